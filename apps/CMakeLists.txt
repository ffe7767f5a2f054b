# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
find_package(CLI11 2 REQUIRED CONFIG)

add_executable(lara_cli lara.cpp)
set_target_properties(lara_cli PROPERTIES OUTPUT_NAME lara)
lara_target_defaults(lara_cli)
target_link_libraries(lara_cli PRIVATE lara::lara CLI11::CLI11)

if(LARA_INSTALL)
  install(TARGETS lara_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
