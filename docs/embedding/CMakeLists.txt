# A program that embeds idprtl through its installed CMake package.
#   cmake --install build --prefix /tmp/idprtl-prefix
#   cmake -S docs/embedding -B /tmp/embed -DCMAKE_PREFIX_PATH=/tmp/idprtl-prefix && cmake --build /tmp/embed
#   /tmp/embed/solve_spec specs/quadrotor_inspection_both.yaml
cmake_minimum_required(VERSION 3.20)
project(idprtl_embedding LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(idprtl 0.1 REQUIRED)
add_executable(solve_spec solve_spec.cc)
target_link_libraries(solve_spec PRIVATE idprtl::idprtl)
