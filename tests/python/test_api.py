"""The API of docs/python.md against the command line and the plan files."""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import idprtl
from conftest import CLI, SOURCE_DIR, run_cli, spec_path



def without_seconds(plan_file):
    d = json.loads(plan_file) if isinstance(plan_file, str) else plan_file
    # Every timing (bmc_seconds, search_seconds, convex_seconds, ...) differs from run to run.
    for k in [k for k in d["stats"] if k.endswith("_seconds")]:
        d["stats"].pop(k)
    return d


@pytest.mark.parametrize("name,seed", [("examples/reach_avoid.yaml", 0), ("examples/either_or.yaml", 3),
                                       ("quadrotor_inspection_both.yaml", 1)])
def test_solve_equals_the_cli_and_round_trips(tmp_path, name, seed):
    problem = idprtl.load_spec(spec_path(name))
    result = idprtl.solve(problem, seed=seed, time_limit=30)
    assert result.status == "feasible"
    cli_plan = tmp_path / "cli.json"
    p = run_cli("solve", spec_path(name), "--seed", str(seed), "--time-limit", "30", "-o", str(cli_plan), "-q")
    assert p.returncode == 0, p.stderr
    # The same plan file as `idprtl solve -o`, except the timings.
    assert without_seconds(result.to_json()) == without_seconds(cli_plan.read_text())

    plan = result.plan
    data = json.loads(result.to_json())["plan"]
    H, n, m = data["steps"], problem.n, problem.m
    assert plan.inputs.shape == (H, m) and plan.means.shape == (H + 1, n)
    assert plan.covariances.shape == (H + 1, n, n)
    assert plan.steps == H and plan.loop_start == data["loop_start"]
    assert plan.loop_start is None or isinstance(plan.loop_start, int)
    # The arrays equal the plan file's numbers exactly (%.17g round-trips).
    assert np.array_equal(plan.inputs, np.array(data["inputs"]))
    assert np.array_equal(plan.means, np.array(data["means"]))
    assert np.array_equal(plan.covariances, np.array(data["covariances"]))
    assert list(plan.cells) == data["cells"]

    # Written and read back: the same arrays, and the verifier's verdict of the CLI.
    (tmp_path / "py.json").write_text(result.to_json())
    back = idprtl.load_plan(str(tmp_path / "py.json"))
    for a in ("inputs", "means", "covariances"):
        assert np.array_equal(getattr(back, a), getattr(plan, a))
    assert back.loop_start == plan.loop_start and back.discrete_cells == plan.discrete_cells
    valid, message = idprtl.verify(problem, back)
    assert valid
    assert message == run_cli("verify", spec_path(name), str(tmp_path / "py.json")).stdout.strip()
    assert not plan.inputs.flags.writeable  # copies of an immutable plan: not silently editable


def test_either_or_has_a_loop(either_or):
    plan = idprtl.solve(either_or, seed=0).plan
    assert isinstance(plan.loop_start, int) and 0 <= plan.loop_start < plan.steps
    np.testing.assert_allclose(plan.means[-1], plan.means[plan.loop_start], rtol=1e-6, atol=1e-9)


def test_result_fields(reach_avoid):
    r = idprtl.solve(reach_avoid, seed=2)
    assert r.status == "feasible" and "verified: valid" in r.message
    assert bool(r)
    s = r.statistics
    # Every key of the plan file's stats, and the solver's own counters beside them.
    assert set(json.loads(r.to_json())["stats"]) <= set(s)
    assert {"blocked", "wall_seconds", "emptiness_seconds", "convex_plans", "convex_lp_solves",
            "convex_blocked"} <= set(s)
    assert s["stage"] in ("convex", "sparse_rrt")
    assert s["iterations"] >= 1 and 0 < s["total_seconds"] <= s["wall_seconds"]
    assert "feasible" in repr(r)


def test_infeasible_has_no_plan():
    problem = idprtl.load_spec(spec_path("examples/infeasible_by_abstraction.yaml"))
    # A long limit: the emptiness check gets a share of it, and the tag is the plain
    # abstraction-empty only if that share suffices (else the tightened proof stands).
    r = idprtl.solve(problem, time_limit=60)
    assert r.status == "infeasible" and r.plan is None and not r
    d = json.loads(r.to_json())
    assert d["status"] == "infeasible" and "plan" not in d and d["reason"] == r.message
    # infeasible only with a proof (plan-format 1.1): its tag, as in the plan file
    assert r.proof == "abstraction-empty" and d["proof"] == r.proof and r.proof_detail


