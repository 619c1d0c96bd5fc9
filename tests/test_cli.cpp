// The `sawopt` executable as a tested artifact: exit codes and messages word for
// word, every bundled problem, the shared reference cases through the loaders and the
// command, and output files that are complete or absent. The binary is SAWOPT_CLI; it runs
// through std::system with stdout and stderr captured in files.

#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "test_files.hpp"

#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/geometry.hpp"
#include "sawopt/model.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/report.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using sawopt::test::read_text;
using sawopt::test::write_text;

const fs::path kSource = SAWOPT_SOURCE_DIR;
const std::string kUsageHint = "Run with --help for more information.\n";

using sawopt::test::temp_dir;

json read_json(const fs::path& p) { return json::parse(read_text(p)); }

using Run = sawopt::test::CliRun;

// Runs sawopt with `args` in `cwd` (the source directory by default), after `prefix` (a
// command that runs it, e.g. as another user).
Run run(const std::vector<std::string>& args, const fs::path& cwd = kSource,
        const std::string& prefix = "") {
  return sawopt::test::run_cli(args, cwd, prefix);
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// Every number in `doc` is finite and nothing is null (nlohmann writes NaN as null).
void check_all_finite(const json& doc, const std::string& where = "") {
  if (doc.is_null()) {
    FAIL_CHECK("null at " << where);
  } else if (doc.is_number_float()) {
    CHECK_MESSAGE(std::isfinite(doc.get<double>()), "at " << where);
  } else if (doc.is_array()) {
    for (std::size_t i = 0; i < doc.size(); ++i) check_all_finite(doc[i], where + "/" + std::to_string(i));
  } else if (doc.is_object()) {
    for (auto it = doc.begin(); it != doc.end(); ++it) check_all_finite(it.value(), where + "/" + it.key());
  }
}

bool near(double a, double b, double rel = 1e-9, double scale = 0) {
  const double s = std::max({std::abs(a), std::abs(b), scale});
  return std::abs(a - b) <= rel * s;
}

// The bundled problems (the files of problems/ whose "format" is "sawopt.problem", so not
// e.g. a JSON Schema beside them) with their postures; empty when there are none yet.
struct Bundled {
  fs::path problem, posture;  // relative to the source directory
};
std::vector<Bundled> bundled_problems() {
  std::vector<Bundled> out;
  const fs::path dir = kSource / "problems";
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".json") {
      const json doc = json::parse(read_text(e.path()), nullptr, /*allow_exceptions=*/false);
      // A file that does not parse stays in, so that its failure shows.
      if (doc.is_object() && doc.value("format", json()) != "sawopt.problem") continue;
      // Version-2 (spatial) problems: tests/test_spatial_problems.cpp.
      if (doc.is_object() && doc.value("version", json()) == 2) continue;
      const fs::path name = e.path().filename();
      out.push_back({fs::path("problems") / name, fs::path("problems") / "postures" / name});
    }
  }
  std::sort(out.begin(), out.end(), [](const Bundled& a, const Bundled& b) { return a.problem < b.problem; });
  return out;
}

const fs::path kDualProblem = "problems/paper-dual-arm.json";
const fs::path kDualPosture = "problems/postures/paper-dual-arm.json";

bool have_dual() { return fs::exists(kSource / kDualProblem) && fs::exists(kSource / kDualPosture); }

// A dual-arm problem and a posture of it, in memory: the bundled one, or else the dual-arm
// case of the shared reference cases.
std::pair<json, json> dual_arm_case() {
  if (have_dual()) return {read_json(kSource / kDualProblem), read_json(kSource / kDualPosture)};
  const json cases = read_json(kSource / "tests/data/reference-cases.json").at("cases");
  for (const json& c : cases) {
    if (c.at("problem").at("arms").size() == 2) return {c.at("problem"), c.at("posture")};
  }
  FAIL("no dual-arm reference case");
  return {};
}

// Writes the dual-arm problem and its posture (optionally edited) into a fresh directory.
struct Files {
  fs::path dir, problem, posture;
};
Files write_dual(const json& problem, const json& posture) {
  Files f;
  f.dir = temp_dir();
  f.problem = f.dir / "problem.json";
  f.posture = f.dir / "posture.json";
  write_text(f.problem, problem.dump(1));
  write_text(f.posture, posture.dump(1));
  return f;
}

