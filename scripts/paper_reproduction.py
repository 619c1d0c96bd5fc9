#!/usr/bin/env python3
"""The paper's section VII, reproduced with today's bundled problems (run by reproduce.sh).

    python3 scripts/paper_reproduction.py --sawopt build/sawopt --out build/reproduce [--quick]

Needs the maps reproduce.sh has written (OUT/map-single.json, OUT/map-dual.json) and its
comparison at x = 0.5 m (OUT/compare.json). It then
  1. writes the two paper problems with the workspace box widened to x from 0.25 m (into
     OUT/widened/, never into problems/) and compares them at the paper's Fig. 8 and 9
     points, (0.3, -0.3) and (0.3, -0.1); draws docs/paper-fig{8,9}-{a,b,c}.svg: (a) the
     single arm's and (b) the dual arm's best-F_imp posture, (c) the single arm with every
     impulse times F_dual / F_single, all three at one impulse scale;
  2. reports the areas enclosed by the impulse curves (sawopt compare's impulse_areas);
  3. over the maps, per cell both arms reach: the ratio of best F_imp, the worst joint
     shares, and where the paper's claims fail (docs/paper-map-histograms.svg, drawn here:
     a documentation figure of the numbers below, not a figure of one result file, so it
     does not belong to the library's plot layer);
  4. maps both problems with the assumptions the paper leaves open varied (centres of mass,
     joint ranges, blade, rate limits) and compares their optimal regions with the bundled
     problems' on the same grid (1 cm; with --quick 2 cm);
  5. writes docs/reproduction.md (every table, figure and command) and OUT/paper-summary.md
     (the README's paragraph, verdicts computed from the numbers).
--quick: the variants on a 2 cm grid, for trying the script (the documents say so).
"""

import argparse
import concurrent.futures
import copy
import html
import json
import math
import os
import shlex
import statistics
import subprocess
import sys
import time

# The paper's figure points (Fig. 8, Fig. 9) and the widened box's lower x.
PAPER_POINTS = [("8", (0.3, -0.3)), ("9", (0.3, -0.1))]
WIDENED_X = [0.25, 0.65]
# C2, "almost identical": the dual arm's worst joint impulse within this factor of the single
# arm's (either way), both at their best-F_imp postures.
IDENTICAL_WITHIN = 1.2
# C4, "along x with y around -0.3 m": the region's centroid within this of y = -0.3 m and its
# x extent at least half the workspace box's width.
C4_Y, C4_Y_TOL, C4_X_FRACTION = -0.3, 0.05, 0.5

ap = argparse.ArgumentParser()
ap.add_argument("--sawopt", required=True)
ap.add_argument("--out", required=True)
ap.add_argument("--single", default="problems/paper-single-arm.json")
ap.add_argument("--dual", default="problems/paper-dual-arm.json")
ap.add_argument("--docs", default="docs")
ap.add_argument("--quick", action="store_true")
args = ap.parse_args()
S, OUT, DOCS = args.sawopt, args.out, args.docs
t_start = time.time()


def show(argv):
    """A command as docs/reproduction.md prints it: build paths as in a default build."""
    shown = [a.replace(S, "build/sawopt").replace(OUT + "/", "build/reproduce/") for a in argv]
    return " ".join(shlex.quote(a) for a in shown)


commands = {}   # name -> (command shown, seconds)


def run(name, argv, save=True):
    """Runs argv; its stdout goes to OUT/name (when save). Returns stdout."""
    print("paper_reproduction.py: " + " ".join(argv), file=sys.stderr)
    t0 = time.time()
    r = subprocess.run(argv, stdout=subprocess.PIPE, check=True)
    commands[name] = (show(argv), time.time() - t0)
    if save:
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(r.stdout)
    return r.stdout


def load(path):
    with open(path) as f:
        return json.load(f)


def dump(obj, path):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")
    return path


def f2(v):
    return "%.2f" % v


def f3(v):
    return "%.3f" % v


def xy(p):
    return "(%.2f, %.2f)" % (p[0], p[1])


single_pb, dual_pb = load(args.single), load(args.dual)

# ---- 1. the paper's points, the box widened --------------------------------------------------


def widened(pb):
    w = copy.deepcopy(pb)
    w["name"] = pb["name"] + "-widened"
    w["task"]["workspace"]["x"] = list(WIDENED_X)
    w["description"] = ("%s with the workspace box widened to x from %.2f m, so that the "
                        "paper's Fig. 8 and 9 points (x = 0.3 m) are inside it. " % (
                            pb["name"], WIDENED_X[0])) + pb["description"]
    return w


def no_rates(pb):
    w = copy.deepcopy(pb)
    for arm in w["arms"]:
        for j in arm["joints"]:
            j.pop("max_rate", None)
    w["task"].pop("tool_rate", None)
    w["name"] = pb["name"] + "-no-rates"
    return w


wsingle = dump(widened(single_pb), os.path.join(OUT, "widened", "paper-single-arm-widened.json"))
wdual = dump(widened(dual_pb), os.path.join(OUT, "widened", "paper-dual-arm-widened.json"))
at_args = []
for _, p in PAPER_POINTS:
    at_args += ["--at", str(p[0]), str(p[1])]
paper_cmp = json.loads(run("compare-paper.json", [S, "compare", wsingle, wdual] + at_args))

# Where an arm cannot reach a paper point: would it without rate limits?
unreach_why = {}
for fig, p in PAPER_POINTS:
    point = next(q for q in paper_cmp["points"] if abs(q["contact_point"][0] - p[0]) < 1e-9
                 and abs(q["contact_point"][1] - p[1]) < 1e-9)
    for side, pb in (("a", widened(single_pb)), ("b", widened(dual_pb))):
        if not point[side]["reachable"]:
            path = dump(no_rates(pb), os.path.join(OUT, "widened", pb["name"] + "-no-rates.json"))
            c = json.loads(run("compare-paper-no-rates-%s-%s.json" % (fig, side),
                               [S, "compare", path, path, "--at", str(p[0]), str(p[1])]))
            unreach_why[(fig, side)] = c["points"][0]["a"]["reachable"]


