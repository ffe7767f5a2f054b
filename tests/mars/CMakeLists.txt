# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(mars test_site_beliefs.cpp test_mars_rover.cpp test_exact_reference.cpp test_active_agent.cpp)
