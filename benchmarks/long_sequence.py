#!/usr/bin/env python3
"""Long visit-in-order sequences (issue 29): `idprtl solve` and `idprtl check --paths 1` (stdlib only).

  python3 benchmarks/long_sequence.py [--runs 3] [--sizes 8,16,32,64,128] [--family order]
                                      [--idprtl build/bin/idprtl] [--time-limit 60] [--keep DIR]

A 2-D double integrator (the dynamics of specs/examples/stepping_stones.yaml: dt 0.25, |a| <= 1,
|v| <= 1.5) starts at rest in `home` and must visit r unit boxes in a fixed order, then rest at
home forever:  F(b1 & F(b2 & ... F(br & F G home))).

Families:
  order     the tuned family: boxes on a grid 3 apart, visited row by row in a serpentine, so
            consecutive boxes are neighbours.
  shuffled  HELD OUT (never tuned on): the same grid, the order a fixed random permutation
            (seed 29), so the run crosses the map and passes over other boxes on the way.
  avoid     HELD OUT (never tuned on): the serpentine order, boxes 0.8 wide, with an obstacle
            (a 0.6 x 0.6 box, `G !o_j`, its own state subformula) between every fourth pair of
            consecutive boxes, so the run must detour around it.

Per size and family, `--runs` runs each (medians printed):
  solve:  `idprtl solve SPEC --quiet --time-limit T -o PLAN`; "discrete s" is the plan's
          total_seconds - search_seconds - convex_seconds (everything before and around the
          continuous layer: the emptiness check, BMC / the explicit search, verification; with
          one iteration this is the time to the first abstract path, up to the verification of
          the plan, a few ms), "total s" the plan's total_seconds, "wall s" the process's wall
          clock; the plan is re-checked with `idprtl verify`.
  check:  `idprtl check SPEC --paths 1` wall clock, on a copy of the spec with
          solver.max_bound = 2r + 8 and solver.time_limit = T (with the default bound of 20
          check could not see the path, which needs 2r + 3). solve gets the spec without them
          (the automatic bound).
"""
import argparse
import json
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time

DYNAMICS = """system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [%g, %g, 1.5, 1.5]}
initial:
  mean: [0.5, 0.5, 0, 0]
  covariance: {diagonal: [0.0001, 0.0001, 0.0001, 0.0001]}
eps: 0.05
"""


def grid(r):
    """Cell (col, row) of box i in the serpentine order, and the number of columns."""
    cols = math.ceil(math.sqrt(r))
    cells = []
    for i in range(r):
        row, col = divmod(i, cols)
        if row % 2:
            col = cols - 1 - col
        cells.append((col, row))
    return cells, cols


def spec(r, family, max_bound=None, time_limit=None):
    cells, cols = grid(r)
    rows = math.ceil(r / cols)
    width = 0.8 if family == 'avoid' else 1.0
    order = list(range(r))
    if family == 'shuffled':
        random.Random(29).shuffle(order)
    size_x, size_y = 3.0 * cols + 2.0, 3.0 * rows + 2.0
    s = "name: long-sequence-%s-%d\n" % (family, r)
    s += "description: visit %d boxes in order (%s), then rest at home (benchmarks/long_sequence.py)\n" % (r, family)
    s += DYNAMICS % (size_x, size_y)
    s += "predicates:\n  home: {box: {px: [0, 1], py: [0, 1]}}\n"
    centres = []
    for i in range(r):
        col, row = cells[order[i]]
        x, y = 3.0 * col + 2.0, 3.0 * row + 2.0
        centres.append((x + 0.5, y + 0.5))
        s += "  b%d: {box: {px: [%g, %g], py: [%g, %g]}}\n" % (i + 1, x, x + width, y, y + width)
    avoid = []
    if family == 'avoid':
        for i in range(0, r - 1, 4):
            (x0, y0), (x1, y1) = centres[i], centres[i + 1]
            cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
            name = "o%d" % (len(avoid) + 1)
            avoid.append(name)
            s += "  %s: {box: {px: [%g, %g], py: [%g, %g]}}\n" % (name, cx - 0.3, cx + 0.3, cy - 0.3, cy + 0.3)
    f = "F G home"
    for i in range(r, 0, -1):
        f = "F(b%d & %s)" % (i, f)
    for name in reversed(avoid):
        f = "G !%s & %s" % (name, f)
    s += 'formula: "%s"\n' % f
    if max_bound is not None:
        s += "solver:\n  max_bound: %d\n  time_limit: %g\n" % (max_bound, time_limit)
    return s


