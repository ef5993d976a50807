"""setuptools build of the Python package `idprtl` through the project's CMake (pyproject.toml).

The extension `idprtl._idprtl` and the library `libidprtl.so.N` it links are built by CMake
(Release, no tests or benchmarks) in a folder of their own, installed into a staging prefix
(the extension's RPATH then includes $ORIGIN), and copied into the wheel side by side. The
other libraries (Z3, yaml-cpp, GLPK, CLP, muParser) are the system's: the wheel is for the
machine that built it (scripts/install-deps.sh), not a manylinux wheel.

IDPRTL_CMAKE_BUILD_DIR=DIR reuses an existing CMake build folder (e.g. the README's `build`)
instead of configuring a new one: `cmake --build DIR` then only brings it up to date.
CMAKE_BUILD_PARALLEL_LEVEL sets the build's jobs (default 2). setuptools' own folders go to
build-pip (ignored by git, apart from CMake's `build`), or to IDPRTL_BUILD_BASE, with the
egg-info.
"""
import glob
import os
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


def version():
    with open(os.path.join(ROOT, "include", "idprtl", "version.h")) as f:
        return re.search(r'kVersion = "([^"]+)"', f.read()).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        build_dir = os.environ.get("IDPRTL_CMAKE_BUILD_DIR")
        if build_dir:
            build_dir = os.path.abspath(build_dir)
            if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
                sys.exit("setup.py: IDPRTL_CMAKE_BUILD_DIR=%s is not a CMake build folder" % build_dir)
        else:
            build_dir = os.path.abspath(os.path.join(self.build_temp, "cmake"))
            subprocess.check_call(["cmake", "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                                   "-DIDPRTL_BUILD_TESTS=OFF", "-DIDPRTL_BUILD_BENCHMARKS=OFF",
                                   "-DIDPRTL_BUILD_PYTHON=ON", "-DPython3_EXECUTABLE=" + sys.executable])
        subprocess.check_call(["cmake", "--build", build_dir, "-j", jobs])
        stage = os.path.abspath(os.path.join(self.build_temp, "stage"))
        shutil.rmtree(stage, ignore_errors=True)
        subprocess.check_call(["cmake", "--install", build_dir, "--prefix", stage],
                              stdout=subprocess.DEVNULL)
        built = glob.glob(os.path.join(stage, "**", "idprtl", "_idprtl*.so"), recursive=True)
        if len(built) != 1:
            sys.exit("setup.py: expected one installed extension under %s, found %s" % (stage, built))
        # libidprtl.so.N (the SONAME the extension needs), the file itself, not a symlink.
        needed = re.search(r"NEEDED\s+\S*?\s*\[?(libidprtl\.so\.[0-9]+)\]?",
                           subprocess.check_output(["objdump", "-p", built[0]], text=True))
        if not needed:
            sys.exit("setup.py: %s does not link libidprtl" % built[0])
        libs = glob.glob(os.path.join(stage, "**", needed.group(1)), recursive=True)
        if len(libs) != 1:
            sys.exit("setup.py: expected one %s under %s, found %s" % (needed.group(1), stage, libs))
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built[0], target)
        shutil.copyfile(os.path.realpath(libs[0]), os.path.join(os.path.dirname(target), needed.group(1)))


BUILD_BASE = os.environ.get("IDPRTL_BUILD_BASE") or os.path.join(ROOT, "build-pip")
os.makedirs(BUILD_BASE, exist_ok=True)
setup(version=version(), ext_modules=[Extension("idprtl._idprtl", sources=[])],
      cmdclass={"build_ext": CMakeBuild},
      # The egg-info too, not in src/python: nothing is written into the source tree.
      options={"build": {"build_base": BUILD_BASE}, "egg_info": {"egg_base": BUILD_BASE}})
