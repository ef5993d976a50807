#!/usr/bin/env python3
"""Team benchmarks (issue 23): runs `idprtl solve SPEC --seed S --time-limit T --quiet -o PLAN`
for every spec and seed, one at a time, and prints one line per run and a summary per spec
(solved count, median wall seconds over all runs, an unsolved run counting as the limit).

  benchmarks/teams_benchmark.py --binary build/bin/idprtl --seeds 1,2,3,4,5 \\
      benchmarks/specs/teams/beacon_team_*_layout0.yaml

--binary may be a wrapper script (e.g. one that sets LD_LIBRARY_PATH for a snapshot of main).
Extra solve flags go after --extra, e.g. --extra=--no-decompose.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def run(binary, spec, seed, limit, extra):
    with tempfile.TemporaryDirectory() as tmp:
        plan = os.path.join(tmp, "plan.json")
        cmd = [binary, "solve", spec, "--seed", str(seed), "--time-limit", str(limit), "--quiet", "-o", plan] + extra
        t0 = time.monotonic()
        try:
            # A hard stop at the limit + 60 s: a solve that overruns its limit counts as unsolved.
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=limit + 60)
        except subprocess.TimeoutExpired:
            return "killed", time.monotonic() - t0, 0, False, ["killed at the time limit + 60 s"]
        wall = time.monotonic() - t0
        status, groups, decomposed = {0: "feasible", 1: "infeasible", 3: "unknown"}.get(p.returncode, f"exit{p.returncode}"), 0, False
        if os.path.exists(plan):
            with open(plan) as f:
                stats = json.load(f).get("stats", {})
            groups, decomposed = stats.get("decomposition_groups", 0), stats.get("decomposed", False)
        return status, wall, groups, decomposed, p.stdout.strip().splitlines()[-1:] if p.stdout else []


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default="build/bin/idprtl")
    ap.add_argument("--seeds", default="1,2,3,4,5")
    ap.add_argument("--time-limit", type=float, default=60)
    ap.add_argument("--extra", default="", help="extra solve flags, space separated")
    ap.add_argument("specs", nargs="+")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    extra = a.extra.split() if a.extra else []
    summary = []
    for spec in a.specs:
        times, solved = [], 0
        for seed in seeds:
            status, wall, groups, decomposed, last = run(a.binary, spec, seed, a.time_limit, extra)
            solved += status == "feasible"
            times.append(wall if status == "feasible" else max(wall, a.time_limit))
            print(f"{os.path.basename(spec)} seed {seed}: {status} {wall:.2f} s groups {groups} decomposed {decomposed}"
                  f" | {last[0] if last else ''}", flush=True)
        summary.append((os.path.basename(spec), solved, len(seeds), statistics.median(times), max(times)))
    print("\n| spec | solved | median s | max s |\n| --- | --- | --- | --- |")
    for name, solved, n, med, mx in summary:
        print(f"| {name} | {solved}/{n} | {med:.2f} | {mx:.2f} |")


if __name__ == "__main__":
    sys.exit(main())
