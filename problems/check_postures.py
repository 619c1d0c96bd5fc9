#!/usr/bin/env python3
"""Checks every bundled problem against its posture (Python 3 standard library only).

For each problems/<name>.json this script

  * validates the problem against CONTRACT section 2 (format, version, required keys,
    unknown keys, finite numbers, positive masses/lengths/inertias, unique names,
    len(joints) == len(links) + 1, ordered bounds),
  * loads problems/postures/<name>.json (CONTRACT section 3) and checks its shape,
  * runs forward kinematics per CONTRACT section 1 and checks that every arm reaches its
    grasp point with the same tool pose (position to 1e-12 m, angle to 1e-12 rad modulo
    2 pi), that every joint angle lies within its limits, the contact point within the
    workspace and the tool angle (from arm 0) within its range,

and prints one line per problem. The exit code is 0 when every problem passes, 1 otherwise.

    python3 problems/check_postures.py              # all problems beside this script
    python3 problems/check_postures.py --coverage   # also: how much of each workspace is
                                                    # reachable by some feasible posture
    python3 problems/check_postures.py a.json b.json
    python3 problems/check_postures.py --reference tests/data/reference-cases.json
                                                    # this script's kinematics against the
                                                    # independent reference cases

Forward kinematics (CONTRACT 1): the absolute angle of link k of an arm is
base.angle + q[0] + ... + q[k]; link k runs `length` along its own x axis from its
proximal joint; the wrist is the tip of the last link; the tool angle is
phi = (last link angle) + q_wrist - grasp.angle, and the tool frame is placed so that its
grasp point coincides with the wrist. The contact point is the tool pose applied to
blade.from + s (blade.to - blade.from).
"""

import json
import math
import os
import sys

CLOSURE_TOLERANCE = 1e-12  # stricter than the contract's 1e-6: bundled postures are exact

# ---- problem validation (CONTRACT 2) ---------------------------------------------------

TOP_KEYS = {"format", "version", "name", "description", "arms", "tool", "task", "solver"}
TOP_REQUIRED = {"format", "version", "name", "arms", "tool", "task"}
ARM_KEYS = {"name", "base", "links", "joints", "grasp"}
ARM_REQUIRED = {"name", "base", "links", "joints", "grasp"}
BASE_KEYS = {"position", "angle"}
LINK_KEYS = {"name", "length", "mass", "com", "inertia"}
LINK_REQUIRED = {"length", "mass", "com", "inertia"}
JOINT_KEYS = {"name", "limits"}
GRASP_KEYS = {"point", "angle"}
TOOL_KEYS = {"name", "mass", "com", "inertia", "blade"}
TOOL_REQUIRED = {"mass", "com", "inertia", "blade"}
BLADE_KEYS = {"from", "to"}
TASK_KEYS = {"direction", "speed", "restitution", "chip", "workspace", "tool_angle"}
TASK_REQUIRED = {"direction", "speed"}
CHIP_KEYS = {"inertia", "lever"}
WORKSPACE_KEYS = {"x", "y"}
SOLVER_KEYS = {"seed", "points", "time_limit", "grid"}


class Invalid(Exception):
    """A problem or posture file that breaks the contract: `path: message`."""


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _number(v, path, positive=False, nonnegative=False):
    if not _is_number(v):
        raise Invalid(f"{path}: must be a number, got {json.dumps(v)}")
    if not math.isfinite(v):
        raise Invalid(f"{path}: must be finite, got {v}")
    if positive and not v > 0:
        raise Invalid(f"{path}: must be > 0, got {v}")
    if nonnegative and not v >= 0:
        raise Invalid(f"{path}: must be >= 0, got {v}")
    return float(v)


def _vec2(v, path):
    if not isinstance(v, list) or len(v) != 2:
        raise Invalid(f"{path}: must be an array of 2 numbers, got {json.dumps(v)}")
    return (_number(v[0], f"{path}/0"), _number(v[1], f"{path}/1"))


