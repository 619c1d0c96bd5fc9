// The posture figure of a spatial problem (sawopt/spatial_figure.hpp) and `sawopt plot
// posture` on a version-2 file. The bundled planar problems written in space
// (reference::embed_planar) are drawn, and the SVG is read back: its front and top views put
// the joints where the planar engine puts them, at the scale the 0.1 m bar states; the top
// view's external section reaches the largest F(u) over u in the x-y plane, computed here
// from the planar engine's A_W; the top view's internal curves are the planar geometry's. The
// command writes a well-formed SVG, and refuses a posture that does not close (exit 2, the
// words `evaluate` uses, no file), a singular one (exit 3, no file) and views that make no
// sense.

#include <doctest/doctest.h>


#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "reference/spatial_random.hpp"
#include "cli_run.hpp"
#include "test_files.hpp"

#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/geometry.hpp"
#include "sawopt/model.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/spatial_figure.hpp"
#include "sawopt/spatial_io.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using sawopt::test::read_text;
using sawopt::test::write_text;
namespace ref = sawopt::reference;

const fs::path kSource = SAWOPT_SOURCE_DIR;

struct Planar {
  std::string name;
  sawopt::Problem problem;
  sawopt::Posture posture;
};

Planar bundled(const std::string& name) {
  Planar p;
  p.name = name;
  p.problem = sawopt::load_problem(kSource / "problems" / (name + ".json"));
  p.posture = sawopt::load_posture(kSource / "problems" / "postures" / (name + ".json"), p.problem);
  return p;
}

// The part of the SVG that draws one view: from its group's start to the next view's.
std::string view_part(const std::string& svg, const std::string& view) {
  const std::size_t at = svg.find("class=\"view view-" + view + "\"");
  REQUIRE(at != std::string::npos);
  const std::size_t next = svg.find("class=\"view view-", at + 1);
  return svg.substr(at, next == std::string::npos ? std::string::npos : next - at);
}

// (The SVG is scanned by hand, not with std::regex: libstdc++'s regex recurses once per
// character matched, and a path's long d attribute overflows the stack under AddressSanitizer.)

// Every "x,y" pair of numbers in a path's d attribute.
std::vector<Eigen::Vector2d> path_points(const std::string& d) {
  std::vector<Eigen::Vector2d> pts;
  const char* c = d.c_str();
  const char* end = c + d.size();
  while (c < end) {
    if (!(std::isdigit(static_cast<unsigned char>(*c)) || *c == '-' || *c == '.')) {
      ++c;
      continue;
    }
    char* after = nullptr;
    const double x = std::strtod(c, &after);
    if (after == c) {
      ++c;
      continue;
    }
    if (*after != ',') {
      c = after;
      continue;
    }
    char* after_y = nullptr;
    const double y = std::strtod(after + 1, &after_y);
    if (after_y == after + 1) {
      c = after + 1;
      continue;
    }
    pts.emplace_back(x, y);
    c = after_y;
  }
  return pts;
}

// The value of attribute `name` in the tag that starts at `tag` ("" if absent).
std::string attribute(const std::string& svg, std::size_t tag, const std::string& name) {
  const std::size_t close = svg.find('>', tag);
  const std::size_t at = svg.find(" " + name + "=\"", tag);
  if (at == std::string::npos || at > close) return "";
  const std::size_t from = at + name.size() + 3;
  return svg.substr(from, svg.find('"', from) - from);
}

std::vector<std::vector<Eigen::Vector2d>> paths_of_class(const std::string& svg,
                                                         const std::string& cls) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (std::size_t at = svg.find("<path "); at != std::string::npos; at = svg.find("<path ", at + 1)) {
    if (attribute(svg, at, "class") == cls) out.push_back(path_points(attribute(svg, at, "d")));
  }
  return out;
}

std::vector<Eigen::Vector2d> circles_of_class(const std::string& svg, const std::string& cls) {
  std::vector<Eigen::Vector2d> out;
  for (std::size_t at = svg.find("<circle "); at != std::string::npos;
       at = svg.find("<circle ", at + 1)) {
    if (attribute(svg, at, "class") != cls) continue;
    out.emplace_back(std::stod(attribute(svg, at, "cx")), std::stod(attribute(svg, at, "cy")));
  }
  return out;
}

