# libFuzzer targets over spec text, formula text and plan files (-DIDPRTL_FUZZ=ON, clang++ only).
#   CXX=clang++ cmake -S . -B build-fuzz -DIDPRTL_FUZZ=ON -DIDPRTL_BUILD_BENCHMARKS=OFF \
#     -DIDPRTL_BUILD_PYTHON=OFF && cmake --build build-fuzz -j2 --target fuzz_targets
# scripts/fuzz-smoke.sh does this and runs each target briefly (CI); docs/fuzzing.md: longer runs.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IDPRTL_FUZZ needs clang++ (configure with CXX=clang++)")
endif()

set(IDPRTL_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined
                      -fno-sanitize-recover=undefined)

# The code under test: the library's own sources (the SOURCES of target idprtl, src/CMakeLists.txt,
# so whatever the library is made of, including IDPRTL_SKIP_MODULES), compiled again with
# coverage instrumentation and the sanitizers, into a static archive. The linker takes from it
# only the objects a target reaches, so a new dependency of the loader or the verifier is
# already in the list.
get_target_property(IDPRTL_FUZZ_SOURCES idprtl SOURCES)
get_target_property(IDPRTL_FUZZ_LIBS idprtl LINK_LIBRARIES)
get_target_property(IDPRTL_FUZZ_SOURCE_DIR idprtl SOURCE_DIR)
list(TRANSFORM IDPRTL_FUZZ_SOURCES PREPEND ${IDPRTL_FUZZ_SOURCE_DIR}/ REGEX "^[^/]")
add_library(idprtl_fuzz_core STATIC ${IDPRTL_FUZZ_SOURCES})
target_include_directories(idprtl_fuzz_core
  PUBLIC ${PROJECT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/src ${GLPK_INCLUDE_DIR})
target_compile_options(idprtl_fuzz_core PRIVATE ${IDPRTL_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_libraries(idprtl_fuzz_core PUBLIC ${IDPRTL_FUZZ_LIBS})

set(IDPRTL_FUZZ_TARGETS fuzz_spec fuzz_formula fuzz_plan)
foreach(target IN LISTS IDPRTL_FUZZ_TARGETS)
  add_executable(${target} ${target}.cc)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE ${IDPRTL_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE idprtl_fuzz_core)
endforeach()
# The fixed spec of fuzz_plan.
target_compile_definitions(fuzz_plan PRIVATE
  IDPRTL_FUZZ_PLAN_SPEC="${CMAKE_CURRENT_SOURCE_DIR}/plan_spec.yaml")
add_custom_target(fuzz_targets DEPENDS ${IDPRTL_FUZZ_TARGETS})

# The generator of fuzz_plan's seeds (tests/fuzz/corpus/plan; not a fuzz target).
add_executable(make_plan_seeds make_plan_seeds.cc)
target_include_directories(make_plan_seeds PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(make_plan_seeds PRIVATE ${IDPRTL_FUZZ_FLAGS})
target_link_options(make_plan_seeds PRIVATE -fsanitize=address,undefined)
target_link_libraries(make_plan_seeds PRIVATE idprtl_fuzz_core)
