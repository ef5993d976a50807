"""Ctrl-C at random moments: `idprtl solve` and Python's `solve` on a slow spec, each sent SIGINT
at 20 seeded random moments, must end cleanly every time: exit 3 / `unknown` with the reason
"interrupted" (never "internal error", exit 4, or a RuntimeError), where Python's `solve`
raises KeyboardInterrupt with that Result as its `result`; `idprtl simulate` exits 3 with a
report over the runs that finished, Python's `simulate` raises KeyboardInterrupt with that
report as its `report`.

The spec (tests/data/specs/sigint_narrow_passages.yaml) spends its first second or so in the
up-front emptiness check (Z3) and the next seconds in the convex stage's LPs (CLP) and the
Sparse-RRT, so half the moments fall in the first 1.2 s, half in 1.2-4 s.

The latency (signal to exit, or to the solve's return) is measured and printed (`pytest -s`);
the target is 0.5 s, the assertion a generous LATENCY_LIMIT for loaded CI machines. Registered
with ctest as SigintTests (PythonTests leaves this file out).
"""
import json
import os
import random
import signal
import statistics
import subprocess
import sys
import time

import pytest

from conftest import CLI, SOURCE_DIR, spec_path

SLOW = os.path.join(SOURCE_DIR, "tests", "data", "specs", "sigint_narrow_passages.yaml")
LATENCY_LIMIT = 5.0


def moments(seed):
    rng = random.Random(seed)
    return [rng.uniform(0.05, 1.2) for _ in range(10)] + [rng.uniform(1.2, 4.0) for _ in range(10)]


def sigint_caught(pid):
    """True once process `pid` has a handler for SIGINT (its SigCgt mask in /proc)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("SigCgt:"):
                    return bool(int(line.split()[1], 16) & (1 << (signal.SIGINT - 1)))
    except FileNotFoundError:
        pass
    return False


def wait_for_handler(p):
    deadline = time.monotonic() + 30
    while not sigint_caught(p.pid):
        assert p.poll() is None, "the process ended before it handled SIGINT: " + p.communicate()[1]
        assert time.monotonic() < deadline, "no SIGINT handler after 30 s"
        time.sleep(0.001)


def summary(name, latencies):
    line = (f"{name}: SIGINT latency over {len(latencies)} moments: median {statistics.median(latencies):.3f} s, "
            f"max {max(latencies):.3f} s")
    print(line)
    return line


def test_cli_solve_ends_cleanly_after_sigint_at_20_random_moments(tmp_path):
    plan = tmp_path / "plan.json"
    latencies = []
    for at in moments(2025):
        p = subprocess.Popen([CLI, "solve", SLOW, "--time-limit", "60", "-o", str(plan), "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for_handler(p)
        time.sleep(at)
        assert p.poll() is None, f"the solve ended within {at:.2f} s: the spec is no longer slow enough"
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
        latencies.append(time.monotonic() - sent)
        where = f"SIGINT at {at:.3f} s: "
        assert p.returncode == 3, where + out + err
        assert out.startswith("unknown: interrupted;"), where + out
        assert err == "", where + err
        with open(plan) as f:
            written = json.load(f)
        assert (written["status"], written["reason"]) == ("unknown", "interrupted"), where
        assert latencies[-1] < LATENCY_LIMIT, where + f"{latencies[-1]:.3f} s"
    summary("idprtl solve", latencies)


SOLVE_SCRIPT = """
import sys, time, idprtl
problem = idprtl.load_spec(sys.argv[1])
print("solving", flush=True)
try:
    r = idprtl.solve(problem, time_limit=60)
    print("returned |", r.status, "|", r.message, "|", time.monotonic(), flush=True)
except KeyboardInterrupt as e:
    r = e.result
    print("KeyboardInterrupt |", r.status, "|", r.message, "|", time.monotonic(), flush=True)
