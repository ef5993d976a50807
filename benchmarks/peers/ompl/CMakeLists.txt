# Peer comparison against OMPL (docs/benchmarks.md): a separate CMake project, so that the
# main build, its tests and the README's commands never need OMPL.
#
#   cmake -S benchmarks/peers/ompl -B build-ompl && cmake --build build-ompl -j2
#
# It builds the idprtl library from this checkout (tests and Google Benchmarks off) and links
# the comparison against it and against Debian's OMPL 1.5 (libompl-dev). run.sh does all this.
cmake_minimum_required(VERSION 3.20)
project(idprtl_ompl_peers LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(ompl REQUIRED)
# Debian's omplConfig.cmake lists Boost's development symlinks (libboost_serialization.so, ...)
# that libompl-dev does not pull in; libompl.so records its own runtime dependencies, so the
# missing ones can be dropped.
set(OMPL_LINK_LIBRARIES "")
foreach(lib IN LISTS OMPL_LIBRARIES)
  if(NOT IS_ABSOLUTE "${lib}" OR EXISTS "${lib}")
    list(APPEND OMPL_LINK_LIBRARIES "${lib}")
  endif()
endforeach()

get_filename_component(IDPRTL_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
set(IDPRTL_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(IDPRTL_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
add_subdirectory(${IDPRTL_ROOT} idprtl EXCLUDE_FROM_ALL)

add_library(ompl_peers STATIC deterministic_task.cc ompl_planners.cc)
target_include_directories(ompl_peers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${OMPL_INCLUDE_DIRS})
target_link_libraries(ompl_peers PUBLIC idprtl::idprtl ${OMPL_LINK_LIBRARIES})
target_compile_options(ompl_peers PRIVATE -Wall -Wextra)

# The OMPL half alone (needs only the spec loader of the library).
add_executable(ompl_side_only ompl_side_only.cc)
target_link_libraries(ompl_side_only PRIVATE ompl_peers)
target_compile_definitions(ompl_side_only PRIVATE IDPRTL_SOURCE_DIR="${IDPRTL_ROOT}")
target_compile_options(ompl_side_only PRIVATE -Wall -Wextra)

# The comparison: idprtl's Synthesizer and VerifyPlan against SST and LTLPlanner.
add_executable(peer_comparison peer_comparison.cc)
target_link_libraries(peer_comparison PRIVATE ompl_peers)
target_compile_definitions(peer_comparison PRIVATE IDPRTL_SOURCE_DIR="${IDPRTL_ROOT}")
target_compile_options(peer_comparison PRIVATE -Wall -Wextra)

# The independent check's own test (run by run.sh before the comparison).
add_executable(deterministic_task_test deterministic_task_test.cc)
target_link_libraries(deterministic_task_test PRIVATE ompl_peers)
target_compile_options(deterministic_task_test PRIVATE -Wall -Wextra)
