# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(approx test_conformance.cpp test_skewing.cpp test_tile_coder.cpp
                   test_lookup_table.cpp alloc_counter.cpp)
