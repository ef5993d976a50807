#!/usr/bin/env python3
"""Sparse-RRT pruning by deadlines (docs/time_bounds.md, "Pruning the search"): `idprtl solve`
on specs/examples/reach_avoid.yaml with `!obstacle U[0,B] goal` for several B, seeds 1-5, with and
without --no-deadline-pruning; prints successes and the median solve time (plan file
total_seconds; failures count at the time limit).

  python3 benchmarks/deadline_pruning.py [--deadlines 200,40,32] [--time-limit 10]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
BASE = os.path.join(ROOT, "specs", "examples", "reach_avoid.yaml")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--deadlines", default="200,40,32")
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--seeds", default="1,2,3,4,5")
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "bin", "idprtl"))
    args = ap.parse_args()
    text = open(BASE).read()
    tmp = tempfile.mkdtemp()
    for b in args.deadlines.split(","):
        spec = os.path.join(tmp, "spec%s.yaml" % b)
        with open(spec, "w") as f:
            f.write(re.sub(r'formula: "[^"]*"', 'formula: "!obstacle U[0,%s] goal"' % b, text))
        for flags in ([], ["--no-deadline-pruning"]):
            ok, times, steps = 0, [], []
            for seed in args.seeds.split(","):
                plan = os.path.join(tmp, "plan.json")
                subprocess.run([args.cli, "solve", spec, "--quiet", "--seed", seed, "--time-limit",
                                str(args.time_limit), "-o", plan] + flags, capture_output=True, text=True)
                d = json.load(open(plan))
                if d["status"] == "feasible":
                    ok += 1
                    times.append(d["stats"]["total_seconds"])
                    steps.append(d["plan"]["steps"])
                else:
                    times.append(args.time_limit)
            print("U[0,%s] %-24s feasible %d/%d, median %.3f s (times %s), plan steps %s"
                  % (b, "pruning" if not flags else "no pruning", ok, len(times), statistics.median(times),
                     ", ".join("%.3f" % t for t in times), steps), flush=True)


if __name__ == "__main__":
    main()