// Checks an `evaluate` document field by field against the library run in-process.
void check_against_library(const json& doc, const fs::path& problem_file, const fs::path& posture_file) {
  const sawopt::Problem problem = sawopt::load_problem(problem_file);
  const sawopt::Posture posture = sawopt::load_posture(posture_file, problem);
  const sawopt::Model model(problem);
  sawopt::Data ws(model);
  const sawopt::Evaluation& ev = sawopt::evaluate(model, ws, posture.q, posture.blade);
  REQUIRE(ev.status == sawopt::EvalStatus::ok);

  CHECK(doc.at("format") == "sawopt.evaluation");
  CHECK(doc.at("version") == 1);
  CHECK(doc.at("problem") == problem.name);
  // Doubles round-trip through the text, so the numbers are the same, not merely close.
  CHECK(doc.at("F_imp").get<double>() == ev.F_imp);
  CHECK(doc.at("w_ii").get<double>() == ev.w_ii);
  CHECK(doc.at("effective_mass").get<double>() == ev.effective_mass);
  CHECK(doc.at("tool_angle").get<double>() == ev.tool_angle);
  CHECK(doc.at("closure_residual").get<double>() == ev.closure_residual);
  CHECK(doc.at("contact_point") == json::array({ev.p_WC.x(), ev.p_WC.y()}));
  CHECK(doc.at("external_impulse") == json::array({ev.F_ext_W.x(), ev.F_ext_W.y()}));

  const json& joints = doc.at("joint_impulses");
  REQUIRE(joints.size() == static_cast<std::size_t>(model.num_joints()));
  std::size_t i = 0;
  for (const sawopt::ArmSpec& arm : problem.arms) {
    for (const sawopt::JointSpec& joint : arm.joints) {
      const json& j = joints[i];
      const Eigen::Vector2d impulse = ev.joint_impulses_W.segment<2>(2 * i);
      CHECK(j.at("arm") == arm.name);
      CHECK(j.at("joint") == joint.name);
      CHECK(j.at("angle").get<double>() == posture.q[i]);
      CHECK(j.at("impulse") == json::array({impulse.x(), impulse.y()}));
      CHECK(j.at("magnitude").get<double>() == impulse.norm());
      ++i;
    }
  }
  const std::vector<std::string> broken = sawopt::violations(model, ev, posture.q);
  CHECK(doc.at("violations") == json(broken));
  CHECK(doc.at("feasible") == broken.empty());

  // The posture object goes straight back into the loader and gives the same posture.
  const sawopt::Posture again = sawopt::parse_posture(doc.at("posture"), problem, "<output>");
  CHECK(again.q == posture.q);
  CHECK(again.blade == posture.blade);
  check_all_finite(doc);
}

}  // namespace

// ---- usage ------------------------------------------------------------------------------

TEST_CASE("cli: no arguments is a usage error") {
  const Run r = run({});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == "A subcommand is required\n" + kUsageHint);
}

TEST_CASE("cli: unknown options and subcommands are usage errors") {
  Run r = run({"--bogus"});
  CHECK(r.code == 2);
  CHECK(r.err == "The following argument was not expected: --bogus\n" + kUsageHint);

  r = run({"frobnicate"});
  CHECK(r.code == 2);
  CHECK(r.err == "The following argument was not expected: frobnicate\n" + kUsageHint);

  const Files f = write_dual(dual_arm_case().first, dual_arm_case().second);
  r = run({"evaluate", f.problem.string(), "--posture", f.posture.string(), "--bogus"});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == "The following argument was not expected: --bogus\n" + kUsageHint);

  r = run({"evaluate", f.problem.string()});
  CHECK(r.code == 2);
  CHECK(r.err == "--posture is required\n" + kUsageHint);

  r = run({"evaluate", f.problem.string(), "--posture", f.posture.string(), "-o", ""});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == "--output: the output path is empty\n" + kUsageHint);

  r = run({"evaluate", f.problem.string(), "--posture", f.posture.string(), "--geometry", "2"});
  CHECK(r.code == 2);
  CHECK(r.err == "--geometry: Value 2 not in range 3 to 100000\n" + kUsageHint);
}

