// Reading and writing problem documents (docs/format.md, Problem file). The reader checks
// the document's shape (kinds of values, required and unknown keys, numbers finite and at
// most 1e6 in magnitude) while it builds the Problem, in one pass; the semantic rules
// (positive masses, ordered limits, unique names, ...) are validate_problem(const Problem&)'s
// (problem.hpp), applied to what was built. The writer, to_json, is at the end.

#include "sawopt/problem_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "io/document_reader.hpp"
#include "io/json_detail.hpp"
#include "sawopt/spatial_io.hpp"

namespace sawopt {

using nlohmann::json;

namespace {

using detail::child;
using detail::parent;
using detail::show;

// ---- reading ----------------------------------------------------------------------------

// Reads a problem document in the document's order and builds the Problem as it goes. A
// value of the wrong kind is reported once, its children are not looked at, and the part of
// the Problem it would have filled is marked unreliable: no semantic rule is then checked
// under it (no cascades). Within an object, its fields come first, in the document's order,
// then its unknown keys.
class Reader : detail::DocumentReader {
 public:
  explicit Reader(std::string_view source) : DocumentReader(source) {}

  Problem problem;

  /// Reads `doc` into `problem`, then checks the semantic rules on it; returns every
  /// diagnostic, in document order.
  std::vector<Diagnostic> read(const json& doc) {
    problem.source = source_;
    document(doc);
    return finish(semantics_ ? validate_problem(problem) : std::vector<Diagnostic>{},
                  [](Diagnostic&) {}, [&](Diagnostic& d) { shown_as_written(doc, d); });
  }

 private:
  // validate_problem words a value from the double it holds ("got -1"); the document may
  // have written it otherwise ("-1.0", "1e-7"): show it as written.
  static void shown_as_written(const json& doc, Diagnostic& d) {
    const auto got = d.message.rfind(", got ");
    if (got == std::string::npos) return;
    const json::json_pointer pointer(d.pointer);
    if (!doc.contains(pointer)) return;
    const json& v = doc.at(pointer);
    const bool pair = v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number();
    if (v.is_number() || pair) d.message = d.message.substr(0, got + 6) + show(v);
  }

  bool vec2(const json& v, const std::string& ptr, Eigen::Vector2d& out) {
    visit(ptr);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
      wrong(ptr, "must be an array of 2 numbers, got " + show(v));
      return false;
    }
    const std::size_t before = unreliable_.size();
    number(v[0], child(ptr, 0), out.x());
    number(v[1], child(ptr, 1), out.y());
    if (unreliable_.size() == before) return true;
    unreliable_.insert(ptr);
    return false;
  }

  void interval(const json& v, const std::string& ptr, Interval& out) {
    Eigen::Vector2d p(out.lo, out.hi);
    if (vec2(v, ptr, p)) out = {p[0], p[1]};
  }

  // ---- the document ----

  void document(const json& doc) {
    if (!object(doc, "")) {
      semantics_ = false;
      return;
    }
    bool foreign = false;  // another kind or version of document: checking on would mislead
    if (const json* f = field(doc, "", "format", true)) {
      if (!(f->is_string() && *f == "sawopt.problem")) {
        report("/format", "must be \"sawopt.problem\", got " + show(*f));
        foreign = true;
      }
    }
    if (const json* v = field(doc, "", "version", true)) {
      if (v->is_number_integer() && *v == 2) {
        const auto planar = planar_arms_under_version_2(doc);
        report("/version",
               planar ? *planar : "version 2 (spatial) problems are read by load_spatial_problem");
        foreign = true;
      } else if (!(v->is_number_integer() && *v == 1)) {
        report("/version", "must be the integer 1, got " + show(*v));
        foreign = true;
      }
    }
    if (foreign) {
      semantics_ = false;
      return;
    }
    if (const json* v = field(doc, "", "name", true)) string(*v, "/name", problem.name);
    if (const json* v = field(doc, "", "description", false))
      string(*v, "/description", problem.description);
    if (const json* v = field(doc, "", "arms", true)) arms(*v, "/arms");
    if (const json* v = field(doc, "", "tool", true)) tool(*v, "/tool");
    if (const json* v = field(doc, "", "task", true)) task(*v, "/task");
    if (const json* v = field(doc, "", "solver", false)) solver(*v, "/solver");
    unknown_keys(doc, "",
                 {"format", "version", "name", "description", "arms", "tool", "task", "solver"});
  }

