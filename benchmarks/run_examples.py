#!/usr/bin/env python3
"""Benchmark harness for the example suite.

Solves every example spec over S seeds with a time limit, verifies every feasible plan, and
writes a CSV of the runs plus a Markdown table of status counts, median / min / max solver
time (the plan's stats.total_seconds), the median wall clock of a solve, iterations and plan
length per example.

By default the solves are tasks of `idprtl.sweep` (the Python module built into build/python,
Dask distributed): --workers K local worker processes (default 1, so that the timings are
not disturbed by each other), or an existing cluster with --scheduler ADDRESS. The wall clock is
then that of the solve() call on the worker. With --cli the harness runs `idprtl solve` and
`idprtl verify` as processes instead, one after the other (no Python module needed); the wall
clock is then that of the whole `idprtl solve` process (start-up, spec loading and plan writing
included), and the table also gives that process's CPU time (user + system) and the 1-minute
load average at its start: on a shared machine the wall clock grows with the load.

  python3 benchmarks/run_examples.py [--seeds 10] [--time-limit 30] [--out build/bench]
                                     [--workers 1] [--scheduler ADDRESS] [--python-dir build/python]
                                     [--cli [--idprtl build/bin/idprtl]] [--stage portfolio|convex_first|sparse_rrt]
                                     [--name examples] [SPEC ...]

Without SPEC arguments it runs specs/quadrotor_inspection*.yaml and specs/examples/*.yaml.
Run it with the interpreter the module was built for (Debian's /usr/bin/python3).
--stage is passed to `idprtl solve` and implies --cli (default: the solver's default, the
portfolio); the table says which stage produced the plans (the plan's stats.stage) and how many
runs finished under 10 s. --name names the output files (NAME.csv, NAME.md). The multi-robot
patrols (scripts/make_patrol_specs.py) are run with

  python3 benchmarks/run_examples.py --name patrol --time-limit 60 benchmarks/specs/patrol/*.yaml

Exit status 1 if any plan reported feasible fails the verifier (that would be a bug), or if
an example of EXPECTED does not get its verdict (status and, for `infeasible`, the proof tag of
plan-format 1.1) on some seed.
"""
import argparse
import csv
import glob
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time


# The verdicts the examples must get on every seed: status -> proof tag (None: any / none).
# Infeasible examples must be proved; a bounded search is never `infeasible` (plan-format 1.1).
EXPECTED = {
    'infeasible_by_abstraction.yaml': ('infeasible', 'abstraction-empty'),
    'infeasible_by_uncertainty.yaml': ('infeasible', 'covariance-lower-bound'),
    'separating_wall.yaml': ('infeasible', 'abstraction-empty'),
    'stepping_stones_gaps_noise.yaml': ('infeasible', 'covariance-lower-bound'),
}
# Examples that have plans: they may end `unknown` (a budget), never `infeasible` (also every stlpy_*).
NEVER_INFEASIBLE = {'stepping_stones_gaps.yaml', 'reach_avoid_deadline.yaml'}


def verdict_problem(row):
    name = os.path.basename(row['spec'])
    if name in EXPECTED:
        status, proof = EXPECTED[name]
        if row['status'] != status or (proof and row['proof'] != proof):
            return 'expected %s (%s), got %s (%s)' % (status, proof, row['status'], row['proof'])
    # The stlpy family (scripts/make_stlpy_specs.py): benchmarks/stlpy_reference_milp.py finds a plan of each.
    if (name in NEVER_INFEASIBLE or name.startswith('stlpy_')) and row['status'] == 'infeasible':
        return 'reported infeasible, but it has plans'
    return ''


