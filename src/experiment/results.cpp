// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/results.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "lara/core/atomic_file.hpp"
#include "lara/core/check.hpp"
#include "lara/version.hpp"

namespace fs = std::filesystem;

namespace lara {
namespace {

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string padded(int v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", v);
  return buf;
}

std::string compiler_id() {
#if defined(__clang__)
  return "clang " __clang_version__;
#elif defined(__GNUC__)
  return "gcc " __VERSION__;
#else
  return "unknown";
#endif
}

const char* kTrialHeader = "replication,trial,steps,outcome,total_reward,cost,criterion,memory";
const char* kSummaryHeader = "trial,n,steps_mean,steps_sd,steps_ci95,cost_mean,cost_sd,cost_ci95,terminated_fraction";

// The trials.csv header of a problem: the fixed columns, then its metrics.
std::string trial_header(const std::vector<std::string>& metrics) {
  std::string h = kTrialHeader;
  for (const auto& m : metrics) h += "," + m;
  return h;
}

void write_trial_row(std::ostream& out, const TrialRecord& t) {
  out << t.replication << ',' << t.trial << ',' << t.steps << ',' << to_string(t.outcome) << ','
      << g17(t.total_reward) << ',' << g17(t.cost) << ',' << g17(t.criterion) << ',' << t.memory;
  for (double m : t.metrics) out << ',' << g17(m);
}

// A summary number; NaN (no value) is an empty cell.
std::string g17_or_empty(double v) { return std::isnan(v) ? std::string() : g17(v); }


std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();  // a trailing empty cell
  return cells;
}

}  // namespace

std::string now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string replication_path(const std::string& dir, int replication) {
  return dir + "/replications/rep-" + padded(replication) + ".csv";
}

std::string trajectory_path(const std::string& dir, int replication, int trial) {
  return dir + "/trajectories/rep-" + padded(replication) + "-trial-" + padded(trial) + ".csv";
}

std::string value_map_path(const std::string& dir, int replication, int trial) {
  return dir + "/values/rep-" + padded(replication) + "-trial-" + padded(trial) + ".csv";
}

std::string evaluation_path(const std::string& dir, int replication) {
  return dir + "/replications/rep-" + padded(replication) + "-evaluations.csv";
}

namespace {
const char* const kEvaluationHeader = "replication,trial,training_steps,episode,steps,outcome,total_reward,cost";
}  // namespace

void write_evaluations(const std::string& path, const std::vector<EvaluationRecord>& rows) {
  write_file_atomic(path, [&](std::ostream& out) {
    out << kEvaluationHeader << '\n';
    for (const auto& e : rows) {
      out << e.replication << ',' << e.trial << ',' << e.training_steps << ',' << e.episode << ',' << e.steps << ','
          << to_string(e.outcome) << ',' << g17(e.total_reward) << ',' << g17(e.cost) << '\n';
    }
  });
}

void write_evaluation_aggregate(const std::string& dir, int replications) {
  std::vector<EvaluationRecord> all;
  for (int r = 0; r < replications; ++r) {
    for (const auto& e : read_evaluations(evaluation_path(dir, r))) all.push_back(e);
  }
  write_evaluations(dir + "/evaluations.csv", all);  // %.17g reads back exactly: the same text
}

std::vector<EvaluationRecord> read_evaluations(const std::string& path) {
  std::ifstream in(path);
  LARA_CHECK_IO(in.good(), path, ": cannot open");
  std::string line;
  std::getline(in, line);
  LARA_CHECK_IO(line == kEvaluationHeader, path, ": unexpected header");
  std::vector<EvaluationRecord> out;
  for (int row = 2; std::getline(in, line); ++row) {
    const auto c = split_csv(line);
    LARA_CHECK_IO(c.size() == 8 && (c[5] == "terminated" || c[5] == "truncated"), path, ":", row, ": malformed row");
    EvaluationRecord e;
    try {
      e.replication = std::stoi(c[0]);
      e.trial = std::stoi(c[1]);
      e.training_steps = std::stoll(c[2]);
      e.episode = std::stoi(c[3]);
      e.steps = std::stoi(c[4]);
      e.total_reward = std::stod(c[6]);
      e.cost = std::stod(c[7]);
    } catch (const std::exception&) {
      LARA_CHECK_IO(false, path, ":", row, ": malformed row");
    }
    e.outcome = c[5] == "terminated" ? Outcome::Terminated : Outcome::Truncated;
    out.push_back(e);
  }
  return out;
}

