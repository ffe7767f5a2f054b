# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
set(LARA_AREA_SOURCES site_beliefs.cpp automata.cpp way_map.cpp lookahead.cpp exact_reference.cpp active_agent.cpp)