def point_of(fig):
    p = dict(PAPER_POINTS)[fig]
    return next(q for q in paper_cmp["points"] if abs(q["contact_point"][0] - p[0]) < 1e-9
                and abs(q["contact_point"][1] - p[1]) < 1e-9)


def max_radius(curve):
    return max(math.hypot(x, y) for x, y in curve)


def nice_round(v):
    e = 10 ** math.floor(math.log10(v))
    for m in (1, 2, 2.5, 5, 10):
        if m * e >= v:
            return m * e
    return 10 * e


def placeholder_svg(path, title, lines):
    w, h = 640, 200
    body = ['<?xml version="1.0" encoding="UTF-8"?>',
            '<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="%d" height="%d" '
            'viewBox="0 0 %d %d">' % (w, h, w, h),
            '<title>%s</title>' % html.escape(title),
            '<rect width="100%" height="100%" fill="#ffffff"/>',
            '<rect x="10" y="10" width="%d" height="%d" fill="none" stroke="#888" '
            'stroke-dasharray="6 4"/>' % (w - 20, h - 20),
            '<text x="30" y="50" font-family="sans-serif" font-size="17" font-weight="bold" '
            'fill="#222">%s</text>' % html.escape(title)]
    for i, line in enumerate(lines):
        body.append('<text x="30" y="%d" font-family="sans-serif" font-size="13" fill="#222">%s'
                    '</text>' % (85 + 22 * i, html.escape(line)))
    body.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(body) + "\n")


figures = {}   # fig -> list of (panel, svg path, caption)
for fig, p in PAPER_POINTS:
    point = point_of(fig)
    a, b = point["a"], point["b"]
    postures, radii = {}, []
    for side, problem in (("a", wsingle), ("b", wdual)):
        if point[side]["reachable"]:
            postures[side] = dump(point[side]["best_F_imp"]["posture"],
                                  os.path.join(OUT, "fig%s-%s-posture.json" % (fig, side)))
            ev = json.loads(run("fig%s-%s-evaluate.json" % (fig, side),
                                [S, "evaluate", problem, "--posture", postures[side],
                                 "--geometry", "72"]))
            g = ev["geometry"]
            r = max([max_radius(g["external"])] + [max_radius(j["curve"]) for j in g["internal"]])
            radii.append(r)
    scale = point.get("F_imp_ratio_b_over_a")
    if scale is not None:
        radii.append(scale * radii[0])
    # One impulse scale for the three panels: the largest curve about 0.4 m across.
    per_metre = nice_round(2 * max(radii) / 0.4) if radii else 1
    panels = []
    where = "(%.1f, %.1f)" % p
    for panel, side, problem, mult, what in (
            ("a", "a", wsingle, None, "single arm"),
            ("b", "b", wdual, None, "dual arm"),
            ("c", "a", wsingle, scale, "single arm delivering the dual F_imp")):
        path = os.path.join(DOCS, "paper-fig%s-%s.svg" % (fig, panel))
        title = "Fig. %s (%s) %s" % (fig, panel, what)
        other = "b" if side == "a" else "a"
        if side in postures and (panel != "c" or scale is not None):
            argv = [S, "plot", "posture", problem, "--posture", postures[side], "--impulse-scale",
                    "%g" % per_metre, "--title", title, "-o", path]
            if panel == "c":
                argv += ["--scale-impulses", "%.6g" % scale]
            run("fig%s-%s.svg" % (fig, panel), argv, save=False)
        else:
            missing = side if side not in postures else other
            arm = "single arm" if missing == "a" else "dual arm"
            lines = ["The %s has no feasible posture with its contact point at %s" % (arm, where),
                     "(joint ranges, tool-angle bounds, rate limits; the workspace box widened",
                     "to x from %.2f m)." % WIDENED_X[0]]
            if unreach_why.get((fig, missing)):
                lines.append("Without rate limits it reaches the point: the rate limits exclude it.")
            elif (fig, missing) in unreach_why:
                lines.append("Not even without rate limits: its reach, joint ranges or tool-angle bounds exclude it.")
            if panel == "c":
                lines.append("So panel (c), the single arm at the dual arm's F_imp, cannot be drawn.")
            placeholder_svg(path, "%s at %s: not drawn" % (title, where), lines)
            commands["fig%s-%s.svg" % (fig, panel)] = ("(placeholder written by "
                                                       "scripts/paper_reproduction.py)", 0)
        panels.append((panel, path, title))
    figures[fig] = (panels, per_metre)

# ---- 2. the comparison tables (the paper's points and x = 0.5 m) -----------------------------
cmp05 = load(os.path.join(OUT, "compare.json"))
compare05_cmd = "build/sawopt compare ..."
if os.path.exists(os.path.join(OUT, "compare.json.cmd")):
    with open(os.path.join(OUT, "compare.json.cmd")) as f:
        compare05_cmd = show(f.read().strip().split(" "))


def joints_of(side_json, key="best_F_imp"):
    return [(j["arm"], j["joint"], j["magnitude"]) for j in side_json[key]["joint_impulses"]]


def worst(side_json):
    return max(m for _, _, m in joints_of(side_json))


def c3_point(point):
    """Per joint kind: the single arm scaled to the dual arm's F_imp against the larger of the
    dual arm's two joints of that kind. Returns (worst-joint verdict, list of joints where the
    single arm carries less)."""
    scaled = {j["joint"]: j["magnitude"] for j in point["a_at_b_external_impulse"]["joint_impulses"]}
    dual = {}
    for arm, joint, m in joints_of(point["b"]):
        dual.setdefault(joint, []).append((m, arm))
    less = []
    for joint, m in scaled.items():
        if joint in dual:
            top, arm = max(dual[joint])
            if m <= top:
                less.append("%s (%s %s %.2f N s against %.2f)" % (joint, arm, joint, top, m))
    return max(scaled.values()) > worst(point["b"]), less


