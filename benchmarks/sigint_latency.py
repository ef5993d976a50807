#!/usr/bin/env python3
"""Ctrl-C latency: how long `idprtl solve`, Python's `idprtl.solve` and `idprtl simulate` take to
end after SIGINT (stdlib only; the Python part needs the module on PYTHONPATH).

  PYTHONPATH=build/python /usr/bin/python3 benchmarks/sigint_latency.py [--repeats 3] [--moments 20]

The slow spec is tests/data/specs/sigint_narrow_passages.yaml (about 1 s in the up-front
emptiness check, Z3, then seconds in the convex stage's LPs and the Sparse-RRT). Each repeat
sends SIGINT at --moments seeded random moments (half in the first 1.2 s, half in 1.2-4 s;
seed = repeat index), as tests/python/test_sigint.py does (which checks the outcome and only
a generous bound on the time). CLI latency: signal to process exit (the plan file written and
the process torn down). Python latency: signal to the KeyboardInterrupt out of `solve`. Prints the median and
maximum per repeat and over all. The target is 0.5 s.
"""
import argparse
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
SLOW = os.path.join(ROOT, "tests", "data", "specs", "sigint_narrow_passages.yaml")
SOLVE_SCRIPT = """
import sys, time, idprtl
problem = idprtl.load_spec(sys.argv[1])
print("solving", flush=True)
raised = "returned"
try:
    r = idprtl.solve(problem, time_limit=60)
except KeyboardInterrupt as e:  # the partial Result is on the exception
    r, raised = e.result, "KeyboardInterrupt"
print(raised, "|", r.status, "|", r.message, "|", time.monotonic(), flush=True)
"""


def moments(seed, count):
    rng = random.Random(seed)
    half = count // 2
    return [rng.uniform(0.05, 1.2) for _ in range(half)] + [rng.uniform(1.2, 4.0) for _ in range(count - half)]


def sigint_caught(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("SigCgt:"):
                    return bool(int(line.split()[1], 16) & (1 << (signal.SIGINT - 1)))
    except FileNotFoundError:
        pass
    return False


def cli_once(cli, at, plan):
    p = subprocess.Popen([cli, "solve", SLOW, "--time-limit", "60", "-o", plan, "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    while not sigint_caught(p.pid):
        time.sleep(0.001)
    time.sleep(at)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate()
    latency = time.monotonic() - sent
    ok = p.returncode == 3 and out.startswith("unknown: interrupted;")
    return latency, ok


def python_once(at):
    p = subprocess.Popen([sys.executable, "-c", SOLVE_SCRIPT, SLOW], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "solving"
    time.sleep(at)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate()
    raised, status, message, returned = [s.strip() for s in out.split("|")]
    return float(returned) - sent, (raised, status, message) == ("KeyboardInterrupt", "unknown", "interrupted")


def simulate_once(cli, at, plan, report):
    spec = os.path.join(ROOT, "specs", "examples", "reach_avoid.yaml")
    p = subprocess.Popen([cli, "simulate", spec, plan, "--runs", "3000000", "-o", report, "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    while not sigint_caught(p.pid):
        time.sleep(0.001)
    time.sleep(at)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    p.communicate()
    return time.monotonic() - sent, p.returncode == 3


def line(name, xs):
    return f"{name}: {len(xs)} moments, median {statistics.median(xs) * 1000:.1f} ms, max {max(xs) * 1000:.1f} ms"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--moments", type=int, default=20)
    ap.add_argument("--idprtl", default=os.path.join(ROOT, "build", "bin", "idprtl"))
    ap.add_argument("--no-python", action="store_true")
    ap.add_argument("--simulate", type=int, default=5, help="interrupted `idprtl simulate` runs (reach_avoid, 3e6 runs)")
    args = ap.parse_args()
    everything = {"idprtl solve": [], "Python solve": []}
    with tempfile.TemporaryDirectory() as tmp:
        plan = os.path.join(tmp, "plan.json")
        for r in range(args.repeats):
            cli, py = [], []
            for at in moments(r, args.moments):
                latency, ok = cli_once(args.idprtl, at, plan)
                if not ok:
                    print(f"idprtl solve: SIGINT at {at:.3f} s did not end `unknown: interrupted`")
                cli.append(latency)
                if not args.no_python:
                    latency, ok = python_once(at)
                    if not ok:
                        print(f"Python solve: SIGINT at {at:.3f} s did not raise KeyboardInterrupt with unknown / interrupted")
                    py.append(latency)
            print(f"repeat {r}: " + line("idprtl solve", cli) + ("" if args.no_python else "; " + line("Python solve", py)))
            everything["idprtl solve"] += cli
            everything["Python solve"] += py
        if args.simulate:
            sim_plan = os.path.join(tmp, "reach_avoid.json")
            subprocess.run([args.idprtl, "solve", os.path.join(ROOT, "specs", "examples", "reach_avoid.yaml"),
                            "-o", sim_plan, "--quiet"], check=True, stdout=subprocess.DEVNULL)
            rng = random.Random(99)
            sim = []
            for _ in range(args.simulate):
                latency, ok = simulate_once(args.idprtl, rng.uniform(0.2, 2.0), sim_plan, os.path.join(tmp, "r.json"))
                if not ok:
                    print("idprtl simulate: did not exit 3")
                sim.append(latency)
            everything["idprtl simulate"] = sim
    for name, xs in everything.items():
        if xs:
            print("all repeats: " + line(name, xs))


if __name__ == "__main__":
    main()
