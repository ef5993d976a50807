"""Independent Monte Carlo of a closed-loop plan, written apart from `idprtl simulate`.

Usage: /usr/bin/python3 closed_loop_independent_mc.py SPEC PLAN [RUNS] [--no-saturation]

Flies the plan's first pass (positions 0..H) as `chance: closed_loop` describes its execution:
a Kalman filter with the plan's feedback gain, u = u_nom + F (mhat - m), the executed input
clipped to box `input_bounds` (not with --no-saturation; polytope bounds are not projected),
the measurement noise drawn at the true state and the filter taking W at its own prediction
(state-dependent `noise` as a `diagonal` of expressions: `^` is a power, min/max as muParser's;
constant noise as a diagonal or a matrix). Box predicates only.

Two counts of (literal, position) pairs on the true state, each against 1 - eps - 3 SE and 0.9:
- the plan's cells: at every position, each predicate its discrete-path cell names (a box:
  each face; a negated box: its best face on the true state);
- every certified pair: each face literal of each box and its negation, wherever the plan's
  own S + D (`covariances`, `estimate_covariances`) certifies it; under `execution.noise:
  expected` the plan's S~ + D~ (`expected_covariances`, `expected_estimate_covariances`).
With --cp-beta B (e.g. 0.001): also the plan's pairs whose one-sided Clopper-Pearson upper
bound at confidence 1 - B is below 1 - eps (the statistical certificate's test, issue 24).
Also prints the predicted position sd sqrt(S + D) against the simulated one at the last
position. numpy and PyYAML only; a different random stream from `idprtl simulate`."""
import json, re, sys
from math import sqrt
import numpy as np
import yaml
from statistics import NormalDist

cp_beta = None
if "--cp-beta" in sys.argv:
    i = sys.argv.index("--cp-beta"); cp_beta = float(sys.argv[i + 1]); del sys.argv[i:i + 2]
args = [a for a in sys.argv[1:] if not a.startswith("--")]
saturate = "--no-saturation" not in sys.argv
spec = yaml.safe_load(open(args[0]))
plan_file = json.load(open(args[1]))
runs = int(args[2]) if len(args) > 2 else 20000
sysd = spec["system"]; states = sysd.get("states") or [f"x{i}" for i in range(len(sysd["A"]))]
A = np.array(sysd["A"], float); B = np.array(sysd["B"], float); C = np.array(sysd["C"], float)
n = len(A); p = len(C)


def matrix(v):
    if isinstance(v, dict) and "diagonal" in v:
        return np.diag([float(x) for x in v["diagonal"]])
    return np.array(v, float)


R = matrix(sysd["disturbance"])
noise = sysd["noise"]
if isinstance(noise, dict) and any(isinstance(e, str) for e in noise["diagonal"]):
    exprs = [str(e).replace("^", "**") for e in noise["diagonal"]]
    used = {s for e in exprs for s in states if re.search(r"\b%s\b" % re.escape(s), e)}

    def w_diag(X):  # runs x n -> runs x p (variances)
        env = {s: X[:, i] for i, s in enumerate(states)}
        env.update(min=np.minimum, max=np.maximum, sqrt=np.sqrt, exp=np.exp, abs=np.abs)
        return np.stack([np.broadcast_to(np.asarray(eval(e, {"__builtins__": {}}, env), float),
                                         (len(X),)) for e in exprs], 1)
else:
    W = matrix(noise)
    Wl = np.linalg.cholesky(W)
    w_diag = None
ib = sysd.get("input_bounds", {})
box_inputs = "lower" in ib and "upper" in ib
lo = np.array(ib["lower"], float) if box_inputs else None
hi = np.array(ib["upper"], float) if box_inputs else None
eps = float(spec.get("eps", 0.05))
plan = plan_file["plan"]
U = np.array(plan["inputs"], float); M = np.array(plan["means"], float)
F = np.array(plan["feedback_gain"], float)
S = np.array(plan["covariances"], float); D = np.array(plan["estimate_covariances"], float)
if "expected_covariances" in plan:  # execution.noise: expected: certified on S~ + D~
    S = np.array(plan["expected_covariances"], float)
    D = np.array(plan["expected_estimate_covariances"], float)
H = len(U)
m0 = np.array(spec["initial"]["mean"], float); S0 = matrix(spec["initial"]["covariance"])
cells = plan["cells"]; dcells = plan_file["discrete_path"]["cells"]

