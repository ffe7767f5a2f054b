// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/experiment.hpp"

#include <filesystem>

#include "lara/core/check.hpp"

namespace lara {

ExperimentSpec load_experiment(const Config& config, const ExperimentOverrides& overrides,
                               const std::string& default_name) {
  ExperimentSpec spec;
  const Config exp = config.table("experiment");
  spec.name = exp.string("name", default_name);
  spec.trials = static_cast<int>(exp.integer("trials", 1, 1, 1000000));
  const int file_trials = spec.trials;
  spec.replications = static_cast<int>(exp.integer("replications", 1, 1, 100000));
  spec.seed = static_cast<std::uint64_t>(exp.integer("seed", 0, 0, INT64_MAX));
  if (overrides.trials > 0) config.resolve("experiment.trials", spec.trials = overrides.trials);
  if (overrides.replications > 0) {
    config.resolve("experiment.replications", spec.replications = overrides.replications);
  }
  if (overrides.seed >= 0) {
    spec.seed = static_cast<std::uint64_t>(overrides.seed);
    config.resolve("experiment.seed", overrides.seed);
  }

  const Config problem = config.table("problem");
  spec.problem = read_problem(problem.required_string("name", problem_names()), problem);
  const Config agent = config.table("agent");
  spec.agent = read_agent(agent.required_string("name", agents().names()), agent);

  const Config output = config.table("output");
  // Recorded trials are checked against the file's trial count; a --trials override that
  // shortens the run drops the ones beyond it.
  for (std::int64_t t : output.integers("record", {}, 1, file_trials)) {
    if (t <= spec.trials) spec.record_trials.push_back(static_cast<int>(t));
  }
  for (std::int64_t n : output.integers("value_map", {}, 2, 1000)) spec.value_map.push_back(static_cast<int>(n));
  spec.output_dir = output.string("directory", "results/" + spec.name);
  if (!overrides.output_dir.empty()) config.resolve("output.directory", spec.output_dir = overrides.output_dir);

  // Build one replication's parts now, so that every combination is checked up front.
  const Scenario scenario = make_problem(spec.problem, 0);
  if (!spec.value_map.empty()) {
    if (spec.value_map.size() != 2) output.fail("value_map", "must have 2 entries (nodes per observation dimension)");
    if (scenario.environment->observation_space().dim() != 2) {
      output.fail("value_map", "needs a 2-D observation; '" + spec.problem_name() + "' observes " +
                                   std::to_string(scenario.environment->observation_space().dim()));
    }
  }
  make_agent(*spec.agent, scenario, 0);
  config.finish();
  spec.resolved_json = config.resolved_json();
  spec.config_hash = config.resolved_hash();
  return spec;
}

ExperimentSpec load_experiment_file(const std::string& path, const ExperimentOverrides& overrides) {
  return load_experiment(Config::parse_file(path), overrides, std::filesystem::path(path).stem().string());
}

}  // namespace lara