def point_rows(comparison):
    rows = []
    for p in comparison["points"]:
        a, b = p["a"], p["b"]
        if not (a["reachable"] and b["reachable"]):
            rows.append("| %s | %s | %s | | | | | | |" % (
                xy(p["contact_point"]),
                f2(a["best_F_imp"]["F_imp"]) if a["reachable"] else "unreachable",
                f2(b["best_F_imp"]["F_imp"]) if b["reachable"] else "unreachable"))
            continue
        ok, less = c3_point(p)
        rows.append("| %s | %s (knee %s) | %s (knee %s) | %s | %s | %s | %s | %s | %s |" % (
            xy(p["contact_point"]), f2(a["best_F_imp"]["F_imp"]), f2(a["knee"]["F_imp"]),
            f2(b["best_F_imp"]["F_imp"]), f2(b["knee"]["F_imp"]), f2(p["F_imp_ratio_b_over_a"]),
            f2(p["area_ratio_b_over_a"]["external"]),
            f2(p["area_ratio_b_over_a"]["internal_largest"]),
            ", ".join(f2(m) for _, _, m in joints_of(a)),
            ", ".join(f2(j["magnitude"]) for j in p["a_at_b_external_impulse"]["joint_impulses"]),
            ", ".join(f2(m) for _, _, m in joints_of(b))))
    return rows


def table(head, rows):
    return "\n".join(["| " + " | ".join(head) + " |",
                      "| " + " | ".join("---" for _ in head) + " |"] + rows)


CMP_HEAD = ["contact point", "single `F_imp` (N s)", "dual `F_imp` (N s)", "`F_imp` ratio",
            "external area ratio", "largest internal area ratio",
            "single joints (N s)", "single joints at dual `F_imp`", "dual joints (N s)"]


def area_rows(comparison):
    rows = []
    for p in comparison["points"]:
        for side, label in (("a", "single"), ("b", "dual")):
            s = p[side]
            if not s["reachable"]:
                continue
            ia = s["impulse_areas"]
            rows.append("| %s | %s | %.4g | %s |" % (
                xy(p["contact_point"]), label, ia["external"],
                ", ".join("%s/%s %.3g" % (j["arm"], j["joint"], j["area"]) for j in ia["internal"])))
    return rows


# ---- 3. over the maps --------------------------------------------------------------------------
map_s = load(os.path.join(OUT, "map-single.json"))
map_d = load(os.path.join(OUT, "map-dual.json"))


def key(p):
    return (round(p[0], 4), round(p[1], 4))


def knee_point(c):
    return c["front"][c["knee"]]


cells_s = {key(c["contact_point"]): c for c in map_s["cells"] if c["reachable"]}
cells_d = {key(c["contact_point"]): c for c in map_d["cells"] if c["reachable"]}
both = sorted(set(cells_s) & set(cells_d), key=lambda k: (k[1], k[0]))
same_grid = (map_s["grid"]["nx"], map_s["grid"]["ny"], map_s["grid"]["x"], map_s["grid"]["y"]) == \
            (map_d["grid"]["nx"], map_d["grid"]["ny"], map_d["grid"]["x"], map_d["grid"]["y"])
rows = []
for k in both:
    cs, cd = cells_s[k], cells_d[k]
    Fs, Fd = cs["best_F_imp"]["F_imp"], cd["best_F_imp"]["F_imp"]
    share_s, share_d = cs["best_F_imp"]["worst_joint_share"], cd["best_F_imp"]["worst_joint_share"]
    rows.append({
        "p": k, "ratio": Fd / Fs,
        "share_s": share_s, "share_d": share_d,
        "knee_share_s": knee_point(cs)["worst_joint_share"],
        "knee_share_d": knee_point(cd)["worst_joint_share"],
        # C2: the worst joint impulses (N s) at the best-F_imp postures
        "worst_ratio": (share_d * Fd) / (share_s * Fs),
        # C3: the single arm at the dual arm's F_imp carries share_s * F_dual at its worst joint
        "c3": share_s > share_d,
    })


def shoelace(curve):
    n = len(curve)
    return 0.5 * abs(sum(curve[k][0] * curve[(k + 1) % n][1] - curve[(k + 1) % n][0] * curve[k][1]
                         for k in range(n)))


def curve_areas(problem_path, posture, tag):
    """The areas of the external impulse curve and of the largest internal one of a posture
    (`sawopt evaluate --geometry`)."""
    path = os.path.join(OUT, "cells", tag + ".json")
    dump(posture, path)
    r = subprocess.run([S, "evaluate", problem_path, "--posture", path, "--geometry",
                        str(MAP_AREA_SAMPLES)], stdout=subprocess.PIPE, check=True)
    g = json.loads(r.stdout)["geometry"]
    return shoelace(g["external"]), max(shoelace(j["curve"]) for j in g["internal"])


# C1 over the map: the external curves' areas of each cell's best-F_imp postures, by
# `sawopt evaluate --geometry` (two at a time, one per core) and the shoelace formula.
MAP_AREA_SAMPLES = 720
t0 = time.time()
jobs = []
for r in rows:
    k = r["p"]
    tag = "%+.3f%+.3f" % k
    jobs.append((args.single, cells_s[k]["best_F_imp"]["posture"], "single" + tag))
    jobs.append((args.dual, cells_d[k]["best_F_imp"]["posture"], "dual" + tag))
with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
    areas = list(pool.map(lambda j: curve_areas(*j), jobs))
for i, r in enumerate(rows):
    r["area_ratio"] = areas[2 * i + 1][0] / areas[2 * i][0]
    r["internal_area_ratio"] = areas[2 * i + 1][1] / areas[2 * i][1]
commands["map-areas"] = ("build/sawopt evaluate PROBLEM --posture CELL_POSTURE --geometry %d "
                         "(each cell's best-F_imp posture, both problems)" % MAP_AREA_SAMPLES,
                         time.time() - t0)
ratios = [r["ratio"] for r in rows]
area_ratios = [r["area_ratio"] for r in rows]
dual_area_wins = sum(1 for v in area_ratios if v > 1)
single_area_ge = [r["p"] for r in rows if r["area_ratio"] <= 1]
c2_hold = sum(1 for r in rows if 1 / IDENTICAL_WITHIN <= r["worst_ratio"] <= IDENTICAL_WITHIN)
c2_area_hold = sum(1 for r in rows
                   if 1 / IDENTICAL_WITHIN ** 2 <= r["internal_area_ratio"] <= IDENTICAL_WITHIN ** 2)
