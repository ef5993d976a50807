#!/usr/bin/env python3
"""Pickled round trips and the cost of the argument checks (issue 26).

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_pickle.py [--repeats N]

On reach-avoid. Overhead of solve: the Python call's wall clock minus the C++ solve's own wall clock
(Result.statistics["wall_seconds"]), i.e. the argument checks, the GIL and Ctrl-C set-up, the
Result's construction. Also the whole call of verify and load_spec_string, and the pickle round
trips of a Problem, a Plan and a Result, each checked bit-identical (to_json and the arrays'
bytes). Prints medians over N repeats (default 200).
"""
import argparse
import os
import pickle
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def median_ms(f, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=200)
    a = ap.parse_args()
    import idprtl
    spec = os.path.join(HERE, "..", "specs", "examples", "reach_avoid.yaml")
    problem = idprtl.load_spec(spec)
    overhead = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        r = idprtl.solve(problem, seed=0, time_limit=30)
        overhead.append(time.perf_counter() - t - r.statistics["wall_seconds"])
    plan = r.plan
    print("solve overhead (Python call - C++ solve wall): median %.3f ms, max %.3f ms over %d calls"
          % (1e3 * statistics.median(overhead), 1e3 * max(overhead), a.repeats))
    print("verify call: median %.3f ms" % median_ms(lambda: idprtl.verify(problem, plan), a.repeats))
    text = problem.spec_text
    print("load_spec_string call: median %.3f ms" % median_ms(lambda: idprtl.load_spec_string(text), a.repeats))
    for name, obj in (("Problem", problem), ("Plan", plan), ("Result", r)):
        print("pickle round trip of a %s: median %.3f ms" % (
            name, median_ms(lambda: pickle.loads(pickle.dumps(obj)), a.repeats)))
    # Bit-identical copies.
    rb = pickle.loads(pickle.dumps(r))
    pb = pickle.loads(pickle.dumps(plan))
    same = (rb.to_json() == r.to_json() and pb.to_json() == plan.to_json() and
            all(getattr(x, k).tobytes() == getattr(plan, k).tobytes()
                for x in (pb, rb.plan) for k in ("inputs", "means", "covariances")) and
            pickle.loads(pickle.dumps(problem)).spec_text == problem.spec_text)
    print("pickled round trips bit-identical:", same)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