double scale_bar_ppm(const std::string& svg) {
  const std::size_t group = svg.find("class=\"scale-bar-length\"");
  REQUIRE(group != std::string::npos);
  const std::size_t line = svg.find("<line ", group);
  REQUIRE(line != std::string::npos);
  return (std::stod(attribute(svg, line, "x2")) - std::stod(attribute(svg, line, "x1"))) / 0.1;
}

double stated_impulse_per_metre(const std::string& svg) {
  const std::string label = "impulse curves: 1 m = ";
  const std::size_t at = svg.find(label);
  REQUIRE(at != std::string::npos);
  return std::stod(svg.substr(at + label.size(), 32));
}

// Pixels from world points: px = ox + ppm x, py = oy - ppm y (y up), fitted by least
// squares over the pairs. Returns the largest residual (px); ppm and the offsets out.
struct Fit {
  double ppm = 0, ox = 0, oy = 0, worst = 0;
};
Fit fit_similarity(const std::vector<Eigen::Vector2d>& world, const std::vector<Eigen::Vector2d>& px) {
  REQUIRE(world.size() == px.size());
  REQUIRE(world.size() >= 2);
  // Unknowns (ppm, ox, oy); rows px_x = ox + ppm x, px_y = oy - ppm y.
  Eigen::MatrixXd M(2 * world.size(), 3);
  Eigen::VectorXd b(2 * world.size());
  for (std::size_t i = 0; i < world.size(); ++i) {
    M.row(2 * i) << world[i].x(), 1, 0;
    M.row(2 * i + 1) << -world[i].y(), 0, 1;
    b(2 * i) = px[i].x();
    b(2 * i + 1) = px[i].y();
  }
  const Eigen::Vector3d x = M.colPivHouseholderQr().solve(b);
  Fit f{x(0), x(1), x(2), (M * x - b).cwiseAbs().maxCoeff()};
  return f;
}

using sawopt::test::temp_dir;

using Run = sawopt::test::CliRun;

Run run(const std::vector<std::string>& args, const fs::path& cwd) {
  return sawopt::test::run_cli(args, cwd);
}