TEST_CASE("cli: --help and --version") {
  Run r = run({"--version"});
  CHECK(r.code == 0);
  CHECK(r.out.rfind("sawopt ", 0) == 0);
  CHECK(r.err == "");

  r = run({"--help"});
  CHECK(r.code == 0);
  CHECK(r.out.find("evaluate") != std::string::npos);
  CHECK(r.out.find("validate") != std::string::npos);

  r = run({"evaluate", "--help"});
  CHECK(r.code == 0);
  CHECK(r.out.find("--posture POSTURE") != std::string::npos);
  CHECK(r.out.find("-o,--output OUT") != std::string::npos);
}

// ---- bad input: exit 2, one line per problem, naming the file and the JSON path -----------

TEST_CASE("cli: missing files") {
  const fs::path dir = temp_dir();
  const std::string missing = (dir / "missing.json").string();
  Run r = run({"validate", missing});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == missing + ": cannot open: No such file or directory\n");

  r = run({"evaluate", missing, "--posture", missing});
  CHECK(r.code == 2);
  CHECK(r.err == missing + ": cannot open: No such file or directory\n");

  const Files f = write_dual(dual_arm_case().first, dual_arm_case().second);
  r = run({"evaluate", f.problem.string(), "--posture", missing});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == missing + ": cannot open: No such file or directory\n");
}

TEST_CASE("cli: a bad problem is refused with every problem named") {
  auto [problem, posture] = dual_arm_case();
  problem["arms"][0]["links"][1]["mass"] = -1;
  const Files one = write_dual(problem, posture);
  const std::string p = one.problem.string();

  Run r = run({"validate", p});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == p + ": /arms/0/links/1/mass: must be > 0, got -1\n");

  r = run({"evaluate", p, "--posture", one.posture.string()});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == p + ": /arms/0/links/1/mass: must be > 0, got -1\n");

  // validate reports all of them, in document order, one line each.
  problem["arms"][1]["links"][0]["length"] = 0;
  const Files two = write_dual(problem, posture);
  r = run({"validate", two.problem.string()});
  CHECK(r.code == 2);
  CHECK(r.err == two.problem.string() + ": /arms/0/links/1/mass: must be > 0, got -1\n" +
                     two.problem.string() + ": /arms/1/links/0/length: must be > 0, got 0\n");
}

TEST_CASE("cli: validate accepts a good problem and says what it holds") {
  const auto [problem, posture] = dual_arm_case();
  const Files f = write_dual(problem, posture);
  const Run r = run({"validate", "problem.json"}, f.dir);
  CHECK(r.code == 0);
  CHECK(r.err == "");
  std::size_t joints = 0;
  for (const json& arm : problem.at("arms")) joints += arm.at("joints").size();
  CHECK(r.out == "problem.json: valid (2 arms, " + std::to_string(joints) + " joints)\n");

  json single = problem;
  single["arms"].erase(1);
  write_text(f.dir / "single.json", single.dump());
  const Run s = run({"validate", "single.json"}, f.dir);
  CHECK(s.code == 0);
  CHECK(s.out == "single.json: valid (1 arm, " +
                     std::to_string(single["arms"][0]["joints"].size()) + " joints)\n");
}

TEST_CASE("cli: validate --posture accepts every bundled problem with its bundled posture") {
  const std::vector<Bundled> all = bundled_problems();
  if (all.empty()) {
    MESSAGE("problems/ holds no bundled problems yet: skipped");
    return;
  }
  for (const Bundled& b : all) {
    CAPTURE(b.problem);
    const Run r = run({"validate", b.problem.string(), "--posture", b.posture.string()});
    CHECK(r.code == 0);
    CHECK(r.err == "");
    const json doc = read_json(kSource / b.problem);
    std::size_t joints = 0;
    for (const json& arm : doc.at("arms")) joints += arm.at("joints").size();
    const std::size_t arms = doc.at("arms").size();
    CHECK(r.out == b.problem.string() + ": valid (" + std::to_string(arms) +
                       (arms == 1 ? " arm, " : " arms, ") + std::to_string(joints) + " joints)\n" +
                       b.posture.string() + ": a feasible posture that closes\n");
  }
}