def _interval(v, path):
    lo, hi = _vec2(v, path)
    if lo > hi:
        raise Invalid(f"{path}: lower bound {lo} exceeds upper bound {hi}")
    return (lo, hi)


def _object(v, path, allowed, required=()):
    if not isinstance(v, dict):
        raise Invalid(f"{path}: must be an object")
    for key in v:
        if key not in allowed:
            raise Invalid(f"{path}/{key}: unknown key")
    for key in required:
        if key not in v:
            raise Invalid(f"{path}/{key}: required key is missing")
    return v


def _string(v, path):
    if not isinstance(v, str):
        raise Invalid(f"{path}: must be a string, got {json.dumps(v)}")
    return v


def parse_problem(doc):
    """Validates a problem document and returns it in plain Python form."""
    _object(doc, "", TOP_KEYS, TOP_REQUIRED)
    if doc["format"] != "sawopt.problem":
        raise Invalid(f"/format: must be \"sawopt.problem\", got {json.dumps(doc['format'])}")
    if doc["version"] != 1 or isinstance(doc["version"], bool):
        raise Invalid(f"/version: must be 1, got {json.dumps(doc['version'])}")
    problem = {"name": _string(doc["name"], "/name"),
               "description": _string(doc.get("description", ""), "/description")}
    if not isinstance(doc["arms"], list) or not doc["arms"]:
        raise Invalid("/arms: must be a non-empty array")
    arms, arm_names = [], set()
    for a, arm in enumerate(doc["arms"]):
        p = f"/arms/{a}"
        _object(arm, p, ARM_KEYS, ARM_REQUIRED)
        name = _string(arm["name"], f"{p}/name")
        if name in arm_names:
            raise Invalid(f"{p}/name: duplicate arm name {json.dumps(name)}")
        arm_names.add(name)
        base = _object(arm["base"], f"{p}/base", BASE_KEYS, {"position"})
        grasp = _object(arm["grasp"], f"{p}/grasp", GRASP_KEYS, {"point"})
        if not isinstance(arm["links"], list) or not arm["links"]:
            raise Invalid(f"{p}/links: must be a non-empty array")
        links, link_names = [], set()
        for k, link in enumerate(arm["links"]):
            lp = f"{p}/links/{k}"
            _object(link, lp, LINK_KEYS, LINK_REQUIRED)
            lname = _string(link.get("name", str(k)), f"{lp}/name")
            if lname in link_names:
                raise Invalid(f"{lp}/name: duplicate link name {json.dumps(lname)}")
            link_names.add(lname)
            length = _number(link["length"], f"{lp}/length", positive=True)
            links.append({"name": lname, "length": length,
                          "mass": _number(link["mass"], f"{lp}/mass", positive=True),
                          "com": _number(link["com"], f"{lp}/com"),
                          "inertia": _number(link["inertia"], f"{lp}/inertia", positive=True)})
        if not isinstance(arm["joints"], list) or len(arm["joints"]) != len(links) + 1:
            raise Invalid(f"{p}/joints: must hold len(links) + 1 = {len(links) + 1} joints")
        joints, joint_names = [], set()
        for k, joint in enumerate(arm["joints"]):
            jp = f"{p}/joints/{k}"
            _object(joint, jp, JOINT_KEYS, {"limits"})
            jname = _string(joint.get("name", str(k)), f"{jp}/name")
            if jname in joint_names:
                raise Invalid(f"{jp}/name: duplicate joint name {json.dumps(jname)}")
            joint_names.add(jname)
            joints.append({"name": jname, "limits": _interval(joint["limits"], f"{jp}/limits")})
        arms.append({"name": name,
                     "base_position": _vec2(base["position"], f"{p}/base/position"),
                     "base_angle": _number(base.get("angle", 0.0), f"{p}/base/angle"),
                     "links": links, "joints": joints,
                     "grasp_point": _vec2(grasp["point"], f"{p}/grasp/point"),
                     "grasp_angle": _number(grasp.get("angle", 0.0), f"{p}/grasp/angle")})
    problem["arms"] = arms

    tool = _object(doc["tool"], "/tool", TOOL_KEYS, TOOL_REQUIRED)
    blade = _object(tool["blade"], "/tool/blade", BLADE_KEYS, BLADE_KEYS)
    blade_from = _vec2(blade["from"], "/tool/blade/from")
    blade_to = _vec2(blade["to"], "/tool/blade/to")
    if blade_from == blade_to:
        raise Invalid("/tool/blade: from and to must differ")
    if "name" in tool:
        _string(tool["name"], "/tool/name")
    problem["tool"] = {"mass": _number(tool["mass"], "/tool/mass", positive=True),
                       "com": _vec2(tool["com"], "/tool/com"),
                       "inertia": _number(tool["inertia"], "/tool/inertia", positive=True),
                       "blade_from": blade_from, "blade_to": blade_to}

    task = _object(doc["task"], "/task", TASK_KEYS, TASK_REQUIRED)
    direction = _vec2(task["direction"], "/task/direction")
    if math.hypot(*direction) == 0:
        raise Invalid("/task/direction: must not be zero")
    restitution = _number(task.get("restitution", 0.0), "/task/restitution", nonnegative=True)
    if restitution > 1:
        raise Invalid(f"/task/restitution: must be <= 1, got {restitution}")
    chip = task.get("chip")
    if chip is not None:
        _object(chip, "/task/chip", CHIP_KEYS, CHIP_KEYS)
        chip = {"inertia": _number(chip["inertia"], "/task/chip/inertia", positive=True),
                "lever": _vec2(chip["lever"], "/task/chip/lever")}
    inf = (-math.inf, math.inf)
    workspace = {"x": inf, "y": inf}
    if "workspace" in task:
        _object(task["workspace"], "/task/workspace", WORKSPACE_KEYS)
        for axis in ("x", "y"):
            if axis in task["workspace"]:
                workspace[axis] = _interval(task["workspace"][axis], f"/task/workspace/{axis}")
    tool_angle = _interval(task["tool_angle"], "/task/tool_angle") if "tool_angle" in task else inf
    problem["task"] = {"direction": direction,
                       "speed": _number(task["speed"], "/task/speed", positive=True),
                       "restitution": restitution, "chip": chip,
                       "workspace": workspace, "tool_angle": tool_angle}

    if "solver" in doc:
        solver = _object(doc["solver"], "/solver", SOLVER_KEYS)
        if "seed" in solver and (not isinstance(solver["seed"], int) or solver["seed"] < 0
                                 or isinstance(solver["seed"], bool)):
            raise Invalid(f"/solver/seed: must be a non-negative integer, got {solver['seed']}")
        if "points" in solver and (not isinstance(solver["points"], int) or solver["points"] < 2
                                   or isinstance(solver["points"], bool)):
            raise Invalid(f"/solver/points: must be an integer >= 2, got {solver['points']}")
        if "time_limit" in solver:
            _number(solver["time_limit"], "/solver/time_limit", positive=True)
    return problem