def test_options_none_means_the_spec_and_bad_options_raise(reach_avoid):
    # None: the spec's solver section (time_limit 30 here), as the CLI without flags.
    assert idprtl.solve(reach_avoid, seed=None, time_limit=None).status == "feasible"
    with pytest.raises(ValueError, match="time_limit must be positive"):
        idprtl.solve(reach_avoid, time_limit=0)
    with pytest.raises(ValueError, match="max_bound"):
        idprtl.solve(reach_avoid, max_bound=0)


def test_a_plan_from_inputs(reach_avoid):
    plan = idprtl.solve(reach_avoid, seed=0).plan
    again = idprtl.Plan(reach_avoid, plan.inputs)
    np.testing.assert_allclose(again.means, plan.means, rtol=1e-12, atol=1e-12)
    assert idprtl.verify(reach_avoid, again)[0]
    bad = idprtl.Plan(reach_avoid, plan.inputs[: plan.steps // 2])  # stops before the goal
    valid, message = idprtl.verify(reach_avoid, bad)
    assert not valid and message
    with pytest.raises(ValueError, match="expected 2 columns"):
        idprtl.Plan(reach_avoid, np.zeros((3, 3)))


@pytest.mark.parametrize("bad", ["A_not_square.yaml", "formula_unknown_predicate.yaml", "yaml_unclosed_bracket.yaml",
                                 "noise_expression_unknown_variable.yaml", "missing_formula.yaml"])
def test_bad_spec_raises_spec_error_with_the_cli_message(bad):
    path = spec_path("invalid/" + bad)
    with pytest.raises(idprtl.SpecError) as info:
        idprtl.load_spec(path)
    e = info.value
    assert isinstance(e, ValueError)
    p = run_cli("check", path)
    assert p.returncode == 2
    assert str(e) == p.stderr.strip() and "\n" not in str(e)
    assert str(e).startswith(path + ": ") and e.file == path
    # The same from text, with the given file name.
    with open(path) as f:
        with pytest.raises(idprtl.SpecError) as info2:
            idprtl.load_spec_string(f.read(), path)
    assert str(info2.value) == str(e)


def test_spec_error_for_missing_files_and_bad_plans(tmp_path):
    with pytest.raises(idprtl.SpecError, match="cannot open file"):
        idprtl.load_spec(str(tmp_path / "nope.yaml"))
    with pytest.raises(idprtl.SpecError, match="^<string>: "):
        idprtl.load_spec_string("name: [")
    (tmp_path / "bad.json").write_text("{\"format\": ")
    with pytest.raises(idprtl.SpecError, match="bad.json: JSON syntax error"):
        idprtl.load_plan(str(tmp_path / "bad.json"))
    infeasible = idprtl.solve(idprtl.load_spec(spec_path("examples/infeasible_by_abstraction.yaml")), time_limit=10)
    (tmp_path / "none.json").write_text(infeasible.to_json())
    with pytest.raises(idprtl.SpecError, match="has no plan"):
        idprtl.load_plan(str(tmp_path / "none.json"))


def test_a_plan_for_another_spec_is_bad_input(reach_avoid):
    quad = idprtl.load_spec(spec_path("quadrotor_inspection_both.yaml"))
    plan = idprtl.load_plan(spec_path("plans/quadrotor_inspection_both.json"))
    assert idprtl.verify(quad, plan)[0]
    # Made for another spec: said so (the command line only warns), before any size check.
    with pytest.raises(idprtl.SpecError, match="spec: the plan was made for spec 'quadrotor-inspection-both', "
                                               "not for 'reach-avoid'"):
        idprtl.verify(reach_avoid, plan)
    # Renamed, it still does not fit: the size check.
    renamed = idprtl.Plan.from_dict(dict(plan.to_dict(), spec=reach_avoid.name))
    with pytest.raises(idprtl.SpecError, match=r"plan.inputs\[0\]: expected 2 inputs"):
        idprtl.verify(reach_avoid, renamed)


def test_verify_reports_what_the_cli_reports():
    quad = spec_path("quadrotor_inspection_both.yaml")
    for name in ("quadrotor_inspection_both.skip_pole1.json", "quadrotor_inspection_both.too_high.json"):
        path = os.path.join(os.path.dirname(spec_path("")), "..", "tests", "data", "plans", name)
        valid, message = idprtl.verify(idprtl.load_spec(quad), idprtl.load_plan(path))
        assert not valid
        assert "invalid: " + message == run_cli("verify", quad, path).stdout.strip()


def _timing_free(report):
    report = dict(report)
    report.pop("wall_seconds", None)
    report.pop("threads", None)
    return report


def test_simulate_is_reproducible_per_seed_and_equals_the_cli(tmp_path, reach_avoid):
    result = idprtl.solve(reach_avoid, seed=0)
    a = idprtl.simulate(reach_avoid, result.plan, runs=200, seed=5, threads=1)
    b = idprtl.simulate(reach_avoid, result.plan, runs=200, seed=5, threads=2)
    c = idprtl.simulate(reach_avoid, result.plan, runs=200, seed=6)
    assert a["format"] == "idprtl-simulation/1" and a["runs"] == 200 and a["seed"] == 5
    assert _timing_free(a) == _timing_free(b)
    assert _timing_free(a) != _timing_free(c)
    # The same report as `idprtl simulate --out`.
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(result.to_json())
    out = tmp_path / "report.json"
    p = run_cli("simulate", spec_path("examples/reach_avoid.yaml"), str(plan_path), "--runs", "200", "--seed", "5",
                "--out", str(out), "-q")
    assert p.returncode == 0, p.stderr
    loaded = idprtl.load_plan(str(plan_path))
    assert _timing_free(json.loads(out.read_text())) == _timing_free(
        idprtl.simulate(reach_avoid, loaded, runs=200, seed=5))
    with pytest.raises(ValueError, match="^simulate: runs must be at least 1, got 0$"):
        idprtl.simulate(reach_avoid, result.plan, runs=0)


# A solve that takes long and that no proof cuts short: the goal box at the start needs a
# covariance that only the beacon at x = 10 gives, and the way back loses it again (the
# covariance lower bound, with the beacon's noise everywhere, cannot exclude it).
SLOW_SPEC = """
name: slow-beacon
system:
  states: [x]
  inputs: [u]
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[0.01]]
  noise: {diagonal: ["0.01 + (x - 10)^2"]}
  input_bounds: {lower: [-0.2], upper: [0.2]}
  state_bounds: {lower: [0], upper: [10]}
initial: {mean: [0.1], covariance: [[1]]}
predicates:
  goal: {box: {x: [0, 0.3]}}
formula: "F goal"
"""


@pytest.fixture
def slow_spec(tmp_path):
    spec = tmp_path / "slow.yaml"
    spec.write_text(SLOW_SPEC)
    return str(spec)


def test_the_gil_is_released_during_solve(slow_spec):
    problem = idprtl.load_spec(slow_spec)
    ticks = []
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault(
        "r", idprtl.solve(problem, time_limit=0.8, max_bound=40, samples=200000)))
    worker.start()
    while worker.is_alive():
        ticks.append(time.monotonic())
        time.sleep(0.01)
    worker.join()
    assert out["r"].status == "unknown" and "time limit" in out["r"].message
    # The main thread ran all along (about 80 ticks on an idle machine; 1 or 2 if the GIL were held).
    assert len(ticks) > 5


SLOW_SOLVE = """
import sys, time, idprtl
problem = idprtl.load_spec(sys.argv[1])
print("solving", flush=True)
t = time.monotonic()
try:
    r = idprtl.solve(problem, time_limit=60, max_bound=40, samples=200000)
    print("returned", "|", r.status, "|", r.message, "|", time.monotonic() - t, flush=True)
except KeyboardInterrupt as e:
    r = e.result
    print("KeyboardInterrupt", "|", r.status, "|", r.message, "|", time.monotonic() - t, flush=True)
"""


def interrupted(script, spec):
    """Runs `script` on `spec` in a new Python, sends it SIGINT 1 s into its solve, and returns
    the fields of its last line (split at "|")."""
    p = subprocess.Popen([sys.executable, "-c", script, spec],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "solving"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 0, err
    return [s.strip() for s in out.split("|")]


def test_ctrl_c_interrupts_a_solve(slow_spec):
    # The Python convention: KeyboardInterrupt, with the partial Result on it.
    raised, status, message, seconds = interrupted(SLOW_SOLVE, slow_spec)
    assert (raised, status, message) == ("KeyboardInterrupt", "unknown", "interrupted")
    assert float(seconds) < 10


CUSTOM_HANDLER = """
import signal, sys, time, idprtl
calls = []
def handler(signum, frame):
    calls.append(signum)
    raise RuntimeError("stopped by the program's own handler")
signal.signal(signal.SIGINT, handler)
problem = idprtl.load_spec(sys.argv[1])
print("solving", flush=True)
t = time.monotonic()
try:
    idprtl.solve(problem, time_limit=60, max_bound=40, samples=200000)
    print("no exception", flush=True)
except RuntimeError as e:
    print(e, "|", calls == [signal.SIGINT], "|", time.monotonic() - t, flush=True)
"""


def test_a_programs_own_sigint_handler_runs_during_a_solve(slow_spec):
    message, called, seconds = interrupted(CUSTOM_HANDLER, slow_spec)
    assert (message, called) == ("stopped by the program's own handler", "True")
    assert float(seconds) < 10


def test_threads_solving_one_problem_get_the_serial_plans():
    # State-dependent noise: the calls that find the Problem busy work on a private copy.
    problem = idprtl.load_spec(spec_path("examples/either_or_active.yaml"))
    serial = [idprtl.solve(problem, seed=s).plan.inputs for s in range(4)]
    out = {}
    threads = [threading.Thread(target=lambda s=s: out.__setitem__(s, idprtl.solve(problem, seed=s).plan.inputs))
               for s in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s in range(4):
        assert np.array_equal(out[s], serial[s])


def test_the_gil_is_released_during_simulate(reach_avoid):
    plan = idprtl.solve(reach_avoid, seed=0).plan
    ticks, out = [], {}
    worker = threading.Thread(target=lambda: out.setdefault(
        "r", idprtl.simulate(reach_avoid, plan, runs=20000, seed=1, threads=1)))
    start = time.monotonic()
    worker.start()
    while worker.is_alive():
        ticks.append(time.monotonic())
        time.sleep(0.005)
    worker.join()
    elapsed = time.monotonic() - start
    assert out["r"]["runs"] == 20000
    # The main thread ran meanwhile (1 or 2 ticks if the GIL were held). 20000 runs: the seed-0
    # reach-avoid plan has 37 steps since the steering keeps to the state bounds (88 before),
    # and 1500 runs of it could end within 0.1 s; since the engine's speed-up (386162e) 5000
    # runs took 0.086 s in a fresh root, so the flight must be longer for the ticks to count.
    assert elapsed > 0.1 and len(ticks) > 3, (elapsed, len(ticks))


def assert_without_is_bad_input(problem, result, key, tmp_path):
    """The result's plan file without plan[key] is bad input for verify (SpecError naming it)."""
    d = json.loads(result.to_json())
    del d["plan"][key]
    path = tmp_path / ("no_" + key + ".json")
    path.write_text(json.dumps(d))
    with pytest.raises(idprtl.SpecError, match=key):
        idprtl.verify(problem, idprtl.load_plan(str(path)))


def test_closed_loop_plans_carry_the_gain_and_the_estimate_covariances(tmp_path, reach_avoid):
    problem = idprtl.load_spec(os.path.join(SOURCE_DIR, "tests", "data", "specs", "closed_loop_double.yaml"))
    r = idprtl.solve(problem, seed=0)
    assert r.status == "feasible"
    plan = r.plan
    data = json.loads(r.to_json())["plan"]
    H = data["steps"]
    assert plan.estimate_covariances.shape == (H + 1, 2, 2)
    np.testing.assert_array_equal(plan.estimate_covariances, np.array(data["estimate_covariances"]))
    np.testing.assert_array_equal(plan.feedback_gain, np.array(data["feedback_gain"]))
    assert plan.feedback_gain.shape == (1, 2)
    assert np.all(plan.estimate_covariances[0] == 0)  # D[0] = 0
    assert idprtl.verify(problem, plan)[0]
    # A plan made from the inputs gets the same F and D; a plan file without D is bad input.
    again = idprtl.Plan(problem, plan.inputs, plan.loop_start)
    np.testing.assert_allclose(again.estimate_covariances, plan.estimate_covariances, rtol=1e-12, atol=1e-15)
    assert_without_is_bad_input(problem, r, "estimate_covariances", tmp_path)
    # MLO plans carry neither.
    mlo = idprtl.solve(reach_avoid, seed=0).plan
    assert mlo.estimate_covariances is None and mlo.feedback_gain is None


def test_expected_noise_plans_carry_their_certified_covariances(tmp_path):
    # execution.noise: expected (docs/closed_loop.md): the plan carries S~ and D~, S~ + D~ is
    # at least the contract's S + D where the camera is worse off the mean, and a plan file
    # without them is bad input.
    text = open(os.path.join(SOURCE_DIR, "tests", "data", "specs", "closed_loop_2d_camera.yaml")).read()
    text = text.replace("chance: closed_loop}", "chance: closed_loop, noise: expected}")
    spec = tmp_path / "camera_expected.yaml"
    spec.write_text(text)
    problem = idprtl.load_spec(str(spec))
    r = idprtl.solve(problem, seed=0)
    assert r.status == "feasible"
    plan = r.plan
    data = json.loads(r.to_json())["plan"]
    H = data["steps"]
    assert plan.expected_covariances.shape == (H + 1, 4, 4)
    np.testing.assert_array_equal(plan.expected_covariances, np.array(data["expected_covariances"]))
    np.testing.assert_array_equal(plan.expected_estimate_covariances,
                                  np.array(data["expected_estimate_covariances"]))
    certified = plan.expected_covariances + plan.expected_estimate_covariances
    contract = plan.covariances + plan.estimate_covariances
    assert np.max(certified[:, 0, 0] - contract[:, 0, 0]) > 1e-3
    ok, message = idprtl.verify(problem, plan)[:2]
    assert ok and "expected noise" in message
    assert_without_is_bad_input(problem, r, "expected_covariances", tmp_path)


def test_result_shows_the_flown_task_success_when_the_statistical_check_ran():
    # closed_loop with state-dependent noise: the check runs (docs/closed_loop.md); constant
    # noise: it does not, and both fields are None.
    capped = idprtl.load_spec(os.path.join(SOURCE_DIR, "tests/data/specs/certificate_steep_range_wide.yaml"))
    r = idprtl.solve(capped, seed=1)
    assert r.status == "feasible"
    cert = r.statistical_certificate
    assert cert["runs"] == 2000 and cert["seed"] == 1 and cert["relied_pairs"] > 0
    frac, low, high = r.task_success
    one = cert["task_success_one_lap"]
    assert frac == one["fraction"] and (low, high) == tuple(one["ci95"]) and low <= frac <= high
    assert json.loads(r.to_json())["statistical_certificate"]["runs"] == 2000
    assert "flown task success" in repr(r)
    # The flights' time is a stage of its own in the statistics.
    assert 0 < r.statistics["certificate_seconds"] <= r.statistics["total_seconds"]
    constant = idprtl.load_spec(os.path.join(SOURCE_DIR, "tests/data/specs/closed_loop_double.yaml"))
    r2 = idprtl.solve(constant, seed=0)
    assert r2.status == "feasible" and r2.statistical_certificate is None and r2.task_success is None
    assert r2.statistics["certificate_seconds"] == 0


def test_a_tight_deadline_is_met_by_the_horizon_milp_and_its_statistics_say_so():
    # specs/examples/reach_avoid_deadline.yaml with U[0,40]: the untimed layers' plans miss it,
    # the whole-horizon MILP retimes one (docs/time_bounds.md); statistics carries its count.
    with open(spec_path("examples/reach_avoid_deadline.yaml")) as f:
        text = f.read().replace('formula: "!obstacle U[0,200] goal"', 'formula: "!obstacle U[0,40] goal"')
    assert "U[0,40]" in text
    result = idprtl.solve(idprtl.load_spec_string(text), seed=1, time_limit=60)
    assert result.status == "feasible", result.message
    assert result.statistics["stage"] == "horizon_milp"
    assert result.statistics["horizon_milps"] >= 1
    assert result.plan.steps <= 40
