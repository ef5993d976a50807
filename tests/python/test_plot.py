"""idprtl.plot on an Agg canvas: it draws the regions, the path, ellipses, start and loop."""
import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import idprtl  # noqa: E402
import sys  # noqa: E402

plot_module = sys.modules["idprtl.plot"]  # (idprtl.plot is the function)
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
    # Regions: a fill and an outline per predicate (four boxes, all in the formula).
    assert len(by_gid(ax, "region")) == len(by_gid(ax, "region_outline")) == len(either_or.predicates)
    assert not by_gid(ax, "unused_region")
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


def legend_labels(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_regions_are_outlined_above_the_ellipses_and_the_legend_shows_the_cells():
    problem = idprtl.load_spec(spec_path("examples/either_or_active.yaml"))
    plan = idprtl.solve(problem, seed=0, time_limit=30).plan
    fig, ax = plt.subplots()
    idprtl.plot(problem, plan, ax=ax)
    ellipses = by_gid(ax, "ellipse")
    fills, outlines = by_gid(ax, "region"), by_gid(ax, "region_outline")
    assert ellipses and len(fills) == len(outlines) == len(problem.predicates)
    # Drawn in zorder: fills under the ellipses, outlines above them, the path above all.
    top_ellipse = max(e.get_zorder() for e in ellipses)
    assert max(f.get_zorder() for f in fills) < min(e.get_zorder() for e in ellipses)
    assert min(o.get_zorder() for o in outlines) > top_ellipse
    assert by_gid(ax, "mean_path")[0].get_zorder() > max(o.get_zorder() for o in outlines)
    # The legend: every region and one entry per cell the path visits, in its colour.
    labels = legend_labels(ax)
    assert labels[:len(problem.predicates)] == [p["name"] for p in problem.predicates]
    visited = list(dict.fromkeys(plan.cells[:-1]))
    cell_labels = labels[len(problem.predicates):]
    assert cell_labels == [plot_module._cell_label(plan, c) for c in visited]
    assert cell_labels[0].startswith("cell %d: " % visited[0])
    handles = ax.get_legend().legend_handles if hasattr(ax.get_legend(), "legend_handles") \
        else ax.get_legend().legendHandles
    colours = [matplotlib.colors.to_hex(h.get_color()) for h in handles[len(problem.predicates):]]
    assert colours == [plot_module.CELL_COLOURS[c % len(plot_module.CELL_COLOURS)] for c in visited]
    path_colours = {matplotlib.colors.to_hex(c) for c in by_gid(ax, "mean_path")[0].get_colors()}
    assert set(colours) == path_colours
    assert ax.get_title() == problem.name
    plt.close(fig)


def label_boxes(ax):
    fig = ax.figure
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    return {t.get_gid(): t.get_window_extent(r) for t in ax.texts}


def test_start_and_loop_labels_do_not_collide(reach_avoid, either_or):
    plan = idprtl.solve(reach_avoid, seed=0).plan
    # Loops that start at or near the start: one label when they coincide, else two apart.
    for loop in (0, 1, 2, 3):
        own = idprtl.Plan(reach_avoid, plan.inputs[:6] * 0.0, loop)  # stays at the start
        fig, ax = plt.subplots(figsize=(4, 4))
        idprtl.plot(reach_avoid, own, ax=ax)
        boxes = label_boxes(ax)
        if loop == 0:
            assert [t.get_text() for t in ax.texts] == ["start, loop"]
        else:
            assert sorted(t.get_text() for t in ax.texts) == ["loop", "start"]
            assert not boxes["start_label"].overlaps(boxes["loop_label"])
        plt.close(fig)
    # A solved plan with a loop: labels apart as well.
    plan = idprtl.solve(either_or, seed=0).plan
    assert plan.loop_start is not None
    fig, ax = plt.subplots()
    idprtl.plot(either_or, plan, ax=ax)
    boxes = label_boxes(ax)
    assert not boxes["start_label"].overlaps(boxes["loop_label"])
    plt.close(fig)


def test_both_views_get_a_legend_and_a_title_and_unused_predicates_are_faint():
    quad = idprtl.load_spec(spec_path("quadrotor_inspection_both.yaml"))
    plan = idprtl.load_plan(spec_path("plans/quadrotor_inspection_both.json"))
    axes = idprtl.plot(quad, plan)
    assert len(axes) == 2
    assert [a.get_title() for a in axes] == ["%s: px-py" % quad.name, "%s: px-pz" % quad.name]
    used = plot_module.used_predicates(quad)
    assert "pline" not in used and {"line", "pole1", "pole2", "home"} <= used
    for a in axes:
        assert a.get_legend() is not None
        labels = legend_labels(a)
        assert labels[-1] == "mean path"  # this plan file has no cells: one colour
        faint = by_gid(a, "unused_region")
        for f in faint:
            assert f.get_alpha() < 0.1
        assert all(f.get_label().endswith("(unused)") for f in faint)
        assert all(r.get_alpha() > 0.3 for r in by_gid(a, "region"))
    assert len(plan.cells) == 0
    # The top view draws pline (it is a box over px, py), faint and named unused.
    assert "pline (unused)" in legend_labels(axes[0])
    # A given title names the views as well; legend=False leaves both out.
    axes = idprtl.plot(quad, plan, title="T", legend=False)
    assert [a.get_title() for a in axes] == ["T: px-py", "T: px-pz"]
    assert all(a.get_legend() is None for a in axes)
    plt.close("all")


def test_label_placement_keeps_start_and_loop_apart_wherever_the_loop_is():
    # The loop start at every distance and direction from the start within a few label
    # heights (the old fixed offsets, start above-right and loop below-right, put the loop's
    # label onto the start's when the loop was ~18 points above the start).
    fig, ax = plt.subplots(figsize=(4, 4))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    checked = 0
    for dx in np.linspace(-1.0, 1.0, 9):
        for dy in np.linspace(-1.0, 1.0, 21):
            for t in list(ax.texts):
                t.remove()
            plot_module._place_labels(ax, [("start", 5.0, 5.0, "start_label"),
                                           ("loop", 5.0 + dx, 5.0 + dy, "loop_label")])
            a, b = (t.get_window_extent(r) for t in ax.texts)
            assert not a.overlaps(b), (dx, dy)
            checked += 1
    assert checked == 9 * 21
    plt.close(fig)
