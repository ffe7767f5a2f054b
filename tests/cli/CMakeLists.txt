# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# The command line in-process (apps/cli.hpp): registrations from test code reach `lara list`,
# and docs/registry.md is what `lara list --markdown` prints.
if(TARGET lara_cli_lib)
  lara_add_test_area(cli test_cli.cpp)
  target_link_libraries(lara_test_cli PRIVATE lara_cli_lib)
  target_compile_definitions(lara_test_cli PRIVATE LARA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
