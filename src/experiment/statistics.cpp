// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "lara/core/check.hpp"

namespace lara {

std::vector<EvaluationSummary> summarize_evaluations(const std::vector<EvaluationRecord>& records) {
  // (trial, replication) -> sum of returns, episodes, training steps
  std::map<int, std::map<int, std::tuple<double, int, long long>>> points;
  for (const auto& e : records) {
    auto& [sum, count, steps] = points[e.trial][e.replication];
    sum += e.total_reward;
    ++count;
    steps = e.training_steps;
  }
  std::vector<EvaluationSummary> out;
  for (const auto& [trial, reps] : points) {
    EvaluationSummary s;
    s.trial = trial;
    s.n = static_cast<int>(reps.size());
    std::vector<double> means;
    double steps = 0;
    for (const auto& [rep, v] : reps) {
      means.push_back(std::get<0>(v) / std::get<1>(v));
      steps += static_cast<double>(std::get<2>(v));
    }
    s.training_steps_mean = steps / s.n;
    double mean = 0;
    for (double m : means) mean += m;
    mean /= s.n;
    double var = 0;
    for (double m : means) var += (m - mean) * (m - mean);
    s.return_mean = mean;
    s.return_ci95 = s.n > 1 ? student_t_975(s.n - 1) * std::sqrt(var / (s.n - 1) / s.n) : 0.0;
    s.return_min = *std::min_element(means.begin(), means.end());
    s.return_max = *std::max_element(means.begin(), means.end());
    out.push_back(s);
  }
  return out;
}

double student_t_975(int df) {
  LARA_CHECK(df >= 1, "student_t_975: degrees of freedom must be at least 1, got ", df);
  static const double table[] = {12.706204736, 4.302652730, 3.182446305, 2.776445105, 2.570581836,
                                 2.446911851, 2.364624252, 2.306004135, 2.262157163, 2.228138852,
                                 2.200985160, 2.178812830, 2.160368656, 2.144786688, 2.131449546,
                                 2.119905299, 2.109815578, 2.100922040, 2.093024054, 2.085963447,
                                 2.079613845, 2.073873068, 2.068657610, 2.063898562, 2.059538553,
                                 2.055529439, 2.051830516, 2.048407142, 2.045229642, 2.042272456};
  if (df <= 30) return table[df - 1];
  // Cornish–Fisher expansion around the normal quantile; error below 1e-6 for df > 30.
  const double z = 1.959963984540054, n = df;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * n * n * n);
}

std::vector<SummaryRow> summarize(const std::vector<TrialRecord>& records,
                                  const std::vector<std::string>& metric_names) {
  int trials = 0;
  for (const auto& r : records) trials = std::max(trials, r.trial);
  std::vector<SummaryRow> rows(static_cast<std::size_t>(trials));
  std::vector<std::vector<const TrialRecord*>> by_trial(static_cast<std::size_t>(trials));
  for (const auto& r : records) by_trial[static_cast<std::size_t>(r.trial - 1)].push_back(&r);
  for (int t = 0; t < trials; ++t) {
    SummaryRow& row = rows[static_cast<std::size_t>(t)];
    const auto& group = by_trial[static_cast<std::size_t>(t)];
    row.trial = t + 1;
    row.n = static_cast<int>(group.size());
    if (group.empty()) continue;
    double s_sum = 0, c_sum = 0, term = 0;
    for (const auto* r : group) {
      s_sum += r->steps;
      c_sum += r->cost;
      term += r->outcome == Outcome::Terminated;
    }
    row.steps_mean = s_sum / row.n;
    row.cost_mean = c_sum / row.n;
    row.terminated_fraction = term / row.n;
    if (row.n > 1) {
      double s_var = 0, c_var = 0;
      for (const auto* r : group) {
        s_var += (r->steps - row.steps_mean) * (r->steps - row.steps_mean);
        c_var += (r->cost - row.cost_mean) * (r->cost - row.cost_mean);
      }
      row.steps_sd = std::sqrt(s_var / (row.n - 1));
      row.cost_sd = std::sqrt(c_var / (row.n - 1));
      const double q = student_t_975(row.n - 1) / std::sqrt(static_cast<double>(row.n));
      row.steps_ci95 = q * row.steps_sd;
      row.cost_ci95 = q * row.cost_sd;
    }
    for (std::size_t m = 0; m < metric_names.size(); ++m) {
      SummaryRow::Metric metric;
      metric.name = metric_names[m];
      double sum = 0, var = 0;
      for (const auto* r : group) {
        LARA_CHECK(r->metrics.size() == metric_names.size(), "summarize: trial ", r->trial, " of replication ",
                   r->replication, " has ", r->metrics.size(), " metrics, expected ", metric_names.size());
        if (r->metrics[m] >= 0) sum += r->metrics[m], ++metric.n;
      }
      metric.mean = metric.n > 0 ? sum / metric.n : std::nan("");
      for (const auto* r : group) {
        if (r->metrics[m] >= 0) var += (r->metrics[m] - metric.mean) * (r->metrics[m] - metric.mean);
      }
      metric.ci95 = metric.n > 1 ? student_t_975(metric.n - 1) * std::sqrt(var / (metric.n - 1) / metric.n)
                                 : (metric.n == 1 ? 0.0 : std::nan(""));
      row.metrics.push_back(metric);
    }
  }
  return rows;
}

}  // namespace lara
