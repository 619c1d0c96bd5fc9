// bench_evaluate: how fast is sawopt::evaluate / evaluate_gradients on the paper's two
// problems, does it allocate, and how does it compare with a straightforward
// implementation (bench/naive_evaluate.hpp: maximal coordinates, dynamic Eigen, explicit
// KKT inverse; gradients by central differences of it)? Prints figures; not a test.
//
//   bench_evaluate [reference-cases.json] [--seconds S] [--runs N]
//   bench_evaluate [reference-cases.json] --profile evaluate|gradients|baseline N
//
// The first form prints the table. The second only runs N calls of one kernel on the
// dual-arm problem (for valgrind --tool=callgrind). The JSON defaults to
// <source dir>/tests/data/reference-cases.json, the source dir taken from __FILE__.
//
// Allocations are counted by replacing every global operator new / delete variant in this
// binary, and also malloc / calloc / realloc / aligned_alloc / posix_memalign / memalign
// (glibc-style interposition onto __libc_*): Eigen's dynamic matrices allocate with
// std::malloc, not operator new, so counting operator new alone would show the baseline
// allocation-free.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <malloc.h>
#include <time.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sawopt/evaluation.hpp"
#include "sawopt/model.hpp"
#include "sawopt/problem.hpp"

#include "alloc_counter.hpp"
#include "timing.hpp"
#include "naive_evaluate.hpp"

// =========================================================================================
// Allocation counting
// =========================================================================================
namespace {
// operator new's calls, counted apart from malloc's (alloc_counter.hpp).
std::atomic<unsigned long long> g_new_calls{0};
using bench::bump;
}  // namespace

