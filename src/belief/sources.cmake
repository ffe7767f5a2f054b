# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
set(LARA_AREA_SOURCES belief.cpp belief_lqr.cpp belief_dp.cpp dual_agent.cpp gain_dual.cpp)
