# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(core test_space.cpp test_rng.cpp test_criterion.cpp test_episode.cpp
                   test_trajectory.cpp test_binary_io.cpp)
