// The figures of sawopt/svg.hpp and `sawopt plot`: well-formed XML (a small checker here,
// and xmllint where it is installed), the elements the figures promise (a circle per joint, a
// path per internal impulse curve, the knee and anchors, hatched and outlined cells), one
// common scale for every impulse curve, a render by rsvg-convert that is not blank (where it
// is installed; CI may not have it), the documents' input errors (read back by
// pareto_from_json() and map_from_json()) and the figures' argument errors word for word,
// and atomic files.

#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "test_files.hpp"

#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/geometry.hpp"
#include "sawopt/model.hpp"
#include "sawopt/pareto.hpp"
#include "sawopt/results_io.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/report.hpp"
#include "sawopt/svg.hpp"
#include "sawopt/workspace_map.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;
using nlohmann::json;
using sawopt::Model;

namespace {

using sawopt::test::read_text;
using sawopt::test::write_text;
using sawopt::test::shell_quote;

const fs::path kSource = SAWOPT_SOURCE_DIR;

using sawopt::test::temp_dir;

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  REQUIRE(status != -1);
  REQUIRE(WIFEXITED(status));
  return WEXITSTATUS(status);
}

bool have(const char* tool) {
  return shell(std::string("command -v ") + tool + " >/dev/null 2>&1") == 0;
}

// ---- a minimal XML well-formedness check ------------------------------------------------
// Balanced, properly nested tags with legal names; attributes quoted, unique per element;
// text and attribute values with no raw '<' and only the five predefined or numeric
// entities; one root element. Returns "" or what is wrong, and where.

bool name_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':'; }
bool name_char(char c) {
  return name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
}

std::string check_entities(const std::string& s, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to; ++i) {
    if (s[i] == '<') return "raw '<' at byte " + std::to_string(i);
    if (s[i] != '&') continue;
    const std::size_t semi = s.find(';', i);
    if (semi == std::string::npos || semi > to) return "unterminated entity at byte " + std::to_string(i);
    const std::string e = s.substr(i + 1, semi - i - 1);
    static const std::set<std::string> named = {"amp", "lt", "gt", "quot", "apos"};
    const bool numeric = e.size() > 1 && e[0] == '#' &&
                         std::all_of(e.begin() + 1, e.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) || c == 'x'; });
    if (!named.count(e) && !numeric) return "unknown entity &" + e + "; at byte " + std::to_string(i);
    i = semi;
  }
  return "";
}

std::string xml_problem(const std::string& s) {
  std::size_t i = 0;
  std::vector<std::string> stack;
  int roots = 0;
  if (s.starts_with("<?xml")) {
    i = s.find("?>");
    if (i == std::string::npos) return "unterminated XML declaration";
    i += 2;
  }
  while (i < s.size()) {
    const std::size_t lt = s.find('<', i);
    const std::size_t text_end = lt == std::string::npos ? s.size() : lt;
    if (std::string e = check_entities(s, i, text_end); !e.empty()) return e;
    if (stack.empty() && s.find_first_not_of(" \t\r\n", i) < text_end) {
      return "text outside the root element at byte " + std::to_string(i);
    }
    if (lt == std::string::npos) break;
    i = lt + 1;
    if (s.compare(i, 3, "!--") == 0) {
      const std::size_t end = s.find("-->", i);
      if (end == std::string::npos) return "unterminated comment";
      i = end + 3;
      continue;
    }
    const bool closing = i < s.size() && s[i] == '/';
    if (closing) ++i;
    const std::size_t name_at = i;
    if (i >= s.size() || !name_start(s[i])) return "bad tag name at byte " + std::to_string(i);
    while (i < s.size() && name_char(s[i])) ++i;
    const std::string name = s.substr(name_at, i - name_at);
    if (closing) {
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (i >= s.size() || s[i] != '>') return "bad closing tag </" + name;
      if (stack.empty() || stack.back() != name) {
        return "</" + name + "> closes <" + (stack.empty() ? std::string("nothing") : stack.back()) + ">";
      }
      stack.pop_back();
      ++i;
      continue;
    }
    std::set<std::string> attrs;
    bool self_closing = false;
    for (;;) {
      const std::size_t before = i;
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (i >= s.size()) return "unterminated tag <" + name;
      if (s[i] == '>') { ++i; break; }
      if (s.compare(i, 2, "/>") == 0) { i += 2; self_closing = true; break; }
      if (i == before) return "no space before an attribute of <" + name + "> at byte " + std::to_string(i);
      const std::size_t an = i;
      if (!name_start(s[i])) return "bad attribute name in <" + name + "> at byte " + std::to_string(i);
      while (i < s.size() && name_char(s[i])) ++i;
      const std::string attr = s.substr(an, i - an);
      if (!attrs.insert(attr).second) return "duplicate attribute " + attr + " in <" + name + ">";
      if (i >= s.size() || s[i] != '=') return "attribute " + attr + " of <" + name + "> has no value";
      ++i;
      if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) return "attribute " + attr + " of <" + name + "> is not quoted";
      const char q = s[i++];
      const std::size_t end = s.find(q, i);
      if (end == std::string::npos) return "unterminated attribute " + attr;
      if (std::string e = check_entities(s, i, end); !e.empty()) return e;
      i = end + 1;
    }
    if (stack.empty()) ++roots;
    if (!self_closing) stack.push_back(name);
  }
  if (!stack.empty()) return "<" + stack.back() + "> is never closed";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

