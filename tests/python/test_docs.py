"""The printed figures of docs/python.md come from running the code: the worked example
(docs/python_example.py) is run and its output must equal, line for line, the block the doc
quotes after "It prints:". A change of the solver that changes a figure fails here until the
doc is updated (so the doc cannot go stale)."""
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR

DOC = os.path.join(SOURCE_DIR, "docs", "python.md")
EXAMPLE = os.path.join(SOURCE_DIR, "docs", "python_example.py")


def quoted_block(text, after):
    """The first fenced block after the line `after`."""
    start = text.index(after)
    m = re.compile(r"```[a-z]*\n(.*?)```", re.S).search(text, start)
    return m.group(1).splitlines()


def test_the_worked_examples_printed_lines_are_what_it_prints(tmp_path):
    with open(DOC, encoding="utf-8") as f:
        doc = f.read()
    quoted = quoted_block(doc, "It prints:")
    assert len(quoted) >= 8
    env = dict(os.environ)
    p = subprocess.run([sys.executable, EXAMPLE, "."], cwd=str(tmp_path), env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=180)
    assert p.returncode == 0, p.stderr
    printed = p.stdout.splitlines()
    assert printed == quoted, "docs/python.md quotes:\n%s\nthe example prints:\n%s" % (
        "\n".join(quoted), "\n".join(printed))
    # The doc's code block is the example's calls (the same spec, seed and runs).
    code = "\n".join(quoted_block(doc, "## A worked example"))
    with open(EXAMPLE, encoding="utf-8") as f:
        example = f.read()
    for call in re.findall(r"idprtl\.(?:solve|simulate)\([^)]*\)", code):
        assert call in example, call
