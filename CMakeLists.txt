cmake_minimum_required(VERSION 3.22)
project(sratrl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SRATRL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SRATRL_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(SRATRL_WITH_TORCH "Build the learning layer (rl) on LibTorch" ON)
option(SRATRL_BUILD_PYTHON "Build the Python package (pybind11 module over the env layer)" ON)
option(SRATRL_BUILD_FUZZ "Build the libFuzzer harnesses (clang; see the fuzz preset)" OFF)

include(cmake/Warnings.cmake)
include(cmake/Dependencies.cmake)

add_subdirectory(src)
add_subdirectory(apps)

if(SRATRL_BUILD_TESTS)
  enable_testing()
  include(cmake/SratrlTest.cmake)
  add_subdirectory(tests)
endif()
if(SRATRL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SRATRL_BUILD_FUZZ OR SRATRL_BUILD_TESTS)
  add_subdirectory(fuzz)  # libFuzzer harnesses, or (tests) the same harnesses over their regression inputs
endif()
if(SRATRL_BUILD_PYTHON)
  add_subdirectory(python)  # after enable_testing(): it registers the pytest suite
endif()