def parse_posture(doc, problem):
    """Validates a posture document (CONTRACT 3) against its problem: (q per arm, s)."""
    _object(doc, "", {"joints", "blade"}, {"joints", "blade"})
    joints = _object(doc["joints"], "/joints", {a["name"] for a in problem["arms"]},
                     {a["name"] for a in problem["arms"]})
    q = {}
    for arm in problem["arms"]:
        values = joints[arm["name"]]
        path = f"/joints/{arm['name']}"
        if not isinstance(values, list) or len(values) != len(arm["joints"]):
            raise Invalid(f"{path}: must hold {len(arm['joints'])} joint angles")
        q[arm["name"]] = [_number(v, f"{path}/{i}") for i, v in enumerate(values)]
    s = _number(doc["blade"], "/blade")
    if not 0 <= s <= 1:
        raise Invalid(f"/blade: must lie in [0, 1], got {s}")
    return q, s


# ---- kinematics (CONTRACT 1) -----------------------------------------------------------

def rotate(angle, v):
    c, s = math.cos(angle), math.sin(angle)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


def arm_kinematics(arm, q):
    """Joint positions (base, ..., wrist), link absolute angles and the tool pose
    (origin, phi) that this arm imposes."""
    theta = arm["base_angle"]
    p = arm["base_position"]
    joints_xy, link_angles = [p], []
    for k, link in enumerate(arm["links"]):
        theta += q[k]
        link_angles.append(theta)
        p = (p[0] + link["length"] * math.cos(theta), p[1] + link["length"] * math.sin(theta))
        joints_xy.append(p)
    phi = theta + q[len(arm["links"])] - arm["grasp_angle"]
    g = rotate(phi, arm["grasp_point"])
    origin = (p[0] - g[0], p[1] - g[1])
    return joints_xy, link_angles, origin, phi


