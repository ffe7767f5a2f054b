# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(approx_memory test_instance_based.cpp test_case_based.cpp ../approx/alloc_counter.cpp)
