# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
lara_add_test_area(core test_space.cpp test_rng.cpp test_criterion.cpp test_episode.cpp
                   test_trajectory.cpp test_binary_io.cpp test_umbrella.cpp test_stepper.cpp)

# Every public header is reachable from the umbrella (GCC and Clang list includes with -MM).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_test(NAME core.umbrella_reaches_every_header
           COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   "-DINCLUDES=${PROJECT_SOURCE_DIR}/include;${PROJECT_BINARY_DIR}/generated/include;$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/umbrella.cmake)
  set_tests_properties(core.umbrella_reaches_every_header PROPERTIES LABELS core)
endif()
