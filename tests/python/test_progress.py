"""Progress and cancel (issue 26, item 4): solve(progress=callback) is called once per iteration
with a dict, solve(cancel=token) takes any object with is_set(), and an exception from either
stops the solve and propagates. (Ctrl-C: test_api.py and test_sigint.py.)"""
import subprocess
import sys
import threading
import time

import pytest

import idprtl
from conftest import SOURCE_DIR, spec_path
from test_api import SLOW_SPEC

KEYS = {"iteration", "bound", "cells", "deepest_cell", "elapsed", "vertices", "success", "outcome", "path"}


@pytest.fixture(scope="module")
def slow():
    return idprtl.load_spec_string(SLOW_SPEC, "slow.yaml")


@pytest.mark.parametrize("name,seed", [("examples/reach_avoid.yaml", 0), ("examples/either_or.yaml", 3),
                                       ("quadrotor_inspection_both.yaml", 1),
                                       ("examples/infeasible_by_abstraction.yaml", 0)])
def test_progress_is_called_once_per_iteration_with_a_dict(name, seed):
    problem = idprtl.load_spec(spec_path(name))
    calls = []
    result = idprtl.solve(problem, seed=seed, time_limit=30, progress=calls.append)
    assert len(calls) == result.statistics["iterations"]
    assert [c["iteration"] for c in calls] == list(range(1, len(calls) + 1))
    for c in calls:
        assert set(c) == KEYS
        assert isinstance(c["bound"], int) and isinstance(c["cells"], int) and isinstance(c["elapsed"], float)
        assert -1 <= c["deepest_cell"] < c["cells"] and c["elapsed"] >= 0
    assert [c["elapsed"] for c in calls] == sorted(c["elapsed"] for c in calls)
    if result.status == "feasible":
        assert calls[-1]["success"] and calls[-1]["bound"] == result.statistics["bound"]
    # The same plan with and without the callback.
    assert idprtl.solve(problem, seed=seed, time_limit=30).to_json().split('"stats"')[0] == \
        result.to_json().split('"stats"')[0]


def test_progress_runs_on_a_slow_solve_and_its_exception_stops_it(slow):
    calls = []

    def progress(d):
        calls.append(d)
        if len(calls) == 2:
            raise ZeroDivisionError("stop here")
    t = time.monotonic()
    with pytest.raises(ZeroDivisionError, match="stop here"):
        idprtl.solve(slow, time_limit=30, max_bound=40, samples=20000, progress=progress)
    assert len(calls) == 2 and time.monotonic() - t < 25


def test_a_keyboard_interrupt_from_progress_carries_the_result(slow):
    def progress(d):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt) as e:
        idprtl.solve(slow, time_limit=30, max_bound=40, samples=20000, progress=progress)
    assert e.value.result.status == "unknown" and e.value.result.message == "interrupted"


@pytest.mark.parametrize("on_main_thread", [True, False])
def test_cancel_with_an_event_ends_the_solve_cancelled(slow, on_main_thread):
    event = threading.Event()
    timer = threading.Timer(0.5, event.set)
    out = {}

    def run():
        t = time.monotonic()
        out["r"] = idprtl.solve(slow, time_limit=60, max_bound=40, samples=200000, cancel=event)
        out["seconds"] = time.monotonic() - t
    timer.start()
    if on_main_thread:
        run()
    else:
        worker = threading.Thread(target=run)
        worker.start()
        worker.join()
    r = out["r"]
    assert (r.status, r.message) == ("unknown", "cancelled")
    assert '"reason": "cancelled"' in r.to_json()
    assert 0.4 < out["seconds"] < 5.0


class Token:
    """Not a threading.Event: anything with is_set()."""
    def __init__(self):
        self.polls = 0

    def is_set(self):
        self.polls += 1
        return self.polls > 3


def test_cancel_takes_any_object_with_is_set(slow):
    token = Token()
    r = idprtl.solve(slow, time_limit=60, max_bound=40, samples=200000, cancel=token)
    assert (r.status, r.message) == ("unknown", "cancelled") and token.polls == 4


def test_an_unset_token_changes_nothing_and_a_failing_is_set_propagates(slow):
    problem = idprtl.load_spec(spec_path("examples/either_or.yaml"))
    assert idprtl.solve(problem, seed=3, cancel=threading.Event()).to_json().split('"stats"')[0] == \
        idprtl.solve(problem, seed=3).to_json().split('"stats"')[0]

    class Broken:
        def is_set(self):
            raise OSError("token broke")
    with pytest.raises(OSError, match="token broke"):
        idprtl.solve(slow, time_limit=60, max_bound=40, samples=200000, cancel=Broken())
    with pytest.raises(TypeError, match="cancel"):
        idprtl.solve(problem, cancel=object())
    with pytest.raises(TypeError, match="progress"):
        idprtl.solve(problem, progress=3)
