"""The worked example of docs/python.md: solve, inspect, verify, simulate, save, plot.

    PYTHONPATH=build/python /usr/bin/python3 docs/python_example.py [OUT_DIR]

writes OUT_DIR/plan.json and OUT_DIR/either_or_active.png (default OUT_DIR: the current folder).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed; in a notebook, leave this out
import matplotlib.pyplot as plt  # noqa: E402

import idprtl  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "."
here = os.path.dirname(os.path.abspath(__file__))
spec = os.path.join(here, "..", "specs", "examples", "either_or_active.yaml")

problem = idprtl.load_spec(spec)
print(problem)
result = idprtl.solve(problem, seed=0, time_limit=30)
print(result.status, "-", result.message)
print("statistics:", {k: result.statistics[k] for k in ("bound", "iterations", "tree_nodes")})

plan = result.plan
print("inputs", plan.inputs.shape, "means", plan.means.shape, "covariances", plan.covariances.shape,
      "loop_start", plan.loop_start)
print("final position deviation: %.3f" % plan.covariances[-1, 0, 0] ** 0.5)

valid, message = idprtl.verify(problem, plan)
print("verify:", valid, message)

report = idprtl.simulate(problem, plan, runs=1000, seed=0)
true = report["satisfied"]["true_state"]
print("closed loop: task achieved in %d of %d runs (95%% interval %.3f-%.3f)"
      % (true["successes"], true["trials"], true["ci95"][0], true["ci95"][1]))

with open(os.path.join(out, "plan.json"), "w") as f:
    f.write(result.to_json())  # the plan file of `idprtl solve -o`
again = idprtl.load_plan(os.path.join(out, "plan.json"))
assert (again.inputs == plan.inputs).all()

fig, ax = plt.subplots(figsize=(6, 6))
idprtl.plot(problem, plan, ax=ax)
fig.tight_layout()
fig.savefig(os.path.join(out, "either_or_active.png"), dpi=80)
print("wrote", os.path.join(out, "either_or_active.png"))
