cmake_minimum_required(VERSION 3.20)
project(idprtl VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(IDPRTL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(IDPRTL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(IDPRTL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IDPRTL_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(IDPRTL_BUILD_PYTHON "Build the Python module into build/python/idprtl (needs pybind11, Python 3 dev files)" ON)
set(IDPRTL_SKIP_MODULES "" CACHE STRING "Source modules (and their tests) to leave out, for work in progress")

# The sanitizers of IDPRTL_SANITIZE; programs linked against the instrumented library need
# them too (tests/CMakeLists.txt passes them to the embedding example).
set(IDPRTL_SANITIZER_FLAGS "")
if(IDPRTL_SANITIZE)
  set(IDPRTL_SANITIZER_FLAGS -fsanitize=address,undefined)
  add_compile_options(${IDPRTL_SANITIZER_FLAGS} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(${IDPRTL_SANITIZER_FLAGS})
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/IdprtlModules.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(muparser REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(Z3 REQUIRED IMPORTED_TARGET z3)
find_library(GLPK_LIBRARY glpk REQUIRED)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)

add_subdirectory(src)

if(IDPRTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IDPRTL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(IDPRTL_BUILD_PYTHON)
  add_subdirectory(src/python)  # after enable_testing(): registers the pytest suite with ctest
endif()

# Package config so that other projects can find_package(idprtl) and link idprtl::idprtl.
install(DIRECTORY include/idprtl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT idprtlTargets NAMESPACE idprtl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/idprtl)
configure_package_config_file(cmake/idprtlConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/idprtlConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/idprtl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/idprtlConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/idprtlConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/idprtlConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/idprtl)
