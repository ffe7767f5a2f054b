// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/runner.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <thread>

#include "lara/core/atomic_file.hpp"
#include "lara/core/check.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"

namespace fs = std::filesystem;

namespace lara {

std::uint64_t replication_seed(const ExperimentSpec& spec, int r) {
  return derive_seed(spec.seed, static_cast<std::uint64_t>(r));
}

namespace {

// Greedy episodes after training trial t (learning off), appended to `out`. Episode e starts from
// the same generator at every evaluation point, apart from the training trials' streams.
void evaluate(const ExperimentSpec& spec, Scenario& scenario, Agent& agent, std::uint64_t seed, int replication,
              int t, long long training_steps, std::vector<EvaluationRecord>& out) {
  const bool off = agent.set_learning(false);
  LARA_CHECK(off, "agent '", spec.agent_name(), "' cannot stop learning for evaluation episodes");
  const std::uint64_t base = derive_seed(seed, stream_id("evaluation"));
  for (int e = 1; e <= spec.evaluation.episodes; ++e) {
    Rng rng(base, static_cast<std::uint64_t>(e));
    const EpisodeResult r = run_episode(*scenario.environment, *scenario.task, agent, rng);
    EvaluationRecord row;
    row.replication = replication;
    row.trial = t;
    row.training_steps = training_steps;
    row.episode = e;
    row.steps = r.steps;
    row.outcome = r.outcome;
    row.total_reward = r.total_reward;
    row.cost = r.cost();
    out.push_back(row);
  }
  agent.set_learning(true);
}

std::vector<TrialRecord> run_replication_counted(const ExperimentSpec& spec, int replication,
                                                 const std::atomic<bool>* cancel, const std::string& results_dir,
                                                 std::atomic<long long>* trials_counter,
                                                 std::vector<EvaluationRecord>* evaluations) {
  const std::uint64_t seed = replication_seed(spec, replication);
  Scenario scenario = make_problem(spec.problem, seed);
  auto agent = make_agent(*spec.agent, scenario, derive_seed(seed, stream_id("agent")));
  const ProblemEntry& problem = *spec.problem->entry;
  std::vector<TrialRecord> rows;
  rows.reserve(static_cast<std::size_t>(spec.trials));
  TrajectoryRecorder recorder;
  // Problems with trial metrics record every trial's states to compute them.
  const bool metrics = !problem.metric_names.empty();
  long long training_steps = 0;
  std::vector<EvaluationRecord> discarded;
  for (int t = 1; t <= spec.trials; ++t) {
    if (cancel && cancel->load()) break;
    const bool record = std::find(spec.record_trials.begin(), spec.record_trials.end(), t) != spec.record_trials.end();
    EpisodeOptions options;
    if (record || metrics) options.recorder = &recorder;
    if (scenario.begin_trial) scenario.begin_trial(t);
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
    if (metrics) row.metrics = scenario.trial_metrics ? scenario.trial_metrics(recorder, r) : problem.metrics(recorder, r);
    rows.push_back(row);
    if (trials_counter) ++*trials_counter;
    training_steps += r.steps;
    if (spec.evaluation.every > 0 && t % spec.evaluation.every == 0) {
      evaluate(spec, scenario, *agent, seed, replication, t, training_steps, evaluations ? *evaluations : discarded);
    }
    if (record && !results_dir.empty()) {
      recorder.write_csv(trajectory_path(results_dir, replication, t));
      if (!spec.value_map.empty()) {
        write_value_map(value_map_path(results_dir, replication, t), *agent,
                        scenario.environment->observation_space(), spec.value_map);
      }
    }
  }
  return rows;
}

}  // namespace

std::vector<TrialRecord> run_replication(const ExperimentSpec& spec, int replication, const std::atomic<bool>* cancel,
                                         const std::string& results_dir) {
  if (!results_dir.empty() && !spec.record_trials.empty()) fs::create_directories(results_dir + "/trajectories");
  return run_replication_counted(spec, replication, cancel, results_dir, nullptr, nullptr);
}

RunSummary run_experiment(const ExperimentSpec& spec, const RunOptions& options) {
  LARA_CHECK(options.jobs >= 0 && options.jobs <= kMaxJobs, "jobs must be in [0, ", kMaxJobs,
             "] (0: one per core), got ", options.jobs);
  const std::string dir = spec.output_dir;
  const int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string manifest_path = dir + "/manifest.json";
  const std::string started = now_iso8601();
  RunSummary summary;
  summary.output_dir = dir;

  std::vector<bool> done(static_cast<std::size_t>(spec.replications), false);
  if (options.resume) {
    LARA_CHECK(fs::exists(manifest_path), "--resume: no earlier run in '", dir, "' (", manifest_path, " is missing)");
    LARA_CHECK(manifest_config_hash(manifest_path) == std::to_string(spec.config_hash), "--resume: '", dir,
               "' holds a run of a different configuration; use another --out");
    for (int r = 0; r < spec.replications; ++r) {
      if (fs::exists(replication_path(dir, r))) {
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
    for (const char* f : {"trials.csv", "summary.csv", "timing.csv", "evaluations.csv"}) fs::remove(dir + "/" + f, ec);
  }
  fs::create_directories(dir + "/replications");
  // A killed writer may leave its temporary file (never a partial result file); sweep them.
  for (const auto& entry : fs::directory_iterator(dir + "/replications")) {
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) fs::remove(entry.path());
  }
  if (!spec.record_trials.empty()) fs::create_directories(dir + "/trajectories");
  std::vector<std::uint64_t> seeds;
  for (int r = 0; r < spec.replications; ++r) seeds.push_back(replication_seed(spec, r));
  write_text_atomic(manifest_path, manifest_json(spec, seeds, "running", started, "", jobs));

  const std::vector<std::string>& metric_names = spec.problem->entry->metric_names;
  std::vector<int> todo;
  for (int r = 0; r < spec.replications; ++r) if (!done[static_cast<std::size_t>(r)]) todo.push_back(r);
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{summary.replications_resumed};
  std::atomic<long long> trials_done{static_cast<long long>(summary.replications_resumed) * spec.trials};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::atomic<bool> stop{false};

  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size() || stop.load() || (options.cancel && options.cancel->load())) return;
      try {
        std::vector<EvaluationRecord> evaluations;
        std::vector<TrialRecord> rows =
            run_replication_counted(spec, todo[i], options.cancel, dir, &trials_done, &evaluations);
        if (static_cast<int>(rows.size()) == spec.trials) {
          // before the replication's own file, whose presence marks the replication done
          if (spec.evaluation.every > 0) write_evaluations(evaluation_path(dir, todo[i]), evaluations);
          write_replication(replication_path(dir, todo[i]), rows, metric_names);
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
  try {
    for (int k = 0; k < n_threads; ++k) threads.emplace_back(worker);
  } catch (const std::system_error& e) {
    // Fewer threads than asked: the ones running finish the work (results do not depend on
    // the thread count); with none, the run cannot start.
    if (threads.empty()) {
      write_text_atomic(manifest_path, manifest_json(spec, seeds, "interrupted", started, now_iso8601(), jobs));
      throw std::runtime_error(std::string("cannot start a worker thread: ") + e.what());
    }
  }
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
    write_text_atomic(manifest_path, manifest_json(spec, seeds, "interrupted", started, now_iso8601(), jobs));
    return summary;
  }

  // Assemble the aggregates from the replication files, in replication order.
  std::vector<TrialRecord> all;
  all.reserve(static_cast<std::size_t>(spec.replications) * static_cast<std::size_t>(spec.trials));
  for (int r = 0; r < spec.replications; ++r) {
    for (auto& row : read_replication(replication_path(dir, r), spec.trials, metric_names)) all.push_back(row);
  }
  write_aggregates(dir, all, metric_names);
  if (spec.evaluation.every > 0) write_evaluation_aggregate(dir, spec.replications);
  write_text_atomic(manifest_path, manifest_json(spec, seeds, "complete", started, now_iso8601(), jobs));
  summary.complete = true;
  return summary;
}

}  // namespace lara
