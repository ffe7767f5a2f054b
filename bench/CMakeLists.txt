# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# Benchmarks: each prints its figures and the ratio against a baseline measured in the same run.
# They are built with the project but never run by the test suite; see docs/benchmarks.md.
find_package(benchmark REQUIRED)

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
