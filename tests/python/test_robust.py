"""No argument crashes the interpreter (issue 26, item 1): every public function, given None, a
wrong type, a wrong shape, NaN or a huge value for any parameter, raises TypeError, ValueError
or idprtl.SpecError naming the function and the parameter, never crashes and never returns
garbage. Paths may be os.PathLike; a plan made for another spec is a SpecError saying so."""
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import idprtl
from conftest import spec_path

BAD = {
    "None": None, "True": True, "str": "x", "bytes": b"x", "float": 1.5, "negative": -1,
    "zero": 0, "huge_int": 2 ** 70, "nan": float("nan"), "inf": float("inf"),
    "neg_inf": float("-inf"), "list": [], "dict": {}, "object": object(),
    "array": np.zeros((2, 3)), "np_nan": np.float64("nan"), "huge_float": 1e308,
}


@pytest.fixture(scope="module")
def ra():
    problem = idprtl.load_spec(spec_path("examples/reach_avoid.yaml"))
    result = idprtl.solve(problem, seed=0, time_limit=30)
    assert result.status == "feasible"
    return problem, result.plan


def calls(problem, plan):
    """(function name, call(**overrides), the valid arguments by name)."""
    return [
        ("solve", lambda **k: idprtl.solve(**k),
         dict(problem=problem, seed=0, time_limit=5.0, max_bound=None, samples=None)),
        ("verify", lambda **k: idprtl.verify(**k), dict(problem=problem, plan=plan)),
        ("simulate", lambda **k: idprtl.simulate(**k),
         dict(problem=problem, plan=plan, runs=20, seed=0, threads=None, laps=None, feedback=True)),
        ("load_spec", lambda **k: idprtl.load_spec(**k), dict(path=spec_path("examples/reach_avoid.yaml"))),
        ("load_spec_string", lambda **k: idprtl.load_spec_string(**k),
         dict(text=problem.spec_text, file_name="x.yaml")),
        ("load_plan_string", lambda **k: idprtl.load_plan_string(**k), dict(text=plan.to_json(), file_name="p.json")),
        ("Plan", lambda **k: idprtl.Plan(**k), dict(problem=problem, inputs=plan.inputs, loop_start=plan.loop_start)),
        ("Plan.from_dict", lambda **k: idprtl.Plan.from_dict(**k), dict(d=plan.to_dict())),
        ("plot", lambda **k: idprtl.plot(**k), dict(problem=problem, plan=plan, ellipse_every=4, legend=True, title=None)),
    ]


# Values that are valid for a parameter (None: the spec's / the default).
VALID = {("solve", "seed", "None"), ("solve", "time_limit", "None"), ("solve", "max_bound", "None"),
         ("solve", "samples", "None"), ("solve", "seed", "zero"), ("solve", "time_limit", "float"),
         ("simulate", "threads", "None"), ("simulate", "laps", "None"), ("simulate", "seed", "zero"),
         ("simulate", "feedback", "True"), ("simulate", "feedback", "zero"), ("Plan", "loop_start", "None"),
         ("Plan", "loop_start", "zero"), ("plot", "title", "str"), ("plot", "title", "None"),
         ("plot", "legend", "True"), ("plot", "legend", "zero"), ("plot", "plan", "None"),
         ("plot", "ellipse_every", "zero"), ("Plan", "inputs", "list"),
         ("load_spec_string", "file_name", "str"), ("load_plan_string", "file_name", "str")}


