#!/usr/bin/env python3
"""The cost of calling idprtl from Python, against the C++ solve itself, on the example suite.

For every example spec and seed, `idprtl.solve(problem, seed=s)` is timed from Python
(time.perf_counter around the call) and compared with the C++ solve inside that very call,
timed in C++ (statistics["wall_seconds"]: a Synthesizer made, Solve(), and everything it made
destroyed again, as a C++ caller would time it; statistics["total_seconds"], the plan file's
figure, ends before that clean-up, e.g. the Z3 context's deletion). The difference is what the
Python call costs beyond the solve: argument conversion, the options, starting the solve thread
that lets Ctrl-C through (main thread only), building the plan file and the Result. The plan's arrays (inputs, means, covariances) are converted on access; their cost
is timed separately, as is a trivial call (problem.n) for scale.

  /usr/bin/python3 benchmarks/python_overhead.py [--seeds 5] [--repeats 3] [--time-limit 30]
      [--python-dir build/python] [--out build/bench] [SPEC ...]

Writes build/bench/python_overhead.csv and python_overhead.md (medians per spec and overall,
from the main thread and from a second thread). Besides the example suite it measures the two
held-out specs of tests/python/test_heldout.py (written to a temporary folder; nothing was
tuned on them), reported on their own lines.
"""
import argparse
import csv
import glob
import os
import statistics
import sys
import tempfile
import threading
import time


def _name(spec, heldout_dir):
    return "held-out: " + os.path.basename(spec) if spec.startswith(heldout_dir) else os.path.relpath(spec)


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def measure(idprtl, problem, seed, time_limit):
    t0 = time.perf_counter()
    r = idprtl.solve(problem, seed=seed, time_limit=time_limit)
    wall = time.perf_counter() - t0
    arrays = float("nan")
    if r.plan is not None:
        t0 = time.perf_counter()
        plan = r.plan
        plan.inputs, plan.means, plan.covariances  # noqa: B018 (the conversion is timed)
        arrays = time.perf_counter() - t0
    return r, wall, arrays


def in_thread(fn, *args):
    out = []
    t = threading.Thread(target=lambda: out.append(fn(*args)))
    t.start()
    t.join()
    return out[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("specs", nargs="*")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=30)
    ap.add_argument("--python-dir", default="build/python")
    ap.add_argument("--out", default="build/bench")
    a = ap.parse_args()
    sys.path.insert(0, os.path.abspath(a.python_dir))
    import idprtl
    idprtl.tune_process_allocator()  # as `idprtl solve` does
    specs = a.specs or sorted(glob.glob("specs/quadrotor_inspection*.yaml")) + sorted(glob.glob("specs/examples/*.yaml"))
    heldout_dir = tempfile.mkdtemp(prefix="idprtl-heldout-")
    if not a.specs:
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "python"))
        import test_heldout
        for name, text in (("heldout_line.yaml", test_heldout.LINE), ("heldout_room.yaml", test_heldout.ROOM)):
            with open(os.path.join(heldout_dir, name), "w") as f:
                f.write(text)
            specs.append(os.path.join(heldout_dir, name))

    rows = []
    for spec in specs:
        problem = idprtl.load_spec(spec)
        for seed in range(a.seeds):
            for rep in range(a.repeats):
                for where in ("main", "thread"):
                    if where == "main":
                        r, wall, arrays = measure(idprtl, problem, seed, a.time_limit)
                    else:
                        r, wall, arrays = in_thread(measure, idprtl, problem, seed, a.time_limit)
                    solve = r.statistics["wall_seconds"]
                    rows.append({"spec": _name(spec, heldout_dir), "seed": seed, "repeat": rep, "thread": where,
                                 "status": r.status, "solve_seconds": solve, "call_seconds": wall,
                                 "overhead_ms": (wall - solve) * 1e3, "arrays_ms": arrays * 1e3})
        done = [x for x in rows if x["spec"] == _name(spec, heldout_dir)]
        print("%-45s median overhead %.3f ms (solve %.4f s)" % (
            _name(spec, heldout_dir), median([x["overhead_ms"] for x in done if x["thread"] == "main"]),
            median([x["solve_seconds"] for x in done])), file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    for _ in range(100000):
        problem.n  # noqa: B018
    trivial_us = (time.perf_counter() - t0) / 100000 * 1e6

    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "python_overhead.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    lines = ["Command: `%s benchmarks/python_overhead.py --seeds %d --repeats %d`" % (
                 os.path.basename(sys.executable), a.seeds, a.repeats), "",
             "| example | calls | median solve s (C++) | median call s (Python) | median overhead ms (main thread) "
             "| max overhead ms (main) | median overhead ms (other thread) | median arrays ms |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for spec in dict.fromkeys(x["spec"] for x in rows):
        rs = [x for x in rows if x["spec"] == spec]
        main_ = [x["overhead_ms"] for x in rs if x["thread"] == "main"]
        other = [x["overhead_ms"] for x in rs if x["thread"] == "thread"]
        arrays = [x["arrays_ms"] for x in rs if x["arrays_ms"] == x["arrays_ms"]]
        lines.append("| %s | %d | %.4f | %.4f | %.3f | %.3f | %.3f | %s |" % (
            spec, len(rs), median([x["solve_seconds"] for x in rs]), median([x["call_seconds"] for x in rs]),
            median(main_), max(main_), median(other), ("%.3f" % median(arrays)) if arrays else "-"))
    lines.append("")
    for label, rs in (("Example suite", [x for x in rows if not x["spec"].startswith("held-out")]),
                      ("Held-out specs", [x for x in rows if x["spec"].startswith("held-out")])):
        if not rs:
            continue
        all_main = [x["overhead_ms"] for x in rs if x["thread"] == "main"]
        all_other = [x["overhead_ms"] for x in rs if x["thread"] == "thread"]
        lines.append("%s, %d calls: median overhead %.3f ms on the main thread, %.3f ms on another thread; "
                     "calls above 1 ms: %.1f%% on the main thread, %.1f%% on the other." % (
                         label, len(rs), median(all_main), median(all_other),
                         100.0 * sum(1 for x in all_main if x > 1.0) / len(all_main),
                         100.0 * sum(1 for x in all_other if x > 1.0) / len(all_other)))
    lines.append("A trivial call (problem.n) takes %.2f us." % trivial_us)
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "python_overhead.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
