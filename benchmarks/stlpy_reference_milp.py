#!/usr/bin/python3
"""An independent reference for the stlpy family (issue 27 item 6): the exact whole-horizon MILP of
a fully time-bounded spec with constant noise, written apart from idprtl (numpy, scipy's HiGHS
MILP and PyYAML; Debian's /usr/bin/python3 has them). Not part of the build or of the tests.

For each SPEC it builds the plan of H = the formula's horizon steps (the largest position the
bounded formula looks at: F/G/U[a,b] f adds b to f's), without a loop, and asks whether some
inputs satisfy the spec's semantics (spec-format.md: means m[k+1] = A m[k] + B u[k], inputs in
their box, means in the state bounds, every chance atom `h'm + q sd < a` on the covariances of
the Riccati recursion, which with constant noise are the same for every plan). Bounded operators
are encoded over their step indices with binaries, as stlpy's MICP does (big-M, one binary per
atom and position, Boolean products for the operators; only the direction "variable = 1 implies
the subformula holds" is needed, the formula being in negation normal form with `!` on
predicates only). Strict atoms get a margin of 1e-4, the input and state bounds one of 1e-5
(HiGHS's feasibility tolerance would otherwise leave a bound by about 1e-7).

It prints one line per spec: feasible / infeasible / time limit, the HiGHS time, the number of
binaries; with --plans DIR it writes each feasible plan (inputs only, plan-format 1.1) to
DIR/NAME.json, so that `idprtl verify SPEC DIR/NAME.json` can check it independently.

  /usr/bin/python3 benchmarks/stlpy_reference_milp.py [--time-limit 120] [--plans DIR] SPEC ...
"""
import argparse
import json
import math
import os
import re
import sys
import time
from statistics import NormalDist

import numpy as np
import yaml
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import lil_matrix

BIG_M = 100.0
STRICT = 1e-4
BOUND_MARGIN = 1e-5  # the input and state bounds, shrunk (HiGHS meets a bound up to about 1e-7)


def matrix(node, rows, cols):
    if isinstance(node, dict):
        return np.diag([float(v) for v in node['diagonal']])
    return np.array(node, dtype=float).reshape(rows, cols)


# --- formulas: our syntax (spec-format.md), the subset the stlpy specs use ---------------------
TOKEN = re.compile(r'\s*(?:(\[\s*\d+\s*,\s*\d+\s*\])|([A-Za-z_][A-Za-z0-9_]*)|(.))')


def tokenize(text):
    out = []
    for m in TOKEN.finditer(text):
        if m.group(1):
            a, b = m.group(1)[1:-1].split(',')
            out.append(('interval', (int(a), int(b))))
        elif m.group(2):
            out.append(('name', m.group(2)))
        elif m.group(3) and not m.group(3).isspace():
            out.append(('op', m.group(3)))
    return out


class Parser:
    """or := and ('|' and)*; and := until ('&' until)*; until := unary ('U' interval until)?;
    unary := '!' unary | ('F'|'G') interval unary | '(' or ')' | name."""

    def __init__(self, text):
        self.t, self.i = tokenize(text), 0

    def peek(self):
        return self.t[self.i] if self.i < len(self.t) else (None, None)

    def take(self):
        self.i += 1
        return self.t[self.i - 1]

    def interval(self, op):
        kind, v = self.take()
        if kind != 'interval':
            sys.exit('%s without an interval: the reference needs every operator bounded' % op)
        return v

    def parse(self):
        f = self.disj()
        if self.i != len(self.t):
            sys.exit('formula: unexpected %r' % (self.peek(),))
        return f

    def disj(self):
        fs = [self.conj()]
        while self.peek() == ('op', '|'):
            self.take()
            fs.append(self.conj())
        return fs[0] if len(fs) == 1 else ('or', fs)

    def conj(self):
        fs = [self.until()]
        while self.peek() == ('op', '&'):
            self.take()
            fs.append(self.until())
        return fs[0] if len(fs) == 1 else ('and', fs)

    def until(self):
        f = self.unary()
        if self.peek() == ('name', 'U'):
            self.take()
            ab = self.interval('U')
            return ('U', ab, f, self.until())
        return f

    def unary(self):
        kind, v = self.take()
        if (kind, v) == ('op', '!'):
            kind, name = self.take()
            if kind != 'name':
                sys.exit('formula: the reference handles ! on predicates only')
            return ('not', name)
        if kind == 'name' and v in ('F', 'G'):
            return (v, self.interval(v), self.unary())
        if (kind, v) == ('op', '('):
            f = self.disj()
            if self.take() != ('op', ')'):
                sys.exit('formula: missing )')
            return f
        if kind == 'name':
            return ('pred', v)
        sys.exit('formula: unexpected %r' % v)


