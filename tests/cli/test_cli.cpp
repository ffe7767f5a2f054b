// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// A new problem and a new agent, registered from this file only (no file of the library knows
// them), run through the experiment runner and listed by the command line; and the generated
// registry page of the docs is current.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "lara/lara.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace toy {

// A walker on a line: x' = x + step * u, reward -|x| per decision, done within 0.5 of 0.
struct WalkParams {
  double start = 4.0;
  double step = 1.0;
  int time_limit = 20;
};

}  // namespace toy

template <>
struct lara::ParamTraits<toy::WalkParams> {
  static constexpr const char* name = "walk";
  static auto fields() {
    using P = toy::WalkParams;
    return std::make_tuple(lara::field("start", &P::start).min(-10).max(10).unit("m").doc("where the walker starts"),
                           lara::field("step", &P::step).above(0).max(10).unit("m").doc("distance per unit action"),
                           lara::field("time_limit", &P::time_limit).min(1).max(1000).doc("decisions per trial"));
  }
};

namespace toy {

class Walk final : public lara::Environment {
 public:
  explicit Walk(const WalkParams& p)
      : p_(p), states_(lara::BoxSpace::cube(1, -10, 10)), actions_(lara::BoxSpace::cube(1, -1, 1)) {}
  const lara::BoxSpace& state_space() const override { return states_; }
  const lara::BoxSpace& action_space() const override { return actions_; }
  const lara::BoxSpace& observation_space() const override { return states_; }
  void reset(const lara::ConstVectorRef& x, lara::Rng&) override { x_ = x; }
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const lara::ConstVectorRef& u) override { x_(0) += p_.step * u(0); }
  double decision_interval() const override { return 1.0; }

 private:
  WalkParams p_;
  lara::BoxSpace states_, actions_;
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(1);
};

class WalkTask final : public lara::Task {
 public:
  explicit WalkTask(const WalkParams& p) : p_(p) {}
  void initial_state(lara::Rng&, lara::VectorRef x0) const override { x0(0) = p_.start; }
  double reward(const lara::ConstVectorRef&, const lara::ConstVectorRef&, const lara::ConstVectorRef& x) const override {
    return -std::abs(x(0));
  }
  bool is_terminal(const lara::ConstVectorRef& x) const override { return std::abs(x(0)) < 0.5; }
  int time_limit() const override { return p_.time_limit; }

 private:
  WalkParams p_;
};

// Steps toward the origin with a gain.
struct HomingParams {
  double gain = 1.0;
};

}  // namespace toy

template <>
struct lara::ParamTraits<toy::HomingParams> {
  static constexpr const char* name = "homing";
  static auto fields() {
    return std::make_tuple(lara::field("gain", &toy::HomingParams::gain).above(0).max(1).doc("fraction of a full step"));
  }
};

namespace {

void register_toys() {
  lara::register_problem(lara::ProblemEntry::of<toy::WalkParams>(
      "toy-walk", "a walker on a line (registered by tests/cli/test_cli.cpp)",
      [](const toy::WalkParams& p, std::uint64_t, lara::Scenario& s) {
        s.environment = std::make_unique<toy::Walk>(p);
        s.task = std::make_unique<toy::WalkTask>(p);
      }));
  lara::register_agent(lara::AgentEntry::of<toy::HomingParams>(
      "toy-homing", "steps toward the origin (registered by tests/cli/test_cli.cpp)", lara::needs_full_state,
      [](const toy::HomingParams& p, const lara::Scenario&, std::uint64_t) {
        return std::make_unique<lara::ReactiveAgent>("toy-homing", [gain = p.gain](const lara::ConstVectorRef& z,
                                                                                      lara::VectorRef u) {
          u(0) = z(0) > 0 ? -gain : gain;
        });
      }));
}

struct Run {
  int code;
  std::string out, err;
};

Run lara_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "lara");
  std::ostringstream out, err;
  const int code = lara::cli::main(args, out, err);
  return {code, out.str(), err.str()};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

// First in the file: run without a filter, the executable registers the toys in a later case.
TEST_CASE("cli: docs/registry.md is what lara list --markdown prints", "[unit]") {
  const Run md = lara_cli({"list", "--markdown"});
  REQUIRE(md.code == 0);
  const std::string committed = slurp(fs::path(LARA_SOURCE_DIR) / "docs" / "registry.md");
  if (committed != md.out) {
    std::ofstream(fs::temp_directory_path() / "registry.md") << md.out;
    FAIL("docs/registry.md is stale: regenerate it with `lara list --markdown > docs/registry.md` (the current text "
         "is in the temporary directory as registry.md)");
  }
}

