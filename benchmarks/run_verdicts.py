#!/usr/bin/env python3
"""Verdicts and times of `idprtl solve` on the problem families of issue 13 (stdlib only).

  python3 benchmarks/run_verdicts.py [--runs 3] [--idprtl build/bin/idprtl] [--sizes 6,7,8,9,10]

Families (2-D single integrator, |u| <= 1, unit boxes 3 apart, as benchmarks/bmc_benchmark.cc):
  any r      F b1 & ... & F br & F G home (any order)
  order r    F(b1 & F(b2 & ... F br)) (in order, without F G home)
each solved with the automatic bound and refuted with --max-bound one below the bound of the
abstraction's shortest path (read from the automatic solve's message, or given by the family:
any r: 2r + 3, order r: 2r, as the plan's bound shows); plus the example specs of the proofs.
Prints a Markdown table of status, median wall seconds and median CPU seconds (user + system,
which a loaded machine inflates less) over --runs runs.
"""
import argparse
import math
import os
import resource
import statistics
import subprocess
import tempfile
import time


def visit(r, order, home, spacing=3, width=1, umax=1, mixed=False):
    cols = math.ceil(math.sqrt(r))
    size = spacing * cols + 2
    s = ("name: visit-%d\nsystem:\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
         "  disturbance: {diagonal: [0.0001, 0.0001]}\n  noise: {diagonal: [0.01, 0.01]}\n"
         "  input_bounds: {lower: [-%g, -%g], upper: [%g, %g]}\n"
         "  state_bounds: {lower: [0, 0], upper: [%g, %g]}\n"
         "initial:\n  mean: [0.5, 0.5]\n  covariance: {diagonal: [0.0001, 0.0001]}\n"
         "predicates:\n  home: {box: {x0: [0, 1], x1: [0, 1]}}\n") % (r, umax, umax, umax, umax, size, size)
    for i in range(r):
        x, y = spacing * (i % cols) + 2, spacing * (i // cols) + 2
        s += "  b%d: {box: {x0: [%g, %g], x1: [%g, %g]}}\n" % (i + 1, x, x + width, y, y + width)
    if mixed:  # the first half in order, the rest in any order
        h = (r + 1) // 2
        f = ""
        for i in range(h, 0, -1):
            f = "F(b%d%s)" % (i, (" & " + f) if f else "")
        f += "".join(" & F b%d" % (i + 1) for i in range(h, r))
        return s + 'formula: "%s"\n' % f
    if order:
        f = "F G home" if home else ""
        for i in range(r, 0, -1):
            f = "F(b%d%s)" % (i, (" & " + f) if f else "")
    else:
        f = " & ".join("F b%d" % (i + 1) for i in range(r)) + (" & F G home" if home else "")
    return s + 'formula: "%s"\n' % f


CPU = []  # CPU seconds (user + system) of each measurement's runs, median, in the order of the rows


def solve(idprtl, spec, extra, runs, time_limit='120'):
    times, cpu, out = [], [], ''
    for _ in range(runs):
        t0 = time.monotonic()
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        p = subprocess.run([idprtl, 'solve', spec, '--quiet', '--time-limit', str(time_limit)] + extra,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        times.append(time.monotonic() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
        out = p.stdout.strip().split('\n')[0]
    CPU.append(statistics.median(cpu))
    return out.split(':')[0], statistics.median(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--runs', type=int, default=3)
    ap.add_argument('--idprtl', default='build/bin/idprtl')
    ap.add_argument('--sizes', default='6,7,8,9,10')
    ap.add_argument('--refutation-runs', type=int, default=None, help='runs of the refutations (default: --runs)')
    ap.add_argument('--time-limit', default='120')
    ap.add_argument('--skip', default='', help='comma-separated substrings of spec paths to leave out')
    ap.add_argument('--held-out', action='store_true',
                    help='only the held-out families (never tuned on): "spread" = any order with boxes 1.5 wide, '
                         '4 apart, |u| <= 1.5; "mixed" = the first half in order, the rest in any order; each '
                         '"wide" = mixed, boxes 0.8 wide, 2.5 apart, |u| <= 0.7 (added after the '
                         'first two were measured); each refuted with --max-bound one below the bound of the automatic solve')
    a = ap.parse_args()
    rows = []
    print('progress (one line per measurement):', flush=True)
    with tempfile.TemporaryDirectory() as work:
        if a.held_out:
            for r in [int(x) for x in a.sizes.split(',')]:
                for kind, kw in (('spread', dict(spacing=4, width=1.5, umax=1.5)), ('mixed', dict(mixed=True)),
                                 ('wide', dict(spacing=2.5, width=0.8, umax=0.7, mixed=True))):
                    spec = os.path.join(work, '%s%d.yaml' % (kind, r))
                    with open(spec, 'w') as f:
                        f.write(visit(r, False, False, **kw))
                    st, t, out = solve(a.idprtl, spec, [], a.runs, a.time_limit)
                    rows.append(('%s r = %d' % (kind, r), 'automatic', st, t, out))
                    print('| %s r = %d | automatic | %s | %.3f | %s |' % (kind, r, st, t, out[:160]), flush=True)
                    bound = int(out.rsplit('bound ', 1)[1].split()[0]) if 'bound ' in out else 0
                    if bound < 2:
                        continue
                    st, t, out = solve(a.idprtl, spec, ['--max-bound', str(bound - 1)],
                                       a.refutation_runs or a.runs, a.time_limit)
                    rows.append(('%s r = %d' % (kind, r), '--max-bound %d' % (bound - 1), st, t, out))
                    print('| %s r = %d | --max-bound %d | %s | %.3f | %s |' % (kind, r, bound - 1, st, t, out[:160]),
                          flush=True)
            a.sizes = ''
        for r in [int(x) for x in a.sizes.split(',') if x]:
            for kind, order, home, needed in (('any', False, False, 2 * r), ('order', True, False, 2 * r)):
                spec = os.path.join(work, '%s%d.yaml' % (kind, r))
                with open(spec, 'w') as f:
                    f.write(visit(r, order, home))
                st, t, out = solve(a.idprtl, spec, [], a.runs, a.time_limit)
                rows.append(('%s r = %d' % (kind, r), 'automatic', st, t, out))
                print('| %s r = %d | automatic | %s | %.3f | %s |' % (kind, r, st, t, out[:160]), flush=True)
                st, t, out = solve(a.idprtl, spec, ['--max-bound', str(needed - 1)],
                                   a.refutation_runs or a.runs, a.time_limit)
                rows.append(('%s r = %d' % (kind, r), '--max-bound %d' % (needed - 1), st, t, out))
                print('| %s r = %d | --max-bound %d | %s | %.3f | %s |' % (kind, r, needed - 1, st, t, out[:160]), flush=True)
        specs = ['specs/examples/separating_wall.yaml', 'specs/examples/infeasible_by_uncertainty.yaml',
                 'specs/examples/stepping_stones_gaps.yaml', 'specs/examples/stepping_stones_gaps_noise.yaml',
                 'specs/examples/infeasible_by_abstraction.yaml']
        # Issue 25's cases (tests/data/specs/scale; each file states its truth): scales that hid
        # a small state, a spec feasible only within the verifier's tolerance, the belief
        # stepping stones (infeasible, covariance-lower-bound by the index by thresholds).
        specs += ['tests/data/specs/scale/%s.yaml' % n for n in (
            'unmeasured_hides_falling', 'huge_beside_weak', 'millimetres_kilometres', 'unmeasured_hides_growing',
            'noise_spread_scales', 'not_stabilizable_mlo', 'only_within_tolerance', 'belief_stepping_stones')]
        for spec in () if a.held_out else [x for x in specs if not any(k in x for k in a.skip.split(',') if k)]:
            st, t, out = solve(a.idprtl, spec, [], a.runs, a.time_limit)
            rows.append((os.path.basename(spec), 'spec', st, t, out))
            print('| %s | spec | %s | %.3f | %s |' % (os.path.basename(spec), st, t, out[:160]), flush=True)
    print('\nsummary:')
    print('| problem | bound | verdict | median wall s | median CPU s | summary |')
    print('| --- | --- | --- | --- | --- | --- |')
    for (name, bound, st, t, out), c in zip(rows, CPU):
        print('| %s | %s | %s | %.3f | %.3f | %s |' % (name, bound, st, t, c, out[:160].replace('|', '/')))


if __name__ == '__main__':
    main()
