#!/usr/bin/env python3
"""Multi-robot patrol specs (issue 14): k 2-D double integrators, robot i patrols
G F a_i & G F b_i & G !o_i.

  scripts/make_patrol_specs.py --robots 5 --layout 0 -o benchmarks/specs/patrol/patrol_5_layout0.yaml
  scripts/make_patrol_specs.py --all benchmarks/specs/patrol   # robots 2,3,5,8 x layouts 0..4
  scripts/make_patrol_specs.py --separation 0.5 --all benchmarks/specs/patrol_sep --layouts 0,1 --sizes 3,5,8,12

With --separation d (issue 23) the robots interact: G over every pair i < j of
(px_i - px_j >= d | px_j - px_i >= d | py_i - py_j >= d | py_j - py_i >= d), at least d apart
in the max norm, one G over the conjunction of the pairs (4^pairs disjuncts in DNF). The starts
are then redrawn (the robot's layout from a further draw) until every pair of starts is at
least 2 d + 0.3 apart in the max norm; without --separation the specs are as before.
  scripts/make_patrol_specs.py --all benchmarks/specs/patrol --sizes 12,16,24,32 --layouts 0,3,4

Every robot has its own states (px_i, py_i, vx_i, vy_i) and inputs (ax_i, ay_i) with the example
suite's double integrator (dt 0.25, |a| <= 1, positions in [0, 10], |v| <= 1.5) and constant
noise (disturbance diag(1e-4, 1e-4, 4e-4, 4e-4), position measurement variance 0.01, initial
covariance diag(0.01, 0.01, 1e-4, 1e-4)). The layout (targets a_i, b_i: 1 x 1 boxes; obstacle
o_i: a box across the segment between them; start) is drawn from a random generator seeded by
(layout, robot), so layouts differ per robot and per layout number. Layout 0 is the one the
benchmarks were looked at while building; layouts 1 and 2 were held out in the first round and
looked at (profiled) in the second; layouts 3 and 4 were generated before the second round's changes
and held out (never run or looked at until the final measurement).
Issue 23 added 12, 16, 24 and 32 robots (up to 128 states) with --sizes, layouts 0 (tuned on
while building the decomposition, src/synthesis/decomposition.h) and 3, 4 (held out).
"""
import argparse
import os
import random


def layout(seed, robot, attempt=0):
    rng = random.Random(1000003 * seed + robot + 7919 * attempt)
    while True:
        ax, ay = rng.uniform(0.5, 3.0), rng.uniform(0.5, 8.5)
        bx, by = rng.uniform(6.0, 8.5), rng.uniform(0.5, 8.5)
        if rng.random() < 0.5:  # mirror: some robots patrol right to left
            ax, bx = 9.0 - ax - 0.0, 9.0 - bx
        a = (ax, ax + 1.0, ay, ay + 1.0)
        b = (bx, bx + 1.0, by, by + 1.0)
        cx, cy = (ax + bx) / 2 + 0.5, (ay + by) / 2 + 0.5
        w, h = rng.uniform(0.6, 1.4), rng.uniform(0.6, 1.4)
        o = (cx - w, cx + w, cy - h, cy + h)
        sx, sy = rng.uniform(0.5, 9.5), rng.uniform(0.5, 9.5)

        def inside(box, x, y, pad=0.3):
            return box[0] - pad <= x <= box[1] + pad and box[2] - pad <= y <= box[3] + pad

        def overlap(p, q, pad=0.3):
            return not (p[1] + pad < q[0] or q[1] + pad < p[0] or p[3] + pad < q[2] or q[3] + pad < p[2])

        if overlap(a, o) or overlap(b, o) or inside(o, sx, sy, 0.5):
            continue
        if o[0] < 0.2 or o[1] > 9.8 or o[2] < 0.2 or o[3] > 9.8:
            continue
        return a, b, o, (sx, sy)


def matrix(rows):
    return "[" + ", ".join("[" + ", ".join(f"{v:g}" for v in r) + "]" for r in rows) + "]"


def separated_layouts(robots, seed, separation):
    """Layouts of robots 1..robots; with a separation, starts at least 2 d + 0.3 apart."""
    out = []
    for i in range(1, robots + 1):
        attempt = 0
        while True:
            lay = layout(seed, i, attempt)
            sx, sy = lay[3]
            if not separation or all(max(abs(sx - q[3][0]), abs(sy - q[3][1])) >= 2 * separation + 0.3 for q in out):
                break
            attempt += 1
        out.append(lay)
    return out