// Well-formed XML, as far as the figures use it: one root, every tag closed in order,
// attributes quoted, only the five named entities and numeric ones. Empty when well formed.
std::string xml_problem(const std::string& s) {
  std::size_t i = 0;
  if (s.starts_with("<?xml")) {
    i = s.find("?>");
    if (i == std::string::npos) return "unterminated XML declaration";
    i += 2;
  }
  std::vector<std::string> stack;
  int roots = 0;
  // An entity: &amp; &lt; &gt; &quot; &apos; &#DIGITS; &#xHEX;
  const auto entity_at = [&](std::size_t k, std::size_t to) {
    const std::size_t semi = s.find(';', k);
    if (semi == std::string::npos || semi >= to || semi - k > 11) return false;
    const std::string body = s.substr(k + 1, semi - k - 1);
    if (body == "amp" || body == "lt" || body == "gt" || body == "quot" || body == "apos") return true;
    if (body.size() >= 2 && body[0] == '#') {
      const bool hex = body[1] == 'x';
      const std::string digits = body.substr(hex ? 2 : 1);
      if (digits.empty()) return false;
      for (char c : digits) {
        if (!(hex ? std::isxdigit(static_cast<unsigned char>(c)) : std::isdigit(static_cast<unsigned char>(c)))) {
          return false;
        }
      }
      return true;
    }
    return false;
  };
  const auto entities_ok = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = s.find('&', from); k < to; k = s.find('&', k + 1)) {
      if (!entity_at(k, to)) return false;
    }
    return true;
  };
  while (i < s.size()) {
    const std::size_t lt = s.find('<', i);
    const std::size_t text_end = lt == std::string::npos ? s.size() : lt;
    if (!entities_ok(i, text_end)) return "bad entity at byte " + std::to_string(i);
    if (stack.empty() && s.find_first_not_of(" \t\r\n", i) < text_end) return "text outside the root";
    if (lt == std::string::npos) break;
    const std::size_t gt = s.find('>', lt);
    if (gt == std::string::npos) return "unterminated tag";
    const std::string tag = s.substr(lt + 1, gt - lt - 1);
    i = gt + 1;
    if (tag.starts_with("!--")) continue;
    const auto is_name_start = [](char c) {
      return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
    };
    const auto is_name_char = [&](char c) {
      return is_name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' ||
             c == ':' || c == '.';
    };
    const auto name_at = [&](std::size_t k) {  // the name starting at tag[k] ("" if none)
      if (k >= tag.size() || !is_name_start(tag[k])) return std::string();
      std::size_t e = k;
      while (e < tag.size() && is_name_char(tag[e])) ++e;
      return tag.substr(k, e - k);
    };
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = name_at(1);
      if (name.empty() || tag.find_first_not_of(" \t\r\n", 1 + name.size()) != std::string::npos) {
        return "bad tag <" + tag.substr(0, 40);
      }
      if (stack.empty() || stack.back() != name) return "</" + name + "> out of order";
      stack.pop_back();
      continue;
    }
    const std::string element = name_at(0);
    if (element.empty()) return "bad tag <" + tag.substr(0, 40);
    // Attributes: (space name="value")*, then optional space and '/'.
    std::size_t k = element.size();
    bool self_closing = false;
    for (;;) {
      const std::size_t ws = k;
      while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
      if (k == tag.size()) break;
      if (tag[k] == '/' && k + 1 == tag.size()) {
        self_closing = true;
        break;
      }
      const std::string name = name_at(k);
      if (k == ws || name.empty()) return "bad tag <" + tag.substr(0, 40);
      k += name.size();
      if (k + 1 >= tag.size() || tag[k] != '=' || tag[k + 1] != '"') return "bad tag <" + tag.substr(0, 40);
      const std::size_t value_end = tag.find('"', k + 2);
      if (value_end == std::string::npos || tag.find('<', k + 2) < value_end) {
        return "bad tag <" + tag.substr(0, 40);
      }
      k = value_end + 1;
    }
    if (!entities_ok(lt, gt)) return "bad entity in <" + element;
    if (stack.empty()) ++roots;
    if (!self_closing) stack.push_back(element);
  }
  if (!stack.empty()) return "<" + stack.back() + "> is never closed";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

}  // namespace

TEST_CASE("spatial figure: the front and top views put the joints where the planar engine does") {
  for (const std::string name : {"paper-dual-arm", "paper-single-arm", "triple-arm"}) {
    INFO(name);
    const Planar p = bundled(name);
    const sawopt::Model planar(p.problem);
    sawopt::Data data(planar);
    const sawopt::Evaluation& ev = sawopt::evaluate(planar, data, p.posture.q, p.posture.blade);
    REQUIRE(ev.status == sawopt::EvalStatus::ok);
    const sawopt::SpatialModel model(ref::embed_planar(p.problem));
    REQUIRE(model.num_joints() == planar.num_joints());
    const std::string svg = sawopt::spatial_posture_svg(model, p.posture.q, p.posture.blade);
    CHECK(xml_problem(svg) == "");
    const double bar_ppm = scale_bar_ppm(svg);

    for (const std::string view : {"front", "top"}) {
      INFO(view);
      const std::vector<Eigen::Vector2d> px = circles_of_class(view_part(svg, view), "joint");
      REQUIRE(static_cast<int>(px.size()) == planar.num_joints());
      std::vector<Eigen::Vector2d> world;
      for (int j = 0; j < planar.num_joints(); ++j) {
        // Front: (x, z) with z = 0 for every planar joint; top: (x, y).
        const Eigen::Vector2d p_W = ev.p_W_joints.col(j);
        world.emplace_back(p_W.x(), view == "front" ? 0.0 : p_W.y());
      }
      const Fit fit = fit_similarity(world, px);
      CHECK(fit.worst < 0.02);  // pixel coordinates are written with two decimals
      CHECK(fit.ppm > 100);     // a drawing, not a dot
      // One metric scale: the bar's (read to 0.01 px over a bar of tens of pixels).
      CHECK(fit.ppm == doctest::Approx(bar_ppm).epsilon(2e-3));
    }
  }
}

