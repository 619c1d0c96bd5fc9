#pragma once
// Figures as SVG, written by the library itself (no dependency), so that a planner linking
// sawopt draws exactly what `sawopt plot` draws:
//
//   posture_svg  one posture: the arms, the saw and its impulse geometries (paper Fig. 8, 9)
//   pareto_svg   a ParetoSet: F_imp against w_ii, knee and anchors, with small drawings of
//                postures along the front
//   map_svg      a WorkspaceMap: best F_imp and least w_ii over the workspace grid, the
//                optimal sawing region outlined, unreachable cells hatched
//
// The figures take typed inputs; a `solve` or `map` document is read back into them by
// pareto_from_json() and map_from_json() (results_io.hpp). Every figure is a complete,
// well-formed SVG 1.1 document (text escaped, a viewBox, a white background) in pixel units;
// drawings in metres keep x and y at one scale (y up). A wrong argument throws
// sawopt::ArgumentError (error.hpp) naming it.

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "sawopt/model.hpp"
#include "sawopt/pareto.hpp"
#include "sawopt/workspace_map.hpp"

namespace sawopt {

struct PostureFigureOptions {
  /// Directions sampled per impulse curve (impulse_geometry()), >= 8.
  int samples = 72;
  /// The common scale of every impulse curve: one metre of drawing stands for this many
  /// N s per m/s (kg), positive and finite. nullopt: chosen so that the largest curve spans
  /// about a quarter of the drawing, rounded to 1, 2, 2.5 or 5 times a power of ten. Give it
  /// to draw several postures (e.g. one arm and two) at the same scale, as the paper compares
  /// Fig. 8(a)-(c).
  std::optional<double> impulse_per_metre;
  /// Every impulse is drawn and stated multiplied by this factor, positive and finite: the
  /// curves, the arrow to F_imp, F_imp in the title and the joints' |F| in the legend, as if
  /// the approach speed were this many times task.speed (impulses are proportional to it in
  /// one posture). E.g. F_B / F_A draws arm A delivering problem B's external impulse (paper
  /// Fig. 8(c)); the title says so when it is not 1. w_ii and the effective mass do not change.
  double impulse_multiplier = 1;
  /// First line of the title; empty for the problem's name.
  std::string title;

  /// Throws ArgumentError naming the first option out of range, e.g.
  /// "PostureFigureOptions::samples must be >= 8, got 3".
  void validate() const;
};

/// The posture (q, s) of `model` (q: all joint angles, Model::num_joints() of them, in the
/// order of docs/format.md, "Posture file", rad; s: the blade fraction in [0, 1]), as in paper
/// Fig. 8 and 9: links as bars, joints as circles, the contact point as a triangle, each arm's
/// base as a hatched ground symbol, the saw (the blade as a bar inside the outline of the
/// tool's points). The normalized external impulse geometry (geometry.hpp `external`) is
/// dashed and centred on the contact point; each joint's internal impulse curve
/// (`internal[j]`) is solid and centred on that joint; all at one scale
/// (PostureFigureOptions::impulse_per_metre), stated in the legend with a scale bar. Axes in
/// metres with a 0.1 m scale bar; the title holds F_imp, w_ii and the effective mass.
/// Throws ArgumentError when q has the wrong size or a non-finite entry, s is outside
/// [0, 1], the options do not validate(), or the posture does not evaluate with status ok
/// (it does not close, or it is singular): check evaluate() first to tell the user.
std::string posture_svg(const Model& model, const Eigen::VectorXd& q, double s,
                        const PostureFigureOptions& options = {});

/// The front `set` of problem `problem_name`: F_imp (x, N s) against w_ii (y), the points
/// joined in the order given, the knee (set.knee, -1 for none) and both anchors (least w_ii,
/// largest F_imp) marked and labelled. Reads points[i].F_imp and points[i].w_ii, knee,
/// status (cut_short is stated) and hypervolume (stated when finite; pareto_from_json()
/// leaves it NaN when the document has none). With a model (the problem the front was
/// solved for; its name must be `problem_name`), 3 to 5 points along the front (the anchors,
/// the knee, and points between) get a small drawing of their posture (points[i].q, which
/// then needs Model::num_joints() entries, and points[i].blade). Throws ArgumentError naming
/// the argument that is wrong: a non-finite F_imp or w_ii, a knee outside -1 .. size - 1,
/// and with a model a q of the wrong size, a blade outside [0, 1] or another problem's name.
std::string pareto_svg(const ParetoSet& set, const Model* model_or_null,
                       const std::string& problem_name);

/// The workspace map `map` of problem `problem_name`: two heat maps side by side, the F_imp
/// and the w_ii of each grid cell's knee posture (viridis, with colour bars; for w_ii
/// reversed so that bright is good in both), unreachable cells hatched, cells not computed
/// grey, the optimal sawing region (cells with `optimal`) outlined by a thick line, axes in
/// metres. Reads nx, ny, lower, upper, cut_short and per cell p_WC, reachable, computed, and
/// for a reachable cell front[knee].F_imp, front[knee].w_ii and optimal (cell index =
/// iy * nx + ix). Throws ArgumentError when nx or ny is outside 1..100000, cells does not
/// hold nx * ny cells, upper is below lower, a reachable cell's knee does not index its
/// front, or a reachable cell's measures are not finite.
std::string map_svg(const WorkspaceMap& map, const std::string& problem_name);

/// `text` with &, <, >, " and ' replaced by entities, for XML text and attribute values.
/// Bytes that XML 1.0 forbids (control characters other than tab, newline and carriage
/// return) become '?'.
std::string xml_escape(std::string_view text);

}  // namespace sawopt
