# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(nav test_motor_schemas.cpp test_case_perception.cpp test_navigation_signals.cpp test_sins.cpp)
