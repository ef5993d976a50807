# One GoogleTest program per test file: tests/<module>_test.cc (or <module>_<topic>_test.cc).
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB IDPRTL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src IN LISTS IDPRTL_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  idprtl_module_skipped(${name} skip_this)
  if(skip_this)
    continue()
  endif()
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cc)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE idprtl GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json yaml-cpp)
  target_compile_definitions(${name} PRIVATE
    IDPRTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    IDPRTL_CLI="$<TARGET_FILE:idprtl_cli>")
  add_dependencies(${name} idprtl_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The generator of the reference plans in specs/plans/ (not a test).
add_executable(make_reference_plans tools/make_reference_plans.cc)
target_link_libraries(make_reference_plans PRIVATE idprtl)

if(IDPRTL_FUZZ)
  add_subdirectory(fuzz)
endif()

# The embedding example builds against the installed package and solves a spec.
add_test(NAME EmbeddingExampleBuildsAgainstInstalledPackage
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/embedding_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          "${IDPRTL_SANITIZER_FLAGS}")
set_tests_properties(EmbeddingExampleBuildsAgainstInstalledPackage PROPERTIES TIMEOUT 600)

# The interval evaluation of noise expressions is checked against muParser itself.
if(TARGET emptiness_noise_bound_test)
  target_link_libraries(emptiness_noise_bound_test PRIVATE muparser::muparser)
endif()
if(TARGET interrupt_test)
  target_link_libraries(interrupt_test PRIVATE PkgConfig::Z3)  # tests the Z3 interrupt guard directly
endif()