def test_every_public_function_rejects_every_bad_argument_with_its_name(ra, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    problem, plan = ra
    tried = 0
    for func, call, valid in calls(problem, plan):
        for param in valid:
            for label, value in BAD.items():
                args = dict(valid, **{param: value})
                tried += 1
                where = "%s(%s=%s)" % (func, param, label)
                if (func, param, label) in VALID:
                    out = call(**args)
                    assert out is not None or func == "plot", where
                    plt.close("all")
                    continue
                try:
                    out = call(**args)
                except (TypeError, ValueError) as e:
                    error = e
                else:
                    plt.close("all")
                    raise AssertionError("%s returned %r" % (where, out))
                message = str(error)
                assert func.split(".")[0] in message or isinstance(error, idprtl.SpecError), where + ": " + message
                if not isinstance(error, idprtl.SpecError):
                    assert param in message, where + ": " + message
    plt.close("all")
    assert tried == 28 * len(BAD)  # 28 parameters of 9 functions


def test_load_functions_reject_bad_paths_and_texts(tmp_path):
    for func in (idprtl.load_spec, idprtl.load_plan):
        for value in (None, 3, 1.5, [], object()):
            with pytest.raises(TypeError, match="path"):
                func(value)
        with pytest.raises(ValueError, match="NUL"):
            func("a\0b")
        with pytest.raises(idprtl.SpecError, match="cannot open file"):
            func(tmp_path / "missing")
    # Huge, deep or binary texts: SpecError, no crash.
    for text in ("a: " + "1" * 10 ** 6, "[" * 100000, "x: {" * 5000, "\x00\x01\x02", "name: [1, 2"):
        with pytest.raises(ValueError):
            idprtl.load_spec_string(text)
        with pytest.raises(ValueError):
            idprtl.load_plan_string(text)


def test_paths_may_be_pathlike(tmp_path, ra):
    problem, plan = ra
    p = idprtl.load_spec(pathlib.Path(spec_path("examples/reach_avoid.yaml")))
    assert p.name == problem.name
    assert idprtl.load_spec(os.fsencode(spec_path("examples/reach_avoid.yaml"))).name == problem.name
    (tmp_path / "plan.json").write_text(plan.to_json())
    back = idprtl.load_plan(tmp_path / "plan.json")
    assert np.array_equal(back.inputs, plan.inputs)
    assert back.source == str(tmp_path / "plan.json")


def test_wrong_shapes_nan_and_huge_inputs_of_a_plan(ra):
    problem, plan = ra
    m = problem.m
    for inputs, what in ((np.zeros((5, m + 1)), "columns"), (np.zeros((5, m, 2)), "2-D"), (np.zeros(5), "2-D"),
                         (np.full((5, m), np.nan), "not finite"), (np.full((5, m), np.inf), "not finite"),
                         (np.full((50, m), 1.7e308), "overflow"), ([[1, "a"]], "inputs"),
                         (np.array([["a", "b"]]), "inputs")):
        with pytest.raises((TypeError, ValueError), match=what):
            idprtl.Plan(problem, inputs)
    with pytest.raises(ValueError, match="loop_start"):
        idprtl.Plan(problem, np.zeros((5, m)), loop_start=5)
    # An empty plan and a list of lists are fine.
    assert idprtl.Plan(problem, [[0.0] * m] * 3).steps == 3
    assert idprtl.Plan(problem, np.zeros((0, m))).steps == 0


def test_a_plan_made_for_another_spec_is_rejected_saying_so(ra):
    import matplotlib
    matplotlib.use("Agg")
    problem, plan = ra
    other = idprtl.load_spec(spec_path("examples/either_or.yaml"))
    assert (other.n, other.m) == (problem.n, problem.m)  # sizes fit: only the name tells
    for call in (lambda: idprtl.verify(other, plan), lambda: idprtl.simulate(other, plan, runs=10),
                 lambda: idprtl.plot(other, plan)):
        with pytest.raises(idprtl.SpecError, match="the plan was made for spec 'reach-avoid', not for 'either-or'") as e:
            call()
        assert e.value.key == "spec"
    # The same inputs as a plan of the other spec are fine.
    assert isinstance(idprtl.verify(other, idprtl.Plan(other, plan.inputs))[0], bool)


CRASHERS = """
import numpy as np, idprtl
from idprtl import _idprtl
p = idprtl.load_spec(%r)
plan = idprtl.solve(p, time_limit=30).plan
calls = [lambda: idprtl.solve(None), lambda: idprtl.verify(None, plan), lambda: idprtl.simulate(None, plan),
         lambda: idprtl.Plan(None, np.zeros((5, 2))), lambda: idprtl.verify(p, None),
         lambda: idprtl.simulate(p, None), lambda: idprtl.plot(None, plan),
         lambda: _idprtl.solve(None), lambda: _idprtl.verify(None, plan), lambda: _idprtl.verify(p, None),
         lambda: _idprtl.simulate(None, plan), lambda: _idprtl.simulate(p, None),
         lambda: _idprtl.Plan(None, np.zeros((5, 2))), lambda: _idprtl.check_plan(None, None),
         lambda: _idprtl.Plan(p, None)]
for c in calls:
    try:
        c()
        print("returned")
    except TypeError as e:
        print("TypeError")
"""


def test_the_calls_that_crashed_raise_type_error_in_a_fresh_interpreter():
    # In a subprocess: a crash would be exit 139 there, not a dead test run.
    r = subprocess.run([sys.executable, "-c", CRASHERS % spec_path("examples/reach_avoid.yaml")],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["TypeError"] * 15, r.stdout + r.stderr
