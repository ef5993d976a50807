"""Shared paths of the pytest suite. Run by ctest (test PythonTests) with the interpreter CMake
found, PYTHONPATH=build/python, IDPRTL_CLI and IDPRTL_SOURCE_DIR set; by hand:
    PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("IDPRTL_SOURCE_DIR") or os.path.abspath(
    os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("IDPRTL_CLI") or os.path.join(SOURCE_DIR, "build", "bin", "idprtl")


def spec_path(name):
    return os.path.join(SOURCE_DIR, "specs", name)


def run_cli(*args):
    return subprocess.run([CLI, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="session")
def reach_avoid():
    import idprtl
    return idprtl.load_spec(spec_path("examples/reach_avoid.yaml"))


@pytest.fixture(scope="session")
def either_or():
    import idprtl
    return idprtl.load_spec(spec_path("examples/either_or.yaml"))
