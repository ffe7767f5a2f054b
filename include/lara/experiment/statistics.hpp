// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Trial records and their summaries across replications: means, sample standard deviations
/// and Student-t 95% confidence intervals per trial (the rows of summary.csv).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "lara/core/agent.hpp"

namespace lara {

/// One trial's metrics.
struct TrialRecord {
  int replication = 0;   ///< 0-based
  int trial = 0;         ///< 1-based
  int steps = 0;
  Outcome outcome = Outcome::Truncated;
  double total_reward = 0.0;
  double cost = 0.0;
  double criterion = 0.0;
  std::size_t memory = 0;       ///< Agent::memory_size() after the trial
  std::vector<double> metrics;  ///< the problem's per-trial metrics, in its metric_names order
  double wall_time_s = 0.0;     ///< not part of trials.csv (see timing.csv)
};

/// One greedy evaluation episode ([evaluation] every = N): learning off, after training trial
/// `trial`, which ended `training_steps` environment steps into the replication.
struct EvaluationRecord {
  int replication = 0;           ///< 0-based
  int trial = 0;                 ///< the training trial it follows, 1-based
  long long training_steps = 0;  ///< environment steps of training trials 1..trial
  int episode = 0;               ///< 1-based; episode e starts alike at every evaluation point
  int steps = 0;
  Outcome outcome = Outcome::Truncated;
  double total_reward = 0.0;
  double cost = 0.0;
};

/// One row of summary.csv.
struct SummaryRow {
  int trial = 0;
  int n = 0;
  double steps_mean = 0, steps_sd = 0, steps_ci95 = 0;
  double cost_mean = 0, cost_sd = 0, cost_ci95 = 0;
  double terminated_fraction = 0;
  /// Per problem metric (metric_names order): n with a value, mean, 95% CI half-width (mean
  /// and CI are NaN when n is 0).
  struct Metric {
    std::string name;
    int n = 0;
    double mean = 0, ci95 = 0;
  };
  std::vector<Metric> metrics;
};

/// Mean, sample standard deviation and the half-width of the 95% Student-t confidence interval
/// of steps and cost per trial across replications, and the summaries of the problem metrics
/// `metric_names` (the names of the records' `metrics` entries; a negative value means "did not
/// happen" and is left out).
std::vector<SummaryRow> summarize(const std::vector<TrialRecord>& records,
                                  const std::vector<std::string>& metric_names = {});
/// One evaluation point across replications: each replication's mean return over its episodes,
/// then the mean, the 95% CI half-width, the smallest and the largest of those.
struct EvaluationSummary {
  int trial = 0;
  int n = 0;                        ///< replications
  double training_steps_mean = 0;   ///< mean over replications of the training steps behind it
  double return_mean = 0, return_ci95 = 0, return_min = 0, return_max = 0;
};
/// The evaluation points of `records`, by trial.
std::vector<EvaluationSummary> summarize_evaluations(const std::vector<EvaluationRecord>& records);

/// The 0.975 quantile of Student's t with `df` degrees of freedom (df >= 1).
double student_t_975(int df);

}  // namespace lara