def wrap(angle):
    """angle modulo 2 pi, in (-pi, pi]."""
    a = math.fmod(angle, 2 * math.pi)
    if a <= -math.pi:
        a += 2 * math.pi
    elif a > math.pi:
        a -= 2 * math.pi
    return a


def contact_point(problem, origin, phi, s):
    f, t = problem["tool"]["blade_from"], problem["tool"]["blade_to"]
    b = rotate(phi, (f[0] + s * (t[0] - f[0]), f[1] + s * (t[1] - f[1])))
    return (origin[0] + b[0], origin[1] + b[1])


def evaluate_posture(problem, q, s):
    """Everything the checks need: contact point, tool angle, closure residual, failures."""
    failures = []
    poses = [arm_kinematics(arm, q[arm["name"]]) for arm in problem["arms"]]
    _, _, origin, phi = poses[0]
    closure = 0.0
    # Whole turns between each arm's raw tool angle and arm 0's: a tool pose is the same
    # modulo 2 pi (paper-dual-arm's mirrored arm is always one turn off).
    turns = [round((ph - phi) / (2 * math.pi)) for _, _, _, ph in poses]
    for arm, (_, _, o, ph) in zip(problem["arms"][1:], poses[1:]):
        residual = max(math.hypot(o[0] - origin[0], o[1] - origin[1]), abs(wrap(ph - phi)))
        closure = max(closure, residual)
        if not residual <= CLOSURE_TOLERANCE:
            failures.append(f"arm {arm['name']} misses the tool pose by {residual:.3g}")
    margin = math.inf  # least distance to any bound, in rad or m
    for arm in problem["arms"]:
        for joint, value in zip(arm["joints"], q[arm["name"]]):
            lo, hi = joint["limits"]
            if not lo <= value <= hi:
                failures.append(f"{arm['name']}/{joint['name']} = {value:.6g} outside [{lo:.6g}, {hi:.6g}]")
            margin = min(margin, value - lo, hi - value)
    c = contact_point(problem, origin, phi, s)
    for axis, value in zip(("x", "y"), c):
        lo, hi = problem["task"]["workspace"][axis]
        if not lo <= value <= hi:
            failures.append(f"contact {axis} = {value:.6g} outside the workspace [{lo:.6g}, {hi:.6g}]")
        margin = min(margin, value - lo, hi - value)
    lo, hi = problem["task"]["tool_angle"]
    if not lo <= phi <= hi:
        failures.append(f"tool angle {phi:.6g} outside [{lo:.6g}, {hi:.6g}]")
    margin = min(margin, phi - lo, hi - phi)
    return {"contact": c, "phi": phi, "closure": closure, "turns": turns, "margin": margin,
            "failures": failures}


# ---- inverse kinematics and workspace coverage -----------------------------------------

def norm_margin(value, limits):
    """Distance of value to the nearer bound over the width of [lo, hi]; < 0 outside."""
    lo, hi = limits
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return math.inf if lo <= value <= hi else -math.inf
    return min(value - lo, hi - value) / (hi - lo)


