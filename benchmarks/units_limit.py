#!/usr/bin/env python3
"""How far apart the units of a spec's states can be before double arithmetic fails (issue 25).

  python3 benchmarks/units_limit.py [--idprtl build/bin/idprtl] [--spec specs/examples/reach_avoid.yaml]
                                    [--exponents 0,10,20,...]

Rewrites the spec exactly in other units, x'_i = s_i x_i with s_i = 10^e on even states and 10^-e
on odd ones (the transformation of tests/synthesis_metamorphic_test.cc: A, B, C, R, the initial
belief, the bounds, the predicates and the noise expressions), then for each e runs
`idprtl check`, `idprtl solve --seed 0` and `idprtl verify` of the ORIGINAL plan's inputs in the
new units. Prints one Markdown row per e: the ratio of the largest to the smallest initial
variance, check's exit status and warnings, solve's verdict, and whether the original plan
verifies. Needs PyYAML (Debian python3-yaml, which python3-distributed brings).
"""
import argparse
import json
import math
import os
import re
import subprocess
import tempfile

import yaml


def matrix(node, rows, cols):
    if isinstance(node, dict):
        d = node['diagonal']
        return [[float(d[i]) if i == j else 0.0 for j in range(cols)] for i in range(rows)]
    return [[float(x) for x in row] for row in node]


def rescale(spec, s):
    spec = json.loads(json.dumps(spec))
    sy = spec['system']
    A = sy['A']
    n = len(A['diagonal']) if isinstance(A, dict) else len(A)
    names = sy.get('states') or ['x%d' % i for i in range(n)]
    B = matrix(sy['B'], n, len(sy['B'][0]) if not isinstance(sy['B'], dict) else len(sy['B']['diagonal']))
    m = len(B[0])
    Cn = sy['C']
    p = len(Cn['diagonal']) if isinstance(Cn, dict) else len(Cn)
    A = matrix(sy['A'], n, n)
    C = matrix(sy['C'], p, n)
    R = matrix(sy['disturbance'], n, n)
    sy['A'] = [[s[i] * A[i][j] / s[j] for j in range(n)] for i in range(n)]
    sy['B'] = [[s[i] * B[i][j] for j in range(m)] for i in range(n)]
    sy['C'] = [[C[i][j] / s[j] for j in range(n)] for i in range(p)]
    sy['disturbance'] = [[s[i] * s[j] * R[i][j] for j in range(n)] for i in range(n)]
    if isinstance(sy['noise'], dict):
        out = []
        for e in sy['noise']['diagonal']:
            if isinstance(e, str):
                for i, name in enumerate(names):
                    e = re.sub(r'\b%s\b' % re.escape(name), '(%s/%r)' % (name, s[i]), e)
            out.append(e)
        sy['noise']['diagonal'] = out
    sy['state_bounds']['lower'] = [s[i] * float(v) for i, v in enumerate(sy['state_bounds']['lower'])]
    sy['state_bounds']['upper'] = [s[i] * float(v) for i, v in enumerate(sy['state_bounds']['upper'])]
    ini = spec['initial']
    ini['mean'] = [s[i] * float(v) for i, v in enumerate(ini['mean'])]
    S0 = matrix(ini['covariance'], n, n)
    ini['covariance'] = [[s[i] * s[j] * S0[i][j] for j in range(n)] for i in range(n)]
    for name, pr in spec['predicates'].items():
        if 'box' in pr:
            for st, iv in pr['box'].items():
                i = names.index(st)
                pr['box'][st] = [s[i] * float(iv[0]), s[i] * float(iv[1])]
        else:
            pr['h'] = [float(h) / s[i] for i, h in enumerate(pr['h'])]
    ex = spec.get('execution')
    if ex is not None:
        q = ex.get('state_weight', 1)
        Q = [[float(q) if i == j else 0.0 for j in range(n)] for i in range(n)] if not isinstance(q, (list, dict)) else matrix(q, n, n)
        ex['state_weight'] = [[Q[i][j] / (s[i] * s[j]) for j in range(n)] for i in range(n)]
    return spec, n


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    return r.returncode, (r.stdout + r.stderr).strip()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--idprtl', default='build/bin/idprtl')
    ap.add_argument('--spec', default='specs/examples/reach_avoid.yaml')
    ap.add_argument('--exponents', default='0,10,20,30,40,50,60,70,75,80,90,100,120,150')
    ap.add_argument('--time-limit', default='10')
    a = ap.parse_args()
    spec = yaml.safe_load(open(a.spec))
    tmp = tempfile.mkdtemp()
    base_plan = os.path.join(tmp, 'base.json')
    run([a.idprtl, 'solve', a.spec, '--seed', '0', '--quiet', '--time-limit', a.time_limit, '-o', base_plan])
    base = json.load(open(base_plan))
    print('| e | variance ratio | check | solve | original plan in these units |')
    print('|---|---|---|---|---|')
    for e in [int(x) for x in a.exponents.split(',')]:
        A0 = spec["system"]["A"]
        n = len(A0["diagonal"]) if isinstance(A0, dict) else len(A0)
        s = [10.0 ** e if i % 2 == 0 else 10.0 ** -e for i in range(n)]
        new, n = rescale(spec, s)
        path = os.path.join(tmp, 'e%d.yaml' % e)
        with open(path, 'w') as f:
            yaml.safe_dump(new, f)
        S0 = new['initial']['covariance']
        diag = [S0[i][i] for i in range(n) if S0[i][i] > 0]
        ratio = max(diag) / min(diag) if diag else float('nan')
        rc, out = run([a.idprtl, 'check', path])
        warn = [l.strip() for l in out.splitlines() if 'warning' in l.lower()]
        check = 'rc %d%s' % (rc, (': ' + '; '.join(warn))[:160] if warn else (': ' + out.splitlines()[-1][:120] if rc else ''))
        plan = os.path.join(tmp, 'p%d.json' % e)
        rc, out = run([a.idprtl, 'solve', path, '--seed', '0', '--quiet', '--time-limit', a.time_limit, '-o', plan])
        verdict = out.splitlines()[0][:100] if out else 'rc %d' % rc
        if base.get('status') == 'feasible':
            mapped = {k: base[k] for k in base if k in ('format', 'spec', 'status', 'formula')}
            mapped['plan'] = {'inputs': base['plan']['inputs']}
            if 'loop_start' in base['plan']:
                mapped['plan']['loop_start'] = base['plan']['loop_start']
            mp = os.path.join(tmp, 'm%d.json' % e)
            json.dump(mapped, open(mp, 'w'))
            rc, out = run([a.idprtl, 'verify', path, mp])
            ver = out.splitlines()[0][:100] if out else 'rc %d' % rc
        else:
            ver = '-'
        print('| %d | %.3g | %s | %s | %s |' % (e, ratio, check, verdict, ver))


if __name__ == '__main__':
    main()
