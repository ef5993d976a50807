#!/usr/bin/env python3
"""Does the search find plans in other units as it does in the spec's own (issue 25, item 2)?

  python3 benchmarks/units_search.py [--idprtl build/bin/idprtl] [--seeds 1-3] [--time-limit 10]
                                     [--variants orig,uniform,mixed] [--out FILE.csv] SPEC ...

Rewrites each spec exactly in other units (the transformation of benchmarks/units_limit.py and
tests/synthesis_metamorphic_test.cc: A, B, C, R, the initial belief, the bounds, the predicates,
the noise expressions and the LQR state weight), exact in binary:

  orig      the spec as written
  uniform   every state times 2^10 (metres to about millimetres)
  mixed     even states times 2^10, odd states times 2^-10

and runs `idprtl solve --seed S --time-limit T` on each, then `idprtl verify` of every feasible
plan against the spec it was solved for. Prints a Markdown table: per spec and variant, solved
runs (feasible and verified, or infeasible) of all, and the median wall seconds of the solved
runs. A search whose distances and weights are invariant to units solves the variants as often
as the original. Exit status 1 if a feasible plan fails the verifier. Needs PyYAML.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from units_limit import rescale  # noqa: E402

VARIANTS = {
    'orig': None,
    'uniform': lambda n: [2.0 ** 10] * n,
    'mixed': lambda n: [2.0 ** 10 if i % 2 == 0 else 2.0 ** -10 for i in range(n)],
}


def seeds(text):
    if '-' in text:
        a, b = text.split('-')
        return list(range(int(a), int(b) + 1))
    return [int(x) for x in text.split(',')]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--idprtl', default='build/bin/idprtl')
    ap.add_argument('--seeds', default='1-3')
    ap.add_argument('--time-limit', default='10')
    ap.add_argument('--variants', default='orig,uniform,mixed')
    ap.add_argument('--out', default=None)
    ap.add_argument('specs', nargs='+')
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    variants = a.variants.split(',')
    rows, bad = [], 0
    print('| spec | ' + ' | '.join(variants) + ' |')
    print('|---|' + '---|' * len(variants))
    for path in a.specs:
        spec = yaml.safe_load(open(path))
        A0 = spec['system']['A']
        n = len(A0['diagonal']) if isinstance(A0, dict) else len(A0)
        cells = []
        for v in variants:
            if VARIANTS[v] is None:
                vpath = path
            else:
                new, _ = rescale(spec, VARIANTS[v](n))
                vpath = os.path.join(tmp, '%s_%s.yaml' % (os.path.basename(path)[:-5], v))
                with open(vpath, 'w') as f:
                    yaml.safe_dump(new, f)
            solved, times = 0, []
            for s in seeds(a.seeds):
                plan = os.path.join(tmp, 'plan.json')
                if os.path.exists(plan):
                    os.remove(plan)
                t0 = time.monotonic()
                r = subprocess.run([a.idprtl, 'solve', vpath, '--seed', str(s), '--quiet', '--time-limit',
                                    a.time_limit, '-o', plan], capture_output=True, text=True)
                wall = time.monotonic() - t0
                status = {0: 'feasible', 1: 'infeasible', 3: 'unknown'}.get(r.returncode, 'error %d' % r.returncode)
                verified = ''
                if status == 'feasible':
                    vr = subprocess.run([a.idprtl, 'verify', vpath, plan], capture_output=True, text=True)
                    verified = 'yes' if vr.returncode == 0 else 'NO'
                    if vr.returncode != 0:
                        bad += 1
                ok = status == 'infeasible' or verified == 'yes'
                if ok:
                    solved += 1
                    times.append(wall)
                rows.append([os.path.basename(path), v, s, status, verified, '%.3f' % wall])
            med = '%.3f' % statistics.median(times) if times else '-'
            cells.append('%d/%d (%s)' % (solved, len(seeds(a.seeds)), med))
        print('| %s | %s |' % (os.path.basename(path), ' | '.join(cells)), flush=True)
    if a.out:
        with open(a.out, 'w', newline='') as f:
            w = csv.writer(f)
            w.writerow(['spec', 'variant', 'seed', 'status', 'verified', 'wall'])
            w.writerows(rows)
    if bad:
        print('%d feasible plans failed the verifier' % bad)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
