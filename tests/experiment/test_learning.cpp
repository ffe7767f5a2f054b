// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Reduced, deterministic versions of the chapter-4 experiment files (experiments/*.toml): each
// configuration, with fewer trials, 2 replications and a fixed seed, must improve on its first
// trial by at least a margin measured on this reduced run. They catch a change that stops a
// configuration from learning without running the full experiments.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "lara/experiment/runner.hpp"

using namespace lara;

namespace {

struct Reduced {
  const char* file;   // in experiments/
  int trials;         // the reduced run's trials per replication
  double max_ratio;   // mean cost of the last 3 trials / mean cost of the first, at most
};

// Measured ratios (seed 7, 2 replications, 30 trials) are in the comments. The bounds leave room
// for harmless changes (another compiler's rounding) but fail when learning stops: on the double
// integrator a first trial that leaves the box costs ~50 and doing nothing 10, so 0.2 means
// "better than doing nothing"; the instance-based row is loose because its reduced replications
// still leave the box in 3 of the 6 trials 28-30.
const Reduced kReduced[] = {
    {"double-integrator-cmac", 30, 0.2},  // measured 0.101
    {"double-integrator-cmac-skewed", 30, 0.2},  // measured 0.047
    {"double-integrator-instance", 30, 0.8},  // measured 0.620
    {"double-integrator-instance-skewed", 30, 0.2},  // measured 0.099
    {"double-integrator-case", 30, 0.2},  // measured 0.065
    {"double-integrator-case-skewed", 30, 0.2},  // measured 0.050
    {"pendulum-cmac", 30, 0.6},  // measured 0.489
    {"pendulum-cmac-skewed", 30, 0.6},  // measured 0.495
    {"pendulum-case", 30, 0.8},  // measured 0.656
    {"pendulum-case-skewed", 30, 0.8},  // measured 0.664
};

}  // namespace

TEST_CASE("learning: every chapter-4 configuration improves in a reduced run", "[integration]") {
  for (const Reduced& r : kReduced) {
    DYNAMIC_SECTION(r.file) {
      ExperimentOverrides o;
      o.trials = r.trials;
      o.replications = 2;
      o.seed = 7;
      const ExperimentSpec spec = load_experiment_file(std::string(LARA_TEST_DATA_DIR) + "/../../experiments/" + r.file + ".toml", o);
      double first = 0.0, last = 0.0;
      for (int rep = 0; rep < spec.replications; ++rep) {
        const std::vector<TrialRecord> rows = run_replication(spec, rep);
        REQUIRE(static_cast<int>(rows.size()) == r.trials);
        first += rows.front().cost / spec.replications;
        for (int t = r.trials - 3; t < r.trials; ++t) last += rows[static_cast<std::size_t>(t)].cost / (3.0 * spec.replications);
      }
      std::printf("%-36s first %9.4f  last-3 %9.4f  ratio %.4f\n", r.file, first, last, last / first);
      CHECK(last < r.max_ratio * first);
    }
  }
}

TEST_CASE("learning: every experiment file in experiments/ loads and validates", "[unit]") {
  // experiments/gymnasium/ needs the Python module (python/tests check it); sweeps/ holds
  // sweep files.
  namespace fs = std::filesystem;
  int files = 0;
  for (const char* folder : {"/../../experiments", "/../../experiments/mars-rover"}) {
    for (const fs::directory_entry& e : fs::directory_iterator(std::string(LARA_TEST_DATA_DIR) + folder)) {
      if (e.path().extension() != ".toml") continue;
      INFO(e.path().string());
      ExperimentOverrides o;
      o.trials = 1;
      o.replications = 1;
      CHECK_NOTHROW(load_experiment_file(e.path().string(), o));
      ++files;
    }
  }
  CHECK(files >= 20);
}
