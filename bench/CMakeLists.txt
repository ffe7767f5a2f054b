# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# Benchmarks: each prints its figures and the ratio against a baseline measured in the same run,
# min and median over 5 interleaved repetitions (ratio_report.hpp). They are built with the
# project but never run by the test suite; see docs/benchmarks.md.
# LARA_BUILD_BENCH is ON or AUTO here: AUTO skips the benchmarks when Google Benchmark is missing.

# The soak run (docs/reliability.md) needs only lara.
add_executable(soak soak.cpp)
lara_target_defaults(soak)
target_link_libraries(soak PRIVATE lara::lara)

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  string(TOUPPER "${LARA_BUILD_BENCH}" lara_bench_mode)
  if(lara_bench_mode STREQUAL "AUTO")
    message(STATUS "Google Benchmark not found: the benchmarks in bench/ are skipped. To build them, install it "
                   "(Debian/Ubuntu: libbenchmark-dev; or point benchmark_DIR at its CMake config) and reconfigure.")
    return()
  endif()
  message(FATAL_ERROR "LARA_BUILD_BENCH is ${LARA_BUILD_BENCH} but Google Benchmark was not found: install it "
                      "(Debian/Ubuntu: libbenchmark-dev; or point benchmark_DIR at its CMake config), or configure "
                      "with -DLARA_BUILD_BENCH=AUTO or OFF.")
endif()

function(lara_add_bench name)
  add_executable(${name} ${ARGN})
  lara_target_defaults(${name})
  target_link_libraries(${name} PRIVATE lara::lara benchmark::benchmark)
endfunction()

# One executable per bench/bench_<area>.cpp.
file(GLOB LARA_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source IN LISTS LARA_BENCH_SOURCES)
  get_filename_component(name ${source} NAME_WE)
  lara_add_bench(${name} ${source})
endforeach()
