// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The experiment runner (SPEC section 11): replications x trials of one validated experiment
/// (experiment.hpp), parallel replications, progress, resumption, and the results folder
/// (results.hpp).
///
/// **Seeds.** Replication r runs with seed s_r = derive_seed(seed, r): its problem instance is
/// built with s_r, its agent with derive_seed(s_r, stream_id("agent")), and trial t (1-based)
/// draws from Rng(s_r, t). A replication therefore gives the same numbers whichever thread runs
/// it and in whatever order, so `jobs = N` equals a serial run byte for byte.
///
/// An interrupted run leaves only whole files; `resume` re-runs just the replications without
/// a file, and the final files are the same bytes as those of an uninterrupted run.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lara/experiment/experiment.hpp"
#include "lara/experiment/results.hpp"
#include "lara/experiment/statistics.hpp"

namespace lara {

/// Progress of a run, reported from the calling thread a few times a second.
struct RunProgress {
  int replications_done = 0, replications_total = 0;
  long long trials_done = 0, trials_total = 0;
  double elapsed_s = 0.0;
};

/// The most worker threads a run takes (--jobs, RunOptions::jobs, Python's jobs=): more than
/// the replications or cores gain nothing, and a bound keeps a typo from exhausting threads.
inline constexpr int kMaxJobs = 256;

struct RunOptions {
  int jobs = 0;             ///< worker threads, 1..kMaxJobs; 0 = the number of cores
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

/// The seed of replication r: derive_seed(spec.seed, r).
std::uint64_t replication_seed(const ExperimentSpec& spec, int replication);

/// Runs (or resumes) an experiment and writes its results folder. Throws std::invalid_argument
/// when `jobs` is outside 0..kMaxJobs or `resume` is asked for a folder holding a different
/// configuration, and std::runtime_error when no worker thread can be started.
RunSummary run_experiment(const ExperimentSpec& spec, const RunOptions& options = {});

/// Runs one replication in the calling thread (stops early, returning fewer trials, if
/// `cancel` is set); writes recorded trajectories (and value maps) under `results_dir` when it
/// is not empty.
std::vector<TrialRecord> run_replication(const ExperimentSpec& spec, int replication,
                                         const std::atomic<bool>* cancel = nullptr,
                                         const std::string& results_dir = "");

}  // namespace lara
