"""Independent Monte Carlo of a closed-loop plan, written apart from `idprtl simulate`.

Usage: /usr/bin/python3 closed_loop_independent_mc.py SPEC PLAN [RUNS]

Flies the plan's first pass (positions 0..H) with a Kalman filter and the plan's feedback gain
u = u_nom + F (mhat - m) (no input projection), constant noise with diagonal `disturbance` and
`noise`, box predicates only. At every position, for every predicate the plan's discrete path
requires there: a positive box needs each face atom with probability >= 1 - eps, a negated box
some face; counts the (face, position) pairs below 1 - eps - 3 SE on the true state. Also
prints the predicted position sd sqrt(S + D) against the simulated one at the last position."""
import json, sys
import numpy as np
import yaml

spec = yaml.safe_load(open(sys.argv[1]))
plan_file = json.load(open(sys.argv[2]))
runs = int(sys.argv[3]) if len(sys.argv) > 3 else 20000
sysd = spec["system"]
A = np.array(sysd["A"], float); B = np.array(sysd["B"], float); C = np.array(sysd["C"], float)
R = np.diag(sysd["disturbance"]["diagonal"]); W = np.diag(sysd["noise"]["diagonal"])
m0 = np.array(spec["initial"]["mean"], float); S0 = np.diag(spec["initial"]["covariance"]["diagonal"])
eps = spec["eps"]; states = sysd["states"]
plan = plan_file["plan"]
U = np.array(plan["inputs"], float); M = np.array(plan["means"], float); F = np.array(plan["feedback_gain"], float)
H = len(U); n = len(m0)
cells = plan["cells"]; dcells = plan_file["discrete_path"]["cells"]
rng = np.random.default_rng(12345)
x = rng.multivariate_normal(m0, S0, size=runs)
mhat = np.tile(m0, (runs, 1)); P = S0.copy()
traj = np.empty((H + 1, runs, n)); traj[0] = x
for k in range(H):
    u = U[k] + (mhat - M[k]) @ F.T
    x = x @ A.T + u @ B.T + rng.multivariate_normal(np.zeros(n), R, size=runs)
    z = x @ C.T + rng.multivariate_normal(np.zeros(len(W)), W, size=runs)
    mp = mhat @ A.T + u @ B.T; Pp = A @ P @ A.T + R
    K = Pp @ C.T @ np.linalg.inv(C @ Pp @ C.T + W)
    mhat = mp + (z - mp @ C.T) @ K.T; P = (np.eye(n) - K @ C) @ Pp
    traj[k + 1] = x
def faces(box):
    out = []
    for var, (a, b) in box.items():
        i = states.index(var); out.append((i, a, b))
    return out
def box_hold(X, box):
    ok = np.ones(len(X), bool)
    for i, a, b in faces(box): ok &= (X[:, i] >= a) & (X[:, i] <= b)
    return ok
target = 1 - eps
worst = (2.0, None); below = 0; pairs = 0
for k in range(H + 1):
    for lit in dcells[cells[k]]:
        neg = lit.startswith("!"); name = lit.lstrip("!")
        box = spec["predicates"][name]["box"]; X = traj[k]
        if not neg:  # every face atom certified
            fr = []
            for i, a, b in faces(box):
                fr += [np.mean(X[:, i] >= a), np.mean(X[:, i] <= b)]
        else:  # some face certified: the best one
            best = 0.0
            for i, a, b in faces(box):
                best = max(best, np.mean(X[:, i] < a), np.mean(X[:, i] > b))
            fr = [best]
        for f in fr:
            pairs += 1
            se = np.sqrt(target * (1 - target) / runs)
            if f < target - 3 * se: below += 1
            if f < worst[0]: worst = (f, (k, lit))
task = np.ones(runs, bool)
for k in range(H + 1):
    for lit in dcells[cells[k]]:
        neg = lit.startswith("!"); name = lit.lstrip("!")
        h = box_hold(traj[k], spec["predicates"][name]["box"])
        task &= ~h if neg else h
print(f"runs {runs}, steps {H}, pairs {pairs}, below 1-eps-3SE: {below} ({100*below/pairs:.2f}%), "
      f"worst {worst[0]:.4f} at {worst[1]}, every required predicate at every position (jointly): {task.mean():.4f}")
# predicted S + D against the simulated covariance of x - m at the last position
Dl = np.array(plan["estimate_covariances"][-1]); Sl = np.array(plan["covariances"][-1])
emp = np.cov((traj[-1] - M[-1]).T)
print("position sd predicted (S+D):", np.sqrt(np.diag(Sl + Dl))[:2], "simulated:", np.sqrt(np.diag(emp))[:2])