  void arms(const json& v, const std::string& ptr) {
    visit(ptr);
    if (!v.is_array()) {
      wrong(ptr, "must be an array, got " + show(v));
      return;
    }
    for (std::size_t i = 0; i < v.size(); ++i) problem.arms.push_back(arm(v[i], child(ptr, i)));
  }

  ArmSpec arm(const json& v, const std::string& ptr) {
    ArmSpec a;
    if (!object(v, ptr)) return a;
    if (const json* n = field(v, ptr, "name", true)) string(*n, child(ptr, "name"), a.name);
    if (const json* b = field(v, ptr, "base", true)) {
      const std::string bp = child(ptr, "base");
      if (object(*b, bp)) {
        if (const json* p = field(*b, bp, "position", true))
          vec2(*p, child(bp, "position"), a.p_WB);
        if (const json* x = field(*b, bp, "angle", false))
          number(*x, child(bp, "angle"), a.base_angle);
        unknown_keys(*b, bp, {"position", "angle"});
      }
    }
    if (const json* links = field(v, ptr, "links", true)) {
      const std::string lp = child(ptr, "links");
      visit(lp);
      if (!links->is_array()) {
        wrong(lp, "must be an array, got " + show(*links));
      } else {
        for (std::size_t k = 0; k < links->size(); ++k)
          a.links.push_back(link((*links)[k], child(lp, k), k));
      }
    }
    if (const json* joints = field(v, ptr, "joints", true)) {
      const std::string jp = child(ptr, "joints");
      visit(jp);
      if (!joints->is_array()) {
        wrong(jp, "must be an array, got " + show(*joints));
      } else {
        for (std::size_t k = 0; k < joints->size(); ++k)
          a.joints.push_back(joint((*joints)[k], child(jp, k), k));
      }
    }
    if (const json* g = field(v, ptr, "grasp", true)) {
      const std::string gp = child(ptr, "grasp");
      if (object(*g, gp)) {
        if (const json* p = field(*g, gp, "point", true)) vec2(*p, child(gp, "point"), a.p_TG);
        if (const json* x = field(*g, gp, "angle", false))
          number(*x, child(gp, "angle"), a.grasp_angle);
        unknown_keys(*g, gp, {"point", "angle"});
      }
    }
    unknown_keys(v, ptr, {"name", "base", "links", "joints", "grasp"});
    return a;
  }

  LinkSpec link(const json& v, const std::string& ptr, std::size_t index) {
    LinkSpec l;
    l.name = std::to_string(index);  // an unnamed link is called by its index
    if (!object(v, ptr)) return l;
    if (const json* n = field(v, ptr, "name", false)) string(*n, child(ptr, "name"), l.name);
    if (const json* x = field(v, ptr, "length", true)) number(*x, child(ptr, "length"), l.length);
    if (const json* x = field(v, ptr, "mass", true)) number(*x, child(ptr, "mass"), l.mass);
    if (const json* c = field(v, ptr, "com", true)) {
      const std::string cp = child(ptr, "com");
      if (c->is_number()) {
        number(*c, cp, l.p_Lcom.x());  // the number c means (c, 0)
      } else if (c->is_array()) {
        vec2(*c, cp, l.p_Lcom);
      } else {
        visit(cp);
        wrong(cp, "must be a number or an array of 2 numbers, got " + show(*c));
      }
    }
    if (const json* x = field(v, ptr, "inertia", true))
      number(*x, child(ptr, "inertia"), l.inertia);
    unknown_keys(v, ptr, {"name", "length", "mass", "com", "inertia"});
    return l;
  }

