"""Result._repr_html_ and Plan._repr_html_ (Jupyter's rich display): the figures and the inline
plot (a PNG data URI drawn by idprtl.plot)."""
import base64
import html
import pickle
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import idprtl  # noqa: E402
from conftest import spec_path  # noqa: E402


def images(text):
    return [base64.b64decode(m) for m in re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)]


def row(text, key):
    m = re.search(r"<th[^>]*>%s</th><td[^>]*>(.*?)</td>" % re.escape(key), text)
    return None if m is None else html.unescape(m.group(1))


def test_feasible_result_shows_status_figures_and_a_plot(either_or):
    result = idprtl.solve(either_or, seed=0)
    plan = result.plan
    text = result._repr_html_()
    assert "feasible" in text and "idprtl.Result" in text
    assert row(text, "message") == result.message
    assert row(text, "steps") == str(plan.steps)
    assert row(text, "loop") == ("from step %d" % plan.loop_start if plan.loop_start is not None else "no loop")
    assert row(text, "iterations") == str(result.statistics["iterations"])
    assert row(text, "bound") == str(result.statistics["bound"])
    assert row(text, "time") == "%.3g s" % result.statistics["total_seconds"]
    assert row(text, "proof") is None  # only for infeasible
    (png,) = images(text)
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 2000
    assert plt.get_fignums() == []  # no pyplot figure left open (it would be shown twice)


def test_plan_html_has_figures_and_plot_only_with_its_problem(either_or, tmp_path):
    plan = idprtl.solve(either_or, seed=0).plan
    assert plan.problem is either_or
    text = plan._repr_html_()
    assert row(text, "steps") == str(plan.steps)
    assert row(text, "inputs") == "%d x %d" % plan.inputs.shape
    assert row(text, "spec") == either_or.name
    assert len(images(text)) == 1
    # A plan read from a file has no problem: figures, no plot, and a hint.
    path = tmp_path / "plan.json"
    path.write_text(plan.to_json())
    loaded = idprtl.load_plan(path)
    assert loaded.problem is None
    text = loaded._repr_html_()
    assert row(text, "steps") == str(plan.steps) and images(text) == []
    assert "idprtl.plot(problem, plan)" in text
    # A plan of one's own inputs knows its problem; a pickled plan keeps it.
    own = idprtl.Plan(either_or, plan.inputs, plan.loop_start)
    assert own.problem is either_or and len(images(own._repr_html_())) == 1
    copy = pickle.loads(pickle.dumps(plan))
    assert copy.problem is not None and copy.problem.spec_text == either_or.spec_text
    assert copy.to_json() == plan.to_json()
    assert len(images(copy._repr_html_())) == 1


def test_pickled_result_keeps_the_problem_for_its_plot(either_or):
    result = idprtl.solve(either_or, seed=1)
    copy = pickle.loads(pickle.dumps(result))
    assert copy.plan.problem.name == either_or.name
    assert copy.to_json() == result.to_json()
    assert len(images(copy._repr_html_())) == 1


def test_infeasible_result_shows_the_proof():
    problem = idprtl.load_spec(spec_path("examples/infeasible_by_abstraction.yaml"))
    result = idprtl.solve(problem, seed=0)
    assert result.status == "infeasible" and result.proof
    text = result._repr_html_()
    assert "infeasible" in text
    assert row(text, "proof").startswith(result.proof)
    assert row(text, "steps") is None and images(text) == []


def test_two_views_in_one_image():
    problem = idprtl.load_spec(spec_path("quadrotor_inspection.yaml"))
    result = idprtl.solve(problem, seed=0, time_limit=30)
    assert result.status == "feasible"
    (png,) = images(result.plan._repr_html_())
    # The PNG's width (IHDR) is that of two views side by side at 72 dpi: 2 x 4.6 in.
    width = int.from_bytes(png[16:20], "big")
    assert width == round(2 * 4.6 * 72)
