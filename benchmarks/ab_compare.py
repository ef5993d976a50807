#!/usr/bin/env python3
"""A/B of two idprtl builds: every spec and seed solved by both, the order alternating per seed,
one solve at a time; one Markdown row per run (status, the plan's total_seconds, steps, and
whether the two plans have the same inputs).

  BASE=/work/wt-base/build/bin/idprtl NEW=build/bin/idprtl \
    python3 benchmarks/ab_compare.py OUT.md TIME_LIMIT SEEDS(1,2,3) SPEC...

Build each side in its own worktree (`git worktree add`): an executable runs the library of
its own build tree (RUNPATH), so a copied executable is not the commit it was built from.
EXTRA (environment) adds arguments to both sides' `idprtl solve`."""
import json, os, subprocess, sys, time
out, limit, seeds = sys.argv[1], sys.argv[2], [int(s) for s in sys.argv[3].split(",")]
specs = sys.argv[4:]
bins = {"base": os.environ.get("BASE", "build-base/bin/idprtl"), "new": os.environ.get("NEW", "build/bin/idprtl")}
extra = os.environ.get("EXTRA", "").split()
def run(b, spec, seed):
    plan = f"/tmp/ab_{b}_{os.getpid()}.json"
    if os.path.exists(plan): os.remove(plan)
    t0 = time.time()
    r = subprocess.run([bins[b], "solve", spec, "--seed", str(seed), "--time-limit", limit, "-q", "-o", plan] + extra, capture_output=True, text=True)
    wall = time.time() - t0
    st = {0: "feasible", 1: "infeasible", 3: "unknown"}.get(r.returncode, f"rc{r.returncode}")
    tot, steps, inputs = wall, None, None
    try:
        p = json.load(open(plan))
        tot = p.get("stats", {}).get("total_seconds", wall)
        inputs = p.get("plan", {}).get("inputs"); steps = len(inputs) if inputs else None
    except Exception:
        pass
    return st, tot, steps, inputs
with open(out, "w") as f:
    f.write("| spec | seed | base | new | same plan |\n|---|---|---|---|---|\n")
    for spec in specs:
        for seed in seeds:
            res = {}
            for b in (["base", "new"] if seed % 2 else ["new", "base"]):
                res[b] = run(b, spec, seed)
            same = res["base"][3] == res["new"][3]
            line = f"| {os.path.basename(spec)[:-5]} | {seed} | {res['base'][0]} {res['base'][1]:.2f}s {res['base'][2]} | {res['new'][0]} {res['new'][1]:.2f}s {res['new'][2]} | {'yes' if same else 'NO'} |"
            f.write(line + "\n"); f.flush(); print(line, flush=True)