  JointSpec joint(const json& v, const std::string& ptr, std::size_t index) {
    JointSpec j;
    j.name = std::to_string(index);  // an unnamed joint is called by its index
    if (!object(v, ptr)) return j;
    if (const json* n = field(v, ptr, "name", false)) string(*n, child(ptr, "name"), j.name);
    if (const json* l = field(v, ptr, "limits", true)) interval(*l, child(ptr, "limits"), j.limits);
    if (const json* r = field(v, ptr, "max_rate", false)) {
      double rate = 0;
      number(*r, child(ptr, "max_rate"), rate);
      j.max_rate = rate;
    }
    unknown_keys(v, ptr, {"name", "limits", "max_rate"});
    return j;
  }

  void tool(const json& v, const std::string& ptr) {
    ToolSpec& t = problem.tool;
    t.name = "tool";
    if (!object(v, ptr)) return;
    if (const json* n = field(v, ptr, "name", false)) string(*n, child(ptr, "name"), t.name);
    if (const json* x = field(v, ptr, "mass", true)) number(*x, child(ptr, "mass"), t.mass);
    if (const json* c = field(v, ptr, "com", true)) vec2(*c, child(ptr, "com"), t.p_Tcom);
    if (const json* x = field(v, ptr, "inertia", true))
      number(*x, child(ptr, "inertia"), t.inertia);
    if (const json* b = field(v, ptr, "blade", true)) {
      const std::string bp = child(ptr, "blade");
      if (object(*b, bp)) {
        bool from = false, to = false;
        if (const json* p = field(*b, bp, "from", true))
          from = vec2(*p, child(bp, "from"), t.blade.p_T_from);
        if (const json* p = field(*b, bp, "to", true))
          to = vec2(*p, child(bp, "to"), t.blade.p_T_to);
        if (!from || !to) unreliable_.insert(bp);  // no blade to judge as a whole
        unknown_keys(*b, bp, {"from", "to"});
      }
    }
    unknown_keys(v, ptr, {"name", "mass", "com", "inertia", "blade"});
  }

  void task(const json& v, const std::string& ptr) {
    TaskSpec& k = problem.task;
    if (!object(v, ptr)) return;
    // Kept as written here: validate_problem judges a zero direction before it is normalised.
    if (const json* d = field(v, ptr, "direction", true)) vec2(*d, child(ptr, "direction"), k.n_W);
    if (const json* x = field(v, ptr, "speed", true)) number(*x, child(ptr, "speed"), k.speed);
    if (const json* x = field(v, ptr, "restitution", false))
      number(*x, child(ptr, "restitution"), k.restitution);
    if (const json* c = field(v, ptr, "chip", false); c && !c->is_null()) {
      const std::string cp = child(ptr, "chip");
      visit(cp);
      if (!c->is_object()) {
        wrong(cp, "must be null or an object, got " + show(*c));
      } else {
        ChipSpec chip;
        if (const json* x = field(*c, cp, "inertia", true))
          number(*x, child(cp, "inertia"), chip.inertia);
        if (const json* x = field(*c, cp, "lever", true)) vec2(*x, child(cp, "lever"), chip.r_W);
        unknown_keys(*c, cp, {"inertia", "lever"});
        k.chip = chip;
      }
    }
    if (const json* w = field(v, ptr, "workspace", false); w && !w->is_null()) {
      const std::string wp = child(ptr, "workspace");
      visit(wp);
      if (!w->is_object()) {
        wrong(wp, "must be null or an object, got " + show(*w));
      } else {
        if (const json* x = field(*w, wp, "x", true)) interval(*x, child(wp, "x"), k.workspace.x);
        if (const json* y = field(*w, wp, "y", true)) interval(*y, child(wp, "y"), k.workspace.y);
        unknown_keys(*w, wp, {"x", "y"});
      }
    }
    if (const json* t = field(v, ptr, "tool_angle", false); t && !t->is_null()) {
      const std::string tp = child(ptr, "tool_angle");
      if (!t->is_array()) {
        visit(tp);
        wrong(tp, "must be null or an array of 2 numbers, got " + show(*t));
      } else {
        interval(*t, tp, k.tool_angle);
      }
    }
    if (const json* r = field(v, ptr, "tool_rate", false); r && !r->is_null()) {
      double rate = 0;
      number(*r, child(ptr, "tool_rate"), rate);
      k.tool_rate = rate;
    }
    unknown_keys(v, ptr,
                 {"direction", "speed", "restitution", "chip", "workspace", "tool_angle", "tool_rate"});
  }

