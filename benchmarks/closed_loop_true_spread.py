#!/usr/bin/env python3
"""The true-state spread of a closed-loop plan under state-dependent noise, against models of it.

Usage: closed_loop_true_spread.py SPEC PLAN [RUNS] [STEPS]   (STEPS: comma-separated positions)

Written apart from `idprtl simulate` (numpy only): RUNS executions of the plan with the filter's
W at its own prediction, the measurement noise at the true state, the plan's gain F and input
clipping to a box. Prints, at each of STEPS, the Monte Carlo sd of x - m (first three states)
and the sd that these recursions predict (docs/closed_loop.md, "The noise margin"):
  contract  S + D with W at the nominal mean (spec-format.md, "Execution");
  expected  the search's noise margin: S~ + D~ with W~ = max(E[W(x)], W(m)), x ~ N(m, S + D
            before the measurement), E by 3-point Gauss-Hermite quadrature;
  box-k     W~ = max of W over the box m +- k sd (a 9-point grid per used variable: a stand-in
            for an interval upper bound, which is at least as large).
Noise expressions are evaluated by Python after '^' -> '**' (min, max, exp, sqrt, abs).
"""
import itertools
import json
import sys

import numpy as np
import yaml


def main():
    spec = yaml.safe_load(open(sys.argv[1]))
    plan = json.load(open(sys.argv[2]))
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 2000
    p = plan['plan'] if 'plan' in plan else plan
    U = np.array(p['inputs'], float)
    M = np.array(p['means'], float)
    F = np.array(p['feedback_gain'], float)
    H = U.shape[0]
    steps = [int(s) for s in sys.argv[4].split(',')] if len(sys.argv) > 4 else list(range(0, H, max(1, H // 10)))
    sy = spec['system']
    A = np.array(sy['A'], float)
    B = np.array(sy['B'], float)
    C = np.array(sy['C'], float)
    R = np.diag(sy['disturbance']['diagonal'])
    names = sy['states']
    expr = sy['noise']['diagonal']
    n = A.shape[0]
    env0 = dict(min=np.minimum, max=np.maximum, exp=np.exp, sqrt=np.sqrt, abs=np.abs)

    def W(X):  # rows of states -> rows of diagonal variances
        env = dict(env0, **{nm: X[:, i] for i, nm in enumerate(names)})
        return np.stack([np.broadcast_to(np.asarray(eval(e.replace('^', '**'), env), float), (X.shape[0],))
                         for e in expr], axis=1)

    # Monte Carlo of the real execution.
    rng = np.random.default_rng(0)
    m0 = np.array(spec['initial']['mean'], float)
    S0 = np.diag(spec['initial']['covariance']['diagonal'])
    x = m0 + rng.standard_normal((runs, n)) @ np.linalg.cholesky(S0).T
    mh = np.tile(m0, (runs, 1))
    P = np.tile(S0, (runs, 1, 1))
    Lr = np.linalg.cholesky(R)
    lo = np.array(sy['input_bounds']['lower'], float)
    hi = np.array(sy['input_bounds']['upper'], float)
    mc = {}
    for k in range(H + 1):
        if k in steps:
            mc[k] = (x - M[k])[:, :3].std(0)
        if k == H:
            break
        u = np.clip(U[k] + (mh - M[k]) @ F.T, lo, hi)
        x = x @ A.T + u @ B.T + rng.standard_normal((runs, n)) @ Lr.T
        mp = mh @ A.T + u @ B.T
        G = A @ P @ A.T + R
        Wt, Wf = W(x), W(mp)
        y = x @ C.T + rng.standard_normal(Wt.shape) * np.sqrt(Wt)
        CG = np.einsum('ij,njk->nik', C, G)
        Sy = np.einsum('nik,lk->nil', CG, C) + np.einsum('ni,ij->nij', Wf, np.eye(Wf.shape[1]))
        K = np.transpose(np.linalg.solve(Sy, CG), (0, 2, 1))
        mh = mp + np.einsum('nij,nj->ni', K, y - mp @ C.T)
        P = G - np.einsum('nij,njk->nik', K, CG)

    used = [i for i, nm in enumerate(names) if any(nm in e for e in expr)]
    Mcl = A + B @ F

    def expected(m, T):
        w, V = np.linalg.eigh(T[np.ix_(used, used)])
        L = V * np.sqrt(np.maximum(w, 0))
        acc = 0.0
        for z in itertools.product([-1, 0, 1], repeat=len(used)):
            weight = np.prod([2 / 3 if a == 0 else 1 / 6 for a in z])
            xx = m.copy()
            xx[used] += L @ (np.sqrt(3) * np.array(z, float))
            acc = acc + weight * W(xx[None, :])[0]
        return np.maximum(acc, W(m[None, :])[0])

    def box(m, T, kappa):
        sd = np.sqrt(np.diag(T))
        best = W(m[None, :])[0]
        for z in itertools.product(np.linspace(-1, 1, 9), repeat=len(used)):
            xx = m.copy()
            xx[used] += kappa * sd[used] * np.array(z)
            best = np.maximum(best, W(xx[None, :])[0])
        return best

    def model(noise):
        S, D, out = S0.copy(), np.zeros((n, n)), {}
        for k in range(H + 1):
            if k in steps:
                out[k] = np.sqrt(np.diag(S + D))[:3]
            if k == H:
                break
            G = A @ S @ A.T + R
            T = Mcl @ D @ Mcl.T + G
            Wk = np.diag(noise(M[k + 1], T))
            Sn = G - G @ C.T @ np.linalg.solve(C @ G @ C.T + Wk, C @ G)
            D, S = T - Sn, Sn
        return out

    rows = [('monte carlo', mc),
            ('contract', model(lambda m, T: W(m[None, :])[0])),
            ('expected', model(expected)),
            ('box-1', model(lambda m, T: box(m, T, 1.0))),
            ('box-2', model(lambda m, T: box(m, T, 2.0)))]
    print('sd of the first three states of x - m at each position')
    for name, d in rows:
        print('%-12s' % name, ' '.join('%d:%s' % (k, '/'.join('%.3f' % v for v in d[k])) for k in steps))


if __name__ == '__main__':
    main()
