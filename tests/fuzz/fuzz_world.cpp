// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Fuzzes the JSON world-file reader (world_from_json). A rejection (a std::exception) is fine;
// an accepted world must write out (world_to_json) and read back to the same layout.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "rejection.hpp"
#include "lara/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lara::WorldLayout world;
  try {
    world = lara::world_from_json(text);
  } catch (const std::exception& e) {
    lara::fuzz::show_rejection(e);
    return 0;  // the documented rejection
  }
  try {
    if (lara::world_from_json(lara::world_to_json(world)) != world) {
      std::fprintf(stderr, "lara fuzz: an accepted world reads back differently\n");
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lara fuzz: an accepted world does not read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
