#!/usr/bin/env python3
"""Benchmark harness for the example suite (stdlib only).

Runs `idprtl solve` on every example spec over S seeds with a time limit, verifies every
feasible plan with `idprtl verify`, and writes a CSV of the runs plus a Markdown table of
status counts, median / min / max solver time (the plan's stats.total_seconds), the median
wall clock of the whole `idprtl solve` process (start-up, spec loading and plan writing
included), iterations and plan length per example.

  python3 benchmarks/run_examples.py [--seeds 10] [--time-limit 30] [--out build/bench]
                                     [--idprtl build/bin/idprtl] [--stage portfolio|convex_first|sparse_rrt]
                                     [--name examples] [SPEC ...]

Without SPEC arguments it runs specs/quadrotor_inspection*.yaml and specs/examples/*.yaml.
--stage is passed to `idprtl solve` (default: its default, the portfolio); the table then says
which stage produced the plans (the plan's stats.stage) and how many runs finished under 10 s.
--name names the output files (NAME.csv, NAME.md). The multi-robot patrols
(scripts/make_patrol_specs.py) are run with

  python3 benchmarks/run_examples.py --name patrol --time-limit 60 benchmarks/specs/patrol/*.yaml

Exit status 1 if any plan reported feasible fails the verifier (that would be a bug).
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


def run_one(idprtl, spec, seed, time_limit, workdir, stage=None):
    plan = os.path.join(workdir, 'plan-%s-%d.json' % (os.path.basename(spec), seed))
    t0 = time.monotonic()
    p = subprocess.run([idprtl, 'solve', spec, '-o', plan, '--seed', str(seed),
                        '--time-limit', str(time_limit), '--quiet'] + (['--stage', stage] if stage else []),
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    row = {'spec': os.path.relpath(spec), 'seed': seed, 'exit': p.returncode, 'wall_seconds': round(wall, 4),
           'status': '', 'reason': '', 'total_seconds': '', 'iterations': '', 'bound': '', 'steps': '',
           'loop_start': '', 'verified': '', 'stage': ''}
    if os.path.exists(plan):
        with open(plan) as f:
            data = json.load(f)
        row['status'] = data.get('status', '')
        row['reason'] = data.get('reason', '')
        stats = data.get('stats', {})
        row['total_seconds'] = stats.get('total_seconds', '')
        row['iterations'] = stats.get('iterations', '')
        row['bound'] = stats.get('bound', '')
        row['stage'] = stats.get('stage', '')
        if data.get('plan'):
            row['steps'] = data['plan'].get('steps', '')
            row['loop_start'] = data['plan'].get('loop_start', '')
        if row['status'] == 'feasible':
            v = subprocess.run([idprtl, 'verify', spec, plan], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            row['verified'] = 'yes' if v.returncode == 0 else 'NO: ' + (v.stdout + v.stderr).strip()
        os.remove(plan)
    else:
        row['status'] = 'error'
        row['reason'] = (p.stderr or p.stdout).strip()[:200]
    return row


def summarize(rows):
    by_spec = {}
    for r in rows:
        by_spec.setdefault(r['spec'], []).append(r)
    lines = ['| example | runs | feasible | infeasible | unknown | other | feasible under 10 s | median s | min s | max s | median wall s | median iterations | median steps | stage of the plans |',
             '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for spec, rs in by_spec.items():
        counts = {k: sum(1 for r in rs if r['status'] == k) for k in ('feasible', 'infeasible', 'unknown')}
        other = len(rs) - sum(counts.values())
        times = [float(r['total_seconds']) for r in rs if r['total_seconds'] != '']
        its = [int(r['iterations']) for r in rs if r['iterations'] != '']
        steps = [int(r['steps']) for r in rs if r['steps'] != '']
        walls = [float(r['wall_seconds']) for r in rs]
        med = lambda xs, fmt='%.3f': (fmt % statistics.median(xs)) if xs else '-'
        fast = sum(1 for r in rs if r['status'] == 'feasible' and r['total_seconds'] != '' and float(r['total_seconds']) < 10)
        stages = {}
        for r in rs:
            if r['stage']:
                stages[r['stage']] = stages.get(r['stage'], 0) + 1
        stage_text = ', '.join('%s %d' % kv for kv in sorted(stages.items())) or '-'
        lines.append('| %s | %d | %d | %d | %d | %d | %d | %s | %s | %s | %s | %s | %s | %s |' % (
            spec, len(rs), counts['feasible'], counts['infeasible'], counts['unknown'], other, fast,
            med(times), ('%.3f' % min(times)) if times else '-', ('%.3f' % max(times)) if times else '-',
            med(walls), med(its, '%g'), med(steps, '%g'), stage_text))
    return '\n'.join(lines) + '\n'


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('specs', nargs='*')
    ap.add_argument('--seeds', type=int, default=10)
    ap.add_argument('--time-limit', type=float, default=30)
    ap.add_argument('--out', default='build/bench')
    ap.add_argument('--idprtl', default='build/bin/idprtl')
    ap.add_argument('--stage', choices=['portfolio', 'convex_first', 'sparse_rrt'])
    ap.add_argument('--name', default='examples')
    a = ap.parse_args()
    specs = a.specs or sorted(glob.glob('specs/quadrotor_inspection*.yaml')) + sorted(glob.glob('specs/examples/*.yaml'))
    os.makedirs(a.out, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for spec in specs:
            for seed in range(a.seeds):
                r = run_one(a.idprtl, spec, seed, a.time_limit, work, a.stage)
                rows.append(r)
                print('%-45s seed %2d: %-10s %7.3f s %s' % (r['spec'], seed, r['status'], r['wall_seconds'],
                                                         '' if r['verified'] in ('', 'yes') else r['verified']),
                      file=sys.stderr, flush=True)
    csv_path = os.path.join(a.out, a.name + '.csv')
    with open(csv_path, 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    table = summarize(rows)
    md_path = os.path.join(a.out, a.name + '.md')
    with open(md_path, 'w') as f:
        f.write('Command: `python3 benchmarks/run_examples.py %s`\n\n' % ' '.join(sys.argv[1:]))
        f.write(table)
    print(table)
    print('wrote %s and %s' % (csv_path, md_path))
    bad = [r for r in rows if r['status'] == 'feasible' and r['verified'] != 'yes']
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
