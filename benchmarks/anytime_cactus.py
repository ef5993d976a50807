#!/usr/bin/env python3
"""Success against time (a cactus plot) for the anytime search (issue 22).

Runs `idprtl solve` on a suite of specs over seeds with a time limit, for one or more builds
side by side (e.g. the main before the change and the new code), verifies every feasible plan
with that build's `idprtl verify`, and writes

  NAME.csv   every run: build, part, spec, seed, status, reason, proof, wall and solver seconds,
             early (an `unknown` before 90 % of the time limit without a reason that more time
             cannot change), verified
  NAME.md    per build and part: solved fraction at 1, 5, 10, 30 s and at the limit, the
             number of early `unknown`s, failed verifications; then per spec the solved counts
  NAME.png   the cactus plot: fraction of (spec, seed) runs solved against wall time, one
             curve per build and part (matplotlib; skipped with a note if it is missing)

The suite has two parts, reported apart: `tuned` (the repository's examples, which the solver
has been developed on) and `untuned` (benchmarks/specs/anytime/untuned: written before the
anytime search was changed and never tuned on).

  python3 benchmarks/anytime_cactus.py --build new=build/bin/idprtl --build base=/tmp/base/idprtl
         [--seeds 1-5] [--time-limit 60] [--out build/bench] [--name anytime_cactus] [--jobs 1]
         [--part tuned|untuned|all] [SPEC ...]

A solved run is `feasible` (verified) or `infeasible` (with a proof). Runs are done one at a
time by default (--jobs 1) so that timings do not disturb each other. Exit status 1 if a
feasible plan fails the verifier.
"""
import argparse
import csv
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

TUNED = sorted(glob.glob(os.path.join(ROOT, 'specs', 'quadrotor_inspection*.yaml')) +
               glob.glob(os.path.join(ROOT, 'specs', 'examples', '*.yaml')))
UNTUNED = sorted(glob.glob(os.path.join(ROOT, 'benchmarks', 'specs', 'anytime', 'untuned', '*.yaml')))

# Reasons for an `unknown` that more time cannot change (issue 22, item 1).
FINAL_REASONS = ('interrupted', 'no abstract path up to bound', 'the continuous layer cannot run')


def parse_seeds(text):
    if '-' in text:
        a, b = text.split('-')
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(',')]


def run_one(build, binary, part, spec, seed, limit, tmp):
    out = os.path.join(tmp, '%s_%s_%d.json' % (build, os.path.basename(spec), seed))
    t0 = time.monotonic()
    p = subprocess.run([binary, 'solve', spec, '--seed', str(seed), '--time-limit', str(limit),
                        '-q', '-o', out], capture_output=True, text=True, timeout=limit * 3 + 60)
    wall = time.monotonic() - t0
    row = dict(build=build, part=part, spec=os.path.basename(spec), seed=seed, exit=p.returncode,
               wall=round(wall, 4), status='error', reason=p.stderr.strip()[-200:], proof='',
               solver_seconds='', early=0, verified='')
    if os.path.exists(out):
        with open(out) as f:
            plan = json.load(f)
        row['status'] = plan.get('status', 'error')
        row['reason'] = plan.get('reason', '')
        row['proof'] = plan.get('proof', '')
        row['solver_seconds'] = plan.get('stats', {}).get('total_seconds', '')
        if row['status'] == 'feasible':
            v = subprocess.run([binary, 'verify', spec, out], capture_output=True, text=True)
            row['verified'] = int(v.returncode == 0)
        if row['status'] == 'unknown' and wall < 0.9 * limit and \
                not any(r in row['reason'] for r in FINAL_REASONS):
            row['early'] = 1
        os.remove(out)
    return row


