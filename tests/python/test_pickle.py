"""Pickling and JSON (issue 26, item 2): a Problem pickles as its spec text and source name, a
Result and a Plan through their JSON, and the copies are bit-identical; plans from JSON text and
dicts; a Dask task on a real cluster (LocalCluster of worker processes) takes a Problem and
returns a Result."""
import copy
import json
import pickle

import numpy as np
import pytest

import idprtl
from conftest import spec_path

ARRAYS = ("inputs", "means", "covariances", "estimate_covariances", "feedback_gain",
          "expected_covariances", "expected_estimate_covariances")


def same_plan(a, b):
    assert a.to_json() == b.to_json()
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            assert x.dtype == y.dtype == np.float64 and x.shape == y.shape, name
            assert x.tobytes() == y.tobytes(), name  # bit for bit
    assert (a.loop_start, a.steps, list(a.cells), a.discrete_cells, a.discrete_loop, a.spec, a.source) == \
           (b.loop_start, b.steps, list(b.cells), b.discrete_cells, b.discrete_loop, b.spec, b.source)


@pytest.mark.parametrize("name", ["examples/reach_avoid.yaml", "examples/either_or_active.yaml",
                                  "examples/infeasible_by_abstraction.yaml"])
def test_problem_result_and_plan_pickle_bit_identically(name):
    problem = idprtl.load_spec(spec_path(name))
    back = pickle.loads(pickle.dumps(problem))
    assert (back.name, back.source, back.spec_text, back.formula, back.warnings) == \
           (problem.name, problem.source, problem.spec_text, problem.formula, problem.warnings)
    for a in ("A", "B", "C", "initial_mean", "initial_covariance"):
        assert getattr(back, a).tobytes() == getattr(problem, a).tobytes()
    assert copy.deepcopy(problem).spec_text == problem.spec_text

    result = idprtl.solve(problem, seed=1, time_limit=30)
    for protocol in (2, pickle.HIGHEST_PROTOCOL):
        r = pickle.loads(pickle.dumps(result, protocol=protocol))
        assert r.to_json() == result.to_json()
        assert (r.status, r.message, r.proof, r.proof_detail, r.statistics, repr(r), bool(r)) == \
               (result.status, result.message, result.proof, result.proof_detail, result.statistics,
                repr(result), bool(result))
        assert (r.discrete_cells, r.discrete_loop) == (result.discrete_cells, result.discrete_loop)
        assert (r.plan is None) == (result.plan is None)
        if result.plan is not None:
            same_plan(r.plan, result.plan)
            same_plan(pickle.loads(pickle.dumps(result.plan, protocol=protocol)), result.plan)
            # The unpickled pieces work together.
            assert idprtl.verify(back, r.plan) == idprtl.verify(problem, result.plan)
    if result.plan is not None:
        same_plan(copy.copy(result.plan), result.plan)
        same_plan(copy.deepcopy(result.plan), result.plan)


def test_pickled_problem_of_a_string_keeps_its_file_name():
    text = open(spec_path("examples/reach_avoid.yaml")).read()
    problem = idprtl.load_spec_string(text, "mine.yaml")
    back = pickle.loads(pickle.dumps(problem))
    assert back.source == "mine.yaml" and back.spec_text == text


def test_plans_from_json_text_and_dicts(tmp_path):
    problem = idprtl.load_spec(spec_path("examples/either_or.yaml"))
    result = idprtl.solve(problem, seed=3, time_limit=30)
    plan = result.plan
    same = idprtl.load_plan_string(plan.to_json(), "plan")
    same_plan(same, plan)
    d = plan.to_dict()
    assert d == json.loads(result.to_json())
    again = idprtl.Plan.from_dict(d)
    assert again.to_json() == plan.to_json() and again.source == "<dict>"
    # numpy arrays are allowed in the dict.
    d2 = dict(d, plan=dict(d["plan"], inputs=np.array(d["plan"]["inputs"])))
    assert idprtl.Plan.from_dict(d2).inputs.tobytes() == plan.inputs.tobytes()
    # Bad input: SpecError naming <dict> and the key; NaN is rejected before JSON.
    bad = dict(d, plan=dict(d["plan"], steps="many"))
    with pytest.raises(idprtl.SpecError, match=r"^<dict>: plan\.steps"):
        idprtl.Plan.from_dict(bad)
    with pytest.raises(ValueError, match="Plan.from_dict"):
        idprtl.Plan.from_dict(dict(d, plan=dict(d["plan"], inputs=[[float("nan"), 0.0]])))
    with pytest.raises(idprtl.SpecError, match="has no plan"):
        idprtl.load_plan_string(idprtl.solve(idprtl.load_spec(spec_path("examples/infeasible_by_abstraction.yaml")),
                                             time_limit=10).to_json())
    with pytest.raises(idprtl.SpecError, match="^x.json: JSON syntax error"):
        idprtl.load_plan_string("{", "x.json")
    # A plan of your own inputs pickles too.
    mine = idprtl.Plan(problem, plan.inputs[:4], loop_start=2)
    same_plan(pickle.loads(pickle.dumps(mine)), mine)


def test_dask_cluster_solves_a_pickled_problem_and_returns_results():
    # A real cluster: a LocalCluster of 2 worker processes; the Problem and the Results cross
    # process boundaries by pickle.
    from distributed import Client, LocalCluster
    problem = idprtl.load_spec(spec_path("examples/either_or_active.yaml"))
    seeds = [0, 1, 2]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        futures = [client.submit(idprtl.solve, problem, seed=s, time_limit=30, pure=False) for s in seeds]
        results = client.gather(futures)
        pids = set(client.run(lambda: __import__("os").getpid()).values())
    assert len(pids) == 2 and __import__("os").getpid() not in pids
    for s, r in zip(seeds, results):
        assert isinstance(r, idprtl.Result)
        serial = idprtl.solve(problem, seed=s, time_limit=30)
        assert r.status == serial.status == "feasible"
        assert r.plan.inputs.tobytes() == serial.plan.inputs.tobytes()
        assert idprtl.verify(problem, r.plan)[0]