TEST_CASE("cli: validate --posture refuses a posture that does not read, close or fit its bounds") {
  const auto [problem, posture] = dual_arm_case();
  const std::string arm0 = problem.at("arms").at(0).at("name").get<std::string>();
  const std::string arm1 = problem.at("arms").at(1).at("name").get<std::string>();

  // Does not read: an arm the problem does not have.
  json renamed = posture;
  renamed["joints"]["nobody"] = renamed["joints"][arm1];
  Files f = write_dual(problem, renamed);
  Run r = run({"validate", f.problem.string(), "--posture", f.posture.string()});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == f.posture.string() + ": /joints/nobody: no arm of that name in the problem\n");

  // Does not close: arm 1's shoulder turned by 0.1 rad moves its wrist off the grasp point.
  json moved = posture;
  moved["joints"][arm1][0] = moved["joints"][arm1][0].get<double>() + 0.1;
  f = write_dual(problem, moved);
  r = run({"validate", f.problem.string(), "--posture", f.posture.string()});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  const std::string prefix = f.posture.string() + ": /joints: posture does not close: arm " +
                             json(arm1).dump() + " misses the tool by ";
  CHECK(r.err.rfind(prefix, 0) == 0);
  CHECK(r.err.find("(tolerance 1e-06)\n") != std::string::npos);

  // Outside a joint limit: one arm only (no closure), its first joint past its upper limit.
  json single = problem;
  single["arms"].erase(1);
  json one = posture;
  one["joints"].erase(arm1);
  const double hi = single["arms"][0]["joints"][0]["limits"][1].get<double>();
  one["joints"][arm0][0] = hi + 0.25;
  f = write_dual(single, one);
  r = run({"validate", f.problem.string(), "--posture", f.posture.string()});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  const std::string joint = single["arms"][0]["joints"][0].value("name", std::string("0"));
  const json lo = single["arms"][0]["joints"][0]["limits"][0];
  CHECK(r.err.rfind(f.posture.string() + ": /joints/" + arm0 + "/0: joint " +
                        json(arm0 + "/" + joint).dump() + " is outside its limits [" +
                        json(lo.get<double>()).dump() + ", " + json(hi).dump() + "], got " +
                        json(hi + 0.25).dump() + "\n",
                    0) == 0);

  // Without --posture the same problem is valid.
  r = run({"validate", f.problem.string()});
  CHECK(r.code == 0);

  // Too slow for the stroke: every joint limited to 0.01 rad/s, far below what moving the
  // contact point at task.speed needs. One line per joint beyond its max_rate, each naming
  // it; evaluate lists the same joints as violations (and exits 0).
  json slow = problem;
  for (json& arm : slow["arms"])
    for (json& j : arm["joints"]) j["max_rate"] = 0.01;
  f = write_dual(slow, posture);
  r = run({"validate", f.problem.string(), "--posture", f.posture.string()});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  std::istringstream lines(r.err);
  int too_fast = 0;
  for (std::string line; std::getline(lines, line);) {
    INFO(line);
    CHECK(line.rfind(f.posture.string() + ": /joints/", 0) == 0);
    CHECK(line.find(": the stroke needs joint ") != std::string::npos);
    CHECK(line.find("above its max_rate 0.01 (least peak rate ratio ") != std::string::npos);
    ++too_fast;
  }
  CHECK(too_fast >= 1);
  r = run({"evaluate", f.problem.string(), "--posture", f.posture.string()});
  REQUIRE(r.code == 0);
  const json ev = json::parse(r.out);
  CHECK_FALSE(ev.at("feasible").get<bool>());
  CHECK(static_cast<int>(ev.at("violations").size()) == too_fast);
  for (const json& v : ev.at("violations")) CHECK(v.get<std::string>().rfind("joint_rate:", 0) == 0);
  CHECK(ev.at("stroke").at("peak_rate_ratio").get<double>() > 1);
}

TEST_CASE("cli: a posture with the wrong number of angles") {
  auto [problem, posture] = dual_arm_case();
  const std::string arm = problem["arms"][1]["name"];
  const std::size_t n = posture["joints"][arm].size();
  posture["joints"][arm].erase(n - 1);
  const Files f = write_dual(problem, posture);
  const Run r = run({"evaluate", f.problem.string(), "--posture", f.posture.string()});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == f.posture.string() + ": /joints/" + arm + ": must have " + std::to_string(n) +
                     " angles, got " + std::to_string(n - 1) + "\n");
}