def solved(row):
    return row['status'] == 'feasible' and row['verified'] == 1 or row['status'] == 'infeasible'


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--build', action='append', required=True, help='LABEL=PATH of an idprtl binary')
    ap.add_argument('--seeds', default='1-5')
    ap.add_argument('--time-limit', type=float, default=60.0)
    ap.add_argument('--out', default=os.path.join(ROOT, 'build', 'bench'))
    ap.add_argument('--name', default='anytime_cactus')
    ap.add_argument('--jobs', type=int, default=1)
    ap.add_argument('--part', choices=['tuned', 'untuned', 'all'], default='all')
    ap.add_argument('specs', nargs='*')
    a = ap.parse_args()
    builds = []
    for b in a.build:
        label, _, path = b.partition('=')
        if not path or not os.access(path, os.X_OK):
            sys.exit('anytime_cactus: --build %s: not LABEL=EXECUTABLE' % b)
        builds.append((label, path))
    if a.specs:
        suite = [('untuned' if os.path.abspath(s) in UNTUNED else 'tuned', s) for s in a.specs]
    else:
        suite = ([('tuned', s) for s in TUNED] if a.part in ('tuned', 'all') else []) + \
                ([('untuned', s) for s in UNTUNED] if a.part in ('untuned', 'all') else [])
    seeds = parse_seeds(a.seeds)
    os.makedirs(a.out, exist_ok=True)
    # Interleaved (each spec and seed by every build in turn), so that the builds see the same
    # load on a shared machine.
    jobs = [(label, path, part, spec, seed) for part, spec in suite for seed in seeds for label, path in builds]
    rows = []
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = [pool.submit(run_one, label, path, part, spec, seed, a.time_limit, tmp)
                   for label, path, part, spec, seed in jobs]
        for i, fut in enumerate(futures):
            r = fut.result()
            rows.append(r)
            print('[%d/%d] %s %s seed %d: %s in %.2f s%s' % (i + 1, len(jobs), r['build'], r['spec'], r['seed'],
                  r['status'], r['wall'], ' (early unknown: %s)' % r['reason'][:90] if r['early'] else ''),
                  flush=True)
    csv_path = os.path.join(a.out, a.name + '.csv')
    with open(csv_path, 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    marks = [1, 5, 10, 30, a.time_limit]
    lines = ['# Success against time: %s' % a.name, '',
             'Seeds %s, time limit %g s, %d specs (%d tuned, %d untuned).' %
             (a.seeds, a.time_limit, len(suite), sum(p == 'tuned' for p, _ in suite),
              sum(p == 'untuned' for p, _ in suite)), '',
             '| build | part | runs | ' + ' | '.join('solved by %g s' % m for m in marks) +
             ' | early unknown | verifier failures | median wall of solved (s) |',
             '| --- | --- | ---: | ' + ' | '.join('---:' for _ in marks) + ' | ---: | ---: | ---: |']
    bad = 0
    for label, _ in builds:
        for part in ('tuned', 'untuned'):
            rs = [r for r in rows if r['build'] == label and r['part'] == part]
            if not rs:
                continue
            fails = sum(1 for r in rs if r['status'] == 'feasible' and r['verified'] != 1)
            bad += fails
            cells = ['%d/%d' % (sum(1 for r in rs if solved(r) and r['wall'] <= m), len(rs)) for m in marks]
            sw = [r['wall'] for r in rs if solved(r)]
            lines.append('| %s | %s | %d | %s | %d | %d | %s |' % (
                label, part, len(rs), ' | '.join(cells), sum(r['early'] for r in rs), fails,
                '%.3f' % statistics.median(sw) if sw else '-'))
    lines += ['', '| spec | part | ' + ' | '.join('%s solved (median wall s)' % l for l, _ in builds) + ' |',
              '| --- | --- | ' + ' | '.join('---' for _ in builds) + ' |']
    for part, spec in suite:
        name = os.path.basename(spec)
        cells = []
        for label, _ in builds:
            rs = [r for r in rows if r['build'] == label and r['spec'] == name]
            sw = [r['wall'] for r in rs if solved(r)]
            statuses = sorted(set(r['status'] for r in rs))
            cells.append('%d/%d (%s) %s' % (sum(1 for r in rs if solved(r)), len(rs),
                                            '%.3f' % statistics.median(sw) if sw else '-', '/'.join(statuses)))
        lines.append('| %s | %s | %s |' % (name, part, ' | '.join(cells)))
    md = '\n'.join(lines) + '\n'
    with open(os.path.join(a.out, a.name + '.md'), 'w') as f:
        f.write(md)
    print(md)
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for label, _ in builds:
            for part, style in (('tuned', '-'), ('untuned', '--')):
                rs = [r for r in rows if r['build'] == label and r['part'] == part]
                if not rs:
                    continue
                ts = sorted(r['wall'] for r in rs if solved(r))
                ax.step([1e-3] + ts + [a.time_limit], [0] + [(i + 1) / len(rs) for i in range(len(ts))] +
                        [len(ts) / len(rs)], where='post', linestyle=style, label='%s, %s (%d runs)' % (label, part, len(rs)))
        ax.set_xscale('log')
        ax.set_xlabel('wall time (s)')
        ax.set_ylabel('fraction of runs solved')
        ax.set_ylim(0, 1.02)
        ax.set_title('Success against time, seeds %s, limit %g s' % (a.seeds, a.time_limit))
        ax.legend(loc='lower right', fontsize=8)
        ax.grid(True, which='both', alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, a.name + '.png'), dpi=120)
    except ImportError:
        print('anytime_cactus: matplotlib missing, no PNG')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
