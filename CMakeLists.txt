cmake_minimum_required(VERSION 3.25)
project(sawopt VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Impulse-based stance optimisation for sawing by one or more arms")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SAWOPT_BUILD_TESTS "Build the doctest suite" ON)
option(SAWOPT_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(SAWOPT_SANITIZE "Build with the given sanitizers, e.g. address,undefined or thread" "")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
# Debian ships two NLoptConfig.cmake: cmake/nlopt (C only, no AGS/StoGO) and
# cmake/nlopt_cxx (the full library with its C++ parts). Take the second.
if(NOT NLopt_DIR)
  find_path(SAWOPT_NLOPT_CXX_DIR NLoptConfig.cmake
            PATH_SUFFIXES lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx lib/cmake/nlopt_cxx)
  if(SAWOPT_NLOPT_CXX_DIR)
    set(NLopt_DIR ${SAWOPT_NLOPT_CXX_DIR})
  endif()
endif()
find_package(NLopt REQUIRED CONFIG)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

if(SAWOPT_SANITIZE)
  add_compile_options(-fsanitize=${SAWOPT_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${SAWOPT_SANITIZE})
endif()

# ---- library --------------------------------------------------------------------------
file(GLOB SAWOPT_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(sawopt ${SAWOPT_SOURCES})
add_library(sawopt::sawopt ALIAS sawopt)
target_include_directories(sawopt PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sawopt
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt_cxx PkgConfig::IPOPT)
target_compile_options(sawopt PRIVATE -Wall -Wextra -Wpedantic)
find_package(Threads REQUIRED)
target_link_libraries(sawopt PUBLIC Threads::Threads)
set_target_properties(sawopt PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- command line ---------------------------------------------------------------------
file(GLOB SAWOPT_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(sawopt_cli ${SAWOPT_CLI_SOURCES})
set_target_properties(sawopt_cli PROPERTIES OUTPUT_NAME sawopt)
target_link_libraries(sawopt_cli PRIVATE sawopt CLI11::CLI11)
target_compile_options(sawopt_cli PRIVATE -Wall -Wextra)
target_compile_definitions(sawopt_cli PRIVATE SAWOPT_VERSION="${PROJECT_VERSION}")

# ---- tests and benchmarks -------------------------------------------------------------
if(SAWOPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SAWOPT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