TEST_CASE("spatial figure: the top view's sections are the planar impulse geometry at the stated scale") {
  // single-arm-chip has a chip: F(u) = (1 + e) / (u^T A u + c(u)) with c depending on u.
  for (const std::string name : {"paper-dual-arm", "single-arm-chip"}) {
    INFO(name);
    const Planar p = bundled(name);
    const sawopt::Model planar(p.problem);
    sawopt::Data data(planar);
    const sawopt::Evaluation& ev = sawopt::evaluate(planar, data, p.posture.q, p.posture.blade);
    REQUIRE(ev.status == sawopt::EvalStatus::ok);
    const sawopt::SpatialModel model(ref::embed_planar(p.problem));
    sawopt::SpatialPostureFigureOptions opt;
    opt.samples = 720;
    opt.views = {sawopt::SpatialView::top};
    const std::string svg = sawopt::spatial_posture_svg(model, p.posture.q, p.posture.blade, opt);
    const std::string top = view_part(svg, "top");
    const double per_metre = stated_impulse_per_metre(svg);

    // Pixels per metre and the pixel origin, from the joints.
    const std::vector<Eigen::Vector2d> joints_px = circles_of_class(top, "joint");
    REQUIRE(static_cast<int>(joints_px.size()) == planar.num_joints());
    std::vector<Eigen::Vector2d> world;
    for (int j = 0; j < planar.num_joints(); ++j) world.emplace_back(ev.p_W_joints.col(j));
    const Fit fit = fit_similarity(world, joints_px);
    const double px_per_kg = fit.ppm / per_metre;

    // The external section: its largest radius about its centre (the curve is centrally
    // symmetric, so the centre is the mean of its samples) is max over unit u in the x-y
    // plane of F(u), found here by dense sampling of the planar engine's A_W and chip.
    const auto ext = paths_of_class(top, "external-impulse");
    REQUIRE(ext.size() == 1);
    REQUIRE(ext[0].size() == 720);
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto& q : ext[0]) centre += q / static_cast<double>(ext[0].size());
    double r_px = 0;
    for (const auto& q : ext[0]) r_px = std::max(r_px, (q - centre).norm());
    double F_max = 0;
    const double e = p.problem.task.restitution;
    for (int k = 0; k < 36000; ++k) {
      const double t = 2 * std::numbers::pi * k / 36000;
      const Eigen::Vector2d u(std::cos(t), std::sin(t));
      double c = 0;
      if (p.problem.task.chip) {
        const Eigen::Vector2d& r = p.problem.task.chip->r_W;
        c = std::pow(r.x() * u.y() - r.y() * u.x(), 2) / p.problem.task.chip->inertia;
      }
      F_max = std::max(F_max, (1 + e) / (u.dot(ev.A_W * u) + c));
    }
    CHECK(r_px / px_per_kg == doctest::Approx(F_max).epsilon(1e-3));
    if (!p.problem.task.chip) {
      // Without a chip, the largest F(u) is (1 + e) over the least eigenvalue of A.
      const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(ev.A_W).eigenvalues()(0);
      CHECK(F_max == doctest::Approx((1 + e) / lambda_min).epsilon(1e-6));
    }
    // The centre is C.
    const Eigen::Vector2d C_px(fit.ox + fit.ppm * ev.p_WC.x(), fit.oy - fit.ppm * ev.p_WC.y());
    CHECK((centre - C_px).norm() < 0.05);

    // Sample k of every curve is the planar geometry's sample k (the same directions).
    const sawopt::ImpulseGeometry geo = sawopt::impulse_geometry(planar, ev, 720);
    const auto flip = [](const Eigen::Vector2d& v) { return Eigen::Vector2d(v.x(), -v.y()); };
    double worst = 0;
    for (int k = 0; k < 720; ++k) {
      worst = std::max(worst, (ext[0][k] - C_px - px_per_kg * flip(geo.external.col(k))).norm());
    }
    const auto internal = paths_of_class(top, "internal-impulse");
    REQUIRE(static_cast<int>(internal.size()) == planar.num_joints());
    for (int j = 0; j < planar.num_joints(); ++j) {
      REQUIRE(internal[j].size() == 720);
      for (int k = 0; k < 720; ++k) {
        worst = std::max(worst, (internal[j][k] - joints_px[j] -
                                 px_per_kg * flip(geo.internal[j].col(k))).norm());
      }
    }
    CHECK(worst < 0.1);
  }
}

