// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The `lara` command-line runner. Exit codes: 0 success, 1 a run failed (I/O, numerical),
// 2 bad usage or input (unknown problem, agent or option; a bad value or experiment file),
// 130 interrupted (Ctrl-C; finish with --resume).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "lara/lara.hpp"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitFailure = 1;
constexpr int kExitInterrupted = 130;

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted = true; }

struct RunArgs {
  std::string target;  // an experiment file or a problem name
  std::string agent = "lqr";
  std::int64_t seed = -1;
  std::string integrator;
  int substeps = 0;
  std::string trajectory;
  // Experiment files only.
  int trials = 0, replications = 0, jobs = 0;
  std::string out;
  bool resume = false, quiet = false;
};

bool is_experiment_file(const std::string& target) {
  return target.size() > 5 && target.compare(target.size() - 5, 5, ".toml") == 0;
}

std::string format_duration(double s) {
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

void print_summary(const std::vector<lara::SummaryRow>& rows) {
  // Long runs print the first trial, about ten evenly spaced ones and the last.
  const std::size_t n = rows.size();
  const std::size_t stride = n > 12 ? (n + 9) / 10 : 1;
  std::printf("%6s %4s %12s %10s %12s %10s %6s\n", "trial", "n", "steps", "+-95%", "cost", "+-95%", "term");
  for (std::size_t i = 0; i < n; ++i) {
    if (i != 0 && i + 1 != n && (i + 1) % stride != 0) continue;
    const auto& r = rows[i];
    std::printf("%6d %4d %12.2f %10.2f %12.4f %10.4f %6.2f\n", r.trial, r.n, r.steps_mean,
                r.steps_ci95, r.cost_mean, r.cost_ci95, r.terminated_fraction);
  }
}

int run_experiment_file(const RunArgs& args) {
  lara::ExperimentOverrides overrides;
  overrides.trials = args.trials;
  overrides.replications = args.replications;
  overrides.seed = args.seed;
  overrides.output_dir = args.out;
  const lara::ExperimentSpec spec = lara::load_experiment_file(args.target, overrides);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  lara::RunOptions options;
  options.jobs = args.jobs;
  options.resume = args.resume;
  options.cancel = &g_interrupted;
  const bool show_progress = !args.quiet && ::isatty(STDERR_FILENO);
  bool progress_shown = false;
  if (show_progress) {
    options.on_progress = [&](const lara::RunProgress& p) {
      if (p.elapsed_s < 2.0 && p.replications_done < p.replications_total) return;
      const double rate = p.elapsed_s > 0 ? p.trials_done / p.elapsed_s : 0.0;
      const double eta = rate > 0 ? (p.trials_total - p.trials_done) / rate : 0.0;
      std::fprintf(stderr, "\r[lara] %d/%d replications, %lld/%lld trials, %.1f trials/s, ETA %s   ",
                   p.replications_done, p.replications_total, p.trials_done, p.trials_total, rate,
                   format_duration(eta).c_str());
      progress_shown = true;
    };
  }
  if (!args.quiet) {
    std::printf("experiment: %s  problem: %s  agent: %s  %d replications x %d trials  seed: %llu\n",
                spec.name.c_str(), spec.problem.c_str(), spec.agent.c_str(), spec.replications,
                spec.trials, static_cast<unsigned long long>(spec.seed));
    std::fflush(stdout);
  }
  const lara::RunSummary result = lara::run_experiment(spec, options);
  if (progress_shown) std::fprintf(stderr, "\n");
  if (!result.complete) {
    std::fprintf(stderr, "lara: interrupted: %d of %d replications are complete in %s; finish with --resume\n",
                 result.replications_done, spec.replications, spec.output_dir.c_str());
    return kExitInterrupted;
  }
  if (!args.quiet) {
    if (result.replications_resumed > 0) {
      std::printf("resumed: %d replications kept from the earlier run\n", result.replications_resumed);
    }
    print_summary(lara::read_summary(spec.output_dir));
    lara::Scenario scenario = lara::make_problem(spec.problem, spec.problem_options);
    if (auto optimum = lara::reference_cost(scenario)) {
      const auto rows = lara::read_summary(spec.output_dir);
      std::printf("optimal cost (reference): %.4f  last-trial cost / optimum: %.3f\n", *optimum,
                  rows.back().cost_mean / *optimum);
    }
    std::printf("results: %s\n", spec.output_dir.c_str());
  }
  return 0;
}

int run(const RunArgs& args) {
  if (is_experiment_file(args.target)) return run_experiment_file(args);
  // A problem name: one trial, the quick way to try a problem and an agent.
  lara::ProblemOptions options;
  if (!args.integrator.empty()) options.integrator = lara::parse_integrator(args.integrator, "--integrator");
  if (args.substeps != 0) options.substeps = args.substeps;
  lara::Scenario scenario = lara::make_problem(args.target, options);
  auto agent = lara::make_agent(args.agent, scenario);
  const std::uint64_t seed = args.seed < 0 ? 0 : static_cast<std::uint64_t>(args.seed);
  lara::Rng rng(seed);
  lara::TrajectoryRecorder recorder;
  lara::EpisodeOptions episode;
  if (!args.trajectory.empty()) episode.recorder = &recorder;
  const lara::EpisodeResult result =
      lara::run_episode(*scenario.environment, *scenario.task, *agent, rng, episode);
  if (!args.trajectory.empty()) recorder.write_csv(args.trajectory);

  std::printf("problem: %s  agent: %s  seed: %llu\n", scenario.problem.c_str(),
              agent->name().c_str(), static_cast<unsigned long long>(seed));
  std::printf("steps: %d  outcome: %s\n", result.steps, lara::to_string(result.outcome));
  std::printf("cost: %.6f\n", result.cost());
  if (auto optimum = lara::reference_cost(scenario)) {
    std::printf("optimal cost (reference): %.6f  ratio: %.4f\n", *optimum, result.cost() / *optimum);
  }
  if (!args.trajectory.empty()) std::printf("trajectory: %s\n", args.trajectory.c_str());
  return 0;
}

int list() {
  std::printf("problems and their agents:\n");
  for (const auto& problem : lara::problem_names()) {
    std::printf("  %s:", problem.c_str());
    for (const auto& agent : lara::agent_names(problem)) std::printf(" %s", agent.c_str());
    std::printf("\n");
  }
  std::printf("presets ([problem] preset = ...):\n");
  for (const auto& problem : lara::problem_names()) {
    const auto presets = lara::preset_names(problem);
    if (presets.empty()) continue;
    std::printf("  %s:", problem.c_str());
    for (const auto& preset : presets) std::printf(" %s", preset.c_str());
    std::printf("\n");
  }
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("experiments", ec)) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  std::printf("experiment files in ./experiments:%s\n", files.empty() ? " (none)" : "");
  for (const auto& f : files) std::printf("  %s\n", f.c_str());
  return 0;
}