rng = np.random.default_rng(12345)
x = rng.multivariate_normal(m0, S0, size=runs)
mhat = np.tile(m0, (runs, 1)); P = np.tile(S0, (runs, 1, 1))
traj = np.empty((H + 1, runs, n)); traj[0] = x
projected = 0
for k in range(H):
    u = U[k] + (mhat - M[k]) @ F.T
    if saturate and box_inputs:
        clipped = np.clip(u, lo, hi)
        projected += int(np.any(clipped != u, axis=1).sum())
        u = clipped
    x = x @ A.T + u @ B.T + rng.multivariate_normal(np.zeros(n), R, size=runs)
    e = rng.standard_normal((runs, p))
    z = x @ C.T + (e * np.sqrt(w_diag(x)) if w_diag else e @ Wl.T)
    mp = mhat @ A.T + u @ B.T
    Pp = A @ P @ A.T + R
    Wf = np.eye(p)[None] * w_diag(mp)[:, :, None] if w_diag else W[None]
    K = Pp @ C.T @ np.linalg.inv(C @ Pp @ C.T + Wf)
    mhat = mp + np.einsum("rij,rj->ri", K, z - mp @ C.T)
    P = Pp - K @ C @ Pp
    traj[k + 1] = x

boxes = {name: [(states.index(v), float(a), float(b)) for v, (a, b) in pd["box"].items()]
         for name, pd in spec["predicates"].items() if "box" in pd}
target = 1 - eps
se3 = 3 * sqrt(target * (1 - target) / runs)


def tally(fractions):
    below = sum(f < target - se3 for f, _ in fractions)
    b09 = sum(f < 0.9 for f, _ in fractions)
    worst = min(fractions) if fractions else (1.0, None)
    return len(fractions), below, b09, worst


# The plan's cells.
cell_pairs = []
for k in range(H + 1):
    X = traj[k]
    for lit in dcells[cells[k]]:
        neg = lit.startswith("!"); name = lit.lstrip("!")
        if name not in boxes: continue
        if not neg:
            for i, a, b in boxes[name]:
                cell_pairs += [(np.mean(X[:, i] >= a), (f"{name}.{states[i]}.lo", k)),
                               (np.mean(X[:, i] <= b), (f"{name}.{states[i]}.hi", k))]
        else:
            best = max(max(np.mean(X[:, i] < a), np.mean(X[:, i] > b)) for i, a, b in boxes[name])
            cell_pairs.append((best, ("!" + name, k)))
# Every certified pair: a face h'x <= c (or its negation) certified on S + D.
q = NormalDist().inv_cdf(1 - eps)
every = []
for name, faces in boxes.items():
    for i, a, b in faces:
        for k in range(H + 1):
            sd = sqrt(max(0.0, S[k][i][i] + D[k][i][i])); m = M[k][i]; X = traj[k][:, i]
            if m - q * sd > a: every.append((np.mean(X >= a), (f"{name}.{states[i]}.lo", k)))
            if m + q * sd < a: every.append((np.mean(X <= a), (f"!{name}.{states[i]}.lo", k)))
            if m + q * sd < b: every.append((np.mean(X <= b), (f"{name}.{states[i]}.hi", k)))
            if m - q * sd > b: every.append((np.mean(X >= b), (f"!{name}.{states[i]}.hi", k)))


def cp_upper(k, n, beta):
    """One-sided Clopper-Pearson upper bound: the p with P(X <= k; n, p) = beta (bisection)."""
    if k >= n: return 1.0
    from math import lgamma, log, exp
    def cdf(p):
        lp, lq = log(p), log1p(-p)
        return sum(exp(lgamma(n + 1) - lgamma(i + 1) - lgamma(n - i + 1) + i * lp + (n - i) * lq)
                   for i in range(k + 1))
    lo, hi = k / n, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if cdf(mid) > beta: lo = mid
        else: hi = mid
    return hi


if cp_beta is not None:
    from math import log1p
    failing = [(f, pair) for f, pair in cell_pairs if cp_upper(round(f * runs), runs, cp_beta) < target]
    print(f"plan's cells: {len(failing)}/{len(cell_pairs)} with CP upper bound ({100 * (1 - cp_beta):g}%) "
          f"below 1 - eps" + (f", worst {min(failing)[0]:.4f} at {min(failing)[1]}" if failing else ""))
for label, pairs in (("plan's cells", cell_pairs), ("every certified pair", every)):
    total, below, b09, worst = tally(pairs)
    print(f"{label}: {below}/{total} below 1 - eps - 3 SE ({100 * below / max(1, total):.2f}%), "
          f"{b09} below 0.9, worst {worst[0]:.4f} at {worst[1]}")
print(f"runs {runs}, steps {H}, inputs projected: {projected}/{runs * H} "
      f"({100 * projected / max(1, runs * H):.2f}%){'' if saturate else ' (--no-saturation)'}")
emp = np.cov((traj[-1] - M[-1]).T)
print("position sd predicted (" + ("S~+D~" if "expected_covariances" in plan else "S+D") + "):", np.sqrt(np.diag(S[-1] + D[-1]))[:2],
      "simulated:", np.sqrt(np.diag(emp))[:2])