TEST_CASE("spatial figure: impulses scale with impulse_multiplier, the views follow the options") {
  const Planar p = bundled("paper-dual-arm");
  const sawopt::SpatialModel model(ref::embed_planar(p.problem));
  sawopt::SpatialPostureFigureOptions opt;
  opt.impulse_per_metre = 20.0;
  opt.views = {sawopt::SpatialView::side, sawopt::SpatialView::top};
  const std::string one = sawopt::spatial_posture_svg(model, p.posture.q, p.posture.blade, opt);
  opt.impulse_multiplier = 3;
  const std::string three = sawopt::spatial_posture_svg(model, p.posture.q, p.posture.blade, opt);
  CHECK(one.find("view-front") == std::string::npos);
  CHECK(one.find("view-side") < one.find("view-top"));
  CHECK(stated_impulse_per_metre(one) == 20.0);
  const auto diameter = [](const std::vector<Eigen::Vector2d>& c) {
    double d = 0;
    for (const auto& a : c) {
      for (const auto& b : c) d = std::max(d, (a - b).norm());
    }
    return d;
  };
  const double ppm_one = scale_bar_ppm(one), ppm_three = scale_bar_ppm(three);
  const auto ext1 = paths_of_class(view_part(one, "top"), "external-impulse");
  const auto ext3 = paths_of_class(view_part(three, "top"), "external-impulse");
  REQUIRE(ext1.size() == 1);
  REQUIRE(ext3.size() == 1);
  CHECK(diameter(ext3[0]) / ppm_three == doctest::Approx(3 * diameter(ext1[0]) / ppm_one).epsilon(5e-3));
  CHECK(three.find("impulses x 3") != std::string::npos);
}

TEST_CASE("spatial figure: wrong arguments are refused, naming them") {
  const Planar p = bundled("paper-dual-arm");
  const sawopt::SpatialModel model(ref::embed_planar(p.problem));
  sawopt::SpatialPostureFigureOptions opt;
  opt.views = {sawopt::SpatialView::top, sawopt::SpatialView::top};
  CHECK_THROWS_WITH_AS(sawopt::spatial_posture_svg(model, p.posture.q, p.posture.blade, opt),
                       "SpatialPostureFigureOptions::views holds \"top\" twice",
                       sawopt::ArgumentError);
  opt = {};
  opt.samples = 3;
  CHECK_THROWS_WITH_AS(sawopt::spatial_posture_svg(model, p.posture.q, p.posture.blade, opt),
                       "SpatialPostureFigureOptions::samples must be >= 8, got 3",
                       sawopt::ArgumentError);
  CHECK_THROWS_WITH_AS(sawopt::spatial_posture_svg(model, Eigen::VectorXd::Zero(2), 0.5),
                       ("sawopt::spatial_posture_svg: q has 2 entries, the model needs " +
                        std::to_string(model.num_joints()) + " (SpatialModel::num_joints())")
                           .c_str(),
                       sawopt::ArgumentError);
  CHECK_THROWS_WITH_AS(sawopt::spatial_posture_svg(model, p.posture.q, 1.5),
                       "sawopt::spatial_posture_svg: s (blade fraction) must be in [0, 1], got 1.5",
                       sawopt::ArgumentError);
  Eigen::VectorXd open = p.posture.q;
  open(open.size() - 1) += 0.3;  // the last arm's last joint: the arms no longer meet
  CHECK_THROWS_WITH_AS(sawopt::spatial_posture_svg(model, open, p.posture.blade),
                       "sawopt::spatial_posture_svg: the posture's status is not_closed, not ok",
                       sawopt::ArgumentError);
}