TEST_CASE("cli: a dual-arm posture that does not close") {
  auto [problem, posture] = dual_arm_case();
  const std::string arm = problem["arms"][1]["name"];
  // Turning the second arm's wrist keeps its position and turns its tool angle by 0.01
  // rad, so that arm misses the tool pose by 0.01 exactly (to printing precision).
  json& q = posture["joints"][arm];
  q[q.size() - 1] = q[q.size() - 1].get<double>() + 0.01;
  const Files f = write_dual(problem, posture);
  const Run r = run({"evaluate", f.problem.string(), "--posture", f.posture.string()});
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err == f.posture.string() + ": /joints: posture does not close: arm \"" + arm +
                     "\" misses the tool by 1.0e-02 (tolerance 1e-06)\n");
}

TEST_CASE("cli: a singular posture exits 3") {
  // Two two-link arms stretched along one line and meeting at the tool: the loop
  // constraints lose rank (no joint can move the wrists along the line).
  const json arm_links = json::parse(R"([
      {"length": 0.3, "mass": 1.0, "com": 0.15, "inertia": 0.01},
      {"length": 0.3, "mass": 1.0, "com": 0.15, "inertia": 0.01}])");
  const json arm_joints = json::parse(R"([{"limits": [-3, 3]}, {"limits": [-3, 3]}, {"limits": [-3, 3]}])");
  const double pi = 3.141592653589793;
  json problem = {
      {"format", "sawopt.problem"}, {"version", 1}, {"name", "stretched"},
      {"arms", {{{"name", "right"}, {"base", {{"position", {0.0, 0.0}}, {"angle", 0.0}}},
                 {"links", arm_links}, {"joints", arm_joints},
                 {"grasp", {{"point", {0.0, 0.0}}, {"angle", 0.0}}}},
                {{"name", "left"}, {"base", {{"position", {1.2, 0.0}}, {"angle", pi}}},
                 {"links", arm_links}, {"joints", arm_joints},
                 {"grasp", {{"point", {0.0, 0.0}}, {"angle", pi}}}}}},
      {"tool", {{"mass", 1.0}, {"com", {0.1, 0.0}}, {"inertia", 0.01},
                {"blade", {{"from", {0.0, 0.0}}, {"to", {0.2, 0.0}}}}}},
      {"task", {{"direction", {1.0, 0.0}}, {"speed", 1.0}}}};
  const json posture = {{"joints", {{"right", {0.0, 0.0, 0.0}}, {"left", {0.0, 0.0, 0.0}}}},
                        {"blade", 0.5}};
  const Files f = write_dual(problem, posture);
  const fs::path out = f.dir / "out.json";
  const Run r = run({"evaluate", f.problem.string(), "--posture", f.posture.string(), "-o", out.string()});
  CHECK(r.code == 3);
  CHECK(r.out == "");
  CHECK(r.err == "sawopt: singular posture: " + f.posture.string() +
                     ": the loop constraints lose rank or the effective mass along the cutting "
                     "direction is unbounded, so the measures are not finite\n");
  CHECK_FALSE(fs::exists(out));
}

// ---- output ------------------------------------------------------------------------------