"""


def python(script, *args):
    return subprocess.Popen([sys.executable, "-c", script, *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_python_solve_raises_keyboard_interrupt_with_the_partial_result_at_20_random_moments():
    latencies = []
    for at in moments(2026):
        p = python(SOLVE_SCRIPT, SLOW)
        assert p.stdout.readline().strip() == "solving"
        time.sleep(at)
        assert p.poll() is None, f"the solve ended within {at:.2f} s"
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
        where = f"SIGINT at {at:.3f} s: "
        assert p.returncode == 0, where + err
        raised, status, message, returned = [s.strip() for s in out.split("|")]
        assert (raised, status, message) == ("KeyboardInterrupt", "unknown", "interrupted"), where + out
        latencies.append(float(returned) - sent)  # time.monotonic is system-wide (CLOCK_MONOTONIC)
        assert latencies[-1] < LATENCY_LIMIT, where + f"{latencies[-1]:.3f} s"
    summary("Python solve", latencies)


@pytest.fixture(scope="module")
def reach_avoid_plan(tmp_path_factory):
    plan = tmp_path_factory.mktemp("sim") / "plan.json"
    r = subprocess.run([CLI, "solve", spec_path("examples/reach_avoid.yaml"), "-o", str(plan), "--quiet"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return plan


def test_cli_simulate_stops_on_sigint_with_exit_3_and_a_report_of_the_runs_done(reach_avoid_plan, tmp_path):
    report = tmp_path / "report.json"
    svg = tmp_path / "runs.svg"
    p = subprocess.Popen([CLI, "simulate", spec_path("examples/reach_avoid.yaml"), str(reach_avoid_plan),
                          "--runs", "3000000", "-o", str(report), "--plot", str(svg), "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_handler(p)
    time.sleep(1.0)
    assert p.poll() is None, "3 million runs ended within 1 s"
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    latency = time.monotonic() - sent
    print(f"idprtl simulate: SIGINT latency {latency:.3f} s")
    assert p.returncode == 3, out + err
    assert latency < LATENCY_LIMIT
    assert "interrupted: the figures below are over the" in out
    j = json.loads(report.read_text())
    assert j["interrupted"] is True and j["runs_requested"] == 3000000
    assert 0 < j["runs"] < 3000000
    assert j["satisfied"]["true_state"]["trials"] == j["runs"]
    assert j["satisfied"]["belief"]["trials"] == j["runs"]
    # Written atomically: the two files and nothing else (no temporary file left behind).
    assert sorted(os.listdir(tmp_path)) == ["report.json", "runs.svg"]


def test_cli_simulate_that_is_not_interrupted_says_so(reach_avoid_plan, tmp_path):
    report = tmp_path / "report.json"
    r = subprocess.run([CLI, "simulate", spec_path("examples/reach_avoid.yaml"), str(reach_avoid_plan),
                        "--runs", "50", "-o", str(report), "--quiet"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    j = json.loads(report.read_text())
    assert (j["interrupted"], j["runs"], j["runs_requested"]) == (False, 50, 50)


SIMULATE_SCRIPT = """
import sys, time, idprtl
problem = idprtl.load_spec(sys.argv[1])
plan = idprtl.load_plan(sys.argv[2])
print("simulating", flush=True)
try:
    idprtl.simulate(problem, plan, runs=3000000)
    print("finished", flush=True)
except KeyboardInterrupt as e:
    r = e.report  # the report over the runs that finished
    assert r["interrupted"] is True and 0 <= r["runs"] < 3000000, r
    print("KeyboardInterrupt |", time.monotonic(), flush=True)
"""


def test_python_simulate_raises_keyboard_interrupt_on_sigint(reach_avoid_plan):
    p = python(SIMULATE_SCRIPT, spec_path("examples/reach_avoid.yaml"), str(reach_avoid_plan))
    assert p.stdout.readline().strip() == "simulating"
    time.sleep(1.0)
    assert p.poll() is None
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    what, returned = [s.strip() for s in out.split("|")]
    assert what == "KeyboardInterrupt"
    latency = float(returned) - sent
    print(f"Python simulate: SIGINT latency {latency:.3f} s")
    assert latency < LATENCY_LIMIT


FORK_SCRIPT = """
import multiprocessing as mp, os, signal, sys, time, idprtl
spec = sys.argv[1]
print(idprtl.solve(idprtl.load_spec(spec), time_limit=0.3).status, flush=True)  # the parent's Z3 watcher runs
def child(q):
    try:
        r = idprtl.solve(idprtl.load_spec(spec), time_limit=60)
    except KeyboardInterrupt as e:
        r = e.result
    q.put((r.status, r.message, time.monotonic()))
ctx = mp.get_context("fork")
q = ctx.Queue()
p = ctx.Process(target=child, args=(q,))
p.start()
time.sleep(0.25)
sent = time.monotonic()
os.kill(p.pid, signal.SIGINT)
status, message, done = q.get(timeout=60)
p.join()
print(status, "|", message, "|", done - sent, flush=True)
"""


def test_a_forked_child_interrupts_z3_too():
    # glibc: a condition variable copied by fork, with the parent's thread waiting on it, blocks
    # a notify in the child for good (the child's Z3 watcher has its own).
    p = python(FORK_SCRIPT, SLOW)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    first, last = out.strip().splitlines()
    assert first == "unknown"
    status, message, latency = [s.strip() for s in last.split("|")]
    assert (status, message) == ("unknown", "interrupted")
    assert float(latency) < LATENCY_LIMIT
