#!/usr/bin/env python3
"""Closed-loop specs solved over seeds and flown: the success count, the median solve time and
the certified pairs that fall short in execution (docs/closed_loop.md, issue 12's criterion).

For every SPEC and seed: `idprtl solve SPEC --seed S --quiet --time-limit T -o PLAN` (wall
clock of the process and the plan's stats.total_seconds), then, for a feasible plan,
`idprtl simulate SPEC PLAN --runs N --threads 1 -o REPORT`. Per spec it prints the successes,
the median wall and solver times, and for the flown plans the two counts of simulate's report:
the plan's own pairs (`required`: its discrete-path cells) and every certified pair
(`certified`: each literal wherever the plan's beliefs certify it), each as pairs below
1 - eps - 3 SE (the largest share over the plans), plans with a pair below 0.9, and the worst
pair. The criterion holds for a plan when at most 1% of its pairs are below 1 - eps - 3 SE and
none is below 0.9; the last column counts those plans.

  /usr/bin/python3 benchmarks/closed_loop_flown.py [--seeds 10] [--rounds 1] [--runs 2000]
      [--time-limit 60] [--idprtl build/bin/idprtl] [--out build/closed_loop_flown] SPEC ...

Rounds after the first only re-time the solves (the plans are the same per seed).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("specs", nargs="+")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--time-limit", type=float, default=60)
    ap.add_argument("--idprtl", default=os.path.join(os.path.dirname(__file__), "..", "build", "bin", "idprtl"))
    ap.add_argument("--out", default=os.path.join("build", "closed_loop_flown"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for spec in a.specs:
        name = os.path.splitext(os.path.basename(spec))[0]
        walls = [[] for _ in range(a.rounds)]
        solver, flown, solved = [], [], 0
        for r in range(a.rounds):
            for s in range(a.seeds):
                plan = os.path.join(a.out, f"{name}_{s}.json")
                t0 = time.monotonic()
                p = subprocess.run([a.idprtl, "solve", spec, "--seed", str(s), "--quiet", "--time-limit",
                                    str(a.time_limit), "-o", plan], capture_output=True, text=True)
                walls[r].append(time.monotonic() - t0)
                if r > 0:
                    continue
                if p.returncode != 0:
                    print(f"{name} seed {s}: exit {p.returncode}: {p.stdout.strip()}", file=sys.stderr)
                    continue
                solved += 1
                solver.append(json.load(open(plan))["stats"]["total_seconds"])
                report = os.path.join(a.out, f"{name}_{s}.sim.json")
                q = subprocess.run([a.idprtl, "simulate", spec, plan, "--runs", str(a.runs), "--threads", "1",
                                    "-o", report], capture_output=True, text=True)
                if q.returncode != 0:
                    print(f"{name} seed {s}: simulate exit {q.returncode}: {q.stderr.strip()}", file=sys.stderr)
                    continue
                flown.append(json.load(open(report)))
        rows.append((name, solved, walls, solver, flown))

    def counts(reports, key):
        if not reports:
            return "-", 0
        share = max(r[key]["pairs_below_3se"] / max(1, r[key]["pairs"]) for r in reports)
        below09 = sum(1 for r in reports if r[key]["pairs_below_0.9"] > 0)
        worst = min(r[key]["worst_pair_fraction"] for r in reports)
        ok = sum(1 for r in reports
                 if r[key]["pairs_below_3se"] <= 0.01 * r[key]["pairs"] and r[key]["pairs_below_0.9"] == 0)
        return f"{100 * share:.2f}%, {below09}, {worst:.4f}", ok

    print(f"| spec | solved | median wall s (per round) | median solver s | plan's pairs: max share below, "
          f"plans with a pair < 0.9, worst | every certified pair: the same | criterion met (plan's / every) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, solved, walls, solver, flown in rows:
        req, ok_req = counts(flown, "required")
        cert, ok_cert = counts(flown, "certified")
        wall = " / ".join(f"{statistics.median(w):.2f}" for w in walls)
        med = f"{statistics.median(solver):.2f}" if solver else "-"
        print(f"| {name} | {solved}/{a.seeds} | {wall} | {med} | {req} | {cert} | "
              f"{ok_req}/{len(flown)} / {ok_cert}/{len(flown)} |")


if __name__ == "__main__":
    main()