namespace {
void* counted_new(std::size_t n) {
  bump(g_new_calls);
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* counted_new_aligned(std::size_t n, std::align_val_t al) {
  bump(g_new_calls);
  if (void* p = __libc_memalign(static_cast<std::size_t>(al), n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted_new(n); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted_new(n); } catch (...) { return nullptr; }
}
void* operator new(std::size_t n, std::align_val_t al) { return counted_new_aligned(n, al); }
void* operator new[](std::size_t n, std::align_val_t al) { return counted_new_aligned(n, al); }
void* operator new(std::size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  try { return counted_new_aligned(n, al); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  try { return counted_new_aligned(n, al); } catch (...) { return nullptr; }
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }

namespace {

struct AllocSnapshot {
  unsigned long long news, mallocs;
  static AllocSnapshot now() {
    return {g_new_calls.load(std::memory_order_relaxed),
            bench::malloc_calls()};
  }
  unsigned long long total() const { return news + mallocs; }
};

// =========================================================================================
// The problems, from reference-cases.json (built directly, not through the JSON loader)
// =========================================================================================
using nlohmann::json;

Eigen::Vector2d vec2(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }

sawopt::Interval interval(const json& j) {
  sawopt::Interval iv;
  if (j.is_array() && j.size() == 2) {
    if (j[0].is_number()) iv.lo = j[0].get<double>();
    if (j[1].is_number()) iv.hi = j[1].get<double>();
  }
  return iv;
}

sawopt::Problem problem_from_json(const json& j, const std::string& source) {
  sawopt::Problem p;
  p.name = j.at("name").get<std::string>();
  p.description = j.value("description", std::string());
  p.source = source;
  for (const json& ja : j.at("arms")) {
    sawopt::ArmSpec arm;
    arm.name = ja.at("name").get<std::string>();
    const json& base = ja.at("base");
    arm.p_WB = vec2(base.at("position"));
    arm.base_angle = base.value("angle", 0.0);
    int k = 0;
    for (const json& jl : ja.at("links")) {
      sawopt::LinkSpec link;
      link.name = jl.value("name", std::to_string(k++));
      link.length = jl.at("length").get<double>();
      link.mass = jl.at("mass").get<double>();
      const json& com = jl.at("com");
      link.p_Lcom = com.is_number() ? Eigen::Vector2d(com.get<double>(), 0.0) : vec2(com);
      link.inertia = jl.at("inertia").get<double>();
      arm.links.push_back(link);
    }
    k = 0;
    for (const json& jj : ja.at("joints")) {
      sawopt::JointSpec joint;
      joint.name = jj.value("name", std::to_string(k++));
      if (jj.contains("limits")) joint.limits = interval(jj.at("limits"));
      arm.joints.push_back(joint);
    }
    if (arm.joints.size() != arm.links.size() + 1)
      throw std::runtime_error(p.name + ": arm " + arm.name + ": need len(links)+1 joints");
    const json& grasp = ja.at("grasp");
    arm.p_TG = vec2(grasp.at("point"));
    arm.grasp_angle = grasp.value("angle", 0.0);
    p.arms.push_back(arm);
  }
  const json& jt = j.at("tool");
  p.tool.name = jt.value("name", std::string("tool"));
  p.tool.mass = jt.at("mass").get<double>();
  p.tool.p_Tcom = vec2(jt.at("com"));
  p.tool.inertia = jt.at("inertia").get<double>();
  p.tool.blade.p_T_from = vec2(jt.at("blade").at("from"));
  p.tool.blade.p_T_to = vec2(jt.at("blade").at("to"));
  const json& task = j.at("task");
  p.task.n_W = vec2(task.at("direction")).normalized();
  p.task.speed = task.at("speed").get<double>();
  p.task.restitution = task.value("restitution", 0.0);
  if (task.contains("chip") && !task.at("chip").is_null()) {
    sawopt::ChipSpec chip;
    chip.inertia = task.at("chip").at("inertia").get<double>();
    chip.r_W = vec2(task.at("chip").at("lever"));
    p.task.chip = chip;
  }
  if (task.contains("workspace")) {
    p.task.workspace.x = interval(task.at("workspace").at("x"));
    p.task.workspace.y = interval(task.at("workspace").at("y"));
  }
  if (task.contains("tool_angle")) p.task.tool_angle = interval(task.at("tool_angle"));
  return p;
}

struct Posture {
  Eigen::VectorXd q;
  double s = 0;
};

struct Case {
  sawopt::Problem problem;
  Posture posture;
  double expected_F_imp = 0, expected_w_ii = 0;
  Eigen::VectorXd expected_joint_impulses;
};

Case load_case(const json& doc, const std::string& name, const std::string& source) {
  for (const json& c : doc.at("cases")) {
    if (c.at("problem").at("name").get<std::string>() != name) continue;
    Case out;
    out.problem = problem_from_json(c.at("problem"), source);
    const int nj = out.problem.num_joints();
    out.posture.q.resize(nj);
    int i = 0;
    for (const sawopt::ArmSpec& arm : out.problem.arms)
      for (const json& v : c.at("posture").at("joints").at(arm.name)) out.posture.q[i++] = v.get<double>();
    if (i != nj) throw std::runtime_error(name + ": posture has the wrong number of joints");
    out.posture.s = c.at("posture").at("blade").get<double>();
    const json& e = c.at("expected");
    out.expected_F_imp = e.at("F_imp").get<double>();
    out.expected_w_ii = e.at("w_ii").get<double>();
    out.expected_joint_impulses.resize(2 * nj);
    i = 0;
    for (const json& ji : e.at("joint_impulses")) {
      out.expected_joint_impulses[i++] = ji.at("impulse").at(0).get<double>();
      out.expected_joint_impulses[i++] = ji.at("impulse").at(1).get<double>();
    }
    return out;
  }
  throw std::runtime_error(source + ": no case named " + name);
}

// =========================================================================================
// A ring of 64 nearby valid postures
// =========================================================================================
constexpr int kRing = 64;

double unwrap_near(double angle, double reference) {
  return angle + 2 * M_PI * std::round((reference - angle) / (2 * M_PI));
}

// Arm 0's joints (all, the wrist included) and s are perturbed; every other arm is put
// back on the tool by closed-form two-link inverse kinematics on the same elbow branch, so
// each posture of a closed chain closes to round-off (a closed chain with an arm of other
// than two links is refused).
std::vector<Posture> make_ring(const sawopt::Problem& pb, const Posture& p0) {
  std::vector<Posture> ring;
  for (int r = 0; r < kRing; ++r) {
    const double t = 2 * M_PI * r / kRing;
    Posture p = p0;
    const int n0 = static_cast<int>(pb.arms[0].joints.size());
    for (int k = 0; k < n0; ++k) p.q[k] += 0.01 * std::sin(t * (k + 1) + 0.7 * k);
    p.s = std::clamp(p0.s + 0.01 * std::sin(t), 0.0, 1.0);
    if (pb.arms.size() > 1) {
      // tool pose from arm 0
      const sawopt::ArmSpec& a0 = pb.arms[0];
      double theta = a0.base_angle;
      Eigen::Vector2d tip = a0.p_WB;
      for (std::size_t k = 0; k < a0.links.size(); ++k) {
        theta += p.q[k];
        tip += a0.links[k].length * Eigen::Vector2d(std::cos(theta), std::sin(theta));
      }
      const double phi = theta + p.q[a0.links.size()] - a0.grasp_angle;
      const Eigen::Matrix2d R = Eigen::Rotation2Dd(phi).toRotationMatrix();
      const Eigen::Vector2d p_WT = tip - R * a0.p_TG;
      int offset = n0;
      for (std::size_t a = 1; a < pb.arms.size(); ++a) {
        const sawopt::ArmSpec& arm = pb.arms[a];
        if (arm.links.size() != 2)
          throw std::runtime_error(pb.name + ": ring postures need two-link arms");
        const double l0 = arm.links[0].length, l1 = arm.links[1].length;
        const Eigen::Vector2d d = Eigen::Rotation2Dd(-arm.base_angle).toRotationMatrix() *
                                  (p_WT + R * arm.p_TG - arm.p_WB);
        const double c1 = (d.squaredNorm() - l0 * l0 - l1 * l1) / (2 * l0 * l1);
        if (std::abs(c1) > 1) throw std::runtime_error(pb.name + ": ring posture unreachable");
        const double q1 = std::copysign(std::acos(c1), p0.q[offset + 1]);
        const double q0 = std::atan2(d.y(), d.x()) - std::atan2(l1 * std::sin(q1), l0 + l1 * std::cos(q1));
        const double q2 = phi + arm.grasp_angle - (arm.base_angle + q0 + q1);
        p.q[offset] = unwrap_near(q0, p0.q[offset]);
        p.q[offset + 1] = q1;
        p.q[offset + 2] = unwrap_near(q2, p0.q[offset + 2]);
        offset += 3;
      }
    }
    ring.push_back(p);
  }
  return ring;
}

// =========================================================================================
// Timing
// =========================================================================================
using bench::calibrate;
using bench::g_sink;
using bench::ns_per_call;
using bench::Sample;
using bench::Stats;
using bench::stats;
using bench::time_pair;
using Clock = bench::Clock;

// Every allocation: operator new's and malloc's (this binary's operator new does not call malloc).
template <class F>
double allocs_per_call(F& body, long iters) {
  return bench::allocs_per_call(body, iters, [] { return AllocSnapshot::now().total(); });
}

double rel(double a, double b) {
  const double scale = std::max({std::abs(a), std::abs(b), 1e-300});
  return std::abs(a - b) / scale;
}
double rel_vec(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b) {
  const double scale = std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), 1e-300});
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (f >> a >> b >> c) return a + " " + b + " " + c;
  return "?";
}

std::string fmt_allocs(double x) {
  char buf[32];
  if (x == std::floor(x)) std::snprintf(buf, sizeof buf, "%.0f", x);
  else std::snprintf(buf, sizeof buf, "%.2f", x);
  return buf;
}

// Per problem: everything the table and the checks need.
struct Row {
  std::string problem, what;
  Stats prod, base;
  double allocs_prod = 0, allocs_base = 0;
  bool fd = false;
};

struct Checks {
  double F = 0, w = 0, S = 0, impulses = 0;     // production vs baseline, over the rings
  double ref_F = 0, ref_w = 0, ref_impulses = 0;  // production vs reference-cases.json
  double grad_F = 0, grad_w = 0;                // exact vs baseline FD gradients
  double closure = 0;                           // largest closure residual of a ring posture
  int postures = 0;
};

[[noreturn]] void fail(const std::string& why) {
  std::fprintf(stderr, "bench_evaluate: error: %s\n", why.c_str());
  std::exit(1);
}

void check_problem(const Case& c, const sawopt::Model& model, sawopt::Data& ws,
                   const std::vector<Posture>& ring, Checks& ck) {
  const sawopt::Problem& pb = model.problem();
  const int nc = model.num_coordinates();
  Eigen::VectorXd dF(nc), dw(nc), fdF, fdw;
  for (int r = 0; r < kRing; ++r) {
    const Posture& p = ring[r];
    const sawopt::Evaluation& e = sawopt::evaluate(model, ws, p.q, p.s);
    if (e.status != sawopt::EvalStatus::ok)
      fail(pb.name + ": ring posture " + std::to_string(r) + ": production status " + sawopt::to_string(e.status));
    const bench::NaiveResult nr = bench::naive_evaluate(pb, p.q, p.s);
    if (!nr.ok) fail(pb.name + ": ring posture " + std::to_string(r) + ": baseline failed");
    ck.closure = std::max(ck.closure, e.closure_residual);
    ck.F = std::max(ck.F, rel(e.F_imp, nr.F_imp));
    ck.w = std::max(ck.w, rel(e.w_ii, nr.w_ii));
    ck.S = std::max(ck.S, rel_vec(e.S, nr.S));
    ck.impulses = std::max(ck.impulses, rel_vec(e.joint_impulses_W, nr.joint_impulses));
    const sawopt::MeasureGradients g = sawopt::evaluate_gradients(model, ws, p.q, p.s, dF, dw);
    if (g.status != sawopt::EvalStatus::ok) fail(pb.name + ": evaluate_gradients failed");
    if (!bench::naive_gradients(pb, p.q, p.s, fdF, fdw)) fail(pb.name + ": baseline FD failed");
    ck.grad_F = std::max(ck.grad_F, rel_vec(dF, fdF));
    ck.grad_w = std::max(ck.grad_w, rel_vec(dw, fdw));
    ++ck.postures;
  }
  const double tol = 1e-9;
  if (ck.F > tol || ck.w > tol || ck.S > tol || ck.impulses > tol) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s: production and baseline disagree: max rel diff F_imp %.2e, w_ii %.2e, "
                  "S %.2e, joint impulses %.2e (tolerance 1e-9)",
                  pb.name.c_str(), ck.F, ck.w, ck.S, ck.impulses);
    fail(buf);
  }
  const sawopt::Evaluation& e = sawopt::evaluate(model, ws, c.posture.q, c.posture.s);
  ck.ref_F = std::max(ck.ref_F, rel(e.F_imp, c.expected_F_imp));
  ck.ref_w = std::max(ck.ref_w, rel(e.w_ii, c.expected_w_ii));
  ck.ref_impulses = std::max(ck.ref_impulses, rel_vec(e.joint_impulses_W, c.expected_joint_impulses));
}