n_both = len(rows)
dual_wins = sum(1 for r in rows if r["ratio"] > 1)
single_ge = [r["p"] for r in rows if r["ratio"] <= 1]
c3_fail = [r["p"] for r in rows if not r["c3"]]
spacing = map_s["grid"]["spacing"]


def runs(points):
    """Cells grouped by row (y) into runs along x: 'y = -0.30: x 0.35 to 0.41, 0.50'."""
    by_y = {}
    for x, y in points:
        by_y.setdefault(y, []).append(x)
    out = []
    dx = spacing[0] if spacing[0] > 0 else 1
    for y in sorted(by_y):
        xs = sorted(by_y[y])
        parts, start, prev = [], xs[0], xs[0]
        for x in xs[1:] + [None]:
            if x is not None and abs(x - prev - dx) < 1e-6:
                prev = x
                continue
            parts.append(f2(start) if start == prev else "%s to %s" % (f2(start), f2(prev)))
            if x is not None:
                start = prev = x
        out.append("y = %s: x %s" % (f2(y), ", ".join(parts)))
    return out


def histogram_svg(path):
    """Three panels: the ratio of best F_imp; the worst joint shares at the knee; the worst
    joint shares at the best-F_imp posture (C3 compares these two)."""
    W, H, ph, top = 960, 330, 210, 60
    panels = [
        ("dual / single, per cell", [("best F_imp", ratios, "#3b6fb6"),
                                     ("external curve area", area_ratios, "#7d3c98")], 1.0),
        ("worst joint share at the knee", [("single", [r["knee_share_s"] for r in rows], "#c0392b"),
                                           ("dual", [r["knee_share_d"] for r in rows], "#3b6fb6")], None),
        ("worst joint share at the best F_imp", [("single", [r["share_s"] for r in rows], "#c0392b"),
                                                 ("dual", [r["share_d"] for r in rows], "#3b6fb6")], None),
    ]
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="%d" height="%d" '
           'viewBox="0 0 %d %d" font-family="sans-serif">' % (W, H, W, H),
           '<title>paper-single-arm against paper-dual-arm over the map</title>',
           '<rect width="100%" height="100%" fill="#ffffff"/>',
           '<text x="20" y="26" font-size="15" font-weight="bold" fill="#222">%s</text>' % html.escape(
               "The %d cells both arms reach (%s and %s maps): histograms" % (
                   n_both, map_s["problem"], map_d["problem"]))]
    pw = (W - 80) / 3 - 30
    for i, (title, series, mark) in enumerate(panels):
        x0 = 50 + i * (pw + 50)
        vals = [v for _, vs, _ in series for v in vs]
        if not vals:
            continue
        lo, hi = min(vals), max(vals)
        if mark is not None:
            lo, hi = min(lo, mark), max(hi, mark)
        if hi - lo < 1e-9:
            hi = lo + 1
        bins = 20
        width = (hi - lo) / bins
        counts = [[0] * bins for _ in series]
        for si, (_, vs, _) in enumerate(series):
            for v in vs:
                counts[si][min(int((v - lo) / width), bins - 1)] += 1
        cmax = max(max(c) for c in counts) or 1
        out.append('<text x="%.1f" y="%d" font-size="12" fill="#222">%s</text>' % (
            x0, top - 10, html.escape(title)))
        out.append('<rect x="%.1f" y="%d" width="%.1f" height="%d" fill="none" stroke="#888"/>' % (
            x0, top, pw, ph))
        for si, (label, _, colour) in enumerate(series):
            d = "M%.1f,%.1f" % (x0, top + ph)
            for b in range(bins):
                xa, xb = x0 + pw * b / bins, x0 + pw * (b + 1) / bins
                y = top + ph - ph * counts[si][b] / cmax
                d += " L%.1f,%.1f L%.1f,%.1f" % (xa, y, xb, y)
            d += " L%.1f,%.1f" % (x0 + pw, top + ph)
            out.append('<path class="histogram" d="%s" fill="%s" fill-opacity="0.25" stroke="%s" '
                       'stroke-width="1.5"/>' % (d, colour, colour))
            out.append('<text x="%.1f" y="%d" font-size="11" fill="%s">%s</text>' % (
                x0 + pw - 60, top + 16 + 14 * si, colour, html.escape(label)))
        if mark is not None:
            xm = x0 + pw * (mark - lo) / (hi - lo)
            out.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#222" '
                       'stroke-dasharray="4 3"/>' % (xm, top, xm, top + ph))
            out.append('<text x="%.1f" y="%d" font-size="10" fill="#222">%g</text>' % (
                xm + 3, top + 12, mark))
        for t in range(5):
            v = lo + (hi - lo) * t / 4
            xt = x0 + pw * t / 4
            out.append('<text x="%.1f" y="%d" font-size="10" fill="#444" text-anchor="middle">'
                       '%.2f</text>' % (xt, top + ph + 14, v))
        out.append('<text x="%.1f" y="%d" font-size="10" fill="#444">cells (tallest bar: %d)</text>' % (
            x0, top + ph + 32, cmax))
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


hist_path = os.path.join(DOCS, "paper-map-histograms.svg")
if rows:
    histogram_svg(hist_path)

# ---- 4. sensitivity of the optimal region ------------------------------------------------------


def scale_rates(k):
    def f(pb):
        for arm in pb["arms"]:
            for j in arm["joints"]:
                if "max_rate" in j:
                    j["max_rate"] *= k
        if pb["task"].get("tool_rate") is not None:
            pb["task"]["tool_rate"] *= k
    return f


def com_at(frac):
    def f(pb):
        for arm in pb["arms"]:
            for link in arm["links"]:
                link["com"] = frac * link["length"]
    return f


def ranges(deg):
    def f(pb):
        d = math.radians(deg)
        for arm in pb["arms"]:
            for j in arm["joints"]:
                lo, hi = j["limits"]
                j["limits"] = [lo - d, hi + d]
    return f


