# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# cmake -DEXE=<program> -DARGS=<a;b;c> -DEXPECT_CODE=<n> -DEXPECT_REGEX=<re> -P expect.cmake
# Runs the program and fails unless it exits with EXPECT_CODE and its output (stdout for code 0,
# stderr otherwise) matches EXPECT_REGEX.
execute_process(COMMAND ${EXE} ${ARGS} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 60)
if(NOT code STREQUAL "${EXPECT_CODE}")
  message(FATAL_ERROR "exit code ${code}, expected ${EXPECT_CODE}\nstdout:\n${out}\nstderr:\n${err}")
endif()
if(EXPECT_CODE STREQUAL "0")
  set(text "${out}")
else()
  set(text "${err}")
endif()
if(NOT text MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "output does not match '${EXPECT_REGEX}'\nstdout:\n${out}\nstderr:\n${err}")
endif()
