# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# The k-d tree case memory. nanoflann (header-only) is included from kd_build.cpp only, so it is
# a build-time dependency: consumers of lara::lara neither see nor need it.
set(LARA_AREA_SOURCES case_memory.cpp kd_build.cpp)
find_package(nanoflann REQUIRED)
target_link_libraries(lara PRIVATE $<BUILD_INTERFACE:nanoflann::nanoflann>)
