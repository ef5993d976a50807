# One library, one folder per pipeline stage:
#   spec -> problem -> logic/belief -> abstraction -> bmc -> search -> synthesis -> io
# The command line (cli/) only wraps the library.
file(GLOB IDPRTL_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cc)
list(FILTER IDPRTL_SOURCES EXCLUDE REGEX "/(cli|python)/")  # python/: the module, src/python/CMakeLists.txt
# For work in progress: -DIDPRTL_SKIP_MODULES="search;synthesis" leaves those folders out.
foreach(skip IN LISTS IDPRTL_SKIP_MODULES)
  list(FILTER IDPRTL_SOURCES EXCLUDE REGEX "/src/${skip}/")
endforeach()

add_library(idprtl SHARED ${IDPRTL_SOURCES})
add_library(idprtl::idprtl ALIAS idprtl)
target_include_directories(idprtl
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${GLPK_INCLUDE_DIR})
target_link_libraries(idprtl
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp muparser::muparser nlohmann_json::nlohmann_json nanoflann::nanoflann
          Boost::headers PkgConfig::Z3 PkgConfig::CLP PkgConfig::CBC ${GLPK_LIBRARY} Threads::Threads)
target_compile_options(idprtl PRIVATE -Wall -Wextra)
set_target_properties(idprtl PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

file(GLOB IDPRTL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
foreach(skip IN LISTS IDPRTL_SKIP_MODULES)
  list(FILTER IDPRTL_CLI_SOURCES EXCLUDE REGEX "/cli/${skip}_")
endforeach()
add_executable(idprtl_cli ${IDPRTL_CLI_SOURCES})
set_target_properties(idprtl_cli PROPERTIES OUTPUT_NAME idprtl)
target_include_directories(idprtl_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(idprtl_cli PRIVATE idprtl CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(idprtl_cli PRIVATE -Wall -Wextra)

install(TARGETS idprtl EXPORT idprtlTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS idprtl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