def blade_whole(pb):
    pb["tool"]["blade"] = {"from": [0.0, 0.0], "to": [0.5, 0.0]}


def blade_short(pb):
    b = pb["tool"]["blade"]
    p0, p1 = b["from"], b["to"]
    q0 = [p0[i] + 0.25 * (p1[i] - p0[i]) for i in range(2)]
    q1 = [p0[i] + 0.75 * (p1[i] - p0[i]) for i in range(2)]
    b["from"], b["to"] = [round(v, 6) for v in q0], [round(v, 6) for v in q1]


def rates_none(pb):
    for arm in pb["arms"]:
        for j in arm["joints"]:
            j.pop("max_rate", None)
    pb["task"].pop("tool_rate", None)


VARIANTS = [
    ("com-40", "centres of mass at 40 % of each arm link", com_at(0.4)),
    ("com-60", "centres of mass at 60 % of each arm link", com_at(0.6)),
    ("ranges-narrow", "every joint range 10 deg narrower at each end", ranges(-10)),
    ("ranges-wide", "every joint range 10 deg wider at each end", ranges(10)),
    ("blade-whole", "blade along the whole last link, [0, 0] to [0.5, 0] (the old problems)", blade_whole),
    ("blade-short", "blade the middle half of the bundled one", blade_short),
    ("rates-none", "no rate limits", rates_none),
    ("rates-half", "rate limits halved", scale_rates(0.5)),
    ("rates-double", "rate limits doubled", scale_rates(2.0)),
]
# The default 1 cm grid, the bundled problems' regions from reproduce.sh's maps; with --quick a
# 2 cm grid over the paper's 0.3 x 0.8 m box, the bundled problems mapped on it too, so that
# the regions compare cell for cell.
grid_args = ["--grid", "16", "41"] if args.quick else []


def region(m):
    cells = {key(c["contact_point"]) for c in m["cells"] if c.get("reachable") and c.get("optimal")}
    r = m["optimal_region"]
    reach = sum(1 for c in m["cells"] if c.get("reachable"))
    out = {"cells": cells, "n": r["cells"], "reachable": reach, "wall": m["solver"]["wall_time"],
           "grid": (m["grid"]["nx"], m["grid"]["ny"], tuple(m["grid"]["x"]), tuple(m["grid"]["y"]))}
    if r["cells"] > 0:
        out.update(x=r["bounds"]["x"], y=r["bounds"]["y"], centroid=r["centroid"])
    return out


def c4(reg, pb):
    if reg["n"] == 0:
        return False
    box = pb["task"]["workspace"]["x"]
    return (abs(reg["centroid"][1] - C4_Y) <= C4_Y_TOL
            and reg["x"][1] - reg["x"][0] >= C4_X_FRACTION * (box[1] - box[0]) - 1e-9)


def jaccard(reg, base):
    if reg["grid"] != base["grid"]:
        return "n/a (another grid)"
    u = reg["cells"] | base["cells"]
    return "%.2f" % (len(reg["cells"] & base["cells"]) / len(u) if u else 1.0)


sens = {}   # (problem, variant) -> region
for label, pb, base_map in (("single", single_pb, map_s), ("dual", dual_pb, map_d)):
    if args.quick:
        path = dump(pb, os.path.join(OUT, "variants", pb["name"] + "-bundled.json"))
        base = region(json.loads(run("map-%s-bundled-2cm.json" % label,
                                     [S, "map", path, "--quiet"] + grid_args)))
    else:
        base = region(base_map)
    sens[(label, "bundled")] = base
    for name, what, change in VARIANTS:
        v = copy.deepcopy(pb)
        change(v)
        v["name"] = pb["name"] + "-" + name
        path = dump(v, os.path.join(OUT, "variants", v["name"] + ".json"))
        m = json.loads(run("map-%s-%s.json" % (label, name), [S, "map", path, "--quiet"] + grid_args))
        sens[(label, name)] = region(m)


def region_row(label, name, what, reg, base, pb):
    if reg["n"] == 0:
        return "| %s | %s | %d | 0 | | | | %s | no | %.1f |" % (
            label, what, reg["reachable"], jaccard(reg, base), reg["wall"])
    return "| %s | %s | %d | %d | %s to %s | %s to %s | %s | %s | %s | %.1f |" % (
        label, what, reg["reachable"], reg["n"], f2(reg["x"][0]), f2(reg["x"][1]),
        f2(reg["y"][0]), f2(reg["y"][1]), xy(reg["centroid"]),
        jaccard(reg, base), "yes" if c4(reg, pb) else "no", reg["wall"])


sens_rows = []
for label, pb in (("single", single_pb), ("dual", dual_pb)):
    base = sens[(label, "bundled")]
    sens_rows.append(region_row(label, "bundled", "bundled problem", base, base, pb))
    for name, what, _ in VARIANTS:
        sens_rows.append(region_row(label, name, "%s (`%s`)" % (what, name), sens[(label, name)], base, pb))
sens_md = table(["arm", "variant", "reachable cells", "region cells", "region x (m)",
                 "region y (m)", "centroid (m)", "Jaccard with bundled", "C4", "wall s"],
                sens_rows)

# ---- 5. verdicts ---------------------------------------------------------------------------------
paper_pts = [(fig, point_of(fig)) for fig, _ in PAPER_POINTS]
both_paper = [(fig, p) for fig, p in paper_pts if p["a"]["reachable"] and p["b"]["reachable"]]
not_both = [(fig, p) for fig, p in paper_pts if not (p["a"]["reachable"] and p["b"]["reachable"])]


def who_missing(p):
    arms = [n for s, n in (("a", "single"), ("b", "dual")) if not p[s]["reachable"]]
    return " and ".join(arms) + " arm" + ("s" if len(arms) > 1 else "")


def verdict(holds_at, fails_at, at="at", where=""):
    """'holds' or 'fails' (then `where`, e.g. 'at (0.30, -0.30)'), or where each."""
    if holds_at and not fails_at:
        return ("holds " + where).strip()
    if fails_at and not holds_at:
        return ("fails " + where).strip()
    if not holds_at and not fails_at:
        return "cannot be tested"
    return "holds %s %s, fails %s %s" % (at, ", ".join(holds_at), at, ", ".join(fails_at))


