"""The pip route (issue 26, item 5): `pip install --no-build-isolation .` into a venv with the
system's site packages, and `python3 -m build --no-isolation --wheel`, give a package that
imports and solves outside the source tree, with its dist-info version equal to
idprtl.__version__, type stubs, and signatures.

Run by ctest as PythonPipInstall. To stay fast the builds reuse ctest's CMake build folder
(IDPRTL_CMAKE_BUILD_DIR, setup.py), so what is tested is setup.py's staging and packaging, not
a from-scratch CMake configure (docs/python.md gives that time); pip runs with --no-index, so
no network is needed."""
import os
import subprocess
import sys
import zipfile

from conftest import SOURCE_DIR, spec_path

BUILD_DIR = os.environ.get("IDPRTL_BUILD_DIR") or os.path.join(SOURCE_DIR, "build")

CHECK = """
import importlib.metadata as md, inspect, os, sys
import idprtl
assert idprtl.__file__.startswith(sys.argv[1]), idprtl.__file__
assert md.version("idprtl") == idprtl.__version__, (md.version("idprtl"), idprtl.__version__)
here = os.path.dirname(idprtl.__file__)
assert os.path.exists(os.path.join(here, "py.typed")) and os.path.exists(os.path.join(here, "__init__.pyi"))
for f in (idprtl.solve, idprtl.verify, idprtl.simulate, idprtl.load_spec, idprtl.plot, idprtl.Plan):
    inspect.signature(f)
    assert f.__doc__
assert list(inspect.signature(idprtl.solve).parameters)[:3] == ["problem", "seed", "time_limit"]
p = idprtl.load_spec(sys.argv[2])
r = idprtl.solve(p, seed=0)
assert r.status == "feasible" and idprtl.verify(p, r.plan)[0], r
print("ok", idprtl.__version__, idprtl.__file__)
"""


def run(*args, **kw):
    r = subprocess.run(list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    assert r.returncode == 0, " ".join(args) + "\n" + r.stdout[-4000:]
    return r.stdout


def venv(path):
    run(sys.executable, "-m", "venv", "--system-site-packages", str(path))
    return str(path / "bin" / "python")


def test_pip_install_into_a_venv_and_a_wheel(tmp_path):
    env = dict(os.environ, IDPRTL_CMAKE_BUILD_DIR=BUILD_DIR, IDPRTL_BUILD_BASE=str(tmp_path / "setuptools"),
               PIP_NO_CACHE_DIR="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    env.pop("PYTHONPATH", None)  # not the build tree's package
    python = venv(tmp_path / "v")
    run(python, "-m", "pip", "install", "--no-index", "--no-build-isolation", SOURCE_DIR, env=env, cwd=str(tmp_path))
    out = run(python, "-c", CHECK, str(tmp_path / "v"), spec_path("examples/reach_avoid.yaml"), env=env,
              cwd=str(tmp_path))
    assert out.startswith("ok ")

    run(sys.executable, "-m", "build", "--no-isolation", "--wheel", "--outdir", str(tmp_path / "dist"), SOURCE_DIR,
        env=env, cwd=str(tmp_path))
    wheels = os.listdir(tmp_path / "dist")
    assert len(wheels) == 1 and wheels[0].endswith(".whl"), wheels
    names = zipfile.ZipFile(tmp_path / "dist" / wheels[0]).namelist()
    for needed in ("idprtl/__init__.py", "idprtl/api.py", "idprtl/plot.py", "idprtl/sweep.py", "idprtl/py.typed",
                   "idprtl/__init__.pyi", "idprtl/libidprtl.so.0"):
        assert needed in names, (needed, names)
    assert any(n.startswith("idprtl/_idprtl") and n.endswith(".so") for n in names), names
    # Nothing written into the source tree (the builds' folders are under tmp_path).
    assert not any(n.endswith(".egg-info") for n in os.listdir(os.path.join(SOURCE_DIR, "src", "python")))
    python2 = venv(tmp_path / "w")
    run(python2, "-m", "pip", "install", "--no-index", str(tmp_path / "dist" / wheels[0]), env=env, cwd=str(tmp_path))
    out = run(python2, "-c", CHECK, str(tmp_path / "w"), spec_path("examples/reach_avoid.yaml"), env=env,
              cwd=str(tmp_path))
    assert out.startswith("ok ")