def spec(robots, seed, separation=None):
    n, m, p = 4 * robots, 2 * robots, 2 * robots
    A = [[0.0] * n for _ in range(n)]
    B = [[0.0] * m for _ in range(n)]
    C = [[0.0] * n for _ in range(p)]
    for i in range(robots):
        s, u = 4 * i, 2 * i
        for j in range(4):
            A[s + j][s + j] = 1.0
        A[s][s + 2] = A[s + 1][s + 3] = 0.25
        B[s][u] = B[s + 1][u + 1] = 0.03125
        B[s + 2][u] = B[s + 3][u + 1] = 0.25
        C[u][s] = C[u + 1][s + 1] = 1.0
    states, inputs, mean, preds, formula = [], [], [], [], []
    layouts = separated_layouts(robots, seed, separation)
    for i in range(1, robots + 1):
        states += [f"px{i}", f"py{i}", f"vx{i}", f"vy{i}"]
        inputs += [f"ax{i}", f"ay{i}"]
        a, b, o, (sx, sy) = layouts[i - 1]
        mean += [round(sx, 3), round(sy, 3), 0, 0]
        for name, box in (("a", a), ("b", b), ("o", o)):
            preds.append(f"  {name}{i}: {{box: {{px{i}: [{box[0]:.3f}, {box[1]:.3f}], py{i}: [{box[2]:.3f}, {box[3]:.3f}]}}}}")
        formula.append(f"G F a{i} & G F b{i} & G !o{i}")
    title = f"patrol-{robots}-layout{seed}"
    comment = []
    if separation:
        pairs = []
        for i in range(1, robots + 1):
            for j in range(i + 1, robots + 1):
                h = [0.0] * n
                names = []
                for axis, off in (("x", 0), ("y", 1)):
                    for sgn, tag in ((1, "p"), (-1, "m")):
                        # sgn (p_i - p_j) >= d  <=>  -sgn p_i + sgn p_j <= -d
                        h = [0] * n
                        h[4 * (i - 1) + off] = -sgn
                        h[4 * (j - 1) + off] = sgn
                        name = f"s{i}_{j}{axis}{tag}"
                        preds.append(f"  {name}: {{h: [{', '.join(str(v) for v in h)}], a: {-separation:g}}}")
                        names.append(name)
                pairs.append("(" + " | ".join(names) + ")")
        formula.append("G (" + " & ".join(pairs) + ")")
        title = f"patrol-sep{separation:g}-{robots}-layout{seed}"
        comment = [f"# Pairwise separation: every pair of robots at least {separation:g} apart in the max norm, always."]
    lines = [
        f"# Multi-robot patrol: {robots} 2-D double integrators ({n} states), layout {seed}.",
        "# Generated by scripts/make_patrol_specs.py; robot i patrols G F a_i & G F b_i & G !o_i.",
        *comment,
        f"name: {title}",
        "system:",
        f"  states: [{', '.join(states)}]",
        f"  inputs: [{', '.join(inputs)}]",
        "  dt: 0.25",
        f"  A: {matrix(A)}",
        f"  B: {matrix(B)}",
        f"  C: {matrix(C)}",
        f"  disturbance: {{diagonal: [{', '.join(['0.0001, 0.0001, 0.0004, 0.0004'] * robots)}]}}",
        f"  noise: {{diagonal: [{', '.join(['0.01'] * p)}]}}",
        f"  input_bounds: {{lower: [{', '.join(['-1'] * m)}], upper: [{', '.join(['1'] * m)}]}}",
        f"  state_bounds: {{lower: [{', '.join(['0, 0, -1.5, -1.5'] * robots)}], upper: [{', '.join(['10, 10, 1.5, 1.5'] * robots)}]}}",
        "initial:",
        f"  mean: [{', '.join(f'{v:g}' for v in mean)}]",
        f"  covariance: {{diagonal: [{', '.join(['0.01, 0.01, 0.0001, 0.0001'] * robots)}]}}",
        "eps: 0.05",
        "predicates:",
        *preds,
        f"formula: \"{' & '.join(formula)}\"",
        "solver:",
        "  time_limit: 60",
        "",
    ]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robots", type=int, default=2)
    ap.add_argument("--layout", type=int, default=0)
    ap.add_argument("-o", "--output")
    ap.add_argument("--all", metavar="DIR", help="write the --sizes x the --layouts into DIR")
    ap.add_argument("--layouts", default="0,1,2,3,4", help="comma-separated layouts for --all (default 0,1,2,3,4)")
    ap.add_argument("--sizes", default="2,3,5,8", help="comma-separated robot counts for --all (default 2,3,5,8)")
    ap.add_argument("--separation", type=float, help="pairwise separation d (max norm) between every two robots")
    args = ap.parse_args()
    if args.separation is not None and not args.separation > 0:
        ap.error("--separation must be positive")
    if args.all:
        os.makedirs(args.all, exist_ok=True)
        tag = f"_sep{args.separation:g}" if args.separation else ""
        for k in (int(v) for v in args.sizes.split(",")):
            for s in (int(v) for v in args.layouts.split(",")):
                with open(os.path.join(args.all, f"patrol{tag}_{k}_layout{s}.yaml"), "w") as f:
                    f.write(spec(k, s, args.separation))
        return
    text = spec(args.robots, args.layout, args.separation)
    if args.output:
        with open(args.output, "w") as f:
            f.write(text)
    else:
        print(text, end="")


if __name__ == "__main__":
    main()
