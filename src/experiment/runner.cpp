// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/runner.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "lara/core/atomic_file.hpp"
#include "lara/core/check.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"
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

std::string now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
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

std::uint64_t replication_seed(const ExperimentSpec& spec, int r) {
  return derive_seed(spec.seed, static_cast<std::uint64_t>(r));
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

std::string rep_path(const std::string& dir, int r) {
  return dir + "/replications/rep-" + padded(r) + ".csv";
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

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();  // a trailing empty cell
  return cells;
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

nlohmann::ordered_json manifest_json(const ExperimentSpec& spec, const std::string& status,
                                     const std::string& started, const std::string& finished, int jobs) {
  nlohmann::ordered_json m;
  m["lara_version"] = kVersion;
  m["experiment"] = spec.name;
  m["status"] = status;
  m["config_hash"] = std::to_string(spec.config.resolved_hash());
  m["config"] = nlohmann::ordered_json::parse(spec.config.resolved_json());
  std::vector<std::string> seeds;
  for (int r = 0; r < spec.replications; ++r) seeds.push_back(std::to_string(replication_seed(spec, r)));
  m["replication_seeds"] = seeds;
  m["compiler"] = compiler_id();
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  m["machine"] = {{"hostname", host}, {"cores", std::thread::hardware_concurrency()}};
  m["jobs"] = jobs;
  m["started"] = started;
  m["finished"] = finished;
  return m;
}

}  // namespace

ExperimentSpec load_experiment(const Config& config, const ExperimentOverrides& overrides,
                               const std::string& default_name) {
  ExperimentSpec spec;
  spec.config = config;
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
  spec.problem = problem.required_string("name", problem_names());
  if (!preset_names(spec.problem).empty()) {
    spec.problem_options.preset = problem.string("preset", preset_names(spec.problem).front(), preset_names(spec.problem));
  }
  if (problem.has("integrator")) {
    spec.problem_options.integrator =
        parse_integrator(problem.string("integrator", "rk4", {"rk4", "euler", "semi-implicit-euler"}));
  }
  if (problem.has("substeps")) spec.problem_options.substeps = static_cast<int>(problem.integer("substeps", 1, 1, 1000));
  if (problem.has("sensor")) {
    const Config sensor = problem.table("sensor");
    for (std::int64_t k : sensor.integers("keep", {}, 0, 1000)) spec.problem_options.sensor_keep.push_back(static_cast<int>(k));
    if (spec.problem_options.sensor_keep.empty()) sensor.fail("keep", "must name at least one observation entry");
    spec.problem_options.sensor_noise = sensor.numbers("noise", {}, 0.0, 1e6);
  }

  const Config agent = config.table("agent");
  spec.agent = agent.required_string("name", agent_names(spec.problem));

  const Config output = config.table("output");
  // Recorded trials are checked against the file's trial count; a --trials override that
  // shortens the run drops the ones beyond it.
  for (std::int64_t t : output.integers("record", {}, 1, file_trials)) {
    if (t <= spec.trials) spec.record_trials.push_back(static_cast<int>(t));
  }
  for (std::int64_t n : output.integers("value_map", {}, 2, 1000)) spec.value_map.push_back(static_cast<int>(n));
  spec.output_dir = output.string("directory", "results/" + spec.name);
  if (!overrides.output_dir.empty()) config.resolve("output.directory", spec.output_dir = overrides.output_dir);

  // Build one replication's parts now, so that every parameter is read and checked up front.
  Scenario scenario = [&] {
    try {
      return make_problem(spec.problem, spec.problem_options);
    } catch (const std::invalid_argument& e) {
      if (problem.has("sensor")) problem.table("sensor").fail("keep", e.what());
      throw;
    }
  }();
  if (!spec.value_map.empty()) {
    if (spec.value_map.size() != 2) output.fail("value_map", "must have 2 entries (nodes per observation dimension)");
    if (scenario.environment->observation_space().dim() != 2) {
      output.fail("value_map", "needs a 2-D observation; '" + spec.problem + "' observes " +
                                   std::to_string(scenario.environment->observation_space().dim()));
    }
  }
  make_experiment_agent(spec, scenario, 0);
  config.finish();
  return spec;
}

ExperimentSpec load_experiment_file(const std::string& path, const ExperimentOverrides& overrides) {
  return load_experiment(Config::parse_file(path), overrides, fs::path(path).stem().string());
}

std::unique_ptr<Agent> make_experiment_agent(const ExperimentSpec& spec, const Scenario& scenario,
                                             std::uint64_t agent_seed) {
  return make_agent(spec.agent, scenario, spec.config.table("agent"), agent_seed);
}

namespace {

// The agent's state_value() on the spec's value_map grid over the observation box.
void write_value_map(const ExperimentSpec& spec, const Scenario& scenario, const Agent& agent, const std::string& path) {
  const BoxSpace& obs = scenario.environment->observation_space();
  const BoxSpace& actions = scenario.environment->action_space();
  Eigen::Vector2d z;
  if (!state_value(agent, actions, z.setZero())) return;
  fs::create_directories(fs::path(path).parent_path());
  write_file_atomic(path, [&](std::ostream& out) {
    out << obs.name(0) << ',' << obs.name(1) << ",value\n";
    for (int i = 0; i < spec.value_map[0]; ++i) {
      for (int j = 0; j < spec.value_map[1]; ++j) {
        z(0) = obs.low()(0) + obs.width()(0) * i / (spec.value_map[0] - 1);
        z(1) = obs.low()(1) + obs.width()(1) * j / (spec.value_map[1] - 1);
        out << g17(z(0)) << ',' << g17(z(1)) << ',' << g17(*state_value(agent, actions, z)) << '\n';
      }
    }
  });
}

std::vector<TrialRecord> run_replication_counted(const ExperimentSpec& spec, int replication,
                                                 const std::atomic<bool>* cancel,
                                                 const std::string& trajectory_dir,
                                                 std::atomic<long long>* trials_counter) {
  const std::uint64_t seed = replication_seed(spec, replication);
  Scenario scenario = make_problem(spec.problem, spec.problem_options);
  auto agent = make_experiment_agent(spec, scenario, derive_seed(seed, stream_id("agent")));
  std::vector<TrialRecord> rows;
  rows.reserve(static_cast<std::size_t>(spec.trials));
  TrajectoryRecorder recorder;
  // Problems with trial metrics record every trial's states to compute them.
  const bool metrics = !trial_metric_names(spec.problem).empty();
  for (int t = 1; t <= spec.trials; ++t) {
    if (cancel && cancel->load()) break;
    const bool record = std::find(spec.record_trials.begin(), spec.record_trials.end(), t) != spec.record_trials.end();
    EpisodeOptions options;
    if (record || metrics) options.recorder = &recorder;
    Rng rng(seed, static_cast<std::uint64_t>(t));
    const auto start = std::chrono::steady_clock::now();
    const EpisodeResult r = run_episode(*scenario.environment, *scenario.task, *agent, rng, options);
    const auto stop = std::chrono::steady_clock::now();
    TrialRecord row;
    row.replication = replication;
    row.trial = t;
    row.steps = r.steps;
    row.outcome = r.outcome;
    row.total_reward = r.total_reward;
    row.cost = r.cost();
    row.criterion = r.criterion_value;
    row.memory = agent->memory_size();
    row.wall_time_s = std::chrono::duration<double>(stop - start).count();
    if (metrics) row.metrics = trial_metrics(spec.problem, recorder);
    rows.push_back(row);
    if (trials_counter) ++*trials_counter;
    if (record && !trajectory_dir.empty()) {
      recorder.write_csv(trajectory_dir + "/rep-" + padded(replication) + "-trial-" + padded(t) + ".csv");
      if (!spec.value_map.empty()) {
        write_value_map(spec, scenario, *agent, fs::path(trajectory_dir).parent_path().string() + "/values/rep-" +
                                                   padded(replication) + "-trial-" + padded(t) + ".csv");
      }
    }
  }
  return rows;
}

}  // namespace

std::vector<TrialRecord> run_replication(const ExperimentSpec& spec, int replication,
                                         const std::atomic<bool>* cancel,
                                         const std::string& trajectory_dir) {
  return run_replication_counted(spec, replication, cancel, trajectory_dir, nullptr);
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

RunSummary run_experiment(const ExperimentSpec& spec, const RunOptions& options) {
  const std::string dir = spec.output_dir;
  const int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string manifest_path = dir + "/manifest.json";
  const std::string started = now_iso8601();
  RunSummary summary;
  summary.output_dir = dir;

  std::vector<bool> done(static_cast<std::size_t>(spec.replications), false);
  if (options.resume) {
    std::ifstream in(manifest_path);
    LARA_CHECK(in.good(), "--resume: no earlier run in '", dir, "' (", manifest_path, " is missing)");
    nlohmann::json old;
    try {
      in >> old;
    } catch (const nlohmann::json::exception& e) {
      LARA_CHECK_IO(false, manifest_path, ": malformed manifest: ", e.what());
    }
    LARA_CHECK(old.value("config_hash", std::string()) == std::to_string(spec.config.resolved_hash()),
               "--resume: '", dir, "' holds a run of a different configuration; use another --out");
    for (int r = 0; r < spec.replications; ++r) {
      if (fs::exists(rep_path(dir, r))) {
        done[static_cast<std::size_t>(r)] = true;
        ++summary.replications_resumed;
      }
    }
  } else {
    // A fresh run replaces an earlier one in the same folder.
    std::error_code ec;
    fs::remove_all(dir + "/replications", ec);
    fs::remove_all(dir + "/trajectories", ec);
    fs::remove_all(dir + "/values", ec);
    for (const char* f : {"trials.csv", "summary.csv", "timing.csv"}) fs::remove(dir + "/" + f, ec);
  }
  fs::create_directories(dir + "/replications");
  // A killed writer may leave its temporary file (never a partial result file); sweep them.
  for (const auto& entry : fs::directory_iterator(dir + "/replications")) {
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) fs::remove(entry.path());
  }
  if (!spec.record_trials.empty()) fs::create_directories(dir + "/trajectories");
  write_text_atomic(manifest_path, manifest_json(spec, "running", started, "", jobs).dump(2) + "\n");

  const std::vector<std::string> metric_names = trial_metric_names(spec.problem);
  std::vector<int> todo;
  for (int r = 0; r < spec.replications; ++r) if (!done[static_cast<std::size_t>(r)]) todo.push_back(r);
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{summary.replications_resumed};
  std::atomic<long long> trials_done{static_cast<long long>(summary.replications_resumed) * spec.trials};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::atomic<bool> stop{false};
  const std::string traj_dir = spec.record_trials.empty() ? "" : dir + "/trajectories";

  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size() || stop.load() || (options.cancel && options.cancel->load())) return;
      try {
        std::vector<TrialRecord> rows =
            run_replication_counted(spec, todo[i], options.cancel, traj_dir, &trials_done);
        if (static_cast<int>(rows.size()) == spec.trials) {
          write_replication(rep_path(dir, todo[i]), rows, metric_names);
          ++finished;
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> threads;
  const int n_threads = std::min<int>(jobs, std::max<int>(1, static_cast<int>(todo.size())));
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < n_threads; ++k) threads.emplace_back(worker);
  if (options.on_progress) {
    for (;;) {
      const bool last = finished.load() >= spec.replications || stop.load() ||
                        (options.cancel && options.cancel->load());
      RunProgress p;
      p.replications_done = finished.load();
      p.replications_total = spec.replications;
      p.trials_done = trials_done.load();
      p.trials_total = static_cast<long long>(spec.replications) * spec.trials;
      p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      options.on_progress(p);
      if (last) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  summary.replications_done = finished.load();
  if (summary.replications_done < spec.replications) {
    write_text_atomic(manifest_path, manifest_json(spec, "interrupted", started, now_iso8601(), jobs).dump(2) + "\n");
    return summary;
  }

  // Assemble the aggregates from the replication files, in replication order.
  std::vector<TrialRecord> all;
  all.reserve(static_cast<std::size_t>(spec.replications) * static_cast<std::size_t>(spec.trials));
  for (int r = 0; r < spec.replications; ++r) {
    for (auto& row : read_replication(rep_path(dir, r), spec.trials, metric_names)) all.push_back(row);
  }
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
  write_text_atomic(manifest_path, manifest_json(spec, "complete", started, now_iso8601(), jobs).dump(2) + "\n");
  summary.complete = true;
  return summary;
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
