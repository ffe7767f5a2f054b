# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(learn test_lqr.cpp test_grid.cpp test_dynamic_programming.cpp test_one_step_search.cpp
                   test_traces.cpp test_sarsa.cpp test_lookahead.cpp test_perception.cpp test_agent_io.cpp
                   ../approx/alloc_counter.cpp)