void bench_problem(const Case& c, double seconds, int runs, std::vector<Row>& rows, Checks& ck) {
  // Construction first: allocations are counted from the first call after it.
  const sawopt::Model model(c.problem);
  sawopt::Data ws(model);
  const sawopt::Problem& pb = model.problem();
  const std::vector<Posture> ring = make_ring(pb, c.posture);
  const int nc = model.num_coordinates();
  Eigen::VectorXd dF(nc), dw(nc), fdF(nc), fdw(nc);

  auto prod_eval = [&](long iters) {
    double acc = 0;
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      const sawopt::Evaluation& e = sawopt::evaluate(model, ws, p.q, p.s);
      acc += e.F_imp + e.w_ii + e.joint_impulses_W.sum();
    }
    g_sink = g_sink + acc;
  };
  auto prod_grad = [&](long iters) {
    double acc = 0;
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      const sawopt::MeasureGradients g = sawopt::evaluate_gradients(model, ws, p.q, p.s, dF, dw);
      acc += g.F_imp + g.w_ii + dF.sum() + dw.sum();
    }
    g_sink = g_sink + acc;
  };
  auto base_eval = [&](long iters) {
    double acc = 0;
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      const bench::NaiveResult r = bench::naive_evaluate(pb, p.q, p.s);
      acc += r.F_imp + r.w_ii + r.joint_impulses.sum();
    }
    g_sink = g_sink + acc;
  };
  auto base_grad = [&](long iters) {
    double acc = 0;
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      bench::naive_gradients(pb, p.q, p.s, fdF, fdw);
      const bench::NaiveResult r = bench::naive_evaluate(pb, p.q, p.s);  // the values too
      acc += r.F_imp + r.w_ii + fdF.sum() + fdw.sum();
    }
    g_sink = g_sink + acc;
  };

  Row ev{pb.name, "F_imp,w_ii,S", {}, {}, 0, 0, false};
  Row gr{pb.name, "+ gradients (exact)", {}, {}, 0, 0, true};
  // Allocations, from the very first calls after construction.
  ev.allocs_prod = allocs_per_call(prod_eval, 1024);
  gr.allocs_prod = allocs_per_call(prod_grad, 1024);
  ev.allocs_base = allocs_per_call(base_eval, 128);
  gr.allocs_base = allocs_per_call(base_grad, 16);

  check_problem(c, model, ws, ring, ck);

  time_pair(prod_eval, base_eval, seconds, runs, ev.prod, ev.base);
  time_pair(prod_grad, base_grad, seconds, runs, gr.prod, gr.base);
  rows.push_back(ev);
  rows.push_back(gr);

  // The stroke: the same problem with a max_rate (3 rad/s) on every joint, so that
  // evaluate() also computes the stroke's least peak rate ratio; its baseline is evaluate()
  // of the problem without rates (the ratio below 1 is the stroke's share of the cost).
  sawopt::Problem limited = c.problem;
  for (sawopt::ArmSpec& arm : limited.arms)
    for (sawopt::JointSpec& j : arm.joints) j.max_rate = 3.0;
  const sawopt::Model rated(limited);
  sawopt::Data rated_ws(rated);
  auto stroke_eval = [&](long iters) {
    double acc = 0;
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      const sawopt::Evaluation& e = sawopt::evaluate(rated, rated_ws, p.q, p.s);
      acc += e.F_imp + e.stroke.peak_rate_ratio + e.stroke.joint_rates.sum();
    }
    g_sink = g_sink + acc;
  };
  Row st{pb.name, "+ stroke (max_rate)", {}, {}, 0, 0, false};
  st.allocs_prod = allocs_per_call(stroke_eval, 1024);
  st.allocs_base = ev.allocs_prod;
  time_pair(stroke_eval, prod_eval, seconds, runs, st.prod, st.base);
  rows.push_back(st);
}