# "at (0.30, -0.30)": the paper's points that both arms reach, where the verdicts are tested.
paper_at = ("at " + ", ".join(xy(p["contact_point"]) for _, p in both_paper)) if both_paper else \
    "at the paper's points"
untested = "; %s not tested (%s)" % (", ".join(xy(p["contact_point"]) for _, p in not_both), ", ".join(
    "the %s cannot reach %s" % (who_missing(p), xy(p["contact_point"])) for _, p in not_both)) if not_both else ""

c1_h = [xy(p["contact_point"]) for _, p in both_paper if p["area_ratio_b_over_a"]["external"] > 1]
c1_f = [xy(p["contact_point"]) for _, p in both_paper if p["area_ratio_b_over_a"]["external"] <= 1]
c1 = ("**C1** (the dual arm's external impulse curve encloses more area): %s%s%s. Over the map, in the %d cells both reach, the dual arm's external curve "
      "(of the best-`F_imp` postures) is the larger in %d (%.0f %%), its best `F_imp` in %d "
      "(%.0f %%)." % (
          verdict(c1_h, c1_f, where=paper_at),
          " (area ratio %s)" % ", ".join(f2(p["area_ratio_b_over_a"]["external"]) for _, p in both_paper)
          if both_paper else "", untested, n_both, dual_area_wins,
          100.0 * dual_area_wins / max(n_both, 1), dual_wins, 100.0 * dual_wins / max(n_both, 1)))


def within(r, factor):
    return 1 / factor <= r <= factor


def c2_along(p):
    return within(worst(p["b"]) / worst(p["a"]), IDENTICAL_WITHIN)


def c2_area(p):
    # Areas scale as an impulse squared.
    return within(p["area_ratio_b_over_a"]["internal_largest"], IDENTICAL_WITHIN ** 2)


def c2_reading(test, what, value):
    h = [xy(p["contact_point"]) for _, p in both_paper if test(p)]
    f = [xy(p["contact_point"]) for _, p in both_paper if not test(p)]
    return "by %s %s (dual over single %s)" % (
        what, verdict(h, f), ", ".join(f2(value(p)) for _, p in both_paper))


if both_paper:
    c2_points = "%s, %s; %s%s" % (paper_at,
        c2_reading(c2_along, "the worst joint impulse along the cut, within a factor %.1f," % IDENTICAL_WITHIN,
                   lambda p: worst(p["b"]) / worst(p["a"])),
        c2_reading(c2_area, "the largest internal curve's area, within %.2f," % IDENTICAL_WITHIN ** 2,
                   lambda p: p["area_ratio_b_over_a"]["internal_largest"]),
        untested)
else:
    c2_points = "cannot be tested at the paper's points" + untested
c2 = ("**C2** (the internal impulses of single and dual arm almost identical): %s. Over the "
      "map's %d cells both reach, it holds by the worst joint impulse in %d (%.0f %%) and by the "
      "largest internal curve's area in %d (%.0f %%)." % (
          c2_points, n_both, c2_hold, 100.0 * c2_hold / max(n_both, 1),
          c2_area_hold, 100.0 * c2_area_hold / max(n_both, 1)))

c3_h = [xy(p["contact_point"]) for _, p in both_paper if c3_point(p)[0]]
c3_f = [xy(p["contact_point"]) for _, p in both_paper if not c3_point(p)[0]]
c3_less = ["at %s the single arm scaled carries less at %s" % (xy(p["contact_point"]), "; ".join(c3_point(p)[1]))
           for _, p in both_paper if c3_point(p)[1]]
c3_every = [xy(p["contact_point"]) for _, p in both_paper if not c3_point(p)[1]]
c3 = ("**C3** (the single arm at the dual arm's `F_imp` loads its worst joint more than the dual "
      "arm does): %s%s%s. Over the map it holds in %d of the %d cells "
      "(%.0f %%)." % (
          verdict(c3_h, c3_f, where=paper_at),
          ((" (per joint: " + "; ".join(c3_less) + ")") if c3_less else "") +
          ((" (and at every joint there%s: each joint of the single arm, scaled, carries more "
            "than the same joint of either dual arm)" % (
                "" if len(c3_every) == len(both_paper) else ", at " + ", ".join(c3_every)))
           if c3_every else ""),
          untested, n_both - len(c3_fail), n_both, 100.0 * (n_both - len(c3_fail)) / max(n_both, 1)))

reg_s, reg_d = region(map_s), region(map_d)   # the bundled problems' 1 cm maps
c4_list = [(lab, c4(reg, pb)) for lab, reg, pb in (("single", reg_s, single_pb), ("dual", reg_d, dual_pb))]
c4_var = sum(1 for (lab, name), reg in sens.items() if name != "bundled"
             and c4(reg, single_pb if lab == "single" else dual_pb))
# The variants whose verdict differs from the bundled problem's (its 1 cm map).
c4_flips = []
for lab, ok in c4_list:
    pb = single_pb if lab == "single" else dual_pb
    flipped = [name + (" (no reachable cell)" if sens[(lab, name)]["reachable"] == 0 else "")
               for name, _, _ in VARIANTS if c4(sens[(lab, name)], pb) != ok]
    if flipped:
        c4_flips.append("for the %s arm it %s with %s" % (lab, "fails" if ok else "holds",
                                                           ", ".join(flipped)))


def reg_text(reg):
    if reg["n"] == 0:
        return "no region"
    return "x %s to %s, y %s to %s, centroid %s" % (f2(reg["x"][0]), f2(reg["x"][1]), f2(reg["y"][0]),
                                                   f2(reg["y"][1]), xy(reg["centroid"]))


