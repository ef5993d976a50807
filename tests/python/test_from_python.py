"""Problems from Python (issue 26, item 3): Problem.from_dict with numpy arrays, checked by the
C++ loader with `<dict>: KEY: REASON` messages; to_yaml loads back to an equal problem; the
formula builder renders to the spec's syntax."""
import math
import pickle

import numpy as np
import pytest

import idprtl
from idprtl.formula import FALSE, TRUE, F, G, R, U, ap, box, halfspace
from conftest import spec_path
from test_api import without_seconds


def reach_avoid_dict():
    """specs/examples/reach_avoid.yaml, written with numpy and the builder."""
    obstacle = box(px=(3, 5), py=(4, 6))
    goal = box(px=(7, 8), py=(8, 9))
    return {
        "name": "reach-avoid",
        "system": {
            "states": ["px", "py", "vx", "vy"], "inputs": ["ax", "ay"], "dt": 0.25,
            "A": np.array([[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]),
            "B": np.array([[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]),
            "C": np.eye(4)[:2],
            "disturbance": {"diagonal": np.array([0.0001, 0.0001, 0.0004, 0.0004])},
            "noise": {"diagonal": [0.01, 0.01]},
            "input_bounds": {"lower": -np.ones(2), "upper": np.ones(2)},
            "state_bounds": {"lower": [0, 0, -1.5, -1.5], "upper": [10, 10, 1.5, 1.5]},
        },
        "initial": {"mean": np.array([1.0, 2.0, 0, 0]), "covariance": np.diag([0.01, 0.01, 0.0001, 0.0001])},
        "eps": np.float64(0.05),
        "predicates": {"obstacle": obstacle, "goal": goal},
        "formula": U(~obstacle, goal),
        "solver": {"time_limit": 30},
    }


def same_problem(a, b):
    assert (a.name, a.n, a.m, a.p, a.formula, a.state_names, a.input_names, a.eps, a.dt) == \
           (b.name, b.n, b.m, b.p, b.formula, b.state_names, b.input_names, b.eps, b.dt)
    for k in ("A", "B", "C", "initial_mean", "initial_covariance"):
        assert getattr(a, k).tobytes() == getattr(b, k).tobytes(), k
    for x, y in zip(a.state_bounds, b.state_bounds):
        assert x.tobytes() == y.tobytes()
    assert len(a.predicates) == len(b.predicates)
    for p, q in zip(a.predicates, b.predicates):
        assert (p["name"], p["kind"], p["eps"]) == (q["name"], q["kind"], q["eps"])
        for s, t in zip(p["atoms"], q["atoms"]):
            assert (s["name"], s["a"], s["eps"], s["h"].tobytes()) == (t["name"], t["a"], t["eps"], t["h"].tobytes())


def test_a_problem_from_numpy_equals_the_yaml_file_and_solves_the_same():
    built = idprtl.Problem.from_dict(reach_avoid_dict())
    assert built.source == "<dict>"
    from_file = idprtl.load_spec(spec_path("examples/reach_avoid.yaml"))
    same_problem(built, from_file)
    for seed in (0, 2):
        assert without_seconds(idprtl.solve(built, seed=seed, time_limit=None).to_json()) == \
               without_seconds(idprtl.solve(from_file, seed=seed, time_limit=None).to_json())
    # to_yaml loads back to an equal problem; so does a pickle.
    again = idprtl.load_spec_string(built.to_yaml(), "again.yaml")
    same_problem(again, built)
    same_problem(pickle.loads(pickle.dumps(built)), built)
    # A file's text is its own YAML.
    same_problem(idprtl.load_spec_string(from_file.to_yaml()), from_file)


def test_exact_numbers_and_infinite_box_sides_survive_the_text():
    d = reach_avoid_dict()
    d["system"]["disturbance"] = {"diagonal": np.array([1e-4 / 3, 0.1 + 0.2, 4e-4, 4e-4 * math.pi])}
    d["predicates"]["right"] = box(px=(9.5, math.inf))
    d["formula"] = U(~d["predicates"]["obstacle"], d["predicates"]["goal"]) & G(~ap("right"))
    p = idprtl.Problem.from_dict(d)
    q = idprtl.load_spec_string(p.to_yaml())
    same_problem(p, q)
    assert p.formula == "!obstacle U goal & G !right.px.lo"
    upper = [pr for pr in p.predicates if pr["name"] == "right"][0]["upper"]
    assert upper[0] == math.inf


@pytest.mark.parametrize("change,message", [
    (lambda d: d["system"].__setitem__("A", np.zeros((3, 3))), r"^<dict>: system.states: expected 3 names"),
    (lambda d: d["system"].__setitem__("A", np.full((4, 4), np.nan)), r"^<dict>: system.A\[0\]\[0\]: expected a finite number"),
    (lambda d: d["system"].__setitem__("B", np.zeros((4, 3))), r"^<dict>: system"),
    (lambda d: d.pop("name"), r"^<dict>: name: "),
    (lambda d: d.__setitem__("eps", 0.7), r"^<dict>: eps: "),
    (lambda d: d.__setitem__("formula", "F nowhere"), r"^<dict>: formula: unknown predicate 'nowhere'"),
    (lambda d: d.__setitem__("formula", F(ap("nowhere"))), r"^<dict>: formula: unknown predicate 'nowhere'"),
    (lambda d: d["initial"].__setitem__("covariance", -np.eye(4)), r"^<dict>: initial.covariance"),
])
def test_bad_dicts_get_the_loaders_messages(change, message):
    d = reach_avoid_dict()
    change(d)
    with pytest.raises(idprtl.SpecError, match=message):
        idprtl.Problem.from_dict(d)


def test_bad_arguments_of_from_dict_and_the_builder():
    with pytest.raises(TypeError, match="Problem.from_dict: d must be a dict"):
        idprtl.Problem.from_dict(None)
    d = reach_avoid_dict()
    d["system"]["A"] = object()
    with pytest.raises(TypeError, match=r"Problem.from_dict: d: system.A: a object cannot be written"):
        idprtl.Problem.from_dict(d)
    d = reach_avoid_dict()
    d["system"][3] = 1
    with pytest.raises(TypeError, match="keys must be str"):
        idprtl.Problem.from_dict(d)
    with pytest.raises(ValueError, match="not a predicate name"):
        ap("F")
    with pytest.raises(ValueError, match="not a predicate name"):
        box(name="a b", px=(0, 1))
    with pytest.raises(ValueError, match="at least one state"):
        box()
    with pytest.raises(TypeError, match="px must be a pair"):
        box(px=3)
    with pytest.raises(ValueError, match="must be a number"):
        box(px=(math.nan, 1))
    with pytest.raises(ValueError, match="finite"):
        halfspace([1, 0], math.inf)
    with pytest.raises(TypeError, match="sequence of numbers"):
        halfspace(3, 1)
    with pytest.raises(TypeError, match="no truth value"):
        bool(ap("a") & ap("b"))
    with pytest.raises(TypeError, match="expected a formula"):
        ap("a") & 3
    with pytest.raises(ValueError, match="unnamed predicate"):
        str(F(box(px=(0, 1))))


def test_the_builder_renders_the_spec_syntax():
    a, b, c = ap("a"), ap("b"), box(px=(0, 1), name="c")
    assert str(a & b | ~c) == "((a & b) | !c)"
    assert str(F(G(a))) == "F(G(a))"
    assert str(U(a, b)) == "(a U b)"
    assert str(R(a, b)) == "(a R b)"
    assert str(G(a >> b)) == "G((a -> b))"
    assert str(a & True) == "(a & true)" and str(FALSE | "b") == "(false | b)" and str(TRUE) == "true"
    assert halfspace(np.array([1.0, -2.0]), 3, eps=0.1).spec == {"h": [1.0, -2.0], "a": 3.0, "eps": 0.1}
    # Rendered formulas are parsed by the C++ parser: the same NNF as the text.
    d = reach_avoid_dict()
    obstacle, goal = d["predicates"]["obstacle"], d["predicates"]["goal"]
    for built, text in ((G(~obstacle) & F(goal), "G !obstacle & F goal"),
                        (R(obstacle, ~goal) | G(goal >> F(obstacle)), "(obstacle R !goal) | G (goal -> F obstacle)"),
                        (~(F(goal) | obstacle), "!(F goal | obstacle)")):
        d["formula"] = built
        e = dict(d, formula=text)
        assert idprtl.Problem.from_dict(d).formula == idprtl.Problem.from_dict(e).formula
