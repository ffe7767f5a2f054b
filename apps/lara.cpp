// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The `lara` command-line runner. Exit codes: 0 success, 1 a run failed (I/O, numerical),
// 2 bad usage or input (unknown problem, agent or option; a bad value).
#include <cstdio>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "lara/lara.hpp"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitFailure = 1;

struct RunArgs {
  std::string problem;
  std::string agent = "lqr";
  std::uint64_t seed = 0;
  std::string integrator;
  int substeps = 0;
  std::string trajectory;
};

int run(const RunArgs& args) {
  lara::ProblemOptions options;
  if (!args.integrator.empty()) options.integrator = lara::parse_integrator(args.integrator, "--integrator");
  if (args.substeps != 0) options.substeps = args.substeps;
  lara::Scenario scenario = lara::make_problem(args.problem, options);
  auto agent = lara::make_agent(args.agent, scenario);

  lara::Rng rng(args.seed);
  lara::TrajectoryRecorder recorder;
  lara::EpisodeOptions episode;
  if (!args.trajectory.empty()) episode.recorder = &recorder;
  const lara::EpisodeResult result =
      lara::run_episode(*scenario.environment, *scenario.task, *agent, rng, episode);
  if (!args.trajectory.empty()) recorder.write_csv(args.trajectory);

  std::printf("problem: %s  agent: %s  seed: %llu\n", scenario.problem.c_str(),
              agent->name().c_str(), static_cast<unsigned long long>(args.seed));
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
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lara: learning adaptive reactive agents (version " + std::string(lara::kVersion) + ")"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(lara::kVersion));
  app.footer("Exit codes: 0 success, 1 a run failed, 2 bad usage or input.");

  RunArgs args;
  CLI::App* run_cmd = app.add_subcommand("run", "Run one trial of a problem with an agent");
  run_cmd->add_option("problem", args.problem, "Problem name (see `lara list`)")->required();
  run_cmd->add_option("--agent,-a", args.agent, "Agent name (see `lara list`)")->capture_default_str();
  run_cmd->add_option("--seed,-s", args.seed, "Seed of the trial's random streams")->capture_default_str();
  run_cmd->add_option("--integrator", args.integrator, "rk4, euler or semi-implicit-euler (default: the problem's)");
  run_cmd->add_option("--substeps", args.substeps, "Integrator sub-steps per decision (default: the problem's)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--trajectory", args.trajectory, "Write the trial's trajectory to this CSV file");
  app.add_subcommand("list", "List the problems and agents");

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
    return list();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lara: error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lara: failed: %s\n", e.what());
    return kExitFailure;
  }
}