TEST_CASE("spatial figure: plot posture on a version-2 file writes a well-formed SVG") {
  const Planar p = bundled("paper-dual-arm");
  const fs::path dir = temp_dir();
  write_text(dir / "p.json", sawopt::to_json(ref::embed_planar(p.problem)).dump(2));
  write_text(dir / "q.json", sawopt::to_json(p.posture, p.problem).dump(2));

  const Run r = run({"plot", "posture", "p.json", "--posture", "q.json", "-o", "out.svg",
                     "--scale-impulses", "2", "--title", "in space"},
                    dir);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.err == "");
  CHECK(r.out == "");
  const std::string svg = read_text(dir / "out.svg");
  CHECK(xml_problem(svg) == "");
  // The checker itself tells well-formed from not.
  CHECK(xml_problem(R"(<svg a="1"><g/><t>x &amp; &#38; &#x26;</t></svg>)") == "");
  CHECK(xml_problem("<svg><g></svg>") != "");
  CHECK(xml_problem("<svg a=1></svg>") != "");
  CHECK(xml_problem("<svg>&bogus;</svg>") != "");
  CHECK(xml_problem("<svg></svg><svg></svg>") != "");
  CHECK(xml_problem("<svg><g></g>") != "");
  CHECK(svg.find("in space: posture and impulse sections") != std::string::npos);
  for (const std::string view : {"front", "side", "top"}) {
    CHECK(svg.find("class=\"view view-" + view + "\"") != std::string::npos);
  }
  // What the library draws, byte for byte.
  const sawopt::SpatialModel model(ref::embed_planar(p.problem));
  sawopt::SpatialPostureFigureOptions opt;
  opt.impulse_multiplier = 2;
  opt.title = "in space";
  CHECK(svg == sawopt::spatial_posture_svg(model, p.posture.q, p.posture.blade, opt));

  const Run one = run({"plot", "posture", "p.json", "--posture", "q.json", "--views", "top,front"}, dir);
  REQUIRE_MESSAGE(one.code == 0, one.err);
  CHECK(xml_problem(one.out) == "");
  CHECK(one.out.find("view-side") == std::string::npos);
  CHECK(one.out.find("view-top") < one.out.find("view-front"));
}

TEST_CASE("spatial figure: plot posture refuses what evaluate refuses, and views that make no sense") {
  const Planar p = bundled("paper-dual-arm");
  const fs::path dir = temp_dir();
  write_text(dir / "p.json", sawopt::to_json(ref::embed_planar(p.problem)).dump(2));
  sawopt::Posture open = p.posture;
  open.q(open.q.size() - 1) += 0.3;
  write_text(dir / "open.json", sawopt::to_json(open, p.problem).dump(2));

  const Run plot = run({"plot", "posture", "p.json", "--posture", "open.json", "-o", "out.svg"}, dir);
  const Run eval = run({"evaluate", "p.json", "--posture", "open.json"}, dir);
  CHECK(plot.code == 2);
  CHECK(eval.code == 2);
  CHECK(plot.err.find("posture does not close") != std::string::npos);
  CHECK(plot.err == eval.err);
  CHECK(!fs::exists(dir / "out.svg"));

  write_text(dir / "q.json", sawopt::to_json(p.posture, p.problem).dump(2));
  const Run twice =
      run({"plot", "posture", "p.json", "--posture", "q.json", "--views", "top,top", "-o", "out.svg"}, dir);
  CHECK(twice.code == 2);
  CHECK(twice.err == "sawopt: plot posture: --views names top twice\n");
  CHECK(!fs::exists(dir / "out.svg"));
  const Run unknown = run({"plot", "posture", "p.json", "--posture", "q.json", "--views", "back"}, dir);
  CHECK(unknown.code == 2);

  // A singular posture (one joint about z, the blade along its axis, n across it: C cannot
  // move along n): exit 3, as evaluate, and no file.
  sawopt::SpatialProblem axis;
  axis.name = "on-the-axis";
  sawopt::SpatialArm arm;
  arm.name = "arm";
  arm.joints.push_back({"j", {}, Eigen::Vector3d::UnitZ(), {}, {}, 0});
  arm.links.push_back({"l", 1.0, {0.1, 0, 0}, {0.01, 0, 0, 0.01, 0, 0.01}});
  axis.arms.push_back(arm);
  axis.tool = {"tool", 1.0, {0.2, 0, 0}, {0.01, 0, 0, 0.01, 0, 0.01}, {0, 0, 0}, {0, 0, 1}};
  axis.task.n_W = {1, 0, 0};
  axis.task.speed = 1;
  write_text(dir / "axis.json", sawopt::to_json(axis).dump(2));
  write_text(dir / "axis-q.json", R"({"joints": {"arm": [0]}, "blade": 0.5})");
  const Run singular =
      run({"plot", "posture", "axis.json", "--posture", "axis-q.json", "-o", "out.svg"}, dir);
  const Run singular_eval = run({"evaluate", "axis.json", "--posture", "axis-q.json"}, dir);
  CHECK(singular.code == 3);
  CHECK(singular_eval.code == 3);
  CHECK(singular.err.find("sawopt: singular posture: axis-q.json") == 0);
  CHECK(!fs::exists(dir / "out.svg"));

  const fs::path planar = kSource / "problems" / "paper-dual-arm.json";
  const fs::path posture = kSource / "problems" / "postures" / "paper-dual-arm.json";
  const Run flat = run({"plot", "posture", planar.string(), "--posture", posture.string(),
                        "--views", "top", "-o", "out.svg"},
                       dir);
  CHECK(flat.code == 2);
  CHECK(flat.err == "sawopt: plot posture: --views picks the views of a version 2 (spatial) "
                    "problem; " + planar.string() + " is a planar one\n");
  CHECK(!fs::exists(dir / "out.svg"));
}