// Replication files hold the trial rows plus the wall time as a last column.
void write_replication(const std::string& path, const std::vector<TrialRecord>& rows,
                       const std::vector<std::string>& metrics) {
  write_file_atomic(path, [&](std::ostream& out) {
    out << trial_header(metrics) << ",wall_time_s\n";
    for (const auto& t : rows) {
      write_trial_row(out, t);
      out << ',' << g17(t.wall_time_s) << '\n';
    }
  });
}

std::vector<TrialRecord> read_replication(const std::string& path, int expected_trials,
                                          const std::vector<std::string>& metrics) {
  std::ifstream in(path);
  LARA_CHECK_IO(in.good(), path, ": cannot open");
  std::string line;
  std::getline(in, line);
  LARA_CHECK_IO(line == trial_header(metrics) + ",wall_time_s", path, ": unexpected header");
  const std::size_t columns = 9 + metrics.size();
  std::vector<TrialRecord> rows;
  while (std::getline(in, line)) {
    const auto c = split_csv(line);
    LARA_CHECK_IO(c.size() == columns, path, ": malformed row '", line, "'");
    TrialRecord t;
    try {
      t.replication = std::stoi(c[0]);
      t.trial = std::stoi(c[1]);
      t.steps = std::stoi(c[2]);
      LARA_CHECK_IO(c[3] == "terminated" || c[3] == "truncated", path, ": bad outcome '", c[3], "'");
      t.outcome = c[3] == "terminated" ? Outcome::Terminated : Outcome::Truncated;
      t.total_reward = std::stod(c[4]);
      t.cost = std::stod(c[5]);
      t.criterion = std::stod(c[6]);
      t.memory = static_cast<std::size_t>(std::stoull(c[7]));
      for (std::size_t m = 0; m < metrics.size(); ++m) t.metrics.push_back(std::stod(c[8 + m]));
      t.wall_time_s = std::stod(c[columns - 1]);
    } catch (const std::logic_error&) {
      LARA_CHECK_IO(false, path, ": malformed number in row '", line, "'");
    }
    rows.push_back(t);
  }
  LARA_CHECK_IO(static_cast<int>(rows.size()) == expected_trials, path, ": holds ", rows.size(),
                " trials, expected ", expected_trials);
  return rows;
}

void write_aggregates(const std::string& dir, const std::vector<TrialRecord>& all,
                      const std::vector<std::string>& metric_names) {
  write_file_atomic(dir + "/trials.csv", [&](std::ostream& out) {
    out << trial_header(metric_names) << '\n';
    for (const auto& t : all) {
      write_trial_row(out, t);
      out << '\n';
    }
  });
  write_file_atomic(dir + "/timing.csv", [&](std::ostream& out) {
    out << "replication,trial,wall_time_s\n";
    for (const auto& t : all) out << t.replication << ',' << t.trial << ',' << g17(t.wall_time_s) << '\n';
  });
  write_file_atomic(dir + "/summary.csv", [&](std::ostream& out) {
    out << kSummaryHeader;
    for (const auto& m : metric_names) out << ',' << m << "_n," << m << "_mean," << m << "_ci95";
    out << '\n';
    for (const auto& s : summarize(all, metric_names)) {
      out << s.trial << ',' << s.n << ',' << g17(s.steps_mean) << ',' << g17(s.steps_sd) << ','
          << g17(s.steps_ci95) << ',' << g17(s.cost_mean) << ',' << g17(s.cost_sd) << ','
          << g17(s.cost_ci95) << ',' << g17(s.terminated_fraction);
      for (const auto& m : s.metrics) out << ',' << m.n << ',' << g17_or_empty(m.mean) << ',' << g17_or_empty(m.ci95);
      out << '\n';
    }
  });
}

std::string manifest_json(const ExperimentSpec& spec, const std::vector<std::uint64_t>& replication_seeds,
                          const std::string& status, const std::string& started, const std::string& finished,
                          int jobs) {
  nlohmann::ordered_json m;
  m["lara_version"] = kVersion;
  m["experiment"] = spec.name;
  m["status"] = status;
  m["config_hash"] = std::to_string(spec.config_hash);
  m["config"] = nlohmann::ordered_json::parse(spec.resolved_json);
  std::vector<std::string> seeds;
  for (std::uint64_t s : replication_seeds) seeds.push_back(std::to_string(s));
  m["replication_seeds"] = seeds;
  m["compiler"] = compiler_id();
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  m["machine"] = {{"hostname", host}, {"cores", std::thread::hardware_concurrency()}};
  m["jobs"] = jobs;
  m["started"] = started;
  m["finished"] = finished;
  return m.dump(2) + "\n";
}