def best_representative(value, limits):
    """The representative of value modulo 2 pi inside limits farthest from its bounds,
    or None."""
    lo, hi = limits
    best, best_margin = None, -math.inf
    v = value + 2 * math.pi * math.ceil((lo - value) / (2 * math.pi))
    while v <= hi:
        if norm_margin(v, limits) > best_margin:
            best, best_margin = v, norm_margin(v, limits)
        v += 2 * math.pi
    return best


def arm_ik(arm, origin, phi, raw, samples=48, min_elbow_sine=0.0):
    """Joint vectors within the limits that put this arm's wrist on its grasp point for
    tool pose (origin, phi). Two links: the law of cosines, both elbow branches; three
    links: the last link's absolute angle sampled (`samples` values), then two links.
    Each joint takes its representative modulo 2 pi farthest from its bounds; the wrist
    of arm 0 (raw=True) takes the raw value that gives tool angle phi, since the bound on
    phi applies to the raw sum of CONTRACT 1. Elbows with |sin| below min_elbow_sine
    (near straight or folded) are skipped."""
    n = len(arm["links"])
    if n not in (2, 3):
        raise ValueError(f"arm {arm['name']}: inverse kinematics for {n} links is not implemented")
    g = rotate(phi, arm["grasp_point"])
    wrist = (origin[0] + g[0], origin[1] + g[1])
    bx, by = arm["base_position"]
    l1, l2 = arm["links"][0]["length"], arm["links"][1]["length"]
    lasts = [None] if n == 2 else [-math.pi + 2 * math.pi * (i + 0.5) / samples
                                   for i in range(samples)]
    for t3 in lasts:
        target = wrist if t3 is None else (
            wrist[0] - arm["links"][2]["length"] * math.cos(t3),
            wrist[1] - arm["links"][2]["length"] * math.sin(t3))
        dx, dy = target[0] - bx, target[1] - by
        c2 = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        if abs(c2) > 1:
            continue
        for sign in (1, -1):
            q2 = sign * math.acos(c2)
            if abs(math.sin(q2)) < min_elbow_sine:
                continue
            t1 = math.atan2(dy, dx) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
            q, prev = [], arm["base_angle"]
            for a in [t1, t1 + q2] + ([] if t3 is None else [t3]):
                v = best_representative(a - prev, arm["joints"][len(q)]["limits"])
                if v is None:
                    break
                q.append(v)
                prev += v
            else:
                qw = phi + arm["grasp_angle"] - prev
                limits = arm["joints"][n]["limits"]
                qw = (qw if limits[0] <= qw <= limits[1] else None) if raw else \
                    best_representative(qw, limits)
                if qw is not None:
                    yield q + [qw]


def coverage(problem, nx=7, ny=9, nphi=9, ns=11):
    """(reached, total): the cells of an nx-by-ny grid over the workspace that some
    feasible posture puts the contact point on, sampling the tool angle (nphi values),
    the blade fraction (ns) and each arm's redundancy; None for an unbounded workspace."""
    ws, ta = problem["task"]["workspace"], problem["task"]["tool_angle"]
    if not all(math.isfinite(v) for v in ws["x"] + ws["y"] + ta):
        return None
    f, t = problem["tool"]["blade_from"], problem["tool"]["blade_to"]

    def reachable(cx, cy):
        for a in range(nphi):
            phi = ta[0] + (ta[1] - ta[0]) * a / (nphi - 1)
            for b in range(ns):
                s = b / (ns - 1)
                off = rotate(phi, (f[0] + s * (t[0] - f[0]), f[1] + s * (t[1] - f[1])))
                origin = (cx - off[0], cy - off[1])
                if all(next(arm_ik(arm, origin, phi, k == 0), None) is not None
                       for k, arm in enumerate(problem["arms"])):
                    return True
        return False

    cells = [reachable(ws["x"][0] + (ws["x"][1] - ws["x"][0]) * i / (nx - 1),
                       ws["y"][0] + (ws["y"][1] - ws["y"][0]) * j / (ny - 1))
             for i in range(nx) for j in range(ny)]
    return sum(cells), len(cells)


