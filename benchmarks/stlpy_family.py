#!/usr/bin/env python3
"""The stlpy family with its time bounds (issue 27 item 6; stdlib only).

Runs `idprtl solve` on each spec for each seed with a time limit, verifies every feasible plan
with `idprtl verify`, and prints a Markdown table per spec: solved (feasible and verified) over
the seeds, the median of the plan file's stats.total_seconds over all runs (a run without a plan
file counts at the time limit), the verified count, the median plan length, and the status /
reason of the runs that did not give a verified plan (numbers in the reasons shown as #). `--extra-args` is passed on to every
`idprtl solve` (split like a shell would), so that the same specs can be run with and without a
solver mode and the two tables compared, e.g.

  python3 benchmarks/stlpy_family.py --seeds 1-3 --time-limit 30
  python3 benchmarks/stlpy_family.py --seeds 1-3 --time-limit 30 --extra-args="--some-mode milp"

(write `--extra-args=...` with `=` when the arguments start with `-`).

Default specs: specs/examples/stlpy_*.yaml (part `tuned`) and benchmarks/specs/stlpy/untuned/*.yaml
(part `untuned`: held out, written before the solver was run on them). Runs are done one at a
time so that timings do not disturb each other; the table gives the median 1-minute load
average at the start of the runs. Writes every run to OUT/NAME.csv and the table to
OUT/NAME.md. Exit status 1 if a feasible plan fails the verifier.

  python3 benchmarks/stlpy_family.py [--seeds 1-3] [--time-limit 30] [--idprtl build/bin/idprtl]
         [--extra-args ARGS] [--out build/bench] [--name stlpy_family] [--from-csv CSV] [SPEC ...]
"""
import argparse
import csv
import glob
import json
import os
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TUNED = sorted(glob.glob(os.path.join(ROOT, 'specs', 'examples', 'stlpy_*.yaml')))
UNTUNED = sorted(glob.glob(os.path.join(ROOT, 'benchmarks', 'specs', 'stlpy', 'untuned', '*.yaml')))


def parse_seeds(text):
    if '-' in text:
        a, b = text.split('-')
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(',')]


def run_one(idprtl, spec, seed, limit, extra, tmp):
    out = os.path.join(tmp, '%s_%d.json' % (os.path.basename(spec), seed))
    load = os.getloadavg()[0]
    t0 = time.monotonic()
    p = subprocess.run([idprtl, 'solve', spec, '--seed', str(seed), '--time-limit', str(limit), '-q', '-o', out] + extra,
                       capture_output=True, text=True, timeout=limit * 3 + 60)
    wall = time.monotonic() - t0
    row = dict(spec=os.path.relpath(spec, ROOT), seed=seed, exit=p.returncode, wall=round(wall, 4), load1=round(load, 2),
               status='error', reason=(p.stderr or p.stdout).strip()[-200:], proof='', total_seconds='', steps='',
               verified='')
    if os.path.exists(out):
        with open(out) as f:
            plan = json.load(f)
        row['status'] = plan.get('status', 'error')
        row['reason'] = plan.get('reason', '')
        row['proof'] = plan.get('proof', '')
        row['total_seconds'] = plan.get('stats', {}).get('total_seconds', '')
        if plan.get('plan'):
            row['steps'] = plan['plan'].get('steps', '')
        if row['status'] == 'feasible':
            v = subprocess.run([idprtl, 'verify', spec, out], capture_output=True, text=True)
            row['verified'] = 'yes' if v.returncode == 0 else 'NO: ' + (v.stdout + v.stderr).strip()[-200:]
        os.remove(out)
    return row


def short(reason):
    """The reason without the last failed plan's details and with # for its numbers, so that
    runs that failed the same way share a line (the CSV has the full reasons)."""
    reason = re.sub(r'\d+(\.\d+)?', '#', reason.split(', the last:')[0].split(' (exact timing')[0])
    return reason if len(reason) <= 160 else reason[:157] + '...'


