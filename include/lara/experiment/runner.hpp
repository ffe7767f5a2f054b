// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The experiment runner (SPEC section 11): replications x trials of one problem and agent
/// configuration, with per-trial metrics, summaries across replications, a manifest, atomic
/// result files, parallel replications and resumption.
///
/// **Seeds.** Replication r runs with seed s_r = derive_seed(seed, r); its agent is built with
/// derive_seed(s_r, stream_id("agent")) and trial t (1-based) draws from Rng(s_r, t). A
/// replication therefore gives the same numbers whichever thread runs it and in whatever order,
/// so `jobs = N` equals a serial run byte for byte.
///
/// **Results folder** (`output_dir`):
/// | file | content |
/// |---|---|
/// | `manifest.json` | resolved config, config hash, seeds, lara version, compiler, machine, start/end, status |
/// | `replications/rep-NNNN.csv` | the trial rows of one finished replication (written when it finishes) |
/// | `trials.csv` | every replication x trial: `replication,trial,steps,outcome,total_reward,cost,criterion,memory`, then the problem's metrics (below) |
/// | `summary.csv` | per trial across replications: `trial,n,steps_mean,steps_sd,steps_ci95,cost_mean,cost_sd,cost_ci95,terminated_fraction`, then three columns per problem metric (below) |
/// | `timing.csv` | `replication,trial,wall_time_s` (kept apart so the other files are reproducible) |
/// | `trajectories/rep-NNNN-trial-NNNN.csv` | recorded trials (TrajectoryRecorder CSV) |
/// | `values/rep-NNNN-trial-NNNN.csv` | with `[output] value_map = [n0, n1]` (2-D observations only): after each recorded trial, the agent's state_value() on an n0 x n1 grid over the observation box, `<z0 name>,<z1 name>,value`, z0 varying slowest (agents without one write nothing) |
///
/// **Problem metrics.** A problem with trial_metric_names() (scenarios.hpp; the pendulum:
/// `first_upright,upright_steps`) gets those columns appended to trials.csv and to the
/// replication files (before `wall_time_s`); problems without any (the double integrator) keep
/// exactly the columns above. In summary.csv each metric M adds `M_n,M_mean,M_ci95`: the
/// replications with a value (a negative value means "did not happen", e.g. first_upright = -1
/// for a trial that never got upright, and is left out), and the mean and 95% CI half-width
/// over those (empty cells when M_n is 0; CI 0 when M_n is 1).
/// Every file is written to a temporary name and renamed. An interrupted run leaves only whole
/// files; `resume` re-runs just the replications without a file, and the final files are the
/// same bytes as those of an uninterrupted run.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lara/core/agent.hpp"
#include "lara/experiment/config.hpp"
#include "lara/experiment/scenarios.hpp"

