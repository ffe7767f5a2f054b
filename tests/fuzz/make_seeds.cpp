// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Writes the seed inputs of the binary and world harnesses, made by lara itself:
//   lara_fuzz_seeds <corpus directory>
// writes <dir>/binary/<loader>-<n> (the selector byte, then to_bytes() of an object of the
// loader's shape) and <dir>/world/generated-<n>.json (world_to_json of generated worlds). The
// experiment seeds are the files of experiments/, copied as they are.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "binary_targets.hpp"
#include "lara/sim/world.hpp"

namespace {

void write(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus directory>\n", argv[0]);
    return 2;
  }
  const fs::path root(argv[1]);
  fs::create_directories(root / "binary");
  fs::create_directories(root / "world");
  const auto& targets = lara::fuzz::binary_targets();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    int n = 0;
    for (const std::string& bytes : targets[i].seeds()) {
      const std::string input = std::string(1, static_cast<char>(i)) + bytes;
      write(root / "binary" / (std::string(targets[i].name) + "-" + std::to_string(n++)), input);
    }
  }
  lara::WorldGeneratorParams params;
  write(root / "world" / "generated-1.json", lara::world_to_json(lara::generate_world(params, 1)));
  params.clutter = 0.25;
  params.sites = 6;
  params.obstacle_gap = 0.2;
  write(root / "world" / "generated-2.json", lara::world_to_json(lara::generate_world(params, 2)));
  params.clutter = 0.0;
  params.sites = 0;
  write(root / "world" / "generated-3.json", lara::world_to_json(lara::generate_world(params, 3)));
  std::printf("seeds written under %s\n", root.string().c_str());
  return 0;
}
