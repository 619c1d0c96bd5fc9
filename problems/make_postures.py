#!/usr/bin/env python3
"""Writes problems/postures/<name>.json for every bundled problem (standard library only).

The posture chosen is the one, on a grid over the workspace, the tool angle, the blade
fraction and each arm's redundancy, that stays farthest from every bound: the least of
its distances to the joint limits, the workspace and tool-angle bounds and the blade
ends, each divided by the width of its range, is as large as possible; elbows within
15 deg of straight or folded (kinematic singularities) are skipped. Every arm is closed
exactly by check_postures.arm_ik (analytic inverse kinematics, closure modulo 2 pi), and
check_postures.evaluate_posture verifies the result with forward kinematics.

    python3 problems/make_postures.py         # rewrites every posture file
    python3 problems/make_postures.py NAME    # only problems/NAME.json
"""

import json
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ beside the problem files
import check_postures as cp  # noqa: E402  (the checker is the authority on kinematics)

MIN_ELBOW_SINE = math.sin(math.radians(15))


def best_solution(arm, origin, phi, raw, samples):
    """(margin, q): the inverse-kinematics solution of this arm farthest from its joint
    limits (least normalised margin), or None."""
    best = None
    for q in cp.arm_ik(arm, origin, phi, raw, samples, MIN_ELBOW_SINE):
        margin = min(cp.norm_margin(v, j["limits"]) for v, j in zip(q, arm["joints"]))
        if best is None or margin > best[0]:
            best = (margin, q)
    return best


def best_posture(problem, nx=13, ny=13, nphi=13, ns=11, samples=72):
    ws, ta = problem["task"]["workspace"], problem["task"]["tool_angle"]
    f, t = problem["tool"]["blade_from"], problem["tool"]["blade_to"]
    best = (-math.inf, None)
    for i in range(1, nx - 1):
        cx = ws["x"][0] + (ws["x"][1] - ws["x"][0]) * i / (nx - 1)
        for j in range(1, ny - 1):
            cy = ws["y"][0] + (ws["y"][1] - ws["y"][0]) * j / (ny - 1)
            box = min(cp.norm_margin(cx, ws["x"]), cp.norm_margin(cy, ws["y"]))
            for a in range(1, nphi - 1):
                phi = ta[0] + (ta[1] - ta[0]) * a / (nphi - 1)
                base = min(box, cp.norm_margin(phi, ta))
                if base <= best[0]:
                    continue
                for b in range(1, ns - 1):
                    s = b / (ns - 1)
                    score = min(base, s, 1 - s)
                    if score <= best[0]:
                        continue
                    off = cp.rotate(phi, (f[0] + s * (t[0] - f[0]), f[1] + s * (t[1] - f[1])))
                    origin = (cx - off[0], cy - off[1])
                    chosen = {}
                    for k, arm in enumerate(problem["arms"]):
                        found = best_solution(arm, origin, phi, k == 0, samples)
                        if found is None:
                            break
                        score = min(score, found[0])
                        if score <= best[0]:
                            break
                        chosen[arm["name"]] = found[1]
                    else:
                        best = (score, (chosen, s))
    return best


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    names = argv or sorted(f[:-5] for f in os.listdir(here) if f.endswith(".json"))
    os.makedirs(os.path.join(here, "postures"), exist_ok=True)
    for name in names:
        with open(os.path.join(here, name + ".json"), encoding="utf-8") as fh:
            problem = cp.parse_problem(json.load(fh))
        score, found = best_posture(problem)
        if found is None:
            raise SystemExit(f"make_postures: {name}: no feasible posture on the grid")
        q, s = found
        doc = {"joints": {arm["name"]: q[arm["name"]] for arm in problem["arms"]}, "blade": s}
        r = cp.evaluate_posture(problem, q, s)
        if r["failures"]:
            raise SystemExit(f"make_postures: {name}: " + "; ".join(r["failures"]))
        # JSON floats are written with repr(), i.e. full double precision.
        text = "{\n  \"joints\": {\n" + ",\n".join(
            f"    {json.dumps(arm)}: [{', '.join(repr(v) for v in values)}]"
            for arm, values in doc["joints"].items()) + f"\n  }},\n  \"blade\": {s!r}\n}}\n"
        assert json.loads(text) == doc
        with open(os.path.join(here, "postures", name + ".json"), "w", encoding="utf-8") as fh:
            fh.write(text)
        print(f"{name}: normalised margin {score:.3f}, closure {r['closure']:.1e}")


if __name__ == "__main__":
    main(sys.argv[1:])
