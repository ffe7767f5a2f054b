// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The registries as their users meet them: every problem with every agent that applies, the
// parameters from the one description, errors that name the key, the exact references.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "lara/core/episode.hpp"
#include "lara/experiment/experiment.hpp"
#include "lara/approx/registry.hpp"
#include "lara/learn/registry.hpp"
#include "lara/sim/double_integrator.hpp"
#include "lara/sim/pendulum.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

Config toml(const std::string& text) { return Config::parse_string(text, ""); }

// An experiment-file table that sets every described key to its described default (tables,
// whose default is not a TOML value, are left out).
std::string defaults_table(const std::vector<ParamDoc>& rows) {
  std::string text;
  for (const auto& r : rows) {
    if (r.type == "table") continue;
    const auto dot = r.key.rfind('.');
    if (dot == std::string::npos) text += r.key + " = " + r.default_value + "\n";
  }
  // Dotted keys go into their sub-tables, after the plain keys.
  for (const auto& r : rows) {
    const auto dot = r.key.rfind('.');
    if (dot != std::string::npos) text += r.key.substr(0, dot) + "." + r.key.substr(dot + 1) + " = " + r.default_value + "\n";
  }
  return text;
}

}  // namespace

TEST_CASE("registry: every problem runs a trial with every agent that applies", "[unit]") {
  REQUIRE(problem_names().size() >= 2);
  for (const auto& problem : problem_names()) {
    const Scenario s = make_problem(problem);
    const auto names = agent_names(s);
    CHECK(!names.empty());
    for (const auto& name : names) {
      INFO(problem << " with " << name);
      Scenario trial = make_problem(problem);
      // SARSA's default CMAC (10 tiles per input) cannot tile the rover's 29 (or more) joint inputs.
      const bool wide = (problem == "rover-navigation" || problem == "mars-rover") && name == "sarsa";
      auto agent = make_agent(name, trial, toml(wide ? "approximator = { kind = \"instance-based\" }" : ""));
      CHECK(agent->name() == name);
      Rng rng(0);
      const EpisodeResult r = run_episode(*trial.environment, *trial.task, *agent, rng);
      CHECK(r.steps > 0);
    }
  }
}

TEST_CASE("registry: an agent that cannot act in a problem says why", "[unit]") {
  const Scenario pendulum = make_problem("pendulum");
  CHECK_THROWS_WITH(make_agent("lqr", pendulum), Contains("agent 'lqr' needs a linear problem"));
  const Scenario sensed = make_problem("double-integrator", toml("sensor = { keep = [0] }"));
  CHECK_THROWS_WITH(make_agent("lqr", sensed), Contains("needs the full state"));
  CHECK(agent_names(sensed) == std::vector<std::string>{"sarsa", "zero"});
}

TEST_CASE("registry: problem parameters reach the simulator and are checked", "[unit]") {
  const Scenario s = make_problem("double-integrator", toml("integrator = \"euler\"\nsubsteps = 2\nmass = 2.5"));
  const auto& env = dynamic_cast<const DoubleIntegrator&>(*s.environment);
  CHECK(env.params().integrator == IntegratorKind::Euler);
  CHECK(env.params().substeps == 2);
  CHECK(env.params().mass == 2.5);
  CHECK_THROWS_WITH(make_problem("double-integrator", toml("substeps = 2000000000")),
                    "substeps must be in [1, 1000], got 2000000000");
  CHECK_THROWS_WITH(make_problem("double-integrator", toml("mass = -1")), "mass must be > 0, got -1");
  CHECK_THROWS_WITH(make_problem("double-integrator", toml("masss = 1")), "unknown key 'masss'");
  CHECK_THROWS_WITH(make_problem("pendulum", toml("preset = \"moon\"")),
                    "preset must be one of swingup, gymnasium-v1, doya; got 'moon'");
  // A preset supplies the defaults; the other keys override them.
  const Scenario doya = make_problem("pendulum", toml("preset = \"doya\"\nmax_torque = 4"));
  const auto& p = dynamic_cast<const Pendulum&>(*doya.environment).params();
  CHECK(p.decision_interval == 0.01);
  CHECK(p.max_torque == 4.0);
  // A combination the simulator rejects names the table.
  CHECK_THROWS_WITH(make_problem("double-integrator", toml("start = [2.0, 0.0]")),
                    Contains("double_integrator_task.start [2, 0] is outside the box"));
}

TEST_CASE("registry: the described defaults read back as the same parameters", "[unit]") {
  for (const ProblemEntry* entry : problems().entries()) {
    INFO(entry->name);
    const auto defaults = read_problem(entry->name, toml(""));
    const auto written = read_problem(entry->name, toml(defaults_table(entry->params.rows())));
    CHECK(written->canonical == defaults->canonical);
  }
  for (const AgentEntry* entry : agents().entries()) {
    INFO(entry->name);
    const std::string text = defaults_table(entry->params.rows());
    CHECK(entry->params.format(entry->params.read(toml(text))) == entry->params.format(entry->params.read(toml(""))));
  }
  for (const ApproximatorEntry* entry : approximators().entries()) {
    INFO(entry->name);
    const std::string text = defaults_table(entry->params.rows());
    CHECK(entry->params.format(entry->params.read(toml(text))) == entry->params.format(entry->params.read(toml(""))));
  }
}

