# examples/: small programs that use sawopt as a library. Three ways in:
#   - in-tree, from sawopt's own CMakeLists.txt (add_subdirectory): sawopt::sawopt is the
#     library target being built, and each example also runs as a CTest test;
#   - standalone, against an installed sawopt:
#       cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/where/sawopt/went
#   - from another project that already did find_package(sawopt) (tests/install/ does).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(sawopt_examples LANGUAGES CXX)
endif()
if(NOT TARGET sawopt::sawopt)
  find_package(sawopt 0.1 REQUIRED)
endif()

add_executable(planner ${CMAKE_CURRENT_SOURCE_DIR}/planner.cpp)
target_link_libraries(planner PRIVATE sawopt::sawopt)
target_compile_features(planner PRIVATE cxx_std_20)
target_compile_options(planner PRIVATE -Wall -Wextra)

# The problem it plans on: the source tree's copy when there is one, else the argument.
get_filename_component(_sawopt_examples_problems ${CMAKE_CURRENT_SOURCE_DIR}/../problems ABSOLUTE)
if(EXISTS ${_sawopt_examples_problems}/paper-dual-arm.json)
  add_test(NAME example.planner
           COMMAND planner ${_sawopt_examples_problems}/paper-dual-arm.json)
  set_tests_properties(example.planner PROPERTIES
    TIMEOUT 300 PASS_REGULAR_EXPRESSION "planned [0-9]+ of [0-9]+ targets")
endif()