# ---- driver ----------------------------------------------------------------------------

def check_file(problem_file, with_coverage):
    """One line for one problem file, and whether it passed."""
    stem = os.path.splitext(os.path.basename(problem_file))[0]
    posture_file = os.path.join(os.path.dirname(problem_file), "postures", stem + ".json")
    try:
        with open(problem_file, encoding="utf-8") as fh:
            doc = json.load(fh)
        problem = parse_problem(doc)
        if problem["name"] != stem:
            raise Invalid(f"/name: {json.dumps(problem['name'])} differs from the file name {json.dumps(stem)}")
    except (OSError, ValueError, Invalid) as err:
        return f"FAIL {stem}: {problem_file}: {err}", False
    try:
        with open(posture_file, encoding="utf-8") as fh:
            q, s = parse_posture(json.load(fh), problem)
    except (OSError, ValueError, Invalid) as err:
        return f"FAIL {stem}: {posture_file}: {err}", False
    r = evaluate_posture(problem, q, s)
    joints = sum(len(a["joints"]) for a in problem["arms"])
    line = (f"{stem}: {len(problem['arms'])} arm(s), {joints} joints; contact "
            f"({r['contact'][0]:.4f}, {r['contact'][1]:.4f}) m, tool angle {r['phi']:.4f} rad, "
            f"blade s = {s:.3f}, closure {r['closure']:.1e}"
            + (f" (turns {r['turns']})" if len(r["turns"]) > 1 else "")
            + f", least margin {r['margin']:.3f} m or rad")
    if with_coverage:
        try:
            cov = coverage(problem)
        except ValueError:  # an arm the inverse kinematics does not handle
            cov = None
        line += "; coverage n/a" if cov is None else f"; workspace coverage {cov[0]}/{cov[1]}"
    if r["failures"]:
        return f"FAIL {line}: " + "; ".join(r["failures"]), False
    return f"ok   {line}", True


def check_reference(path):
    """This script's kinematics against the independent reference cases (CONTRACT 6):
    contact point and tool angle to 1e-12, closure, and the feasibility verdict."""
    with open(path, encoding="utf-8") as fh:
        cases = json.load(fh)["cases"]
    passed = True
    for i, case in enumerate(cases):
        problem = parse_problem(case["problem"])
        q, s = parse_posture(case["posture"], problem)
        r = evaluate_posture(problem, q, s)
        exp = case["expected"]
        error = max(abs(r["contact"][0] - exp["contact_point"][0]),
                    abs(r["contact"][1] - exp["contact_point"][1]),
                    abs(r["phi"] - exp["tool_angle"]))
        ok = error <= 1e-12 and r["closure"] <= CLOSURE_TOLERANCE and \
            (not r["failures"]) == exp["feasible"]
        passed = passed and ok
        print(f"{'ok  ' if ok else 'FAIL'} reference case {i} ({problem['name']}): contact and "
              f"tool angle within {error:.1e}, closure {r['closure']:.1e}, "
              f"feasible {not r['failures']} (expected {exp['feasible']})")
    return passed


def main(argv):
    if argv[:1] == ["--reference"] and len(argv) == 2:
        return 0 if check_reference(argv[1]) else 1
    with_coverage = "--coverage" in argv
    files = [a for a in argv if a != "--coverage"]
    if not files:
        here = os.path.dirname(os.path.abspath(__file__))
        files = sorted(os.path.join(here, f) for f in os.listdir(here) if f.endswith(".json"))
    if not files:
        print("check_postures: no problem files found", file=sys.stderr)
        return 1
    passed = True
    for f in files:
        line, ok = check_file(f, with_coverage)
        print(line)
        passed = passed and ok
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
