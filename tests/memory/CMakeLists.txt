# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(memory test_case_memory.cpp test_case_memory_io.cpp test_case_memory_errors.cpp)