def run(cmd, timeout):
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)
        return p, time.monotonic() - t0
    except subprocess.TimeoutExpired:
        return None, time.monotonic() - t0


def measure(idprtl, r, family, runs, time_limit, tmp):
    solve_spec = os.path.join(tmp, "%s-%d.yaml" % (family, r))
    check_spec = os.path.join(tmp, "%s-%d-check.yaml" % (family, r))
    with open(solve_spec, "w") as f:
        f.write(spec(r, family))
    with open(check_spec, "w") as f:
        f.write(spec(r, family, max_bound=2 * r + 8, time_limit=time_limit))
    plan = os.path.join(tmp, "%s-%d.json" % (family, r))
    disc, total, wall, verdicts = [], [], [], []
    for _ in range(runs):
        if os.path.exists(plan):
            os.remove(plan)
        p, w = run([idprtl, "solve", solve_spec, "--quiet", "--time-limit", str(time_limit), "-o", plan],
                   time_limit * 2 + 30)
        wall.append(w)
        line = p.stdout.strip().split("\n")[0] if p else "killed"
        verdict = line.split(":")[0]
        if verdict == "feasible":
            st = json.load(open(plan))["stats"]
            total.append(st["total_seconds"])
            disc.append(st["total_seconds"] - st.get("search_seconds", 0.0) - st.get("convex_seconds", 0.0))
            v = subprocess.run([idprtl, "verify", solve_spec, plan], stdout=subprocess.PIPE, text=True)
            if v.returncode != 0:
                verdict = "feasible, VERIFY FAILED: " + v.stdout.strip()
            else:
                verdict = "feasible, verified, bound %d" % st["bound"]
        else:
            verdict = line[:160]
        verdicts.append(verdict)
    checks, check_out = [], ""
    for _ in range(runs):
        p, w = run([idprtl, "check", check_spec, "--paths", "1"], time_limit * 2 + 30)
        checks.append(w)
        if p:
            first = [l for l in p.stdout.split("\n") if l.startswith("path 1") or l.startswith("unknown")
                     or l.startswith("no further")]
            check_out = first[0] if first else p.stdout.strip().split("\n")[-1]
        else:
            check_out = "killed"
    med = lambda xs: ("%.3f" % statistics.median(xs)) if xs else "-"
    distinct = sorted(set(verdicts))
    return "| %d | %s | %s | %s | %s | %s | %s |" % (
        r, "; ".join(distinct), med(disc), med(total), med(wall), med(checks), check_out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sizes", default="8,16,32,64,128")
    ap.add_argument("--family", default="order", help="order, shuffled, avoid, or a comma-separated list")
    ap.add_argument("--idprtl", default="build/bin/idprtl")
    ap.add_argument("--time-limit", type=float, default=60)
    ap.add_argument("--keep", default="", help="write the specs and plans into this directory")
    ap.add_argument("--print-spec", default="", help="FAMILY:R: print that spec and exit")
    a = ap.parse_args()
    if a.print_spec:
        fam, r = a.print_spec.split(":")
        sys.stdout.write(spec(int(r), fam))
        return
    tmp = a.keep or tempfile.mkdtemp(prefix="long_sequence_")
    os.makedirs(tmp, exist_ok=True)
    for family in a.family.split(","):
        print("\nfamily %s (%d runs each, medians; time limit %g s)\n" % (family, a.runs, a.time_limit))
        print("| r | solve verdict | solve discrete s | solve total s | solve wall s | check --paths 1 wall s | check's first line |")
        print("|---|---|---|---|---|---|---|")
        for r in [int(x) for x in a.sizes.split(",")]:
            print(measure(a.idprtl, r, family, a.runs, a.time_limit, tmp), flush=True)


if __name__ == "__main__":
    main()
