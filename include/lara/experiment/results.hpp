// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The results folder of an experiment run, and its readers and writers. Every file is written
/// to a temporary name and renamed, so a folder only ever holds whole files.
///
/// | file | content |
/// |---|---|
/// | `manifest.json` | resolved config, config hash, seeds, lara version, compiler, machine, start/end, status |
/// | `replications/rep-NNNN.csv` | the trial rows of one finished replication (written when it finishes), plus `wall_time_s` |
/// | `trials.csv` | every replication x trial: `replication,trial,steps,outcome,total_reward,cost,criterion,memory`, then the problem's metrics |
/// | `summary.csv` | per trial across replications: `trial,n,steps_mean,steps_sd,steps_ci95,cost_mean,cost_sd,cost_ci95,terminated_fraction`, then `M_n,M_mean,M_ci95` per problem metric M |
/// | `timing.csv` | `replication,trial,wall_time_s` (kept apart so the other files are reproducible) |
/// | `evaluations.csv` | with `[evaluation] every = N`: `replication,trial,training_steps,episode,steps,outcome,total_reward,cost`, one row per greedy episode (also `replications/rep-NNNN-evaluations.csv`, written before the replication's own file) |
/// | `trajectories/rep-NNNN-trial-NNNN.csv` | recorded trials (TrajectoryRecorder CSV) |
/// | `values/rep-NNNN-trial-NNNN.csv` | with `[output] value_map = [n0, n1]` (2-D observations only): after each recorded trial, the agent's state_value() on an n0 x n1 grid over the observation box, `<z0 name>,<z1 name>,value`, z0 varying slowest (agents without one write nothing) |
///
/// **Problem metrics.** A problem with per-trial metrics (the pendulum:
/// `first_upright,upright_steps`) gets those columns appended to trials.csv and to the
/// replication files (before `wall_time_s`); problems without any (the double integrator) keep
/// exactly the columns above. In summary.csv each metric M adds `M_n,M_mean,M_ci95`: the
/// replications with a value (a negative value means "did not happen", e.g. first_upright = -1
/// for a trial that never got upright, and is left out), and the mean and 95% CI half-width
/// over those (empty cells when M_n is 0; CI 0 when M_n is 1).
#pragma once

#include <string>
#include <vector>

#include "lara/core/agent.hpp"
#include "lara/core/space.hpp"
#include "lara/experiment/experiment.hpp"
#include "lara/experiment/statistics.hpp"

namespace lara {

/// `<dir>/replications/rep-NNNN.csv`.
std::string replication_path(const std::string& dir, int replication);
/// `<dir>/trajectories/rep-NNNN-trial-NNNN.csv`.
std::string trajectory_path(const std::string& dir, int replication, int trial);
/// `<dir>/values/rep-NNNN-trial-NNNN.csv`.
std::string value_map_path(const std::string& dir, int replication, int trial);

/// `<dir>/replications/rep-NNNN-evaluations.csv`.
std::string evaluation_path(const std::string& dir, int replication);
/// Writes one replication's evaluation episodes.
void write_evaluations(const std::string& path, const std::vector<EvaluationRecord>& rows);
/// Writes evaluations.csv into `dir` from the replication files of replications 0..n-1, in
/// order; std::runtime_error naming a file that is missing or malformed.
void write_evaluation_aggregate(const std::string& dir, int replications);

/// Reads evaluations.csv (or a replication's evaluation file); std::runtime_error naming the
/// path for a wrong header or a malformed row.
std::vector<EvaluationRecord> read_evaluations(const std::string& path);

/// Writes one finished replication's rows (with wall times).
void write_replication(const std::string& path, const std::vector<TrialRecord>& rows,
                       const std::vector<std::string>& metric_names);
/// Reads a replication file written by write_replication; std::runtime_error naming the path
/// for a wrong header, a malformed row or another number of trials than `expected_trials`.
std::vector<TrialRecord> read_replication(const std::string& path, int expected_trials,
                                          const std::vector<std::string>& metric_names);
/// Writes trials.csv, timing.csv and summary.csv of `records` (all replications, in order)
/// into `dir`.
void write_aggregates(const std::string& dir, const std::vector<TrialRecord>& records,
                      const std::vector<std::string>& metric_names);
/// Reads summary.csv of a results folder (for `lara show`), with any metric columns.
std::vector<SummaryRow> read_summary(const std::string& results_dir);

/// The manifest.json text of a run: `status` is "running", "interrupted" or "complete";
/// `started`/`finished` are ISO 8601 UTC times ("" when not yet).
std::string manifest_json(const ExperimentSpec& spec, const std::vector<std::uint64_t>& replication_seeds,
                          const std::string& status, const std::string& started, const std::string& finished,
                          int jobs);
/// The config hash recorded in a manifest file; std::runtime_error when it cannot be read.
std::string manifest_config_hash(const std::string& path);
/// The current UTC time, "2026-12-16T10:00:00Z".
std::string now_iso8601();

/// Writes the agent's state_value() on an n0 x n1 grid over a 2-D observation box, z0 varying
/// slowest; writes nothing (and returns false) when the agent holds no values.
bool write_value_map(const std::string& path, const Agent& agent, const BoxSpace& observations,
                     const std::vector<int>& grid);

}  // namespace lara
