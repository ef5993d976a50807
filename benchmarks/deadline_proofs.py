#!/usr/bin/env python3
"""Proofs of a missed deadline (docs/time_bounds.md): `idprtl solve` on specs/examples/reach_avoid.yaml
with a timed formula, --repeats times each; prints the verdict, the proof tag, the LPs and the
median / max of the plan file's total_seconds (the whole solve, proof included) and of the wall
time of the process.

  python3 benchmarks/deadline_proofs.py [--repeats 5] [--cli build/bin/idprtl]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
BASE = os.path.join(ROOT, "specs", "examples", "reach_avoid.yaml")
# The goal is 19 steps away (|a| <= 1, |v| <= 1.5): 18 is short by one (sd 0 already fails), 19 is
# reachable by the mean only on the goal's edge (the covariance lower bound excludes it), 40 has a plan.
FORMULAS = ["!obstacle U[0,5] goal", "!obstacle U[0,18] goal", "!obstacle U[0,19] goal",
            "F[0,18] goal | F[0,10] (goal & obstacle)", "G[0,30] !obstacle & F[0,12] goal",
            "!obstacle U[0,40] goal", "!obstacle U[0,200] goal"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "bin", "idprtl"))
    args = ap.parse_args()
    text = open(BASE).read()
    tmp = tempfile.mkdtemp()
    for formula in FORMULAS:
        spec = os.path.join(tmp, "spec.yaml")
        with open(spec, "w") as f:
            f.write(re.sub(r'formula: "[^"]*"', 'formula: "%s"' % formula, text))
        plan = os.path.join(tmp, "plan.json")
        totals, walls, proofs, tag, status, lps = [], [], [], "", "", ""
        for _ in range(args.repeats):
            t0 = time.monotonic()
            r = subprocess.run([args.cli, "solve", spec, "--time-limit", "30", "-o", plan],
                               capture_output=True, text=True)
            walls.append(time.monotonic() - t0)
            d = json.load(open(plan))
            totals.append(d["stats"]["total_seconds"])
            status, tag = d["status"], d.get("proof", "")
            m = re.search(r"; (\d+) LPs, ([0-9.e-]+) s\n", r.stderr)
            lps = m.group(1)
            proofs.append(float(m.group(2)))
        print("%-42s %-10s %-22s %4s LPs, proof attempt median %.4f s; solve total median %.4f s (max %.4f); "
              "process median %.3f s" % (formula, status, tag or "-", lps, statistics.median(proofs),
                                         statistics.median(totals), max(totals), statistics.median(walls)))


if __name__ == "__main__":
    main()
