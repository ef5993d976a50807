#!/usr/bin/env python3
"""Solve time of the closed-loop quadrotor specs over seeds (issue 24's "median solve under
1.5 s with the check", issue 22's closed-loop quadrotor timing).

For every SPEC and seed: `idprtl solve SPEC --seed S --time-limit T -q -o PLAN [EXTRA ...]`;
per spec it prints the solved count (status `feasible`), the median of the plans'
`stats.total_seconds` over all seeds (an unsolved run counts with its own total_seconds, or the
time limit if the plan file has none) and the median wall clock of the process. With --builds
several binaries are timed in the same sitting, interleaved seed by seed, so that a change of
the machine's load falls on all of them alike. With --keep DIR the plan files are kept as
DIR/BUILD/SPECNAME_SEED.json (to compare plans between builds, or to `idprtl verify` them).

  /usr/bin/python3 benchmarks/closed_loop_timing.py [--seeds 1-10] [--time-limit 60]
      [--build NAME=PATH ...] [--extra=--no-statistical-check] [--keep DIR] [SPEC ...]

Without SPECs: the repository's closed-loop quadrotor specs, specs/quadrotor_inspection_closed_loop*.yaml
and benchmarks/specs/anytime/untuned/cl_quadrotor_*.yaml. The tuning for issue 24's E[W] speed
was done on specs/quadrotor_inspection_closed_loop.yaml only (the others are checks).
"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SPECS = sorted(glob.glob(os.path.join(ROOT, 'specs', 'quadrotor_inspection_closed_loop*.yaml'))) + \
    sorted(glob.glob(os.path.join(ROOT, 'specs', 'cl_quadrotor_*.yaml'))) + \
    sorted(glob.glob(os.path.join(ROOT, 'benchmarks', 'specs', '**', 'cl_quadrotor_*.yaml'), recursive=True))


def parse_seeds(text):
    if '-' in text:
        a, b = text.split('-')
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(',')]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('specs', nargs='*')
    ap.add_argument('--seeds', default='1-10')
    ap.add_argument('--time-limit', type=float, default=60)
    ap.add_argument('--build', action='append', default=[],
                    help='NAME=PATH of an idprtl binary (repeatable; default: build/idprtl)')
    ap.add_argument('--extra', action='append', default=[], help='an extra argument to solve (repeatable)')
    ap.add_argument('--keep', help='keep the plan files under this directory')
    a = ap.parse_args()
    specs = a.specs or DEFAULT_SPECS
    builds = []
    for b in a.build or ['default=' + os.path.join(ROOT, 'build', 'bin', 'idprtl')]:
        name, _, path = b.partition('=')
        builds.append((name, path))
    seeds = parse_seeds(a.seeds)
    out_dir = a.keep or tempfile.mkdtemp(prefix='closed_loop_timing_')
    with open('/proc/loadavg') as f:
        print('load average at start:', ' '.join(f.read().split()[:3]))
    print('%-44s %-10s %7s %12s %10s' % ('spec', 'build', 'solved', 'median_total', 'median_wall'))
    for spec in specs:
        name = os.path.splitext(os.path.basename(spec))[0]
        res = {b: dict(total=[], wall=[], solved=0) for b, _ in builds}
        for seed in seeds:
            for b, path in builds:
                os.makedirs(os.path.join(out_dir, b), exist_ok=True)
                plan = os.path.join(out_dir, b, '%s_%d.json' % (name, seed))
                if os.path.exists(plan):
                    os.remove(plan)
                t0 = time.monotonic()
                subprocess.run([path, 'solve', spec, '--seed', str(seed), '--time-limit', str(a.time_limit),
                                '-q', '-o', plan] + a.extra, capture_output=True, text=True)
                wall = time.monotonic() - t0
                total = a.time_limit
                if os.path.exists(plan):
                    with open(plan) as f:
                        p = json.load(f)
                    total = p.get('stats', {}).get('total_seconds', total)
                    if p.get('status') == 'feasible':
                        res[b]['solved'] += 1
                    if not a.keep:
                        os.remove(plan)
                res[b]['total'].append(total)
                res[b]['wall'].append(wall)
        for b, _ in builds:
            r = res[b]
            print('%-44s %-10s %4d/%-2d %12.3f %10.3f' % (name, b, r['solved'], len(seeds),
                                                         statistics.median(r['total']),
                                                         statistics.median(r['wall'])), flush=True)
    with open('/proc/loadavg') as f:
        print('load average at end:', ' '.join(f.read().split()[:3]))


if __name__ == '__main__':
    main()
