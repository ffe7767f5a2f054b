// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Fuzzes the experiment-file reader: the text is parsed as TOML (Config::parse_string) and
// loaded as an experiment (load_experiment), which reads every key through the registries'
// typed parameter tables, builds one problem instance and one agent and rejects unknown keys.
// A rejection (a std::exception: ConfigError, std::invalid_argument, std::runtime_error) is
// fine. The registries allow valid experiments that need gigabytes or minutes to build (a
// case-based memory of 2^26 cases, a value-iteration grid of 10^7 nodes); tests/fuzz/run.sh runs
// this harness with out-of-memory and timeout reports recorded rather than fatal, for triage.
#include <cstdint>
#include <exception>
#include <string>

#include "rejection.hpp"
#include "lara/core/config.hpp"
#include "lara/experiment/experiment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const lara::Config config = lara::Config::parse_string(text, "fuzz.toml");
    const lara::ExperimentSpec spec = lara::load_experiment(config);
    static_cast<void>(spec);
  } catch (const std::exception& e) {
    lara::fuzz::show_rejection(e);  // the documented rejection
  }
  return 0;
}
