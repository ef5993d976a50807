"""docs/tutorial.ipynb executed headless (python3-nbclient, the python3 kernel of
python3-ipykernel), as ctest PythonNotebook: every cell runs without error, and the outputs
show what the notebook's text says (a feasible, verified plan, its rich display with an inline
plot, the plot, the closed-loop report, a sweep of 4 seeds as a DataFrame)."""
import os
import re
import time

import pytest

from conftest import SOURCE_DIR

nbformat = pytest.importorskip("nbformat", reason="python3-nbformat (scripts/install-deps.sh)")
nbclient = pytest.importorskip("nbclient", reason="python3-nbclient (scripts/install-deps.sh)")

NOTEBOOK = os.path.join(SOURCE_DIR, "docs", "tutorial.ipynb")


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")  # ipykernel's debugger note
    # The kernel runs in a folder of its own: PYTHONPATH=build/python (relative, by hand) must
    # still find the package.
    paths = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    os.environ["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in paths)
    # The kernel inherits this environment (PYTHONPATH=build/python under ctest).
    client = nbclient.NotebookClient(nb, timeout=180, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path_factory.mktemp("nb"))}})
    start = time.monotonic()
    client.execute()
    seconds = time.monotonic() - start
    print("tutorial.ipynb executed in %.1f s" % seconds)
    return nb, seconds


def cell(nb, tag):
    (c,) = [c for c in nb.cells if tag in c.metadata.get("tags", [])]
    return c


def text_of(c):
    out = []
    for o in c.outputs:
        if o.output_type == "stream":
            out.append(o.text)
        elif "data" in o and "text/plain" in o.data:
            out.append(o.data["text/plain"])
    return "".join(out)


def test_every_cell_runs_and_none_is_stale(executed):
    nb, seconds = executed
    assert nb.metadata["kernelspec"]["name"] == "python3"
    for c in nb.cells:
        if c.cell_type == "code":
            assert not [o for o in c.outputs if o.output_type == "error"], c.source
    # The notebook is committed without outputs: what it shows comes from running it.
    on_disk = nbformat.read(NOTEBOOK, as_version=4)
    assert all(not c.get("outputs") for c in on_disk.cells if c.cell_type == "code")
    assert seconds < 120  # a quick tutorial (typically ~15 s here)


def test_the_outputs_say_what_the_text_says(executed):
    nb, _ = executed
    assert re.match(r"idprtl \d+\.\d+", text_of(cell(nb, "import")))
    assert "<idprtl.Problem 'first-task': 4 states, 2 inputs," in text_of(cell(nb, "problem"))
    yaml = text_of(cell(nb, "yaml"))
    assert 'formula: "(G(!obstacle) & F(goal))"' in yaml and "  obstacle:\n    box: {px: [3.0, 5.0]" in yaml
    # The Result's rich display: status, figures and the inline plot.
    (solve_out,) = [o for o in cell(nb, "solve").outputs if o.output_type == "execute_result"]
    page = solve_out.data["text/html"]
    assert "idprtl.Result" in page and ">feasible<" in page
    assert "data:image/png;base64," in page
    inspect = text_of(cell(nb, "inspect"))
    assert inspect.startswith("feasible - plan found and verified")
    assert "verify: (True," in inspect
    # The plot cell shows one figure (a PNG).
    images = [o for o in cell(nb, "plot").outputs if "data" in o and "image/png" in o.data]
    assert len(images) == 1
    m = re.search(r"task achieved in (\d+) of 500 runs \(95% interval (0\.\d+)-(\d\.\d+)\)",
                  text_of(cell(nb, "simulate")))
    assert m and 0 < int(m.group(1)) <= 500 and float(m.group(2)) <= int(m.group(1)) / 500 <= float(m.group(3))
    # The sweep: a DataFrame of 4 rows, all feasible and verified.
    (sweep_out,) = [o for o in cell(nb, "sweep").outputs if o.output_type == "execute_result"]
    assert "<table" in sweep_out.data["text/html"]
    rows = [line.split() for line in sweep_out.data["text/plain"].splitlines()[1:]]
    assert [r[:3] for r in rows] == [[str(i), str(i), "feasible"] for i in range(4)]
    assert all(r[-1] == "yes" for r in rows)
    summary = text_of(cell(nb, "summary"))
    assert "feasible: 4 of 4" in summary and "verified: 4" in summary
