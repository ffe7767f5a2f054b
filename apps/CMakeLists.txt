# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# The `lara` command line: its commands in a small library (tests run them in-process), and the
# executable.
find_package(CLI11 2 REQUIRED CONFIG)

add_library(lara_cli_lib STATIC cli.cpp)
lara_target_defaults(lara_cli_lib)
target_include_directories(lara_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lara_cli_lib PUBLIC lara::lara PRIVATE CLI11::CLI11)
# the Python extension links it too (lara._core._cli)
set_target_properties(lara_cli_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(lara_cli main.cpp)
set_target_properties(lara_cli PROPERTIES OUTPUT_NAME lara)
lara_target_defaults(lara_cli)
target_link_libraries(lara_cli PRIVATE lara_cli_lib)

if(LARA_INSTALL)
  install(TARGETS lara_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
# In a Python wheel the runner lives inside the package; the `lara` console script runs it.
if(SKBUILD)
  install(TARGETS lara_cli RUNTIME DESTINATION lara/bin)
endif()
