# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# The framework core: spaces, seeded generators, the contracts, episodes, the binary container,
# configuration (validated TOML), parameter descriptions and the registries.
set(LARA_AREA_SOURCES check.cpp rng.cpp space.cpp criterion.cpp atomic_file.cpp binary_io.cpp trajectory.cpp episode.cpp
                      config.cpp params.cpp registry.cpp scenario.cpp sensor.cpp stepper.cpp)
# The configuration and result formats are private details of the compiled core, used
# header-only so that consumers of the static library need neither package.
find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
target_include_directories(lara SYSTEM PRIVATE
  $<BUILD_INTERFACE:$<TARGET_PROPERTY:tomlplusplus::tomlplusplus,INTERFACE_INCLUDE_DIRECTORIES>>)
target_link_libraries(lara PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
