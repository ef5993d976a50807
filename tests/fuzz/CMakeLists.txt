# libFuzzer targets over spec text and formula text (-DIDPRTL_FUZZ=ON, clang++ only).
#   CXX=clang++ cmake -S . -B build-fuzz -DIDPRTL_FUZZ=ON && cmake --build build-fuzz --target fuzz_spec fuzz_formula
# Runs and results: docs/fuzzing.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IDPRTL_FUZZ needs clang++ (configure with CXX=clang++)")
endif()

set(IDPRTL_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined
                      -fno-sanitize-recover=undefined)

# The code under test, compiled again with coverage instrumentation and sanitizers: the spec
# loader, the formula parser and what they use (the rest of the library is not reached).
add_library(idprtl_fuzz_core STATIC
  ${PROJECT_SOURCE_DIR}/src/spec/error.cc
  ${PROJECT_SOURCE_DIR}/src/spec/noise_model.cc
  ${PROJECT_SOURCE_DIR}/src/spec/polytope.cc
  ${PROJECT_SOURCE_DIR}/src/spec/problem.cc
  ${PROJECT_SOURCE_DIR}/src/spec/spec_loader.cc
  ${PROJECT_SOURCE_DIR}/src/logic/formula.cc
  ${PROJECT_SOURCE_DIR}/src/belief/belief.cc
  ${PROJECT_SOURCE_DIR}/src/common/lp.cc)
target_include_directories(idprtl_fuzz_core
  PUBLIC ${PROJECT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/src ${GLPK_INCLUDE_DIR})
target_compile_options(idprtl_fuzz_core PRIVATE ${IDPRTL_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_libraries(idprtl_fuzz_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp muparser::muparser Boost::headers ${GLPK_LIBRARY})

foreach(target fuzz_spec fuzz_formula)
  add_executable(${target} ${target}.cc)
  target_compile_options(${target} PRIVATE ${IDPRTL_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE idprtl_fuzz_core)
endforeach()
