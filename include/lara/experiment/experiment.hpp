// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Experiment files (SPEC section 11): an experiment is one problem and one agent
/// configuration run for replications x trials from a base seed. `load_experiment` reads and
/// validates a whole file — every key typed and range-checked with file:line, unknown keys
/// rejected, one problem instance and one agent built — before anything runs, and keeps the
/// result as immutable, typed configurations that the runner's threads share.
///
/// File layout: `[experiment]` name, trials, replications, seed; `[problem]` name, the
/// problem's keys (`lara show <problem>`) and `sensor`; `[agent]` name, the agent's keys
/// (`lara show <agent>`) and `perception`; `[output]` directory, record, value_map.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lara/core/config.hpp"
#include "lara/core/params.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

/// The [experiment] table; its limits are also those of the command line's --trials,
/// --replications and --seed and of Python's run_experiment.
struct ExperimentParams {
  std::string name;  ///< default: the file's stem
  int trials = 1;
  int replications = 1;
  std::int64_t seed = 0;
};

template <>
struct ParamTraits<ExperimentParams> {
  static constexpr const char* name = "experiment";
  static auto fields() {
    using P = ExperimentParams;
    return std::make_tuple(field("name", &P::name).doc("the experiment's name (default: the file's stem)"),
                           field("trials", &P::trials).min(1).max(1000000).doc("trials per replication"),
                           field("replications", &P::replications).min(1).max(100000).doc("independent replications"),
                           field("seed", &P::seed).min(0).doc("base seed; replication r uses derive_seed(seed, r)"));
  }
};

/// The [evaluation] table: greedy episodes (learning and exploration off) at set intervals, the
/// learning curve of an agent as its user would deploy it.
struct EvaluationParams {
  int every = 0;      ///< after every this many training trials (0: no evaluation)
  int episodes = 10;  ///< episodes per evaluation point
};

template <>
struct ParamTraits<EvaluationParams> {
  static constexpr const char* name = "evaluation";
  static auto fields() {
    using P = EvaluationParams;
    return std::make_tuple(
        field("every", &P::every).min(0).max(1000000).doc("greedy evaluation after every this many trials (0: none)"),
        field("episodes", &P::episodes).min(1).max(100000).doc("greedy episodes per evaluation point"));
  }
};

/// A validated experiment.
struct ExperimentSpec {
  std::string name;                              ///< [experiment] name; default: the file's stem
  std::shared_ptr<const ProblemConfig> problem;  ///< [problem]
  std::shared_ptr<const AgentConfig> agent;      ///< [agent]
  int trials = 1;                                ///< [experiment] trials per replication, >= 1
  int replications = 1;                          ///< [experiment] replications, >= 1
  std::uint64_t seed = 0;                        ///< [experiment] base seed
  std::vector<int> record_trials;  ///< [output] record = [1, 50]: trials whose trajectories are saved
                                   ///< (those beyond a --trials override are dropped)
  std::vector<int> value_map;      ///< [output] value_map = [n0, n1]: value-function grid written after
                                   ///< recorded trials (empty: none)
  EvaluationParams evaluation;     ///< [evaluation]: greedy episodes at intervals (every = 0: none)
  std::string output_dir;          ///< [output] directory; default "results/<name>"
  std::string resolved_json;       ///< every key read, with the value used (defaults included)
  std::uint64_t config_hash = 0;   ///< a stable hash of resolved_json (guards --resume)

  /// The problem's registry name.
  std::string problem_name() const { return problem->name(); }
  /// The agent's registry name.
  const std::string& agent_name() const { return agent->entry->name; }
};

/// Command-line replacements of the file's values, applied when set (output_dir: non-empty)
/// and then checked against ExperimentParams' limits like the file's own values.
struct ExperimentOverrides {
  std::optional<int> trials;
  std::optional<int> replications;
  std::optional<std::int64_t> seed;
  std::string output_dir;
};

/// Reads and validates an experiment: every key is checked (type, range, unknown keys) and one
/// problem instance and agent are built, all before any run starts. `default_name` names the
/// experiment when [experiment] has no name.
ExperimentSpec load_experiment(const Config& config, const ExperimentOverrides& overrides = {},
                               const std::string& default_name = "experiment");
/// load_experiment(Config::parse_file(path)); the default name is the file's stem.
ExperimentSpec load_experiment_file(const std::string& path, const ExperimentOverrides& overrides = {});

}  // namespace lara