TEST_CASE("cli: evaluate every bundled problem with its posture, checked against the library") {
  const std::vector<Bundled> all = bundled_problems();
  if (all.empty()) {
    MESSAGE("problems/ holds no bundled problems yet: skipped");
    return;
  }
  for (const Bundled& b : all) {
    CAPTURE(b.problem);
    REQUIRE_MESSAGE(fs::exists(kSource / b.posture), "no posture " << b.posture);
    const Run v = run({"validate", b.problem.string()});
    CHECK(v.code == 0);
    CHECK(v.out.rfind(b.problem.string() + ": valid (", 0) == 0);

    const Run r = run({"evaluate", b.problem.string(), "--posture", b.posture.string()});
    REQUIRE_MESSAGE(r.code == 0, r.err);
    CHECK(r.err == "");
    CHECK(r.out.find("NaN") == std::string::npos);
    CHECK(r.out.find("nan") == std::string::npos);
    CHECK(r.out.find("inf") == std::string::npos);
    const json doc = json::parse(r.out);
    check_against_library(doc, kSource / b.problem, kSource / b.posture);
    CHECK_FALSE(doc.contains("geometry"));

    // -o writes exactly what stdout gets, and leaves nothing else in the directory.
    const fs::path dir = temp_dir();
    const fs::path out = dir / "out.json";
    const Run o = run({"evaluate", b.problem.string(), "--posture", b.posture.string(), "-o", out.string()});
    CHECK(o.code == 0);
    CHECK(o.out == "");
    CHECK(o.err == "");
    CHECK(read_text(out) == r.out);
    CHECK(listing(dir) == std::set<std::string>{"out.json"});

    // --geometry K adds the sampled impulse geometries, K points per curve.
    const Run g = run({"evaluate", b.problem.string(), "--posture", b.posture.string(), "--geometry", "12"});
    REQUIRE(g.code == 0);
    const json gd = json::parse(g.out);
    const json& geo = gd.at("geometry");
    CHECK(geo.at("samples") == 12);
    CHECK(geo.at("dynamic_ellipse").size() == 12);
    CHECK(geo.at("external").size() == 12);
    REQUIRE(geo.at("internal").size() == doc.at("joint_impulses").size());
    for (std::size_t j = 0; j < geo.at("internal").size(); ++j) {
      CHECK(geo["internal"][j].at("arm") == doc["joint_impulses"][j].at("arm"));
      CHECK(geo["internal"][j].at("joint") == doc["joint_impulses"][j].at("joint"));
      CHECK(geo["internal"][j].at("curve").size() == 12);
    }
    check_all_finite(gd);
    json without = gd;
    without.erase("geometry");
    CHECK(without == doc);
  }
}