c4_text = ("**C4** (the optimal region runs along x at y around -0.3 m, read as: centroid within "
      "%.2f m of y = -0.3 and x extent at least half the box): %s (1 cm maps; single arm: %s; "
      "dual arm: %s). With the assumptions varied it holds in %d of the %d variant "
      "maps%s." % (
          C4_Y_TOL, verdict(["the " + l + " arm" for l, ok in c4_list if ok],
                            ["the " + l + " arm" for l, ok in c4_list if not ok], at="for"),
          reg_text(reg_s), reg_text(reg_d), c4_var, 2 * len(VARIANTS),
          (": " + "; ".join(c4_flips)) if c4_flips else ", the same verdict as the bundled problems"))

# ---- 6. the documents -------------------------------------------------------------------------------
machine = {}
mpath = os.path.join(OUT, "machine.txt")
if os.path.exists(mpath):
    with open(mpath) as f:
        machine = dict(line.rstrip("\n").split("=", 1) for line in f if "=" in line)
with open("/proc/loadavg") as f:
    load_now = " ".join(f.read().split()[:3])
stamp = "%s, commit %s%s, load average %s before the run, %s after this part" % (
    machine.get("date", "?"), machine.get("commit", "?"),
    " (with uncommitted changes)" if machine.get("dirty") == "1" else "",
    machine.get("load_before", "?"), load_now)
elapsed = time.time() - t_start

fig_md = []
for fig, p in PAPER_POINTS:
    panels, per_metre = figures[fig]
    pt = point_of(fig)
    lines = ["### Fig. %s, (%.1f, %.1f)" % (fig, p[0], p[1]), ""]
    if pt["a"]["reachable"] or pt["b"]["reachable"]:
        lines.append("Each panel draws the best-`F_imp` posture that `sawopt compare` found there "
                     "(`best_stances_at`); all panels at one impulse scale, 1 m = %g N s per m/s."
                     % per_metre)
    else:
        lines.append("Neither arm has a feasible posture with its contact point there, even with "
                     "the box widened: each panel says why instead of a drawing.")
    if pt["a"]["reachable"] and pt["b"]["reachable"]:
        lines += ["Panel (c) is panel (a) with every impulse times F_dual / F_single = %.3f "
                  "(`--scale-impulses`)." % pt["F_imp_ratio_b_over_a"]]
    lines.append("")
    for panel, path, title in panels:
        lines += ["![%s](%s)" % (title, os.path.basename(path)), "",
                  "```sh", commands["fig%s-%s.svg" % (fig, panel)][0].replace(DOCS + "/", "docs/"), "```", ""]
    fig_md.append("\n".join(lines))

knee_rows = []
for fig, pt in paper_pts:
    for side, label in (("a", "single"), ("b", "dual")):
        s = pt[side]
        if s["reachable"]:
            knee_rows.append("| %s | %s | %s | %s | %s | %s |" % (
                xy(pt["contact_point"]), label, f2(s["best_F_imp"]["F_imp"]), f3(s["best_F_imp"]["w_ii"]),
                f2(s["knee"]["F_imp"]), f3(s["knee"]["w_ii"])))
        else:
            knee_rows.append("| %s | %s | unreachable | | | |" % (xy(pt["contact_point"]), label))

med = statistics.median(ratios) if ratios else float("nan")
map_table = table(["quantity", "value"], [
    "| cells both arms reach | %d |" % n_both,
    "| same grid | %s (%s, spacing %s m) |" % ("yes" if same_grid else "NO", "%d x %d" % (
        map_s["grid"]["nx"], map_s["grid"]["ny"]), ", ".join(f2(v) for v in spacing)),
    "| fraction where dual > single (best `F_imp`) | %.1f %% (%d cells) |" % (100.0 * dual_wins / max(n_both, 1), dual_wins),
    "| ratio dual / single: median | %s |" % f3(med),
    "| fraction where the dual arm's external curve encloses more area | %.1f %% (%d cells) |" % (
        100.0 * dual_area_wins / max(n_both, 1), dual_area_wins),
    "| external area ratio dual / single: median (range) | %s (%s to %s) |" % (
        f3(statistics.median(area_ratios)), f3(min(area_ratios)), f3(max(area_ratios))) if rows else "| | |",
    "| ratio: range | %s to %s |" % (f3(min(ratios)), f3(max(ratios))) if ratios else "| ratio: range | |",
    "| worst joint share at the knee, single: median (range) | %s (%s to %s) |" % (
        f3(statistics.median([r["knee_share_s"] for r in rows])), f3(min(r["knee_share_s"] for r in rows)),
        f3(max(r["knee_share_s"] for r in rows))) if rows else "| | |",
    "| worst joint share at the knee, dual: median (range) | %s (%s to %s) |" % (
        f3(statistics.median([r["knee_share_d"] for r in rows])), f3(min(r["knee_share_d"] for r in rows)),
        f3(max(r["knee_share_d"] for r in rows))) if rows else "| | |",
    "| C2 holds (worst joint impulses within a factor %.1f) | %d cells |" % (IDENTICAL_WITHIN, c2_hold),
    "| C2 holds (largest internal curves' areas within a factor %.2f) | %d cells |" % (
        IDENTICAL_WITHIN ** 2, c2_area_hold),
    "| largest internal area ratio dual / single: median (range) | %s (%s to %s) |" % (
        f3(statistics.median(r["internal_area_ratio"] for r in rows)),
        f3(min(r["internal_area_ratio"] for r in rows)),
        f3(max(r["internal_area_ratio"] for r in rows))) if rows else "| | |",
    "| C3 fails (single arm at the dual's `F_imp` carries less at its worst joint) | %d cells |" % len(c3_fail),
])

single_ge_md = "\n".join("- " + r for r in runs(single_ge)) if single_ge else "(none)"
c3_fail_md = "\n".join("- " + r for r in runs(c3_fail)) if c3_fail else "(none)"

sens_cmds = "\n".join(v[0] for k, v in commands.items() if k.startswith("map-"))
summary_verdicts = "\n".join("- " + c for c in (c1, c2, c3, c4_text))

