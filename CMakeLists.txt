# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
cmake_minimum_required(VERSION 3.22)

# The version is stated here only; C++ (lara/version.hpp), Python (lara.__version__, through
# scikit-build-core's regex provider) and the package config all read it from this line.
project(lara VERSION 0.1.0 LANGUAGES CXX)

if(NOT DEFINED PROJECT_IS_TOP_LEVEL)  # CMake < 3.21 never reaches here; kept for clarity
  set(PROJECT_IS_TOP_LEVEL ON)
endif()

option(LARA_BUILD_TESTS "Build the Catch2 test executables and the consumer tests" ${PROJECT_IS_TOP_LEVEL})
option(LARA_BUILD_PYTHON "Build the pybind11 extension lara._core" OFF)
option(LARA_BUILD_APPS "Build the lara command-line runner" ${PROJECT_IS_TOP_LEVEL})
# The benchmarks need Google Benchmark, which a plain configure must not require: AUTO (the
# default at top level) builds them when it is found and says how to get it when not, ON makes
# it an error to lack it, OFF skips them (bench/CMakeLists.txt).
if(PROJECT_IS_TOP_LEVEL)
  set(LARA_BUILD_BENCH AUTO CACHE STRING "Build the benchmarks in bench/: AUTO (if Google Benchmark is found), ON or OFF")
else()
  set(LARA_BUILD_BENCH OFF CACHE STRING "Build the benchmarks in bench/: AUTO (if Google Benchmark is found), ON or OFF")
endif()
set_property(CACHE LARA_BUILD_BENCH PROPERTY STRINGS AUTO ON OFF)
option(LARA_INSTALL "Generate the install and export rules" ${PROJECT_IS_TOP_LEVEL})
# libFuzzer harnesses (tests/fuzz, docs/fuzzing.md; clang, the `fuzz` preset). Without it the
# normal test build still replays their corpus.
option(LARA_BUILD_FUZZ "Build the fuzz harnesses as libFuzzer executables" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND PROJECT_IS_TOP_LEVEL)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(laraWarnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(src)

if(LARA_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(LARA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(LARA_BUILD_BENCH)  # ON or AUTO: if() takes any value but a false constant as true
  add_subdirectory(bench)
endif()
if(LARA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(LARA_BUILD_FUZZ)  # the fuzz preset builds the harnesses alone
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(LARA_INSTALL)
  include(laraInstall)
endif()