TEST_CASE("cli: a problem and an agent registered from test code run and are listed", "[unit]") {
  register_toys();
  // The agents that apply come from the requirements, not from a list.
  CHECK(lara::agent_names(lara::make_problem("toy-walk")) == std::vector<std::string>{"lookahead", "sarsa", "toy-homing",
                                                                                        "value-iteration", "zero"});
  const auto pendulum = lara::agent_names(lara::make_problem("pendulum"));
  CHECK(std::find(pendulum.begin(), pendulum.end(), "toy-homing") != pendulum.end());  // it needs only the state

  // Through the runner: an experiment file names them like any built-in.
  const fs::path dir = fs::temp_directory_path() / ("lara_test_cli_toy_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string text = "[experiment]\ntrials = 2\nreplications = 3\nseed = 4\n[problem]\nname = \"toy-walk\"\n"
                           "start = 3.0\n[agent]\nname = \"toy-homing\"\n[output]\ndirectory = \"" +
                           dir.string() + "\"\n";
  const lara::ExperimentSpec spec = lara::load_experiment(lara::Config::parse_string(text, "toy.toml"));
  REQUIRE(lara::run_experiment(spec, lara::RunOptions{2, false, {}, nullptr}).complete);
  // From 3 in unit steps: 2, 1, 0 — three decisions, rewards -2, -1, 0, terminated.
  const std::string trials = slurp(dir / "trials.csv");
  CHECK_THAT(trials, Contains("0,1,3,terminated,-3,3,"));
  CHECK_THAT(trials, Contains("2,2,3,terminated,-3,3,"));
  CHECK_THROWS_WITH(lara::load_experiment(lara::Config::parse_string(
                        "[problem]\nname = \"toy-walk\"\nstep = 0\n[agent]\nname = \"zero\"\n", "bad.toml")),
                    "bad.toml:3: problem.step must be in (0, 10], got 0");
  fs::remove_all(dir);

  // Through the command line: `lara list` and `lara show` print them from the one description.
  const Run list = lara_cli({"list"});
  REQUIRE(list.code == 0);
  CHECK_THAT(list.out, Contains("  toy-walk: a walker on a line (registered by tests/cli/test_cli.cpp)\n"
                                "    agents: lookahead, sarsa, toy-homing, value-iteration, zero\n"));
  CHECK_THAT(list.out, Contains("      start        = 4 m  [-10, 10]\n"));
  CHECK_THAT(list.out, Contains("  toy-homing: steps toward the origin"));
  CHECK_THAT(list.out, Contains("      gain = 1  (0, 1]\n"));
  const Run show = lara_cli({"show", "toy-walk"});
  REQUIRE(show.code == 0);
  CHECK_THAT(show.out, Contains("step  ") && Contains("(0, 10]") && Contains("distance per unit action"));
  const Run run = lara_cli({"run", "toy-walk", "--agent", "toy-homing"});
  CHECK(run.code == 0);
  CHECK_THAT(run.out, Contains("steps: 4  outcome: terminated"));
}

TEST_CASE("cli: errors are one line with the exit code of their kind", "[unit]") {
  const Run unknown = lara_cli({"run", "moon-lander"});
  CHECK(unknown.code == 2);
  CHECK_THAT(unknown.err, Contains("unknown problem 'moon-lander'; known problems: double-integrator, double-integrator-unknown-mass, integrator-unknown-gain, mars-rover, pendulum"));
  const Run option = lara_cli({"list", "--frobnicate"});
  CHECK(option.code == 2);
  const Run missing = lara_cli({"show", "no/such/results"});
  CHECK(missing.code == 2);
  CHECK_THAT(missing.err, Contains("'no/such/results' is not a folder"));
  const Run command = lara_cli({"frobnicate"});
  CHECK(command.code == 2);
  CHECK(command.err == "lara: error: unknown command 'frobnicate'; commands: run, list, show (see lara --help)\n");
  const Run sweep = lara_cli({"sweep", "run", "experiments/sweeps/chapter4-pendulum.toml"});
  CHECK(sweep.code == 2);
  CHECK_THAT(sweep.err, Contains("'sweep' is a command of the Python package's `lara`"));
  const Run seed = lara_cli({"run", "double-integrator", "--seed", "abc"});
  CHECK(seed.code == 2);
  CHECK(seed.err == "lara: error: --seed: must be an integer in [0, 9223372036854775807], got 'abc' (see lara --help)\n");
}