int profile(const Case& c, const std::string& what, long iters) {
  const sawopt::Model model(c.problem);
  sawopt::Data ws(model);
  const std::vector<Posture> ring = make_ring(model.problem(), c.posture);
  Eigen::VectorXd dF(model.num_coordinates()), dw(model.num_coordinates()), fdF, fdw;
  double acc = 0;
  if (what == "evaluate") {
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      acc += sawopt::evaluate(model, ws, p.q, p.s).F_imp;
    }
  } else if (what == "gradients") {
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      acc += sawopt::evaluate_gradients(model, ws, p.q, p.s, dF, dw).F_imp + dF[0];
    }
  } else if (what == "baseline") {
    for (long i = 0; i < iters; ++i) {
      const Posture& p = ring[i & (kRing - 1)];
      acc += bench::naive_evaluate(model.problem(), p.q, p.s).F_imp;
    }
  } else {
    fail("--profile wants evaluate, gradients or baseline, got " + what);
  }
  g_sink = acc;
  std::printf("profile %s on %s: %ld calls, sink %.6g\n", what.c_str(), c.problem.name.c_str(),
              iters, acc);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::filesystem::path data =
        std::filesystem::path(__FILE__).parent_path().parent_path() / "tests" / "data" /
        "reference-cases.json";
    double seconds = 0.2;
    int runs = 7;
    std::string profile_what;
    long profile_iters = 0;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--seconds" && i + 1 < argc) seconds = std::stod(argv[++i]);
      else if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::stoi(argv[++i]));
      else if (a == "--profile" && i + 2 < argc) {
        profile_what = argv[++i];
        profile_iters = std::stol(argv[++i]);
      } else if (a == "-h" || a == "--help") {
        std::printf("usage: %s [reference-cases.json] [--seconds S] [--runs N] "
                    "[--profile evaluate|gradients|baseline N]\n", argv[0]);
        return 0;
      } else if (!a.empty() && a[0] != '-') data = a;
      else fail("unknown argument " + a);
    }

    std::ifstream in(data);
    if (!in) fail("cannot read " + data.string());
    const json doc = json::parse(in);
    const Case single = load_case(doc, "paper-single-arm", data.string());
    const Case dual = load_case(doc, "paper-dual-arm", data.string());
    if (!profile_what.empty()) return profile(dual, profile_what, profile_iters);