doc = "\n\n".join([
    "# Reproducing the paper's section VII",
    "Written by `bash scripts/reproduce.sh%s` (its part `scripts/paper_reproduction.py`, "
    "%.0f s); do not edit by hand. Run on %s. The problems are the bundled ones of that "
    "commit (rate limits and real blades); the paper gives neither, nor centres of mass or "
    "joint ranges (section 4 varies them)." % (" --quick" if args.quick else "", elapsed, stamp),
    "## Verdicts\n\n" + summary_verdicts,
    "How each verdict is computed: C1 compares the areas enclosed by the external impulse "
    "curves (`sawopt compare`'s `impulse_areas`, `sawopt::enclosed_area` over 2880 directions) "
    "of the two best-`F_imp` postures; over the map the same areas (`sawopt evaluate "
    "--geometry %d` of each cell's best-`F_imp` posture, shoelace formula), and best `F_imp`, "
    "the external curve's extent along the cut. C2 compares the largest "
    "joint impulse (N s) of the two best-`F_imp` postures, and the areas of their largest "
    "internal curves (which scale as an impulse squared, hence the squared factor). C3 compares the single arm's joint "
    "impulses times F_dual / F_single with the dual arm's, at the worst joint; per cell, as the "
    "joint impulses scale with `F_imp`, this is the single arm's `worst_joint_share` against "
    "the dual arm's, at their best-`F_imp` postures. C4 reads the map's optimal region "
    "(docs/format.md, \"Workspace map\")." % MAP_AREA_SAMPLES,
    "## 1. At the paper's points\n\nThe paper draws Fig. 8 at (0.3, -0.3) and Fig. 9 at "
    "(0.3, -0.1), outside its own workspace box (x 0.35 to 0.65 m). Here both problems' box is "
    "widened to x from %.2f m (to %.2f m; y unchanged), in copies written to "
    "`build/reproduce/widened/`, not to `problems/`:\n\n```sh\n%s\n```" % (
        WIDENED_X[0], WIDENED_X[1], commands["compare-paper.json"][0]),
    table(CMP_HEAD, point_rows(paper_cmp)),
    "Joint impulses in the order single arm shoulder, elbow, wrist; dual arm right shoulder, "
    "elbow, wrist, then left. The best-`F_imp` posture and the knee of each cell's front "
    "(`MapCell::knee`, the one posture to saw with there):",
    table(["contact point", "arm", "best `F_imp` (N s)", "its `w_ii`", "knee `F_imp` (N s)", "knee `w_ii`"], knee_rows),
    "\n\n".join(fig_md),
    "## 2. Areas of the impulse curves\n\nArea enclosed by each curve of the best-`F_imp` "
    "posture, per unit approach speed (kg^2), at the paper's points and at the README's "
    "points along x = 0.5 m (`%s`):" % compare05_cmd,
    table(["contact point", "arm", "external", "internal, per joint"], area_rows(paper_cmp) + area_rows(cmp05)),
    "At x = 0.5 m:\n\n" + table(CMP_HEAD, point_rows(cmp05)),
    "## 3. Over the whole map\n\nThe maps of the bundled problems (reproduce.sh's `sawopt map`, "
    "default 1 cm grid), cell by cell where both arms reach the contact point:",
    map_table,
    "![histograms](paper-map-histograms.svg)\n\n`docs/paper-map-histograms.svg` is drawn by "
    "`scripts/paper_reproduction.py` itself: it is a documentation figure of numbers gathered "
    "from two map files, not a view of one result, so it stays out of the library's plot layer.",
    "Cells where the single arm's best `F_imp` is at least the dual arm's, as runs along x "
    "per row:\n\n" + single_ge_md,
    "Cells where the single arm's external curve encloses at least the dual arm's area (C1 "
    "fails there):\n\n" + ("\n".join("- " + r for r in runs(single_area_ge)) if single_area_ge else "(none)"),
    "Cells where the single arm at the dual arm's `F_imp` carries less at its worst joint than "
    "the dual arm (C3 fails there):\n\n" + c3_fail_md,
    "## 4. Sensitivity of the optimal region\n\nEach variant changes one thing in both bundled "
    "problems and maps them again, %s. The Jaccard index compares the region's cells with the bundled problem's region (1: the "
    "same cells, 0: none in common; 0 also when a variant has no region). C4 is judged as in "
    "the verdicts. Commands:\n\n```sh\n%s\n```" % (
        "on a 2 cm grid (16 x 41 points over the 0.3 x 0.8 m box, `--quick`), the bundled "
        "problems too, so that the regions compare cell for cell" if args.quick else
        "on the default 1 cm grid, as the bundled problems' maps of section 3", sens_cmds),
    sens_md,
])
with open(os.path.join(DOCS, "reproduction.md"), "w") as f:
    f.write(doc.rstrip() + "\n")

# The README's paragraph.
pts_md = table(["contact point", "single `F_imp`", "dual `F_imp`", "external area ratio",
                "single's worst joint at dual `F_imp` / dual's worst joint"],
               ["| %s | %s | %s | %s | %s |" % (
                   xy(p["contact_point"]),
                   f2(p["a"]["best_F_imp"]["F_imp"]) if p["a"]["reachable"] else "unreachable",
                   f2(p["b"]["best_F_imp"]["F_imp"]) if p["b"]["reachable"] else "unreachable",
                   f2(p["area_ratio_b_over_a"]["external"]) if "area_ratio_b_over_a" in p else "",
                   f2(max(j["magnitude"] for j in p["a_at_b_external_impulse"]["joint_impulses"]) / worst(p["b"]))
                   if "a_at_b_external_impulse" in p else "")
                for _, p in paper_pts])
summary = "\n\n".join([
    "**The paper's claims** (section VII), recomputed with the bundled problems at the paper's "
    "Fig. 8 and 9 points (the workspace box widened to x from %.2f m for this) and over the "
    "maps (%d cells both arms reach): every table, the figures (docs/paper-fig8-a.svg and the "
    "others) and the commands are in [docs/reproduction.md](docs/reproduction.md)." % (WIDENED_X[0], n_both),
    pts_md,
    summary_verdicts,
])
with open(os.path.join(OUT, "paper-summary.md"), "w") as f:
    f.write(summary + "\n")
print("paper_reproduction.py: wrote docs/reproduction.md, docs/paper-*.svg (%.0f s)" % elapsed,
      file=sys.stderr)