def horizon(f):
    k = f[0]
    if k in ('pred', 'not'):
        return 0
    if k in ('and', 'or'):
        return max(horizon(g) for g in f[1])
    if k in ('F', 'G'):
        return f[1][1] + horizon(f[2])
    return f[1][1] + max(horizon(f[2]), horizon(f[3]))


# --- the MILP ---------------------------------------------------------------------------------
class Model:
    def __init__(self):
        self.lb, self.ub, self.integer, self.rows = [], [], [], []

    def var(self, lb, ub, integer=False):
        self.lb.append(lb)
        self.ub.append(ub)
        self.integer.append(1 if integer else 0)
        return len(self.lb) - 1

    def row(self, coefs, lo, hi):
        self.rows.append((coefs, lo, hi))


def solve(path, time_limit, plans_dir):
    spec = yaml.safe_load(open(path))
    sysd = spec['system']
    names = sysd.get('states')
    n = len(sysd['A'])
    A = np.array(sysd['A'], dtype=float)
    B = np.array(sysd['B'], dtype=float)
    m_in = B.shape[1]
    C = np.array(sysd['C'], dtype=float)
    R = matrix(sysd['disturbance'], n, n)
    W = matrix(sysd['noise'], C.shape[0], C.shape[0])
    ulo, uhi = sysd['input_bounds']['lower'], sysd['input_bounds']['upper']
    xlo, xhi = sysd['state_bounds']['lower'], sysd['state_bounds']['upper']
    m0 = np.array(spec['initial']['mean'], dtype=float)
    S = matrix(spec['initial']['covariance'], n, n)
    q = NormalDist().inv_cdf(1 - float(spec.get('eps', 0.05)))
    f = Parser(spec['formula']).parse()
    H = horizon(f)
    covs = [S]
    for _ in range(H):  # the Riccati recursion (constant W)
        G = A @ covs[-1] @ A.T + R
        K = G @ C.T @ np.linalg.inv(C @ G @ C.T + W)
        covs.append(G - K @ C @ G)
    boxes = {}
    for name, p in spec['predicates'].items():
        faces = []  # (h, a): the atom h'x < a
        for state, (lo, hi) in p['box'].items():
            h = np.zeros(n)
            h[names.index(state)] = 1.0
            faces += [(-h, -float(lo)), (h, float(hi))]
        boxes[name] = faces

    md = Model()
    x = [[md.var(-math.inf, math.inf) for _ in range(n)] for _ in range(H + 1)]
    u = [[md.var(ulo[j] + BOUND_MARGIN, uhi[j] - BOUND_MARGIN) for j in range(m_in)] for _ in range(H)]
    for i in range(n):
        md.row({x[0][i]: 1.0}, m0[i], m0[i])
    for k in range(H + 1):
        for i in range(n):
            md.lb[x[k][i]], md.ub[x[k][i]] = xlo[i] + BOUND_MARGIN, xhi[i] - BOUND_MARGIN
    for k in range(H):
        for i in range(n):
            coefs = {x[k + 1][i]: 1.0}
            for j in range(n):
                if A[i, j]:
                    coefs[x[k][j]] = coefs.get(x[k][j], 0.0) - A[i, j]
            for j in range(m_in):
                if B[i, j]:
                    coefs[u[k][j]] = -B[i, j]
            md.row(coefs, 0.0, 0.0)

    def atom(h, a, k, z):
        """z = 1 implies h'm[k] + q sd < a."""
        sd = math.sqrt(max(0.0, float(h @ covs[k] @ h)))
        coefs = {x[k][i]: h[i] for i in range(n) if h[i]}
        coefs[z] = BIG_M
        md.row(coefs, -math.inf, a - q * sd - STRICT + BIG_M)

    memo = {}

    def enc(f, k):
        """A variable in [0, 1] that is 1 only if f holds at position k; None if it cannot."""
        if k > H:
            return None
        key = (id(f), k)
        if key in memo:
            return memo[key]
        kind = f[0]
        if kind == 'pred':
            z = md.var(0, 1, True)
            for h, a in boxes[f[1]]:
                atom(h, a, k, z)
        elif kind == 'not':  # outside the box: some face's negation, -h'x < -a
            bs = []
            for h, a in boxes[f[1]]:
                b = md.var(0, 1, True)
                atom(-h, -a, k, b)
                bs.append(b)
            z = md.var(0, 1)
            md.row({z: 1.0, **{b: -1.0 for b in bs}}, -math.inf, 0.0)
        else:
            if kind == 'and':
                parts, conj = [enc(g, k) for g in f[1]], True
            elif kind == 'or':
                parts, conj = [enc(g, k) for g in f[1]], False
            elif kind == 'F':
                parts, conj = [enc(f[2], k + j) for j in range(f[1][0], f[1][1] + 1)], False
            elif kind == 'G':
                parts, conj = [enc(f[2], k + j) for j in range(f[1][0], f[1][1] + 1)], True
            else:  # U: some j in [a, b] with g at k + j and the left operand at k .. k + j - 1
                parts, conj = [], False
                for j in range(f[1][0], f[1][1] + 1):
                    need = [enc(f[3], k + j)] + [enc(f[2], k + i) for i in range(j)]
                    if any(v is None for v in need):
                        continue
                    y = md.var(0, 1)
                    for v in need:
                        md.row({y: 1.0, v: -1.0}, -math.inf, 0.0)
                    parts.append(y)
            if conj and any(v is None for v in parts):
                z = None
            else:
                parts = [v for v in parts if v is not None]
                if not parts:
                    z = None
                else:
                    z = md.var(0, 1)
                    if conj:
                        for v in parts:
                            md.row({z: 1.0, v: -1.0}, -math.inf, 0.0)
                    else:
                        md.row({z: 1.0, **{v: -1.0 for v in parts}}, -math.inf, 0.0)
        memo[key] = z
        return z

    root = enc(f, 0)
    name = os.path.basename(path)
    if root is None:
        return '%s: H = %d: infeasible (the formula needs positions past H)' % (name, H)
    md.lb[root] = 1.0
    nv = len(md.lb)
    M = lil_matrix((len(md.rows), nv))
    lo, hi = np.empty(len(md.rows)), np.empty(len(md.rows))
    for r, (coefs, a, b) in enumerate(md.rows):
        for j, c in coefs.items():
            M[r, j] = c
        lo[r], hi[r] = a, b
    cost = np.zeros(nv)
    t0 = time.monotonic()
    res = milp(cost, constraints=LinearConstraint(M.tocsr(), lo, hi), integrality=np.array(md.integer),
               bounds=Bounds(np.array(md.lb), np.array(md.ub)), options={'time_limit': time_limit})
    seconds = time.monotonic() - t0
    verdict = {0: 'feasible', 1: 'time limit', 2: 'infeasible'}.get(res.status, 'status %d: %s' % (res.status, res.message))
    if res.status == 1 and res.x is not None:
        verdict = 'feasible'
    if verdict == 'feasible' and plans_dir:
        os.makedirs(plans_dir, exist_ok=True)
        inputs = [[float(res.x[u[k][j]]) for j in range(m_in)] for k in range(H)]
        with open(os.path.join(plans_dir, os.path.splitext(name)[0] + '.json'), 'w') as out:
            json.dump({'format': 'idprtl-plan/1', 'spec': spec['name'], 'status': 'feasible',
                       'plan': {'steps': H, 'loop_start': None, 'inputs': inputs}}, out)
    return '%s: H = %d, %d binaries: %s (%.2f s)' % (name, H, sum(md.integer), verdict, seconds)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('specs', nargs='+')
    ap.add_argument('--time-limit', type=float, default=120)
    ap.add_argument('--plans', default=None, help='write the feasible plans to this directory')
    a = ap.parse_args()
    for path in a.specs:
        print(solve(path, a.time_limit, a.plans), flush=True)


if __name__ == '__main__':
    main()
