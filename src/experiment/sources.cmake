# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# Experiments: loading and validating experiment files, the run loop, statistics and the
# results folder.
set(LARA_AREA_SOURCES experiment.cpp runner.cpp statistics.cpp results.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(lara PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
