# The Python package `idprtl` (docs/python.md): a pybind11 extension `_idprtl` over the public
# headers plus pure-Python modules (plot, sweep), assembled in ${CMAKE_BINARY_DIR}/python/idprtl
# so that `PYTHONPATH=build/python python3 -c 'import idprtl'` works after the build.
#
# The interpreter: Python3_EXECUTABLE when given; otherwise the system's /usr/bin/python3 when it
# exists, the one Debian's python3-dev, python3-numpy, ... belong to (a python3 earlier on PATH,
# e.g. pyenv's, usually lacks them). The tests run with the same interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND NOT DEFINED Python3_ROOT_DIR AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "Python interpreter of the idprtl module and its tests")
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "idprtl: the Python module is not built: it needs Python 3 with its development "
                  "files and pybind11 (Debian: python3-dev pybind11-dev; scripts/install-deps.sh "
                  "installs them). Pass -DIDPRTL_BUILD_PYTHON=OFF to silence this.")
  return()
endif()
message(STATUS "idprtl: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(IDPRTL_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(IDPRTL_PYTHON_PACKAGE ${IDPRTL_PYTHON_DIR}/idprtl)

# Where `cmake --install` puts the package, relative to the prefix: the directory the interpreter
# searches for that prefix (Debian: lib/python3/dist-packages under /usr, else
# lib/python3.X/dist-packages; elsewhere the posix_prefix scheme's site-packages).
if(NOT DEFINED IDPRTL_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
      "import sys, sysconfig\nprefix = sys.argv[1]\nv = '%d.%d' % sys.version_info[:2]\nif 'deb_system' in sysconfig.get_scheme_names():\n    print('lib/python3/dist-packages' if prefix == '/usr' else 'lib/python%s/dist-packages' % v)\nelse:\n    print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '.', 'platbase': '.'})[2:])"
      ${CMAKE_INSTALL_PREFIX}
    OUTPUT_VARIABLE _idprtl_site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _idprtl_rc)
  if(NOT _idprtl_rc EQUAL 0 OR _idprtl_site STREQUAL "")
    set(_idprtl_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
  endif()
  set(IDPRTL_PYTHON_INSTALL_DIR ${_idprtl_site} CACHE STRING
      "Install directory of the Python package, relative to CMAKE_INSTALL_PREFIX")
endif()

pybind11_add_module(_idprtl MODULE NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/module.cc)
target_link_libraries(_idprtl PRIVATE idprtl)
target_compile_options(_idprtl PRIVATE -Wall -Wextra)
# The installed extension finds the installed libidprtl.so relative to itself.
file(RELATIVE_PATH _idprtl_to_lib /${IDPRTL_PYTHON_INSTALL_DIR}/idprtl /${CMAKE_INSTALL_LIBDIR})
set_target_properties(_idprtl PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${IDPRTL_PYTHON_PACKAGE}
  INSTALL_RPATH "$ORIGIN;$ORIGIN/${_idprtl_to_lib}")  # $ORIGIN first: the wheel's copy (setup.py)

# The pure-Python files, copied into the package (a change re-runs the configure step).
set(IDPRTL_PYTHON_SOURCES __init__.py __init__.pyi py.typed api.py display.py formula.py plot.py sweep.py)
foreach(f IN LISTS IDPRTL_PYTHON_SOURCES)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/idprtl/${f} ${IDPRTL_PYTHON_PACKAGE}/${f} COPYONLY)
  list(APPEND _idprtl_installed ${IDPRTL_PYTHON_PACKAGE}/${f})
endforeach()

install(TARGETS _idprtl LIBRARY DESTINATION ${IDPRTL_PYTHON_INSTALL_DIR}/idprtl)
install(FILES ${_idprtl_installed} DESTINATION ${IDPRTL_PYTHON_INSTALL_DIR}/idprtl)

if(IDPRTL_BUILD_TESTS)
  # The pytest suite (tests/python), with the interpreter found above.
  # (test_sigint.py runs on its own, SigintTests: Ctrl-C at 20 moments of a slow solve, ~2 min.)
  add_test(NAME PythonTests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
            --ignore=${PROJECT_SOURCE_DIR}/tests/python/test_sigint.py
            --ignore=${PROJECT_SOURCE_DIR}/tests/python/test_pip_install.py
            --ignore=${PROJECT_SOURCE_DIR}/tests/python/test_notebook.py ${PROJECT_SOURCE_DIR}/tests/python)
  add_test(NAME SigintTests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -s -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_sigint.py)
  # pip install into a venv and python3 -m build --wheel (pyproject.toml, setup.py), reusing this
  # build folder; the package then imports and solves outside the source tree.
  add_test(NAME PythonPipInstall
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_pip_install.py)
  # docs/tutorial.ipynb executed headless (python3-nbclient, python3-ipykernel).
  add_test(NAME PythonNotebook
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -s -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_notebook.py)
  set_tests_properties(PythonTests SigintTests PythonPipInstall PythonNotebook PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${IDPRTL_PYTHON_DIR};IDPRTL_CLI=$<TARGET_FILE:idprtl_cli>;IDPRTL_SOURCE_DIR=${PROJECT_SOURCE_DIR};IDPRTL_BUILD_DIR=${PROJECT_BINARY_DIR}")
  # `cmake --install` puts a working package where the interpreter looks for that prefix.
  add_test(NAME PythonModuleInstalls
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/python/install_test.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE} ${IDPRTL_PYTHON_INSTALL_DIR})
  set_tests_properties(PythonModuleInstalls PROPERTIES TIMEOUT 600)
endif()