int show(const std::string& dir) {
  print_summary(lara::read_summary(dir));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lara: learning adaptive reactive agents (version " + std::string(lara::kVersion) + ")"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(lara::kVersion));
  app.footer("Exit codes: 0 success, 1 a run failed, 2 bad usage or input.");

  RunArgs args;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run an experiment file (replications x trials, results folder) or one trial of a problem");
  run_cmd->add_option("target", args.target, "An experiments/*.toml file, or a problem name (see `lara list`)")
      ->required();
  run_cmd->add_option("--seed,-s", args.seed, "Base seed (default: the file's, or 0)")->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--trials", args.trials, "Override the file's trials per replication")->check(CLI::PositiveNumber);
  run_cmd->add_option("--replications", args.replications, "Override the file's replications")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--jobs,-j", args.jobs, "Replications run in parallel (default: the number of cores)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--out,-o", args.out, "Results folder (default: the file's, or results/<name>)");
  run_cmd->add_flag("--resume", args.resume, "Finish an interrupted run in the results folder");
  run_cmd->add_flag("--quiet,-q", args.quiet, "Print nothing but errors");
  run_cmd->add_option("--agent,-a", args.agent, "Agent name, for a problem name (see `lara list`)")
      ->capture_default_str();
  run_cmd->add_option("--integrator", args.integrator, "rk4, euler or semi-implicit-euler (default: the problem's)");
  run_cmd->add_option("--substeps", args.substeps, "Integrator sub-steps per decision (default: the problem's)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--trajectory", args.trajectory, "Write the trial's trajectory to this CSV file");
  app.add_subcommand("list", "List the problems, agents and experiment files");
  std::string results_dir;
  CLI::App* show_cmd = app.add_subcommand("show", "Print the summary table of a results folder");
  show_cmd->add_option("results", results_dir, "A results folder written by `lara run`")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive as "errors" with exit code 0.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "lara: error: %s (see lara --help)\n", e.what());
    return kExitUsage;
  }
  try {
    if (run_cmd->parsed()) return run(args);
    if (show_cmd->parsed()) return show(results_dir);
    return list();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lara: error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lara: failed: %s\n", e.what());
    return kExitFailure;
  }
}
