"""Held-out checks: the API on specs that are not in the repository, written here into a
temporary folder (a 1-D system, a 3-state system with a half-space and state-dependent
noise, a polytope input set), so that nothing was tuned on them."""
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import idprtl  # noqa: E402

LINE = """
name: heldout-line
system:
  states: [x]
  inputs: [u]
  A: [[1]]
  B: [[0.5]]
  C: [[1]]
  disturbance: [[0.0004]]
  noise: [[0.01]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-5], upper: [5]}
initial: {mean: [-3], covariance: [[0.01]]}
eps: 0.1
predicates:
  right: {h: [-1], a: -2.0}
  band: {box: {x: [1.0, 1.6]}}
formula: "F right & F G band"
"""

ROOM = """
name: heldout-room
system:
  states: [px, py, heading]
  inputs: [ux, uy, w]
  A: [[1, 0, 0], [0, 1, 0], [0, 0, 0.9]]
  B: [[0.2, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]
  C: [[1, 0, 0], [0, 1, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.001]}
  noise: {diagonal: ["min(0.2, 0.0009 + (py - 3)^2 / 20)", "min(0.2, 0.0009 + (py - 3)^2 / 20)"]}
  input_bounds: {H: [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [1, 1, 0]],
                 c: [1, 1, 1, 1, 1, 1, 1.5]}
  state_bounds: {lower: [0, 0, -2], upper: [6, 6, 2]}
initial: {mean: [0.5, 0.5, 0], covariance: {diagonal: [0.01, 0.01, 0.01]}}
predicates:
  wall: {box: {px: [2.5, 3.5], py: [0, 2]}}
  lowside: {h: [0, 1, 0], a: 5.5}
  dock: {box: {px: [4.8, 5.4], py: [4.6, 5.2]}}
formula: "G (!wall & lowside) & F G dock"
"""


@pytest.fixture(params=[("line.yaml", LINE), ("room.yaml", ROOM)], ids=["line", "room"])
def heldout(request, tmp_path):
    name, text = request.param
    path = tmp_path / name
    path.write_text(text)
    return str(path), text


def test_heldout_spec_end_to_end(heldout, tmp_path):
    path, text = heldout
    problem = idprtl.load_spec(path)
    assert problem.source == path and idprtl.load_spec_string(text, path).formula == problem.formula
    result = idprtl.solve(problem, seed=0, time_limit=30)
    assert result.status == "feasible", result.message
    plan = result.plan
    H = plan.steps
    assert plan.inputs.shape == (H, problem.m) and plan.means.shape == (H + 1, problem.n)
    assert plan.covariances.shape == (H + 1, problem.n, problem.n)
    assert isinstance(plan.loop_start, int)  # F G needs a loop
    assert idprtl.verify(problem, plan) == (True, idprtl.verify(problem, plan)[1])
    np.testing.assert_allclose(plan.means[0], problem.initial_mean)
    # Round trip through the plan file.
    out = tmp_path / "plan.json"
    out.write_text(result.to_json())
    back = idprtl.load_plan(str(out))
    assert np.array_equal(back.inputs, plan.inputs) and np.array_equal(back.covariances, plan.covariances)
    assert json.loads(result.to_json())["plan"]["loop_start"] == plan.loop_start
    # Reproducible: the same seed, the same plan.
    assert np.array_equal(idprtl.solve(problem, seed=0, time_limit=30).plan.inputs, plan.inputs)
    report = idprtl.simulate(problem, back, runs=100, seed=3, threads=1)
    again = idprtl.simulate(problem, back, runs=100, seed=3, threads=2)
    for r in (report, again):
        r.pop("wall_seconds"), r.pop("threads")
    assert report == again and report["nominal"]["valid"]
    fig, ax = plt.subplots()
    idprtl.plot(problem, plan, ax=ax)
    fig.canvas.draw()
    (path_lines,) = [a for a in ax.get_children() if a.get_gid() == "mean_path"]
    assert len(path_lines.get_segments()) == H
    plt.close(fig)


def test_heldout_bad_spec(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text(LINE.replace("B: [[0.5]]", "B: [[0.5, 1]]"))
    with pytest.raises(idprtl.SpecError) as info:
        idprtl.load_spec(str(path))
    assert str(info.value).startswith(str(path) + ": system.B: ") and "\n" not in str(info.value)