def run_one(idprtl, spec, seed, time_limit, workdir, stage=None, extra=()):
    plan = os.path.join(workdir, 'plan-%s-%d.json' % (os.path.basename(spec), seed))
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    p = subprocess.run([idprtl, 'solve', spec, '-o', plan, '--seed', str(seed),
                        '--time-limit', str(time_limit), '--quiet'] + (['--stage', stage] if stage else []) + list(extra),
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    row = {'spec': os.path.relpath(spec), 'seed': seed, 'exit': p.returncode, 'wall_seconds': round(wall, 4),
           'cpu_seconds': round(cpu, 4), 'load1': round(load, 2),
           'status': '', 'reason': '', 'proof': '', 'total_seconds': '', 'iterations': '', 'bound': '', 'steps': '',
           'loop_start': '', 'verified': '', 'stage': '', 'convex_program': ''}
    if os.path.exists(plan):
        with open(plan) as f:
            data = json.load(f)
        row['status'] = data.get('status', '')
        row['reason'] = data.get('reason', '')
        row['proof'] = data.get('proof', '')
        stats = data.get('stats', {})
        row['total_seconds'] = stats.get('total_seconds', '')
        row['iterations'] = stats.get('iterations', '')
        row['bound'] = stats.get('bound', '')
        row['stage'] = stats.get('stage', '')
        row['convex_program'] = stats.get('convex_program', '')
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


EXIT = {'feasible': 0, 'infeasible': 1, 'unknown': 3}


def run_sweep(specs, a):
    """The rows of run_one, from idprtl.sweep (one Dask task per solve)."""
    sys.path.insert(0, os.path.abspath(a.python_dir))
    try:
        from idprtl import sweep
    except ImportError as e:
        sys.exit('run_examples.py: cannot import idprtl from %s (%s); build it (IDPRTL_BUILD_PYTHON), run with '
                 'the interpreter it was built for (e.g. /usr/bin/python3), or use --cli' % (a.python_dir, e))
    rows = []
    for r in sweep.run_rows(specs, a.seeds, workers=a.workers, scheduler=a.scheduler, time_limit=a.time_limit):
        rows.append({'spec': r['spec'], 'seed': r['seed'], 'exit': EXIT.get(r['status'], 2),
                     'wall_seconds': round(r['wall_seconds'], 4), 'status': r['status'],
                     'reason': '' if r['status'] == 'feasible' else r['message'], 'proof': r['proof'], 'stage': r['stage'],
                     'total_seconds': r['seconds'], 'iterations': r['iterations'], 'bound': r['bound'],
                     'steps': r['steps'], 'loop_start': r['loop_start'], 'verified': r['verified']})
    return rows


def summarize(rows):
    by_spec = {}
    for r in rows:
        by_spec.setdefault(r['spec'], []).append(r)
    cli = any('cpu_seconds' in r for r in rows)
    lines = ['| example | runs | feasible | infeasible | unknown | other | feasible under 10 s | median s | min s | max s | median wall s |' +
             (' median CPU s | max CPU s | median load |' if cli else '') + ' median iterations | median steps | stage of the plans |',
             '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |' + (' --- | --- | --- |' if cli else '') +
             ' --- | --- | --- |']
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
        programs = {}
        for r in rs:  # the plan's stats.convex_program (--cli runs): lp / milp
            if r.get('convex_program'):
                programs[r['convex_program']] = programs.get(r['convex_program'], 0) + 1
        if programs:
            stage_text += ' (convex program: %s)' % ', '.join('%s %d' % kv for kv in sorted(programs.items()))
        cpu_text = ''
        if cli:
            cpus = [float(r['cpu_seconds']) for r in rs]
            loads = [float(r['load1']) for r in rs]
            cpu_text = ' %s | %.3f | %s |' % (med(cpus), max(cpus), med(loads, '%.1f'))
        lines.append('| %s | %d | %d | %d | %d | %d | %d | %s | %s | %s | %s |%s %s | %s | %s |' % (
            spec, len(rs), counts['feasible'], counts['infeasible'], counts['unknown'], other, fast,
            med(times), ('%.3f' % min(times)) if times else '-', ('%.3f' % max(times)) if times else '-',
            med(walls), cpu_text, med(its, '%g'), med(steps, '%g'), stage_text))
    return '\n'.join(lines) + '\n'


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('specs', nargs='*')
    ap.add_argument('--seeds', type=int, default=10)
    ap.add_argument('--time-limit', type=float, default=30)
    ap.add_argument('--out', default='build/bench')
    ap.add_argument('--workers', type=int, default=1, help='local Dask worker processes (default 1)')
    ap.add_argument('--scheduler', default=None, help='address of an existing Dask scheduler')
    ap.add_argument('--python-dir', default='build/python', help='where the idprtl package is')
    ap.add_argument('--cli', action='store_true', help='run idprtl solve / verify processes instead')
    ap.add_argument('--idprtl', default='build/bin/idprtl', help='the executable (with --cli)')
    ap.add_argument('--stage', choices=['portfolio', 'convex_first', 'sparse_rrt'], help='passed to idprtl solve (implies --cli)')
    ap.add_argument('--name', default='examples', help='output files NAME.csv and NAME.md')
    ap.add_argument('--solve-arg', action='append', default=[], metavar='ARG',
                    help='an argument passed on to idprtl solve (implies --cli; repeat for more, '
                         'e.g. --solve-arg=--disjunctions --solve-arg=milp)')
    a = ap.parse_args()
    specs = a.specs or sorted(glob.glob('specs/quadrotor_inspection*.yaml')) + sorted(glob.glob('specs/examples/*.yaml'))
    specs = [os.path.relpath(s) for s in specs]
    os.makedirs(a.out, exist_ok=True)
    rows = []
    if a.stage or a.solve_arg:
        a.cli = True
    if not a.cli:
        rows = run_sweep(specs, a)
    else:
        with tempfile.TemporaryDirectory() as work:
            for spec in specs:
                for seed in range(a.seeds):
                    r = run_one(a.idprtl, spec, seed, a.time_limit, work, a.stage, a.solve_arg)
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
    wrong = [(r['spec'], r['seed'], verdict_problem(r)) for r in rows if verdict_problem(r)]
    for spec, seed, why in wrong:
        print('WRONG VERDICT %s seed %d: %s' % (spec, seed, why), file=sys.stderr)
    return 1 if bad or wrong else 0


if __name__ == '__main__':
    sys.exit(main())