TEST_CASE("cli: -o that cannot be written gives exit 2 and leaves no file behind") {
  const Files f = write_dual(dual_arm_case().first, dual_arm_case().second);
  const std::vector<std::string> args = {"evaluate", f.problem.string(), "--posture", f.posture.string(), "-o"};
  const auto with_out = [&](const fs::path& out) {
    std::vector<std::string> a = args;
    a.push_back(out.string());
    return a;
  };

  SUBCASE("a directory that does not exist") {
    const fs::path out = f.dir / "no-such-dir" / "out.json";
    const Run r = run(with_out(out));
    CHECK(r.code == 2);
    CHECK(r.out == "");
    CHECK(r.err == out.string() + ": cannot write: No such file or directory\n");
    CHECK_FALSE(fs::exists(out.parent_path()));
  }
  SUBCASE("a path below a regular file") {
    const fs::path out = f.problem / "out.json";
    const Run r = run(with_out(out));
    CHECK(r.code == 2);
    CHECK(r.err == out.string() + ": cannot write: Not a directory\n");
  }
  SUBCASE("an existing directory in place of the file") {
    const fs::path out = f.dir / "taken";
    fs::create_directory(out);
    const Run r = run(with_out(out));
    CHECK(r.code == 2);
    CHECK(r.err == out.string() + ": cannot write: Is a directory\n");
    CHECK(fs::is_directory(out));
    CHECK(listing(f.dir) == std::set<std::string>{"posture.json", "problem.json", "taken"});
  }
  SUBCASE("a read-only directory") {
    const fs::path ro = f.dir / "read-only";
    fs::create_directory(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    // Root ignores directory permissions; then run the command as "nobody" if we can.
    std::string as_user;
    if (::access(ro.c_str(), W_OK) == 0 && ::getuid() == 0 && fs::exists("/usr/bin/setpriv")) {
      as_user = "/usr/bin/setpriv --reuid=65534 --regid=65534 --clear-groups ";
    }
    if (::access(ro.c_str(), W_OK) == 0 && as_user.empty()) {
      MESSAGE("running with privileges that ignore directory permissions: read-only case skipped");
    } else {
      const fs::path out = ro / "out.json";
      const Run r = run(with_out(out), kSource, as_user);
      CHECK(r.code == 2);
      CHECK(r.out == "");
      CHECK(r.err == out.string() + ": cannot write: Permission denied\n");
      CHECK(listing(ro).empty());
    }
    fs::permissions(ro, fs::perms::owner_all);
  }
  SUBCASE("an existing file is replaced whole") {
    const fs::path out = f.dir / "out.json";
    write_text(out, std::string(100000, 'x'));  // longer than the output
    const Run r = run(with_out(out));
    CHECK(r.code == 0);
    const Run s = run({"evaluate", f.problem.string(), "--posture", f.posture.string()});
    CHECK(read_text(out) == s.out);
    CHECK(listing(f.dir) == std::set<std::string>{"out.json", "posture.json", "problem.json"});
  }
  SUBCASE("-o - is stdout") {
    const Run r = run({"evaluate", "problem.json", "--posture", "posture.json", "-o", "-"}, f.dir);
    const Run s = run({"evaluate", "problem.json", "--posture", "posture.json"}, f.dir);
    CHECK(r.code == 0);
    CHECK(r.out == s.out);
    CHECK(listing(f.dir) == std::set<std::string>{"posture.json", "problem.json"});
  }
  SUBCASE("a relative path, from the current directory") {
    const Run r = run({"evaluate", "problem.json", "--posture", "posture.json", "-o", "rel.json"}, f.dir);
    CHECK(r.code == 0);
    CHECK(json::parse(read_text(f.dir / "rel.json")).at("format") == "sawopt.evaluation");
  }
}

TEST_CASE("cli: evaluate reproduces the shared reference cases through the loaders") {
  const json cases = read_json(kSource / "tests/data/reference-cases.json").at("cases");
  REQUIRE(cases.size() > 0);
  int n = 0;
  for (const json& c : cases) {
    CAPTURE(n);
    const Files f = write_dual(c.at("problem"), c.at("posture"));
    const Run r = run({"evaluate", f.problem.string(), "--posture", f.posture.string()});
    REQUIRE_MESSAGE(r.code == 0, r.err);
    const json doc = json::parse(r.out);
    const json& x = c.at("expected");
    check_all_finite(doc);

    for (const char* key : {"F_imp", "w_ii", "effective_mass"}) {
      CAPTURE(key);
      CHECK(near(doc.at(key).get<double>(), x.at(key).get<double>()));
    }
    // Angles compare on a scale of one radian; vectors on the scale of their length.
    CHECK(near(doc.at("tool_angle").get<double>(), x.at("tool_angle").get<double>(), 1e-9, 1.0));
    const auto vec_near = [](const json& a, const json& b) {
      const double scale = std::hypot(b.at(0).get<double>(), b.at(1).get<double>());
      return near(a.at(0).get<double>(), b.at(0).get<double>(), 1e-9, scale) &&
             near(a.at(1).get<double>(), b.at(1).get<double>(), 1e-9, scale);
    };
    CHECK(vec_near(doc.at("contact_point"), x.at("contact_point")));
    CHECK(vec_near(doc.at("external_impulse"), x.at("external_impulse")));

    const json& got = doc.at("joint_impulses");
    const json& want = x.at("joint_impulses");
    REQUIRE(got.size() == want.size());
    for (std::size_t j = 0; j < got.size(); ++j) {
      CAPTURE(j);
      CHECK(got[j].at("arm") == want[j].at("arm"));
      CHECK(got[j].at("joint") == want[j].at("joint"));
      CHECK(vec_near(got[j].at("impulse"), want[j].at("impulse")));
      CHECK(near(got[j].at("magnitude").get<double>(), want[j].at("magnitude").get<double>()));
    }
    CHECK(doc.at("violations") == x.at("violations"));
    CHECK(doc.at("feasible") == x.at("feasible"));
    ++n;
  }
  CHECK(n == static_cast<int>(cases.size()));
}

// The area of a curve sampled at the directions t_k = 2 pi k / K about the origin (as the
// external curve is), as the sum of its circular sectors, r_k^2 (2 pi / K) / 2: a route apart
// from the shoelace formula that converges to the same area of a star-shaped curve.
double sector_area(const Eigen::Matrix2Xd& curve) {
  double sum = 0;
  for (Eigen::Index k = 0; k < curve.cols(); ++k) sum += curve.col(k).squaredNorm();
  return 0.5 * sum * 2 * M_PI / static_cast<double>(curve.cols());
}

TEST_CASE("cli: compare reports the knee, the curves' areas and their ratios, checked against the library") {
  const Run r = run({"compare", "problems/paper-single-arm.json", "problems/paper-dual-arm.json",
                     "--at", "0.5", "-0.3", "--at", "0.3", "-0.1"});
  REQUIRE(r.code == 0);
  const json doc = json::parse(r.out);
  check_all_finite(doc);
  REQUIRE(doc.at("points").size() == 2);
  const sawopt::Model single(sawopt::load_problem(kSource / "problems/paper-single-arm.json"));
  const sawopt::Model dual(sawopt::load_problem(kSource / "problems/paper-dual-arm.json"));
  const json& p = doc["points"][0];
  REQUIRE(p["a"]["reachable"] == true);
  REQUIRE(p["b"]["reachable"] == true);
  for (const auto& [side, model] : {std::pair<const char*, const sawopt::Model*>{"a", &single},
                                    {"b", &dual}}) {
    const char* const side_name = side;  // clang 14 cannot capture a structured binding
    INFO(side_name);
    const json& s = p[side];
    // The knee lies on the cell's front, between its two ends.
    CHECK(s["knee"]["F_imp"].get<double>() <= s["best_F_imp"]["F_imp"].get<double>() * (1 + 1e-12));
    CHECK(s["knee"]["F_imp"].get<double>() >= s["least_w_ii"]["F_imp"].get<double>() * (1 - 1e-12));
    CHECK(s["knee"]["w_ii"].get<double>() >= s["least_w_ii"]["w_ii"].get<double>() * (1 - 1e-12));
    // The areas are those of the best-F_imp posture's curves, in the order arm then joint.
    const sawopt::Posture posture =
        sawopt::parse_posture(s["best_F_imp"]["posture"], model->problem(), "<compare>");
    sawopt::Data data(*model);
    const sawopt::Evaluation& ev = sawopt::evaluate(*model, data, posture.q, posture.blade);
    REQUIRE(ev.status == sawopt::EvalStatus::ok);
    const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(*model, ev, 4 * 2880);
    const json& areas = s["impulse_areas"];
    CHECK(areas["samples"] == 2880);
    CHECK(near(areas["external"].get<double>(), sector_area(g.external), 3e-5));
    REQUIRE(areas["internal"].size() == static_cast<std::size_t>(model->num_joints()));
    double largest = 0;
    for (int j = 0; j < model->num_joints(); ++j) {
      const json& a = areas["internal"][j];
      CHECK(a["arm"].get<std::string>() + "/" + a["joint"].get<std::string>() == model->joint_label(j));
      // internal[j] is the linear image S_j (-external): its area is |det S_j| times.
      const Eigen::Matrix2d S_j = ev.S.middleRows<2>(2 * j);
      CHECK(near(a["area"].get<double>(), std::abs(S_j.determinant()) * areas["external"].get<double>(),
                 1e-9, 1e-12 * areas["external"].get<double>()));
      largest = std::max(largest, a["area"].get<double>());
    }
    CHECK(areas["internal_largest"].get<double>() == largest);
  }
  const json& ratio = p["area_ratio_b_over_a"];
  CHECK(near(ratio["external"].get<double>(), p["b"]["impulse_areas"]["external"].get<double>() /
                                                  p["a"]["impulse_areas"]["external"].get<double>()));
  CHECK(near(ratio["internal_largest"].get<double>(),
             p["b"]["impulse_areas"]["internal_largest"].get<double>() /
                 p["a"]["impulse_areas"]["internal_largest"].get<double>()));
  // A's joint impulses at B's external impulse: A's, times F_B / F_A.
  const double scale = p["b"]["best_F_imp"]["F_imp"].get<double>() / p["a"]["best_F_imp"]["F_imp"].get<double>();
  CHECK(near(p["F_imp_ratio_b_over_a"].get<double>(), scale));
  for (std::size_t j = 0; j < 3; ++j) {
    CHECK(near(p["a_at_b_external_impulse"]["joint_impulses"][j]["magnitude"].get<double>(),
               scale * p["a"]["best_F_imp"]["joint_impulses"][j]["magnitude"].get<double>()));
  }
  // Outside the workspace box neither reaches, and there is nothing to compare.
  const json& out = doc["points"][1];
  CHECK(out["a"] == json{{"reachable", false}});
  CHECK(out["b"] == json{{"reachable", false}});
  CHECK_FALSE(out.contains("area_ratio_b_over_a"));
  CHECK_FALSE(out.contains("F_imp_ratio_b_over_a"));
}
