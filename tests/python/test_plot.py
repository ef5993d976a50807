"""idprtl.plot on an Agg canvas: it draws the regions, the path, ellipses, start and loop."""
import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import idprtl  # noqa: E402
from conftest import spec_path  # noqa: E402


def by_gid(ax, gid):
    return [a for a in ax.get_children() if a.get_gid() == gid]


def test_plot_draws_the_path_onto_an_agg_canvas(either_or):
    plan = idprtl.solve(either_or, seed=0).plan
    fig, ax = plt.subplots()
    assert idprtl.plot(either_or, plan, ax=ax) is ax
    fig.canvas.draw()  # renders without error
    (path,) = by_gid(ax, "mean_path")
    segments = path.get_segments()
    assert len(segments) == plan.steps  # one segment per step
    np.testing.assert_allclose(segments[0][0], plan.means[0, :2])
    np.testing.assert_allclose(segments[-1][1], plan.means[-1, :2])
    # The path's extents are those of the means.
    points = np.concatenate(segments)
    np.testing.assert_allclose(points.min(axis=0), plan.means[:, :2].min(axis=0))
    np.testing.assert_allclose(points.max(axis=0), plan.means[:, :2].max(axis=0))
    # Coloured by cell: as many colours as cells the path visits.
    assert len({tuple(c) for c in path.get_colors()}) == len(set(plan.cells[:-1]))
    # Ellipses every 4 steps plus start, loop start and end (a filled and an outlined one each).
    marks = {k for k in range(plan.steps + 1) if k % 4 == 0 or k in (0, plan.steps, plan.loop_start)}
    assert len(by_gid(ax, "ellipse")) == 2 * len(marks)
    assert len(by_gid(ax, "start")) == 1 and len(by_gid(ax, "loop")) == 1
    # Regions: one patch per predicate (three boxes).
    assert len([p for p in ax.patches if p.get_gid() != "ellipse"]) == len(either_or.predicates)
    assert ax.get_xlim() == (0.0, 10.0)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    assert buf.getvalue()[:4] == b"\x89PNG"
    plt.close(fig)


def test_plot_views_and_errors():
    quad = idprtl.load_spec(spec_path("quadrotor_inspection_both.yaml"))
    plan = idprtl.load_plan(spec_path("plans/quadrotor_inspection_both.json"))
    axes = idprtl.plot(quad, plan)  # top and side views, as `idprtl plot`
    assert len(axes) == 2 and axes[1].get_ylabel() == "pz"
    ax = idprtl.plot(quad, plan, dims=("py", "pz"))
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("py", "pz")
    assert len(by_gid(ax, "mean_path")[0].get_segments()) == plan.steps
    ax = idprtl.plot(quad, None, dims="px,py")  # regions only
    assert not by_gid(ax, "mean_path") and ax.patches
    with pytest.raises(ValueError, match="unknown state 'qq'"):
        idprtl.plot(quad, plan, dims="px,qq")
    plt.close("all")


def test_the_worked_example_of_the_docs_runs(tmp_path):
    import os
    import subprocess
    import sys
    from conftest import SOURCE_DIR
    p = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "docs", "python_example.py"), str(tmp_path)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "verify: True" in p.stdout
    assert (tmp_path / "either_or_active.png").read_bytes()[:4] == b"\x89PNG"
    assert idprtl.load_plan(str(tmp_path / "plan.json")).steps > 0


def test_a_plan_file_without_beliefs_is_plotted_from_its_inputs(tmp_path, reach_avoid):
    import json
    result = idprtl.solve(reach_avoid, seed=0)
    data = json.loads(result.to_json())
    del data["plan"]["means"], data["plan"]["covariances"]  # optional in the contract
    (tmp_path / "p.json").write_text(json.dumps(data))
    plan = idprtl.load_plan(str(tmp_path / "p.json"))
    assert plan.means is None and plan.covariances is None
    ax = idprtl.plot(reach_avoid, plan)
    points = np.concatenate(by_gid(ax, "mean_path")[0].get_segments())
    np.testing.assert_allclose(points.max(axis=0), result.plan.means[:, :2].max(axis=0))
    plt.close("all")