#if defined(NDEBUG) && defined(__OPTIMIZE__)
    const char* build = "Release";
#else
    const char* build = "NOT an optimised NDEBUG build";
#endif
#if defined(__clang__)
    const char* compiler = "clang++ " __clang_version__;
#elif defined(__GNUC__)
    const char* compiler = "g++ " __VERSION__;
#else
    const char* compiler = "unknown compiler";
#endif
    const std::string load_before = load_average();

    std::vector<Row> rows;
    Checks ck;
    bench_problem(single, seconds, runs, rows, ck);
    bench_problem(dual, seconds, runs, rows, ck);

    std::printf("sawopt bench_evaluate (%s, %s, 1 thread)\n", build, compiler);
    std::printf("  %d runs of ~%.2g s per figure after a warm-up, production and baseline "
                "interleaved; median [min] ns per call;\n  a ring of %d nearby valid postures "
                "(arm 0 joints +-0.01 rad, s +-0.01, other arms closed by IK)\n",
                runs, seconds, kRing);
    std::printf("  load average before %s, after %s\n\n", load_before.c_str(),
                load_average().c_str());
    std::printf("%-18s %-21s %21s %24s %8s   %s\n", "problem", "what", "production ns",
                "baseline ns", "ratio", "allocs/call (prod, base)");
    for (const Row& r : rows) {
      char prod[64], base[64];
      std::snprintf(prod, sizeof prod, "%.0f [%.0f]", r.prod.median, r.prod.min);
      std::snprintf(base, sizeof base, "%.0f [%.0f]%s", r.base.median, r.base.min, r.fd ? " (FD)" : "");
      std::printf("%-18s %-21s %21s %24s %7.1fx   %s, %s\n", r.problem.c_str(), r.what.c_str(),
                  prod, base, r.base.median / r.prod.median, fmt_allocs(r.allocs_prod).c_str(),
                  fmt_allocs(r.allocs_base).c_str());
    }
    std::printf("\nthread CPU time (the same runs; excludes time descheduled by other load)\n");
    std::printf("%-18s %-21s %21s %24s %8s   %s\n", "problem", "what", "production ns",
                "baseline ns", "ratio", "load factor wall/cpu (prod, base)");
    for (const Row& r : rows) {
      char prod[64], base[64];
      std::snprintf(prod, sizeof prod, "%.0f [%.0f]", r.prod.cpu_median, r.prod.cpu_min);
      std::snprintf(base, sizeof base, "%.0f [%.0f]%s", r.base.cpu_median, r.base.cpu_min, r.fd ? " (FD)" : "");
      std::printf("%-18s %-21s %21s %24s %7.1fx   %.2f, %.2f\n", r.problem.c_str(), r.what.c_str(),
                  prod, base, r.base.cpu_median / r.prod.cpu_median, r.prod.median / r.prod.cpu_median,
                  r.base.median / r.base.cpu_median);
    }
    // Self-test of the counters: one operator new and one Eigen (std::malloc) allocation.
    AllocSnapshot a0 = AllocSnapshot::now();
    {
      auto* v = new std::vector<int>();
      g_sink = g_sink + static_cast<double>(v->size());
      delete v;
    }
    AllocSnapshot a1 = AllocSnapshot::now();
    {
      Eigen::VectorXd v = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(g_sink != 0) + 7);
      g_sink = g_sink + v.sum();
    }
    AllocSnapshot a2 = AllocSnapshot::now();
    std::printf("\nallocations count every operator new variant and malloc/calloc/realloc/"
                "aligned_alloc/posix_memalign/memalign,\n  from the first call after Model and "
                "Data construction (self-test: new -> %llu, Eigen::VectorXd -> %llu)\n",
                a1.total() - a0.total(), a2.total() - a1.total());
    std::printf("baseline: maximal coordinates, dynamic Eigen per call, (K = [M G^T; G 0]).inverse();"
                " gradients: central FD, 2 evaluations per coordinate (+1 for the values);\n"
                "  + stroke: evaluate() with a max_rate on every joint (the stroke's pivoted QR and exact"
                " minimax included) against evaluate() without\n");

    const double tol = 1e-9;
    const bool agree = ck.F <= tol && ck.w <= tol && ck.S <= tol && ck.impulses <= tol;
    std::printf("\ncheck production vs baseline (%d postures): max rel diff F_imp %.1e, w_ii %.1e, "
                "S %.1e, joint impulses %.1e (tol %.0e): %s\n",
                ck.postures, ck.F, ck.w, ck.S, ck.impulses, tol, agree ? "OK" : "FAIL");
    std::printf("check production vs reference-cases.json: F_imp %.1e, w_ii %.1e, joint impulses %.1e\n",
                ck.ref_F, ck.ref_w, ck.ref_impulses);
    std::printf("check exact vs FD gradients: max rel diff d F_imp %.1e, d w_ii %.1e "
                "(FD step 1e-5: truncation ~1e-10 expected)\n", ck.grad_F, ck.grad_w);
    std::printf("ring postures close to %.1e (<= 1e-6 required)\n", ck.closure);

    bool allocation_free = true;
    for (const Row& r : rows) allocation_free = allocation_free && r.allocs_prod == 0;
    if (!allocation_free) std::printf("WARNING: production allocates per call\n");

    const Row& dual_eval = rows[2];
    const bool met = dual_eval.prod.median <= 500;
    const bool met_cpu = dual_eval.prod.cpu_median <= 500;
    std::printf("target dual-arm evaluate <= 500 ns: %s (steady_clock median %.0f ns, min %.0f ns; "
                "thread CPU time median %.0f ns: %s)\n",
                met ? "MET" : "NOT MET", dual_eval.prod.median, dual_eval.prod.min,
                dual_eval.prod.cpu_median, met_cpu ? "within target" : "over target");
    if (!met && met_cpu)
      std::printf("  (wall time is inflated by load (factor %.2f): re-run on a quiet machine)\n",
                  dual_eval.prod.median / dual_eval.prod.cpu_median);
    return 0;
  } catch (const std::exception& e) {
    fail(e.what());
  }
}
