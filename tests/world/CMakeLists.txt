# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(world test_world_layout.cpp test_rover_world.cpp test_rover_tasks.cpp
                   test_world_svg.cpp test_trap_worlds.cpp)