void check_svg(const std::string& svg, const fs::path& dir) {
  CHECK_MESSAGE(xml_problem(svg) == "", xml_problem(svg));
  CHECK(svg.find("viewBox=\"0 0 ") != std::string::npos);
  CHECK(svg.find("xmlns=\"http://www.w3.org/2000/svg\"") != std::string::npos);
  CHECK(svg.find("fill=\"#ffffff\"") != std::string::npos);  // white background
  CHECK(svg.find("nan") == std::string::npos);
  CHECK(svg.find("inf") == std::string::npos);
  if (have("xmllint")) {
    const fs::path f = dir / "check.svg";
    write_text(f, svg);
    CHECK(shell("xmllint --noout " + shell_quote(f.string()) + " 2>" +
                shell_quote((dir / "xmllint.err").string())) == 0);
    CHECK(read_text(dir / "xmllint.err") == "");
  }
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

// Renders `svg` to PNG with rsvg-convert and compares it with a render of an empty SVG of
// the same size: a figure compresses far worse than a white page. Skipped without the tool.
void check_renders(const std::string& svg, const fs::path& dir, const std::string& name) {
  if (!have("rsvg-convert")) {
    MESSAGE("rsvg-convert is not installed: the render of " << name << " is not checked");
    return;
  }
  std::smatch m;
  REQUIRE(std::regex_search(svg, m, std::regex("width=\"([0-9.]+)\" height=\"([0-9.]+)\"")));
  const fs::path fig = dir / (name + ".svg"), png = dir / (name + ".png");
  const fs::path blank = dir / (name + "-blank.svg"), blank_png = dir / (name + "-blank.png");
  write_text(fig, svg);
  write_text(blank, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + m[1].str() +
                        "\" height=\"" + m[2].str() + "\"><rect width=\"100%\" height=\"100%\" "
                        "fill=\"#ffffff\"/></svg>");
  REQUIRE(shell("rsvg-convert -o " + shell_quote(png.string()) + " " + shell_quote(fig.string()) +
                " 2>" + shell_quote((dir / "rsvg.err").string())) == 0);
  CHECK(read_text(dir / "rsvg.err") == "");
  REQUIRE(shell("rsvg-convert -o " + shell_quote(blank_png.string()) + " " +
                shell_quote(blank.string())) == 0);
  const auto size = fs::file_size(png), blank_size = fs::file_size(blank_png);
  INFO(name << ": " << size << " bytes against " << blank_size << " for a blank page");
  CHECK(size > 8000);
  CHECK(size > 5 * blank_size);
}

// The points of an SVG path's d (pairs "x,y" after M and L).
std::vector<std::pair<double, double>> path_points(const std::string& d) {
  std::vector<std::pair<double, double>> pts;
  const std::regex pair("(-?[0-9.]+),(-?[0-9.]+)");
  for (auto it = std::sregex_iterator(d.begin(), d.end(), pair); it != std::sregex_iterator(); ++it) {
    pts.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
  }
  return pts;
}

// The d of every <path> of a class, in document order.
std::vector<std::string> paths_of_class(const std::string& svg, const std::string& cls) {
  std::vector<std::string> out;
  const std::regex re("<path d=\"([^\"]*)\" class=\"" + cls + "\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

double diameter(const std::vector<std::pair<double, double>>& p) {
  double d = 0;
  for (const auto& a : p) {
    for (const auto& b : p) d = std::max(d, std::hypot(a.first - b.first, a.second - b.second));
  }
  return d;
}

double diameter(const Eigen::Matrix2Xd& c) {
  double d = 0;
  for (int i = 0; i < c.cols(); ++i) {
    for (int j = 0; j < c.cols(); ++j) d = std::max(d, (c.col(i) - c.col(j)).norm());
  }
  return d;
}

struct Bundled {
  std::string name;
  Model model;
  sawopt::Posture posture;
};

const std::vector<Bundled>& bundled() {
  static const std::vector<Bundled> all = [] {
    std::vector<Bundled> v;
    for (const auto& e : fs::directory_iterator(kSource / "problems")) {
      if (e.path().extension() != ".json") continue;
      const fs::path posture = kSource / "problems" / "postures" / e.path().filename();
      if (!fs::exists(posture)) continue;
      if (sawopt::read_json_file(e.path()).value("version", 1) != 1) continue;  // planar only
      sawopt::Problem p = sawopt::load_problem(e.path());
      sawopt::Posture q = sawopt::load_posture(posture, p);
      v.push_back({e.path().stem().string(), Model(std::move(p)), std::move(q)});
    }
    std::sort(v.begin(), v.end(), [](const Bundled& a, const Bundled& b) { return a.name < b.name; });
    return v;
  }();
  return all;
}

const Model& single_arm() {
  static const Model m(sawopt::load_problem(kSource / "problems/paper-single-arm.json"));
  return m;
}

// A small front of `n` points of paper-single-arm, F and w increasing, postures near the
// bundled one.
json small_front(int n, int knee) {
  const sawopt::Posture base =
      sawopt::load_posture(kSource / "problems/postures/paper-single-arm.json", single_arm().problem());
  json points = json::array();
  for (int i = 0; i < n; ++i) {
    sawopt::Posture p = base;
    p.q[0] += 0.08 * i;
    p.q[1] -= 0.05 * i;
    p.blade = 0.2 + 0.1 * i;
    points.push_back({{"F_imp", 0.5 + 0.1 * i + 0.01 * i * i},
                      {"w_ii", 0.6 + 0.02 * i * i},
                      {"posture", sawopt::to_json(p, single_arm().problem())}});
  }
  return {{"format", "sawopt.pareto"}, {"version", 1}, {"problem", "paper-single-arm"},
          {"points", points}, {"knee", knee}, {"hypervolume", {{"value", 0.0123}}}};
}

std::string input_error(const auto& f) {
  try {
    f();
  } catch (const sawopt::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

std::string argument_error(const auto& f) {
  try {
    f();
  } catch (const sawopt::ArgumentError& e) {
    return e.what();
  }
  return "(no ArgumentError)";
}

// The figure of a `solve` document, read back as `sawopt plot pareto` reads it.
std::string pareto_figure(const json& doc, const Model* model, std::string_view source = "<memory>") {
  const sawopt::ParetoDocument d =
      sawopt::pareto_from_json(doc, model ? &model->problem() : nullptr, source);
  return sawopt::pareto_svg(d.set, model, d.problem);
}

// The figure of a `map` document, read back as `sawopt plot map` reads it.
std::string map_figure(const json& doc, std::string_view source = "<memory>") {
  const sawopt::MapDocument d = sawopt::map_from_json(doc, nullptr, source);
  return sawopt::map_svg(d.map, d.problem);
}

// A map document: nx x ny cells; `unreachable` and `optimal` list cell indices.
json small_map(int nx, int ny, const std::set<int>& unreachable, const std::set<int>& optimal) {
  json cells = json::array();
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int k = j * nx + i;
      const double x = nx == 1 ? 0.5 : 0.35 + 0.3 * i / (nx - 1);
      const double y = ny == 1 ? 0.0 : -0.4 + 0.8 * j / (ny - 1);
      json c = {{"i", i}, {"j", j}, {"contact_point", {x, y}}, {"computed", true},
                {"reachable", !unreachable.count(k)}};
      if (!unreachable.count(k)) {
        const double F = 0.4 + 0.05 * i + 0.01 * j, w = 1.2 - 0.03 * j + 0.02 * i;
        c["best_F_imp"] = {{"F_imp", F}};
        c["least_w_ii"] = {{"w_ii", w}};
        // The cell's front, its knee in the middle.
        c["front"] = json::array({{{"F_imp", 0.5 * F}, {"w_ii", w}},
                                  {{"F_imp", 0.9 * F}, {"w_ii", 1.1 * w}},
                                  {{"F_imp", F}, {"w_ii", 1.5 * w}}});
        c["knee"] = 1;
        c["optimal"] = optimal.count(k) > 0;
        c["score"] = 0.5;
      } else {
        c["unreachable"] = true;
      }
      cells.push_back(c);
    }
  }
  return {{"format", "sawopt.map"}, {"version", 1}, {"problem", "paper-single-arm"},
          {"grid", {{"nx", nx}, {"ny", ny}, {"x", {0.35, 0.65}}, {"y", {-0.4, 0.4}}}},
          {"cells", cells}};
}

}  // namespace

TEST_CASE("svg: xml_escape escapes markup and drops control characters") {
  CHECK(sawopt::xml_escape("a<b & \"c\" > 'd'") == "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
  CHECK(sawopt::xml_escape(std::string("x\x01y\tz\n", 6)) == "x?y\tz\n");
  CHECK(sawopt::xml_escape("caf\xc3\xa9") == "caf\xc3\xa9");  // UTF-8 passes through
}

TEST_CASE("svg: the well-formedness checker of this file catches what it should") {
  CHECK(xml_problem("<a><b x=\"1\"/></a>") == "");
  CHECK(xml_problem("<a><b></a>") != "");
  CHECK(xml_problem("<a x=1/>") != "");
  CHECK(xml_problem("<a>1 < 2</a>") != "");
  CHECK(xml_problem("<a>&nbsp;</a>") != "");
  CHECK(xml_problem("<a x=\"1\" x=\"2\"/>") != "");
  CHECK(xml_problem("<a/><b/>") != "");
}

TEST_CASE("svg: posture figures of the bundled problems: XML, one circle per joint, one path per internal curve") {
  REQUIRE(bundled().size() >= 4);
  for (const Bundled& b : bundled()) {
    INFO(b.name);
    const std::string svg = sawopt::posture_svg(b.model, b.posture.q, b.posture.blade);
    const fs::path dir = temp_dir();
    check_svg(svg, dir);
    const int J = b.model.num_joints();
    CHECK(count(svg, "<circle cx=") >= static_cast<std::size_t>(J));
    CHECK(count(svg, "class=\"joint\"") == static_cast<std::size_t>(J));
    CHECK(count(svg, "class=\"internal-impulse\"") == static_cast<std::size_t>(J));
    CHECK(count(svg, "class=\"external-impulse\"") == 1);
    CHECK(count(svg, "class=\"contact\"") == 1);
    CHECK(count(svg, "class=\"link\"") == static_cast<std::size_t>(b.model.num_arms()));
    CHECK(count(svg, "class=\"blade\"") == 1);
    CHECK(count(svg, "class=\"tool\"") == 1);
    CHECK(svg.find("stroke-dasharray") != std::string::npos);
    CHECK(svg.find("impulse curves: 1 m = ") != std::string::npos);
    CHECK(svg.find(">0.1 m<") != std::string::npos);
    CHECK(svg.find("<title>" + b.model.problem().name) != std::string::npos);
    // The title states the measures.
    sawopt::Data ws(b.model);
    const sawopt::Evaluation& ev = sawopt::evaluate(b.model, ws, b.posture.q, b.posture.blade);
    REQUIRE(ev.status == sawopt::EvalStatus::ok);
    CHECK(svg.find("effective mass = ") != std::string::npos);
    for (int a = 0; a < b.model.num_arms(); ++a) {
      CHECK(svg.find(">" + b.model.problem().arms[a].name + "<") != std::string::npos);
    }
    check_renders(svg, dir, b.name);
  }
}

TEST_CASE("svg: every impulse curve is drawn at one scale, the one the legend states") {
  for (const Bundled& b : bundled()) {
    INFO(b.name);
    const std::string svg = sawopt::posture_svg(b.model, b.posture.q, b.posture.blade);
    sawopt::Data ws(b.model);
    const sawopt::Evaluation& ev = sawopt::evaluate(b.model, ws, b.posture.q, b.posture.blade);
    const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(b.model, ev, 72);

    // Pixels per metre from the 0.1 m bar; N s per m/s per metre from the legend.
    std::smatch m;
    REQUIRE(std::regex_search(svg, m, std::regex("class=\"scale-bar-length\">\\s*<line x1=\"([0-9.]+)\" "
                                                 "y1=\"[0-9.]+\" x2=\"([0-9.]+)\"")));
    const double ppm = (std::stod(m[2]) - std::stod(m[1])) / 0.1;
    REQUIRE(std::regex_search(svg, m, std::regex("impulse curves: 1 m = ([0-9.e+-]+) N s per m/s")));
    const double per_metre = std::stod(m[1]);
    const double px_per_kg = ppm / per_metre;

    // Each curve's diameter in pixels is its diameter in kg at that one scale.
    const auto ext = paths_of_class(svg, "external-impulse");
    REQUIRE(ext.size() == 1);
    CHECK(diameter(path_points(ext[0])) == doctest::Approx(diameter(g.external) * px_per_kg).epsilon(0.01));
    const auto in = paths_of_class(svg, "internal-impulse");
    REQUIRE(in.size() == g.internal.size());
    double largest = diameter(g.external);
    for (std::size_t j = 0; j < in.size(); ++j) {
      largest = std::max(largest, diameter(g.internal[j]));
      const double expect = diameter(g.internal[j]) * px_per_kg;
      CHECK(diameter(path_points(in[j])) == doctest::Approx(expect).epsilon(0.01).scale(1));
    }
    // The largest curve spans about a quarter of the mechanism: its joints and blade here
    // (the figure also counts the tool's outline and the ground symbols, a few centimetres),
    // and rounding to a nice scale moves it by less than a factor 1.5 either way.
    std::vector<Eigen::Vector2d> points;
    for (int j = 0; j < ev.p_W_joints.cols(); ++j) points.push_back(ev.p_W_joints.col(j));
    const Eigen::Rotation2Dd R_WT(ev.tool_angle);
    points.push_back(ev.p_WT + R_WT * b.model.problem().tool.blade.p_T_from);
    points.push_back(ev.p_WT + R_WT * b.model.problem().tool.blade.p_T_to);
    Eigen::Vector2d lo = points[0], hi = points[0];
    for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const double extent = (hi - lo).maxCoeff();
    const double fraction = largest / per_metre / extent;
    CHECK(fraction > 0.25 / 1.5);
    CHECK(fraction < 0.25 * 1.5 * 1.3);

    // The impulse scale bar says what it measures.
    REQUIRE(std::regex_search(svg, m, std::regex("class=\"scale-bar-impulse\">\\s*<line x1=\"([0-9.]+)\" "
                                                 "y1=\"[0-9.]+\" x2=\"([0-9.]+)\"[\\s\\S]*?>([0-9.e+-]+) N s per m/s<")));
    const double bar_px = std::stod(m[2]) - std::stod(m[1]);
    CHECK(bar_px / px_per_kg == doctest::Approx(std::stod(m[3])).epsilon(0.01));
  }
}

TEST_CASE("svg: a given impulse scale is used and stated") {
  const Bundled& b = bundled().front();
  sawopt::PostureFigureOptions o;
  o.impulse_per_metre = 12.5;
  o.samples = 16;
  o.title = "a <title> & more";
  const std::string svg = sawopt::posture_svg(b.model, b.posture.q, b.posture.blade, o);
  CHECK(xml_problem(svg) == "");
  CHECK(svg.find("impulse curves: 1 m = 12.5 N s per m/s") != std::string::npos);
  CHECK(svg.find("a &lt;title&gt; &amp; more") != std::string::npos);
  const auto in = paths_of_class(svg, "internal-impulse");
  REQUIRE(!in.empty());
  CHECK(path_points(in[0]).size() == 16);
}

TEST_CASE("svg: impulse_multiplier K draws what the scale K times finer draws, and states K times the impulses") {
  for (const Bundled& b : bundled()) {
    INFO(b.name);
    constexpr double K = 1.75, X = 20;
    sawopt::PostureFigureOptions times_k;  // every impulse times K, at 1 m = X
    times_k.impulse_multiplier = K;
    times_k.impulse_per_metre = X;
    sawopt::PostureFigureOptions finer;    // the impulses as they are, at 1 m = X / K
    finer.impulse_per_metre = X / K;
    const std::string a = sawopt::posture_svg(b.model, b.posture.q, b.posture.blade, times_k);
    const std::string c = sawopt::posture_svg(b.model, b.posture.q, b.posture.blade, finer);
    CHECK(xml_problem(a) == "");
    // K c at 1/X metres per kg is c at K/X: the same drawing, pixel for pixel.
    const auto in_a = paths_of_class(a, "internal-impulse"), in_c = paths_of_class(c, "internal-impulse");
    REQUIRE(in_a.size() == static_cast<std::size_t>(b.model.num_joints()));
    CHECK(in_a == in_c);
    CHECK(paths_of_class(a, "external-impulse") == paths_of_class(c, "external-impulse"));
    CHECK(a.find("impulse curves: 1 m = 20 N s per m/s") != std::string::npos);
    CHECK(a.find("impulses x 1.75") != std::string::npos);
    CHECK(c.find("impulses x") == std::string::npos);
    // The title's F_imp and each joint's |F| are the evaluation's times K.
    sawopt::Data ws(b.model);
    const sawopt::Evaluation& ev = sawopt::evaluate(b.model, ws, b.posture.q, b.posture.blade);
    REQUIRE(ev.status == sawopt::EvalStatus::ok);
    std::smatch m;
    REQUIRE(std::regex_search(a, m, std::regex(" = ([0-9.e+-]+) N s")));
    CHECK(std::stod(m[1]) == doctest::Approx(K * ev.F_imp).epsilon(5e-3));
    const std::regex joint_row("\\|F\\| = ([0-9.e+-]+) N s");
    std::vector<double> shown;
    for (auto it = std::sregex_iterator(a.begin(), a.end(), joint_row); it != std::sregex_iterator(); ++it) {
      shown.push_back(std::stod((*it)[1]));
    }
    REQUIRE(shown.size() == static_cast<std::size_t>(b.model.num_joints()));
    for (int j = 0; j < b.model.num_joints(); ++j) {
      CHECK(shown[j] == doctest::Approx(K * ev.joint_impulses_W.segment<2>(2 * j).norm()).epsilon(5e-3).scale(1e-3));
    }
  }
  sawopt::PostureFigureOptions o;
  o.impulse_multiplier = 0;
  CHECK(argument_error([&] { o.validate(); }) ==
        "PostureFigureOptions::impulse_multiplier must be positive and finite, got 0");
  o.impulse_multiplier = std::nan("");
  CHECK(argument_error([&] { o.validate(); }) ==
        "PostureFigureOptions::impulse_multiplier must be positive and finite, got nan");
}

TEST_CASE("svg: posture_svg refuses what it cannot draw, naming the argument") {
  const Model& m = single_arm();
  const sawopt::Posture p =
      sawopt::load_posture(kSource / "problems/postures/paper-single-arm.json", m.problem());
  CHECK(argument_error([&] { sawopt::posture_svg(m, Eigen::VectorXd::Zero(2), 0.5); }) ==
        "sawopt::posture_svg: q has 2 entries, the model needs 3 (Model::num_joints())");
  Eigen::VectorXd q_nan = p.q;
  q_nan[1] = std::nan("");
  CHECK(argument_error([&] { sawopt::posture_svg(m, q_nan, 0.5); }) ==
        "sawopt::posture_svg: q[1] must be finite, got nan");
  CHECK(argument_error([&] { sawopt::posture_svg(m, p.q, 1.5); }) ==
        "sawopt::posture_svg: s (blade fraction) must be in [0, 1], got 1.5");
  sawopt::PostureFigureOptions o;
  o.samples = 3;
  CHECK(argument_error([&] { o.validate(); }) == "PostureFigureOptions::samples must be >= 8, got 3");
  CHECK(argument_error([&] { sawopt::posture_svg(m, p.q, p.blade, o); }) ==
        "PostureFigureOptions::samples must be >= 8, got 3");
  o = {};
  o.impulse_per_metre = 0.0;
  CHECK(argument_error([&] { sawopt::posture_svg(m, p.q, p.blade, o); }) ==
        "PostureFigureOptions::impulse_per_metre must be positive and finite, got 0");
  o.impulse_per_metre = INFINITY;
  CHECK(argument_error([&] { o.validate(); }) ==
        "PostureFigureOptions::impulse_per_metre must be positive and finite, got inf");
  o.impulse_per_metre = 2.5;
  o.samples = 8;
  CHECK_NOTHROW(o.validate());
  // Stretched along the cutting direction: singular.
  Eigen::VectorXd straight(3);
  straight << std::numbers::pi / 2, 0, 0;
  sawopt::Data ws(m);
  if (sawopt::evaluate(m, ws, straight, 0.5).status == sawopt::EvalStatus::singular) {
    CHECK(argument_error([&] { sawopt::posture_svg(m, straight, 0.5); }) ==
          "sawopt::posture_svg: the posture's status is singular, not ok");
  }
  // A dual-arm posture that does not close.
  for (const Bundled& b : bundled()) {
    if (b.model.num_arms() < 2) continue;
    Eigen::VectorXd q = b.posture.q;
    q[0] += 0.2;
    CHECK(argument_error([&] { sawopt::posture_svg(b.model, q, b.posture.blade); }) ==
          "sawopt::posture_svg: the posture's status is not_closed, not ok");
  }
}

TEST_CASE("svg: pareto_svg and map_svg refuse typed inputs they cannot draw, naming the argument") {
  const Model& m = single_arm();
  const sawopt::ParetoDocument front = sawopt::pareto_from_json(small_front(4, 1), &m.problem(), "f");
  REQUIRE(front.set.points.size() == 4);
  CHECK_NOTHROW(sawopt::pareto_svg(front.set, &m, "paper-single-arm"));
  sawopt::ParetoSet set = front.set;
  set.knee = 4;
  CHECK(argument_error([&] { sawopt::pareto_svg(set, nullptr, "p"); }) ==
        "sawopt::pareto_svg: set.knee is 4, must be -1 (no knee) or the index of one of the 4 points");
  set = front.set;
  set.points[2].q.resize(2);
  CHECK(argument_error([&] { sawopt::pareto_svg(set, &m, "paper-single-arm"); }) ==
        "sawopt::pareto_svg: set.points[2].q has 2 entries, the model needs 3 (Model::num_joints())");
  CHECK_NOTHROW(sawopt::pareto_svg(set, nullptr, "paper-single-arm"));  // postures not drawn
  set = front.set;
  set.points[1].w_ii = std::nan("");
  CHECK(argument_error([&] { sawopt::pareto_svg(set, nullptr, "p"); }) ==
        "sawopt::pareto_svg: set.points[1].w_ii must be finite, got nan");
  set = front.set;
  set.points[3].blade = -0.5;
  CHECK(argument_error([&] { sawopt::pareto_svg(set, &m, "paper-single-arm"); }) ==
        "sawopt::pareto_svg: set.points[3].blade must be in [0, 1], got -0.5");
  CHECK(argument_error([&] { sawopt::pareto_svg(front.set, &m, "other"); }) ==
        "sawopt::pareto_svg: problem_name is \"other\", the model's problem is \"paper-single-arm\"");

  const sawopt::MapDocument map = sawopt::map_from_json(small_map(4, 3, {3}, {0}), nullptr, "m");
  CHECK_NOTHROW(sawopt::map_svg(map.map, map.problem));
  sawopt::WorkspaceMap bad = map.map;
  bad.cells.pop_back();
  CHECK(argument_error([&] { sawopt::map_svg(bad, "p"); }) ==
        "sawopt::map_svg: map.cells has 11 entries, the grid needs 12 (map.nx * map.ny)");
  bad = map.map;
  bad.nx = 0;
  CHECK(argument_error([&] { sawopt::map_svg(bad, "p"); }) ==
        "sawopt::map_svg: map.nx must be in 1..100000, got 0");
  bad = map.map;
  bad.upper.y() = bad.lower.y() - 1;
  CHECK(argument_error([&] { sawopt::map_svg(bad, "p"); }) ==
        "sawopt::map_svg: map.upper.y is below map.lower.y");
  bad = map.map;
  bad.cells[5].front[1].F_imp = INFINITY;
  CHECK(argument_error([&] { sawopt::map_svg(bad, "p"); }) ==
        "sawopt::map_svg: map.cells[5].front[knee].F_imp must be finite, got inf");
  bad = map.map;
  bad.cells[5].knee = 3;
  CHECK(argument_error([&] { sawopt::map_svg(bad, "p"); }) ==
        "sawopt::map_svg: map.cells[5].knee must index map.cells[5].front (3 points), got 3");
  bad.cells[5].reachable = false;  // an unreachable cell's measures are not read
  CHECK_NOTHROW(sawopt::map_svg(bad, "p"));
}

TEST_CASE("svg: Pareto figure: the front, knee and anchors, insets with the problem") {
  const json doc = small_front(6, 2);
  const fs::path dir = temp_dir();
  const std::string with = pareto_figure(doc, &single_arm());
  check_svg(with, dir);
  CHECK(count(with, "class=\"front-point\"") == 6);
  CHECK(count(with, "class=\"knee\"") == 1);
  CHECK(count(with, "class=\"anchor\"") == 2);
  CHECK(count(with, "class=\"label-knee\"") == 1);
  CHECK(count(with, "class=\"label-anchor\"") == 2);
  CHECK(with.find(">knee</text>") != std::string::npos);
  CHECK(with.find(">least w<tspan baseline-shift=\"sub\" font-size=\"72%\">ii</tspan></text>") !=
        std::string::npos);
  CHECK(with.find(">largest F<tspan baseline-shift=\"sub\" font-size=\"72%\">imp</tspan></text>") !=
        std::string::npos);
  CHECK(with.find("(N s)") != std::string::npos);
  CHECK(count(with, "class=\"inset\"") == 5);
  CHECK(count(with, "class=\"inset-joint\"") == 5 * 3);
  check_renders(with, dir, "pareto");

  const std::string without = pareto_figure(doc, nullptr);
  CHECK(xml_problem(without) == "");
  CHECK(count(without, "class=\"inset\"") == 0);
  CHECK(count(without, "class=\"front-point\"") == 6);

  // Three points: each gets an inset; a knee on an anchor is marked once, labelled twice.
  const std::string three = pareto_figure(small_front(3, 0), &single_arm());
  CHECK(xml_problem(three) == "");
  CHECK(count(three, "class=\"inset\"") == 3);
  CHECK(three.find(">least w<tspan baseline-shift=\"sub\" font-size=\"72%\">ii</tspan>, knee</text>") !=
        std::string::npos);

  // One point and an empty front.
  CHECK(xml_problem(pareto_figure(small_front(1, 0), &single_arm())) == "");
  json empty = small_front(0, -1);
  const std::string none = pareto_figure(empty, &single_arm());
  CHECK(xml_problem(none) == "");
  CHECK(none.find("the front is empty") != std::string::npos);
}

TEST_CASE("svg: Pareto figure input errors, word for word") {
  const Model& m = single_arm();
  json doc = small_front(4, 1);
  doc["format"] = "sawopt.map";
  CHECK(input_error([&] { pareto_figure(doc, &m, "front.json"); }) ==
        "front.json: /format: must be \"sawopt.pareto\", got \"sawopt.map\"");
  doc = small_front(4, 1);
  doc["version"] = 2;
  CHECK(input_error([&] { pareto_figure(doc, nullptr, "front.json"); }) ==
        "front.json: /version: must be the integer 1, got 2");
  doc = small_front(4, 1);
  doc["points"][2].erase("w_ii");
  CHECK(input_error([&] { pareto_figure(doc, nullptr, "front.json"); }) ==
        "front.json: /points/2: missing required key \"w_ii\"");
  doc = small_front(4, 1);
  doc["points"][1]["F_imp"] = "big";
  CHECK(input_error([&] { pareto_figure(doc, nullptr); }) ==
        "<memory>: /points/1/F_imp: must be a number, got \"big\"");
  doc = small_front(4, 1);
  doc["knee"] = 4;
  CHECK(input_error([&] { pareto_figure(doc, nullptr, "f"); }) ==
        "f: /knee: must be -1 (no knee) or the index of a point, 0 to 3, got 4");
  doc = small_front(4, 1);
  doc["points"][3]["posture"]["joints"]["right"] = {0.1, 0.2};
  const std::string e = input_error([&] { pareto_figure(doc, &m, "f"); });
  CHECK(e.starts_with("f: /points/3/posture/joints/right: "));
  CHECK(input_error([&] { pareto_figure(doc, nullptr, "f"); }) == "(no InputError)");
  doc = small_front(4, 1);
  doc["problem"] = "other";
  CHECK(input_error([&] { pareto_figure(doc, &m, "f"); }) ==
        "f: /problem: the front is of problem \"other\", not of the problem given, "
        "\"paper-single-arm\"");
  CHECK(input_error([&] { pareto_figure(json::array(), nullptr, "f"); }) ==
        "f: must be an object, got []");
}

TEST_CASE("svg: map figure: heat maps, hatched unreachable cells, the optimal region outlined") {
  // 4 x 3; an L-shaped optimal region (cells 0, 1, 4) and two unreachable cells.
  const json doc = small_map(4, 3, {3, 11}, {0, 1, 4});
  const fs::path dir = temp_dir();
  const std::string svg = map_figure(doc, "map.json");
  check_svg(svg, dir);
  CHECK(count(svg, "class=\"cell\"") == 2 * 10);
  CHECK(count(svg, "class=\"cell-unreachable\"") == 2 * 2);
  CHECK(svg.find("<pattern id=\"unreachable\"") != std::string::npos);
  CHECK(count(svg, "fill=\"url(#unreachable)\"") == 2 * 2 + 1);  // and the legend's swatch
  CHECK(count(svg, "<linearGradient") == 2);
  CHECK(svg.find("(N s), bright = more") != std::string::npos);
  CHECK(svg.find("(dimensionless), bright = less") != std::string::npos);
  CHECK(svg.find(">x (m)<") != std::string::npos);
  CHECK(svg.find("of the knee posture at each contact point") != std::string::npos);
  CHECK(svg.find("optimal sawing region: the knee posture&apos;s score within 0.05 of the best") !=
        std::string::npos);
  // The heat maps show the knee posture: moving one cell's knee changes the figure, moving
  // its best F_imp and least w_ii alone does not.
  json moved = doc;
  moved["cells"][5]["knee"] = 2;
  CHECK(map_figure(moved, "map.json") != svg);
  moved = doc;
  moved["cells"][5]["best_F_imp"]["F_imp"] = 9.0;
  moved["cells"][5]["least_w_ii"]["w_ii"] = 0.01;
  CHECK(map_figure(moved, "map.json") == svg);
  // One loop of 6 corners around the L, in both panels.
  const auto outline = paths_of_class(svg, "optimal-region");
  REQUIRE(outline.size() == 2);
  CHECK(path_points(outline[0]).size() == 6);
  check_renders(svg, dir, "map");

  // Two separate regions give two loops per panel; a region with a hole gives two too.
  CHECK(paths_of_class(map_figure(small_map(4, 3, {}, {0, 3})), "optimal-region").size() == 4);
  std::set<int> ring;
  for (int k = 0; k < 9; ++k) if (k != 4) ring.insert(k);
  const auto holed = paths_of_class(map_figure(small_map(3, 3, {}, ring)), "optimal-region");
  CHECK(holed.size() == 4);
  // A single row, a single cell, and no reachable cell at all.
  CHECK(xml_problem(map_figure(small_map(5, 1, {}, {2}))) == "");
  CHECK(xml_problem(map_figure(small_map(1, 1, {}, {0}))) == "");
  const std::string none = map_figure(small_map(2, 2, {0, 1, 2, 3}, {}));
  CHECK(xml_problem(none) == "");
  CHECK(none.find("no cell of the grid is reachable") != std::string::npos);
}

TEST_CASE("svg: map figure input errors, word for word") {
  json doc = small_map(4, 3, {3}, {0});
  doc["cells"].erase(5);
  CHECK(input_error([&] { map_figure(doc, "map.json"); }) ==
        "map.json: /cells: must hold nx * ny = 12 cells, got 11");
  doc = small_map(4, 3, {3}, {0});
  doc["cells"][5]["least_w_ii"].erase("w_ii");
  CHECK(input_error([&] { map_figure(doc, "map.json"); }) ==
        "map.json: /cells/5/least_w_ii: missing required key \"w_ii\"");
  doc = small_map(4, 3, {3}, {0});
  doc["cells"][2]["reachable"] = 1;
  CHECK(input_error([&] { map_figure(doc, "map.json"); }) ==
        "map.json: /cells/2/reachable: must be true or false, got 1");
  doc = small_map(4, 3, {3}, {0});
  doc["grid"]["nx"] = 0;
  CHECK(input_error([&] { map_figure(doc, "map.json"); }) ==
        "map.json: /grid/nx: must be in 1..100000, got 0");
  doc = small_map(4, 3, {3}, {0});
  std::swap(doc["cells"][0], doc["cells"][1]);
  CHECK(input_error([&] { map_figure(doc, "map.json"); }) ==
        "map.json: /cells/0/contact_point: is not grid point (0, 0) at (0.35, -0.4); cells go "
        "row by row, index = j * nx + i");
  doc = small_map(4, 3, {3}, {0});
  doc["format"] = "sawopt.pareto";
  CHECK(input_error([&] { map_figure(doc, "map.json"); }) ==
        "map.json: /format: must be \"sawopt.map\", got \"sawopt.pareto\"");
}

TEST_CASE("svg: figures of the library's own solve and map outputs") {
  const Model& m = single_arm();
  sawopt::SolveOptions so;
  so.points = 4;
  so.archive_samples = 200;
  so.global_evaluations = 60;
  so.refine_iterations = 20;
  const sawopt::ParetoSet front = sawopt::solve(m, so);
  REQUIRE(!front.points.empty());
  const fs::path dir = temp_dir();
  const std::string pareto = pareto_figure(sawopt::to_json(m, front), &m);
  check_svg(pareto, dir);
  // Drawn from the set itself, the figure is the one drawn from its document read back
  // (the document's measures are evaluate()'s of the same postures).
  CHECK(sawopt::pareto_svg(front, &m, m.problem().name) == pareto);
  CHECK(count(pareto, "class=\"front-point\"") == front.points.size());
  CHECK(count(pareto, "class=\"inset\"") == std::min<std::size_t>(5, front.points.size()));

  sawopt::MapOptions mo;
  mo.nx = 4;
  mo.ny = 3;
  mo.phi_samples = 6;
  mo.blade_samples = 3;
  const sawopt::WorkspaceMap map = sawopt::map_workspace(m, mo);
  const json mdoc = sawopt::to_json(m, map);
  const std::string svg = map_figure(mdoc);
  check_svg(svg, dir);
  CHECK(sawopt::map_svg(map, m.problem().name) == svg);
  std::size_t reachable = 0, optimal = 0;
  for (const auto& c : map.cells) reachable += c.reachable, optimal += c.optimal;
  CHECK(count(svg, "class=\"cell\"") == 2 * reachable);
  CHECK(count(svg, "class=\"cell-unreachable\"") == 2 * (map.cells.size() - reachable));
  CHECK((optimal == 0) == paths_of_class(svg, "optimal-region").empty());
}

TEST_CASE("svg: write_file_atomically writes the whole file or nothing") {
  const fs::path dir = temp_dir();
  const fs::path out = dir / "fig.svg";
  sawopt::write_file_atomically(out, "<svg/>\n");
  CHECK(read_text(out) == "<svg/>\n");
  sawopt::write_file_atomically(out, "second");
  CHECK(read_text(out) == "second");
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  CHECK(names == std::set<std::string>{"fig.svg"});
  const fs::path missing = dir / "no-such-dir" / "fig.svg";
  CHECK(input_error([&] { sawopt::write_file_atomically(missing, "x"); }) ==
        missing.string() + ": cannot write: No such file or directory");
  CHECK(input_error([&] { sawopt::write_file_atomically(dir, "x"); }).find("cannot write") !=
        std::string::npos);
}

TEST_CASE("svg: write_file_atomically writes into a FIFO, never replacing it") {
  // A rename over a device or a FIFO would leave a regular file in its place (as root, over
  // /dev/null); a FIFO shows that safely.
  const fs::path dir = temp_dir();
  const fs::path fifo = dir / "pipe", got = dir / "got";
  REQUIRE(shell("mkfifo " + shell_quote(fifo.string())) == 0);
  REQUIRE(shell("cat " + shell_quote(fifo.string()) + " >" + shell_quote(got.string()) + " &") == 0);
  sawopt::write_file_atomically(fifo, "through the pipe\n");  // blocks until cat reads
  for (int i = 0; i < 200 && read_text(got) != "through the pipe\n"; ++i) ::usleep(10000);
  CHECK(read_text(got) == "through the pipe\n");
  CHECK(fs::is_fifo(fifo));
}

TEST_CASE("svg: sawopt plot, exit codes and files") {
  const fs::path dir = temp_dir();
  const auto run = [&](const std::string& args) {
    return shell("cd " + shell_quote(kSource.string()) + " && " + shell_quote(SAWOPT_CLI) + " " +
                 args + " >" + shell_quote((dir / "out").string()) + " 2>" +
                 shell_quote((dir / "err").string()) + " </dev/null");
  };
  const std::string fig = (dir / "fig.svg").string();
  CHECK(run("plot posture problems/paper-dual-arm.json --posture "
            "problems/postures/paper-dual-arm.json -o " + shell_quote(fig)) == 0);
  CHECK(read_text(dir / "err") == "");
  CHECK(xml_problem(read_text(fig)) == "");
  CHECK(count(read_text(fig), "class=\"joint\"") == 6);
  // To stdout, with options.
  CHECK(run("plot posture problems/paper-single-arm.json --posture "
            "problems/postures/paper-single-arm.json --samples 24 --impulse-scale 5") == 0);
  CHECK(read_text(dir / "out").find("1 m = 5 N s per m/s") != std::string::npos);
  CHECK(run("plot posture problems/paper-single-arm.json --posture "
            "problems/postures/paper-single-arm.json --impulse-scale 5 --scale-impulses 1.5") == 0);
  CHECK(read_text(dir / "out").find("impulses x 1.5") != std::string::npos);
  CHECK(run("plot posture problems/paper-single-arm.json --posture "
            "problems/postures/paper-single-arm.json --scale-impulses 0") == 2);
  CHECK(read_text(dir / "err").find("--scale-impulses") != std::string::npos);
  // A dual-arm posture that does not close: bad input, as `evaluate` says it.
  json p = json::parse(read_text(kSource / "problems/postures/paper-dual-arm.json"));
  p["joints"]["left"][0] = p["joints"]["left"][0].get<double>() + 0.3;
  write_text(dir / "open.json", p.dump());
  CHECK(run("plot posture problems/paper-dual-arm.json --posture " +
            shell_quote((dir / "open.json").string()) + " -o " + shell_quote(fig + ".2")) == 2);
  CHECK(read_text(dir / "err").find("/joints: posture does not close: arm \"left\" misses the tool by ") !=
        std::string::npos);
  CHECK(!fs::exists(fig + ".2"));
  // Pareto and map documents.
  write_text(dir / "front.json", small_front(5, 2).dump());
  CHECK(run("plot pareto " + shell_quote((dir / "front.json").string()) +
            " --problem problems/paper-single-arm.json -o " + shell_quote(fig)) == 0);
  CHECK(count(read_text(fig), "class=\"inset\"") == 5);
  // A front of another problem than --problem: bad input, nothing written.
  json other = small_front(3, 1);
  other["problem"] = "other";
  write_text(dir / "other.json", other.dump());
  CHECK(run("plot pareto " + shell_quote((dir / "other.json").string()) +
            " --problem problems/paper-single-arm.json -o " + shell_quote(fig + ".3")) == 2);
  CHECK(read_text(dir / "err") == (dir / "other.json").string() +
                                      ": /problem: the front is of problem \"other\", not of the "
                                      "problem given, \"paper-single-arm\"\n");
  CHECK(!fs::exists(fig + ".3"));
  write_text(dir / "map.json", small_map(4, 3, {3}, {0, 1}).dump());
  CHECK(run("plot map " + shell_quote((dir / "map.json").string()) + " -o " + shell_quote(fig)) == 0);
  CHECK(xml_problem(read_text(fig)) == "");
  // A map at the default 1 cm grid of the paper's workspace (31 x 81 cells, several
  // megabytes with its postures) is larger than read_json_file()'s limit for hand-written
  // inputs, and still plots.
  json big = small_map(31, 81, {0, 1, 31}, {2000, 2001, 2031});
  for (json& c : big["cells"]) c["padding"] = std::string(1800, 'x');
  write_text(dir / "big.json", big.dump());
  REQUIRE(fs::file_size(dir / "big.json") > sawopt::kMaxInputFileBytes);
  CHECK(run("plot map " + shell_quote((dir / "big.json").string()) + " -o " + shell_quote(fig)) == 0);
  CHECK(count(read_text(fig), "class=\"cell\"") == 2 * (31 * 81 - 3));
  // Bad documents: exit 2, the file and the JSON path named.
  write_text(dir / "bad.json", "{\"format\": \"sawopt.map\", \"version\": 1}");
  CHECK(run("plot map " + shell_quote((dir / "bad.json").string())) == 2);
  CHECK(read_text(dir / "err") == (dir / "bad.json").string() + ": missing required key \"problem\"\n");
  write_text(dir / "broken.json", "{\"format\": ");
  CHECK(run("plot pareto " + shell_quote((dir / "broken.json").string())) == 2);
  CHECK(read_text(dir / "err").starts_with((dir / "broken.json").string() + ": invalid JSON: "));
  CHECK(run("plot pareto " + shell_quote((dir / "none.json").string())) == 2);
  CHECK(run("plot") == 2);
  CHECK(run("plot map " + shell_quote((dir / "map.json").string()) + " -o ''") == 2);
}
