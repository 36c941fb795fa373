cmake_minimum_required(VERSION 3.20)
project(screwprop VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The area libraries are linked into the Python extension (python/) too, a shared object: position-independent code.
if(NOT DEFINED CMAKE_POSITION_INDEPENDENT_CODE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SCREWPROP_BUILD_TESTS "Build the unit tests" ON)
option(SCREWPROP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SCREWPROP_BUILD_PYTHON "Build the Python module (pybind11; docs/python.md) when pybind11 is found" ON)
option(SCREWPROP_FUZZ "Build the libFuzzer target over the input readers (clang; see docs/fuzzing.md)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.70 REQUIRED)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode)
find_package(hwy REQUIRED)  # Google Highway: the SIMD kernel of model/design_batch (docs/performance.md)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# The revision is baked in so that every result file can say which code made it.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE SCREWPROP_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SCREWPROP_GIT_REVISION)
  set(SCREWPROP_GIT_REVISION "unknown")
endif()
configure_file(include/screwprop/version.hpp.in ${CMAKE_BINARY_DIR}/generated/screwprop/version.hpp @ONLY)

add_library(screwprop_warnings INTERFACE)
target_compile_options(screwprop_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_subdirectory(src)
if(SCREWPROP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SCREWPROP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCREWPROP_BUILD_TESTS OR SCREWPROP_FUZZ)
  add_subdirectory(tests/fuzz)  # the fuzz harness: its regression test, and the libFuzzer target
endif()
if(SCREWPROP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