TEST_CASE("registry: unknown names list the known ones", "[unit]") {
  CHECK_THROWS_WITH(make_problem("moon-lander"), Contains("unknown problem 'moon-lander'; known problems: "));
  CHECK_THROWS_WITH(make_problem("moon-lander"), Contains("double-integrator, double-integrator-unknown-mass, integrator-unknown-gain, mars-rover, pendulum"));
  const Scenario s = make_problem("double-integrator");
  CHECK_THROWS_WITH(make_agent("oracle", s), Contains("unknown agent 'oracle'; known agents: active-rover, automaton, belief-value-iteration, cautious, certainty-equivalence, dual, hand-cases, learning-momentum, lookahead, lqr, "));
  CHECK_THROWS_WITH(make_agent("sarsa", s, toml("approximator = { kind = \"net\" }")),
                    Contains("approximator.kind must be one of case-based, cmac, instance-based, lookup-table; got 'net'"));
}

TEST_CASE("registry: a name is registered once", "[unit]") {
  ProblemEntry twin = *problems().find("pendulum");
  CHECK_THROWS_WITH(register_problem(twin), "problem 'pendulum' is registered twice");
}

TEST_CASE("registry: the pendulum swing-up has a value-iteration reference", "[unit]") {
  // Default grid 101 x 101, 21 torques: a greedy cost of 19.99 per trial (finer grids give
  // 20.09-20.27, see docs/results-chapter4.md); doing nothing costs 400 * pi^2 * 0.05 = 197.
  const auto ref = reference_cost(make_problem("pendulum"));
  REQUIRE(ref.has_value());
  CHECK(*ref == Approx(19.9869).epsilon(1e-4));
  CHECK_FALSE(reference_cost(make_problem("pendulum", toml("preset = \"gymnasium-v1\""))).has_value());
  CHECK_FALSE(reference_cost(make_problem("pendulum", toml("random_start = true"))).has_value());
  CHECK_THROWS_WITH(make_agent("value-iteration", make_problem("pendulum"), toml("actions = 1")),
                    "actions entry 0 must be in [2, 10000], got 1");
}

TEST_CASE("registry: value iteration on the double integrator comes close to the exact LQR", "[unit]") {
  // The oracle: the Riccati optimum from (1, 0). The 101 x 101 grid with 21 forces interpolates
  // V, so the greedy trial costs a little more, never less.
  Scenario s = make_problem("double-integrator");
  const double lqr = *reference_cost(s);
  CHECK(lqr == Approx(1.439432).epsilon(1e-6));
  auto agent = make_agent("value-iteration", s);
  Rng rng(0);
  const EpisodeResult r = run_episode(*s.environment, *s.task, *agent, rng);
  CHECK(r.outcome == Outcome::Truncated);
  CHECK(r.cost() >= lqr - 1e-9);
  CHECK(r.cost() <= 1.01 * lqr);
}

namespace {

struct NoFields {};

}  // namespace

template <>
struct lara::ParamTraits<NoFields> {
  static constexpr const char* name = "no-fields";
  static auto fields() { return std::make_tuple(); }
};

TEST_CASE("registry: a family of problems is named '<family>:<member>'", "[unit]") {
  // A family whose members are double integrators of the mass written after the colon.
  if (!problems().find("test-masses")) {
    ProblemEntry family = ProblemEntry::of<NoFields>(
        "test-masses", "double integrators of a given mass", [](const NoFields&, std::uint64_t, Scenario& out) {
          DoubleIntegratorParams p;
          p.mass = std::stod(out.config->variant);
          out.environment = std::make_unique<DoubleIntegrator>(p);
          out.task = std::make_unique<DoubleIntegratorTask>(p);
        });
    family.family = true;
    register_problem(std::move(family));
  }
  const Scenario s = make_problem("test-masses:2.5");
  CHECK(s.problem == "test-masses:2.5");
  CHECK(s.config->variant == "2.5");
  CHECK(s.config->canonical.rfind("test-masses:2.5 ", 0) == 0);
  // The family is not a problem by itself, and not among the problem names.
  CHECK_THROWS_WITH(make_problem("test-masses"), Contains("is a family: name one of its members, 'test-masses:<id>'"));
  const auto names = problem_names();
  CHECK(std::find(names.begin(), names.end(), "test-masses") == names.end());
  CHECK_THROWS_WITH(make_problem("test-masses:"), Contains("names no member after ':'"));
  CHECK_THROWS_WITH(make_problem("pendulum:x"), Contains("'pendulum' is not a registered family of problems"));
  // Without lara's Python module there is no gymnasium family; the message says where it runs.
  CHECK_THROWS_WITH(make_problem("gymnasium:Pendulum-v1"), Contains("runs through lara's Python module"));
  const char* file = "[experiment]\nname = \"g\"\ntrials = 1\n[problem]\nname = \"gymnasium:Pendulum-v1\"\n[agent]\nname = \"zero\"\n";
  CHECK_THROWS_WITH(load_experiment(Config::parse_string(file, "g.toml")),
                    Contains("g.toml:5: problem.name cannot be used here: problem 'gymnasium:Pendulum-v1' is a Gymnasium environment"));
  // An experiment file's unknown plain name still lists the problems, families as '<family>:<id>'.
  const char* unknown = "[experiment]\nname = \"g\"\ntrials = 1\n[problem]\nname = \"moon\"\n[agent]\nname = \"zero\"\n";
  CHECK_THROWS_WITH(load_experiment(Config::parse_string(unknown, "u.toml")),
                    Contains("test-masses:<id>; got 'moon'"));
}