std::string manifest_config_hash(const std::string& path) {
  std::ifstream in(path);
  LARA_CHECK_IO(in.good(), path, ": cannot open the manifest");
  nlohmann::json manifest;
  try {
    in >> manifest;
  } catch (const nlohmann::json::exception& e) {
    LARA_CHECK_IO(false, path, ": malformed manifest: ", e.what());
  }
  LARA_CHECK_IO(manifest.is_object(), path, ": malformed manifest: not a JSON object");
  return manifest.value("config_hash", std::string());
}

bool write_value_map(const std::string& path, const Agent& agent, const BoxSpace& obs, const std::vector<int>& grid) {
  LARA_CHECK(obs.dim() == 2 && grid.size() == 2, "value map: needs a 2-D observation box and a 2-entry grid");
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  if (!agent.state_value(z)) return false;
  fs::create_directories(fs::path(path).parent_path());
  write_file_atomic(path, [&](std::ostream& out) {
    out << obs.name(0) << ',' << obs.name(1) << ",value\n";
    for (int i = 0; i < grid[0]; ++i) {
      for (int j = 0; j < grid[1]; ++j) {
        z(0) = obs.low()(0) + obs.width()(0) * i / (grid[0] - 1);
        z(1) = obs.low()(1) + obs.width()(1) * j / (grid[1] - 1);
        out << g17(z(0)) << ',' << g17(z(1)) << ',' << g17(*agent.state_value(z)) << '\n';
      }
    }
  });
  return true;
}

std::vector<SummaryRow> read_summary(const std::string& results_dir) {
  const std::string path = results_dir + "/summary.csv";
  std::ifstream in(path);
  LARA_CHECK_IO(in.good(), path, ": cannot open (is '", results_dir, "' a finished results folder?)");
  std::string line;
  std::getline(in, line);
  LARA_CHECK_IO(line.rfind(kSummaryHeader, 0) == 0, path, ": not a lara summary");
  // Metric columns come in threes: M_n, M_mean, M_ci95.
  const auto header = split_csv(line);
  std::vector<std::string> metric_names;
  for (std::size_t i = 9; i < header.size(); i += 3) {
    const std::string& n = header[i];
    const bool ok = i + 2 < header.size() && n.size() > 2 && n.compare(n.size() - 2, 2, "_n") == 0 &&
                    header[i + 1] == n.substr(0, n.size() - 2) + "_mean" &&
                    header[i + 2] == n.substr(0, n.size() - 2) + "_ci95";
    LARA_CHECK_IO(ok, path, ": unexpected metric columns after terminated_fraction in '", line, "'");
    metric_names.push_back(n.substr(0, n.size() - 2));
  }
  const auto number_or_nan = [](const std::string& cell) { return cell.empty() ? std::nan("") : std::stod(cell); };
  std::vector<SummaryRow> rows;
  while (std::getline(in, line)) {
    const auto c = split_csv(line);
    LARA_CHECK_IO(c.size() == header.size(), path, ": malformed row '", line, "'");
    SummaryRow s;
    try {
      s.trial = std::stoi(c[0]);
      s.n = std::stoi(c[1]);
      s.steps_mean = std::stod(c[2]);
      s.steps_sd = std::stod(c[3]);
      s.steps_ci95 = std::stod(c[4]);
      s.cost_mean = std::stod(c[5]);
      s.cost_sd = std::stod(c[6]);
      s.cost_ci95 = std::stod(c[7]);
      s.terminated_fraction = std::stod(c[8]);
      for (std::size_t m = 0; m < metric_names.size(); ++m) {
        SummaryRow::Metric metric;
        metric.name = metric_names[m];
        metric.n = std::stoi(c[9 + 3 * m]);
        metric.mean = number_or_nan(c[10 + 3 * m]);
        metric.ci95 = number_or_nan(c[11 + 3 * m]);
        s.metrics.push_back(metric);
      }
    } catch (const std::logic_error&) {
      LARA_CHECK_IO(false, path, ": malformed number in row '", line, "'");
    }
    rows.push_back(s);
  }
  return rows;
}

}  // namespace lara