namespace lara {

/// A validated experiment.
struct ExperimentSpec {
  std::string name;                    ///< [experiment] name; default: the file's stem
  std::string problem;                 ///< [problem] name
  ProblemOptions problem_options;      ///< [problem] integrator, substeps
  std::string agent;                   ///< [agent] name
  int trials = 1;                      ///< [experiment] trials per replication, >= 1
  int replications = 1;                ///< [experiment] replications, >= 1
  std::uint64_t seed = 0;              ///< [experiment] base seed
  std::vector<int> record_trials;      ///< [output] record = [1, 50]: trials whose trajectories are saved
                                       ///< (those beyond a --trials override are dropped)
  std::vector<int> value_map;          ///< [output] value_map = [n0, n1]: value-function grid written after
                                       ///< recorded trials (empty: none)
  std::string output_dir;              ///< [output] directory; default "results/<name>"
  Config config;                       ///< the parsed document (agent parameters are read from it)
};

/// Reads and validates an experiment: every key is checked (type, range, unknown keys) and one
/// agent is built to validate its parameters, all before any run starts. Overrides from the
/// command line replace the file's values when set (> 0, or non-empty).
struct ExperimentOverrides {
  int trials = 0;
  int replications = 0;
  std::int64_t seed = -1;
  std::string output_dir;
};
/// `default_name` names the experiment when [experiment] has no name.
ExperimentSpec load_experiment(const Config& config, const ExperimentOverrides& overrides = {},
                               const std::string& default_name = "experiment");
/// load_experiment(Config::parse_file(path)); the default name is the file's stem.
ExperimentSpec load_experiment_file(const std::string& path, const ExperimentOverrides& overrides = {});

/// Builds the agent of a spec for a replication seed (used by the runner and by tests).
std::unique_ptr<Agent> make_experiment_agent(const ExperimentSpec& spec, const Scenario& scenario,
                                             std::uint64_t agent_seed);

/// One trial's metrics.
struct TrialRecord {
  int replication = 0;   ///< 0-based
  int trial = 0;         ///< 1-based
  int steps = 0;
  Outcome outcome = Outcome::Truncated;
  double total_reward = 0.0;
  double cost = 0.0;
  double criterion = 0.0;
  std::size_t memory = 0;     ///< Agent::memory_size() after the trial
  std::vector<double> metrics;  ///< the problem's trial_metrics(), in trial_metric_names() order
  double wall_time_s = 0.0;   ///< not part of trials.csv (see timing.csv)
};

/// Progress of a run, reported from the calling thread a few times a second.
struct RunProgress {
  int replications_done = 0, replications_total = 0;
  long long trials_done = 0, trials_total = 0;
  double elapsed_s = 0.0;
};

struct RunOptions {
  int jobs = 0;             ///< worker threads; 0 = the number of cores
  bool resume = false;      ///< keep finished replications of an earlier run of the same config
  std::function<void(const RunProgress&)> on_progress;  ///< may be empty
  const std::atomic<bool>* cancel = nullptr;  ///< set to stop after the current trials
};

struct RunSummary {
  bool complete = false;           ///< every replication finished and the aggregates were written
  int replications_done = 0;       ///< finished replications (including resumed ones)
  int replications_resumed = 0;    ///< of those, kept from the earlier run
  std::string output_dir;
};

/// Runs (or resumes) an experiment and writes its results folder. Throws std::invalid_argument
/// when `resume` is asked for a folder holding a different configuration.
RunSummary run_experiment(const ExperimentSpec& spec, const RunOptions& options = {});

/// Runs one replication in the calling thread (stops early, returning fewer trials, if
/// `cancel` is set); writes recorded trajectories under `trajectory_dir` when not empty.
std::vector<TrialRecord> run_replication(const ExperimentSpec& spec, int replication,
                                         const std::atomic<bool>* cancel = nullptr,
                                         const std::string& trajectory_dir = "");

/// One row of summary.csv.
struct SummaryRow {
  int trial = 0;
  int n = 0;
  double steps_mean = 0, steps_sd = 0, steps_ci95 = 0;
  double cost_mean = 0, cost_sd = 0, cost_ci95 = 0;
  double terminated_fraction = 0;
  /// Per problem metric (trial_metric_names() order): n with a value, mean, 95% CI half-width
  /// (mean and CI are NaN when n is 0).
  struct Metric {
    std::string name;
    int n = 0;
    double mean = 0, ci95 = 0;
  };
  std::vector<Metric> metrics;
};
/// Mean, sample standard deviation and the half-width of the 95% Student-t confidence interval
/// of steps and cost per trial across replications, and the summaries of the problem metrics
/// `metric_names` (the names of the records' `metrics` entries).
std::vector<SummaryRow> summarize(const std::vector<TrialRecord>& records,
                                  const std::vector<std::string>& metric_names = {});
/// The 0.975 quantile of Student's t with `df` degrees of freedom (df >= 1).
double student_t_975(int df);

/// Reads summary.csv of a results folder (for `lara show`), with any metric columns.
std::vector<SummaryRow> read_summary(const std::string& results_dir);

}  // namespace lara