TEST_CASE("spatial figure: random arms in space, every view projects the joints and cuts the section") {
  std::mt19937_64 rng(515);
  ref::SpatialRandomOptions options;
  options.chip_probability = 0;  // F(u) = (1 + e) / (u^T A u): its largest is 1 over A's least eigenvalue
  int drawn = 0, sections = 0;
  for (int trial = 0; trial < 12 && drawn < 4; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
    const sawopt::SpatialModel model(c.problem);
    sawopt::SpatialData data(model);
    const sawopt::SpatialEvaluation ev = sawopt::evaluate(model, data, c.q, c.s);
    if (ev.status != sawopt::EvalStatus::ok) continue;
    ++drawn;
    CAPTURE(trial);
    sawopt::SpatialPostureFigureOptions opt;
    opt.samples = 720;
    const std::string svg = sawopt::spatial_posture_svg(model, c.q, c.s, opt);
    CHECK(xml_problem(svg) == "");
    const double bar_ppm = scale_bar_ppm(svg);
    const double per_metre = stated_impulse_per_metre(svg);
    const double e = c.problem.task.restitution;
    for (const sawopt::SpatialView view :
         {sawopt::SpatialView::front, sawopt::SpatialView::side, sawopt::SpatialView::top}) {
      CAPTURE(sawopt::to_string(view));
      const std::string part = view_part(svg, sawopt::to_string(view));
      // The view's axes, written out here: front (x, z), side (y, z), top (x, y).
      const int h = view == sawopt::SpatialView::side ? 1 : 0;
      const int v = view == sawopt::SpatialView::top ? 1 : 2;
      const std::vector<Eigen::Vector2d> px = circles_of_class(part, "joint");
      REQUIRE(static_cast<int>(px.size()) == model.num_joints());
      std::vector<Eigen::Vector2d> world;
      for (int j = 0; j < model.num_joints(); ++j) {
        world.emplace_back(ev.p_W_joints(h, j), ev.p_W_joints(v, j));
      }
      const Fit fit = fit_similarity(world, px);
      CHECK(fit.worst < 0.02);
      CHECK(fit.ppm == doctest::Approx(bar_ppm).epsilon(2e-3));

      // The external section: largest radius (1 + e) / lambda_min of A's block in the plane,
      // unless it runs out of the view (then it is drawn clipped).
      Eigen::Matrix2d A;
      A << ev.A_W(h, h), ev.A_W(h, v), ev.A_W(v, h), ev.A_W(v, v);
      const double F_max =
          (1 + e) / Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(A).eigenvalues()(0);
      if (F_max > 8 * ev.F_imp / c.problem.task.speed) continue;
      const auto ext = paths_of_class(part, "external-impulse");
      REQUIRE(ext.size() == 1);
      const Eigen::Vector2d C_px(fit.ox + fit.ppm * ev.p_WC(h), fit.oy - fit.ppm * ev.p_WC(v));
      double r_px = 0;
      for (const auto& q : ext[0]) r_px = std::max(r_px, (q - C_px).norm());
      CHECK(r_px * per_metre / fit.ppm == doctest::Approx(F_max).epsilon(2e-3));
      ++sections;
    }
  }
  CHECK(drawn >= 3);
  CHECK(sections >= 6);
}