  void solver(const json& v, const std::string& ptr) {
    SolverSpec& s = problem.solver;
    if (!object(v, ptr)) return;
    // A seed names a random stream rather than measuring anything, so any 64-bit
    // non-negative integer is accepted; the 1e6 bound does not apply to it.
    if (const json* x = field(v, ptr, "seed", false)) {
      const std::string sp = child(ptr, "seed");
      visit(sp);
      if (!x->is_number_integer()) {
        wrong(sp, "must be an integer, got " + show(*x));
      } else if (!x->is_number_unsigned() && x->get<std::int64_t>() < 0) {
        wrong(sp, "must be >= 0, got " + show(*x));
      } else {
        s.seed = x->get<std::uint64_t>();
      }
    }
    if (const json* x = field(v, ptr, "points", false)) integer(*x, child(ptr, "points"), s.points);
    if (const json* x = field(v, ptr, "time_limit", false)) {
      double t = 0;
      number(*x, child(ptr, "time_limit"), t);
      s.time_limit = t;
    }
    if (const json* x = field(v, ptr, "max_effective_mass", false)) {
      double m = 0;
      number(*x, child(ptr, "max_effective_mass"), m);
      s.max_effective_mass = m;
    }
    if (const json* g = field(v, ptr, "grid", false)) {
      const std::string gp = child(ptr, "grid");
      visit(gp);
      if (!g->is_array() || g->size() != 2) {
        wrong(gp, "must be an array of 2 integers, got " + show(*g));
      } else {
        std::optional<int> nx, ny;
        integer((*g)[0], child(gp, 0), nx);
        integer((*g)[1], child(gp, 1), ny);
        if (nx && ny) s.grid = std::pair<int, int>(*nx, *ny);
      }
    }
    unknown_keys(v, ptr, {"seed", "points", "time_limit", "grid", "max_effective_mass"});
  }
};

/// The problem of `doc` and every diagnostic about it (the problem is usable only when
/// there is none).
std::pair<Problem, std::vector<Diagnostic>> read_problem(const json& doc, std::string_view source) {
  Reader reader(source);
  std::vector<Diagnostic> diagnostics = reader.read(doc);
  return {std::move(reader.problem), std::move(diagnostics)};
}

// ---- writing ----------------------------------------------------------------------------

// An integral value is written as a JSON integer ("-1", not "-1.0"): it reads back exactly,
// and a message about it then shows it as validate_problem words it. -0.0 keeps its sign.
json number_json(double x) {
  if (x == std::trunc(x) && std::abs(x) < 1e15 && !(x == 0 && std::signbit(x)))
    return json(static_cast<std::int64_t>(x));
  return json(x);
}
json vec_json(const Eigen::Vector2d& v) {
  return json::array({number_json(v.x()), number_json(v.y())});
}
json interval_json(const Interval& i) {
  return json::array({number_json(i.lo), number_json(i.hi)});
}

}  // namespace

// ---- public -----------------------------------------------------------------------------

std::vector<Diagnostic> validate_problem(const nlohmann::json& doc, std::string_view source) {
  return read_problem(doc, source).second;
}

