# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(belief test_belief.cpp test_belief_lqr.cpp test_belief_dp.cpp test_dual_agent.cpp test_gain_dual.cpp)