def table(rows, seeds, limit):
    lines = ['| spec | solved / seeds | median total_seconds | verified | median steps | median load | failures (status: reason) |',
             '| --- | --- | --- | --- | --- | --- | --- |']
    by_spec = {}
    for r in rows:
        by_spec.setdefault(r['spec'], []).append(r)
    for spec, rs in by_spec.items():
        solved = sum(1 for r in rs if r['status'] == 'feasible' and r['verified'] == 'yes')
        feasible = sum(1 for r in rs if r['status'] == 'feasible')
        times = [float(r['total_seconds']) if r['total_seconds'] != '' else float(limit) for r in rs]
        steps = [int(r['steps']) for r in rs if r['steps'] != '']
        fails = {}
        for r in rs:
            if r['status'] == 'feasible' and r['verified'] == 'yes':
                continue
            what = r['status'] + (' (%s)' % r['proof'] if r['proof'] else '')
            why = short(r['reason']) if r['status'] != 'feasible' else 'verify: ' + r['verified']
            key = '%s: %s' % (what, why.replace('|', '\\|').replace('\n', ' ')) if why else what
            fails.setdefault(key, []).append(str(r['seed']))
        fail_text = '; '.join('%s (seed %s)' % (k, ', '.join(v)) for k, v in fails.items()) or '-'
        lines.append('| %s | %d / %d | %.3f | %d / %d | %s | %.1f | %s |' % (
            os.path.basename(spec), solved, len(rs), statistics.median(times), sum(1 for r in rs if r['verified'] == 'yes'),
            feasible, ('%g' % statistics.median(steps)) if steps else '-',
            statistics.median(float(r['load1']) for r in rs), fail_text))
    return '\n'.join(lines) + '\n'


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('specs', nargs='*')
    ap.add_argument('--seeds', default='1-3', help='e.g. 1-3 or 1,4,7')
    ap.add_argument('--time-limit', type=float, default=30)
    ap.add_argument('--idprtl', default=os.path.join(ROOT, 'build', 'bin', 'idprtl'))
    ap.add_argument('--extra-args', default='', help='arguments passed on to idprtl solve (one string)')
    ap.add_argument('--out', default=os.path.join(ROOT, 'build', 'bench'))
    ap.add_argument('--name', default='stlpy_family', help='output files NAME.csv and NAME.md')
    ap.add_argument('--from-csv', default=None, metavar='CSV',
                    help='no runs: print the tables of an earlier run\'s CSV (its time limit given again)')
    a = ap.parse_args()
    seeds = parse_seeds(a.seeds)
    if a.from_csv:
        with open(a.from_csv) as f:
            rows = list(csv.DictReader(f))
        for part in dict.fromkeys(r['part'] for r in rows):
            print('\n%s:\n' % part)
            print(table([r for r in rows if r['part'] == part], seeds, a.time_limit))
        return 0
    extra = shlex.split(a.extra_args)
    parts = [('given', a.specs)] if a.specs else [('tuned', TUNED), ('untuned', UNTUNED)]
    os.makedirs(a.out, exist_ok=True)
    rows, text = [], 'Command: `python3 benchmarks/stlpy_family.py %s`\n' % ' '.join(shlex.quote(s) for s in sys.argv[1:])
    with tempfile.TemporaryDirectory() as tmp:
        for part, specs in parts:
            part_rows = []
            for spec in specs:
                for seed in seeds:
                    r = run_one(a.idprtl, spec, seed, a.time_limit, extra, tmp)
                    r['part'] = part
                    part_rows.append(r)
                    print('%-50s seed %2d: %-10s %8.3f s %s' % (r['spec'], seed, r['status'], r['wall'],
                                                                '' if r['verified'] in ('', 'yes') else r['verified']),
                          file=sys.stderr, flush=True)
            rows += part_rows
            if part_rows:
                text += '\n%s (%d specs, seeds %s, time limit %g s%s):\n\n' % (
                    part, len(specs), a.seeds, a.time_limit, ', extra args `%s`' % a.extra_args if extra else '')
                text += table(part_rows, seeds, a.time_limit)
    with open(os.path.join(a.out, a.name + '.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, a.name + '.md'), 'w') as f:
        f.write(text)
    print(text)
    return 1 if any(r['status'] == 'feasible' and r['verified'] != 'yes' for r in rows) else 0


if __name__ == '__main__':
    sys.exit(main())