Problem parse_problem(const nlohmann::json& doc, std::string_view source) {
  auto [p, diagnostics] = read_problem(doc, source);
  if (!diagnostics.empty()) throw InputError(std::move(diagnostics));
  // Normalised, except when it is a unit vector already (to round-off): normalising twice
  // can move the last bit, and a problem written back by to_json must read back the same.
  Eigen::Vector2d& n = p.task.n_W;
  if (std::abs(n.squaredNorm() - 1.0) > 16 * std::numeric_limits<double>::epsilon()) n.normalize();
  return p;
}

Problem load_problem(const std::filesystem::path& file) {
  return parse_problem(read_json_file(file), file.string());
}

nlohmann::json to_json(const Problem& problem) {
  json arms = json::array();
  for (const ArmSpec& a : problem.arms) {
    json links = json::array();
    for (const LinkSpec& l : a.links) {
      links.push_back({{"name", l.name},
                       {"length", number_json(l.length)},
                       {"mass", number_json(l.mass)},
                       {"com", l.p_Lcom.y() == 0 ? number_json(l.p_Lcom.x()) : vec_json(l.p_Lcom)},
                       {"inertia", number_json(l.inertia)}});
    }
    json joints = json::array();
    for (const JointSpec& j : a.joints) {
      json joint = {{"name", j.name}, {"limits", interval_json(j.limits)}};
      if (j.max_rate) joint["max_rate"] = number_json(*j.max_rate);
      joints.push_back(std::move(joint));
    }
    arms.push_back({{"name", a.name},
                    {"base",
                     {{"position", vec_json(a.p_WB)}, {"angle", number_json(a.base_angle)}}},
                    {"links", std::move(links)},
                    {"joints", std::move(joints)},
                    {"grasp",
                     {{"point", vec_json(a.p_TG)}, {"angle", number_json(a.grasp_angle)}}}});
  }

  const ToolSpec& t = problem.tool;
  json tool = {{"name", t.name},
               {"mass", number_json(t.mass)},
               {"com", vec_json(t.p_Tcom)},
               {"inertia", number_json(t.inertia)},
               {"blade", {{"from", vec_json(t.blade.p_T_from)}, {"to", vec_json(t.blade.p_T_to)}}}};

  const TaskSpec& k = problem.task;
  json task = {{"direction", vec_json(k.n_W)},
               {"speed", number_json(k.speed)},
               {"restitution", number_json(k.restitution)}};
  task["chip"] =
      k.chip ? json{{"inertia", number_json(k.chip->inertia)}, {"lever", vec_json(k.chip->r_W)}}
             : json(nullptr);
  // An interval left at its default (both ends infinite) is absent from the file. One that
  // is given is written as it is, even with an infinite end, which validate_problem refuses.
  const auto given = [](const Interval& i) {
    return !(i.lo == -std::numeric_limits<double>::infinity() &&
             i.hi == std::numeric_limits<double>::infinity());
  };
  const WorkspaceBox& w = k.workspace;
  task["workspace"] = (given(w.x) || given(w.y))
                          ? json{{"x", interval_json(w.x)}, {"y", interval_json(w.y)}}
                          : json(nullptr);
  task["tool_angle"] = given(k.tool_angle) ? interval_json(k.tool_angle) : json(nullptr);
  if (k.tool_rate) task["tool_rate"] = number_json(*k.tool_rate);

  json doc = json::object();
  doc["format"] = "sawopt.problem";
  doc["version"] = 1;
  doc["name"] = problem.name;
  doc["description"] = problem.description;
  doc["arms"] = std::move(arms);
  doc["tool"] = std::move(tool);
  doc["task"] = std::move(task);
  const SolverSpec& s = problem.solver;
  json solver = json::object();
  if (s.seed) solver["seed"] = *s.seed;
  if (s.points) solver["points"] = *s.points;
  if (s.time_limit) solver["time_limit"] = number_json(*s.time_limit);
  if (s.max_effective_mass) solver["max_effective_mass"] = number_json(*s.max_effective_mass);
  if (s.grid) solver["grid"] = json::array({s.grid->first, s.grid->second});
  if (!solver.empty()) doc["solver"] = std::move(solver);
  return doc;
}

}  // namespace sawopt
