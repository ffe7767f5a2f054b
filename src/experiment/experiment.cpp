// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/experiment.hpp"

#include <algorithm>
#include <filesystem>

#include "lara/core/check.hpp"

namespace lara {
namespace {

// Builds one replication's problem and agent, as the runner will.
void check_buildable(const ExperimentSpec& spec, const Config& output, const Config& evaluation) {
  const Scenario scenario = make_problem(spec.problem, 0);
  if (!spec.value_map.empty()) {
    if (spec.value_map.size() != 2) output.fail("value_map", "must have 2 entries (nodes per observation dimension)");
    if (scenario.environment->observation_space().dim() != 2) {
      output.fail("value_map", "needs a 2-D observation; '" + spec.problem_name() + "' observes " +
                                   std::to_string(scenario.environment->observation_space().dim()));
    }
  }
  auto agent = make_agent(*spec.agent, scenario, 0);
  if (spec.evaluation.every > 0 && !agent->set_learning(false)) {
    evaluation.fail("every", "needs an agent that can stop learning for its evaluation episodes (sarsa, lookahead); '" +
                                 spec.agent_name() + "' cannot");
  }
}

}  // namespace

ExperimentSpec load_experiment(const Config& config, const ExperimentOverrides& overrides,
                               const std::string& default_name) {
  ExperimentSpec spec;
  const Config exp = config.table("experiment");
  ExperimentParams settings;
  settings.name = default_name;
  read_params(exp, settings);
  const int file_trials = settings.trials;
  if (overrides.trials) config.resolve("experiment.trials", settings.trials = *overrides.trials);
  if (overrides.replications) {
    config.resolve("experiment.replications", settings.replications = *overrides.replications);
  }
  if (overrides.seed) config.resolve("experiment.seed", settings.seed = *overrides.seed);
  validate_params(settings);  // the overrides, by the same limits as the file
  spec.name = settings.name;
  spec.trials = settings.trials;
  spec.replications = settings.replications;
  spec.seed = static_cast<std::uint64_t>(settings.seed);

  const Config problem = config.table("problem");
  const std::string problem_name = problem.required_string("name");
  if (problem_name.find(':') == std::string::npos) {
    // A plain name is one of the registered problems (families need "<family>:<member>").
    std::vector<std::string> known = problem_names();
    if (std::find(known.begin(), known.end(), problem_name) == known.end()) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      for (const ProblemEntry* e : problems().entries()) {
        if (e->family) list += ", " + e->name + ":<id>";
      }
      problem.fail("name", "must be one of " + list + "; got '" + quote_for_message(problem_name) + "'");
    }
    spec.problem = read_problem(problem_name, problem);
  } else {
    try {
      spec.problem = read_problem(problem_name, problem);
    } catch (const ConfigError&) {
      throw;
    } catch (const std::invalid_argument& e) {  // no such family, or one this program lacks
      problem.fail("name", std::string("cannot be used here: ") + e.what());
    }
  }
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
  const Config evaluation = config.table("evaluation");
  read_params(evaluation, spec.evaluation);
  if (!overrides.output_dir.empty()) config.resolve("output.directory", spec.output_dir = overrides.output_dir);

  // Build one replication's parts now, so that every combination is checked up front; what
  // fails here (a world file that cannot be read, say) is the file's fault: a ConfigError.
  try {
    check_buildable(spec, output, evaluation);
  } catch (const std::runtime_error& e) {
    throw ConfigError(config.source() + ": " + e.what());
  }
  config.finish();
  spec.resolved_json = config.resolved_json();
  spec.config_hash = config.resolved_hash();
  return spec;
}

ExperimentSpec load_experiment_file(const std::string& path, const ExperimentOverrides& overrides) {
  return load_experiment(Config::parse_file(path), overrides, std::filesystem::path(path).stem().string());
}

}  // namespace lara
