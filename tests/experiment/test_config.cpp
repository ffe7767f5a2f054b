// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include "lara/core/config.hpp"
#include "lara/experiment/runner.hpp"
#include "lara/sim/double_integrator.hpp"

using namespace lara;
using Catch::Matchers::Contains;
using Catch::Matchers::EndsWith;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;

namespace {

const char* kGood = R"(# a valid experiment
[experiment]
name = "di"
trials = 3
replications = 2
seed = 11

[problem]
name = "double-integrator"
integrator = "euler"

[agent]
name = "zero"

[output]
directory = "out/di"
record = [1, 3]
)";

ExperimentSpec load(const std::string& text) {
  return load_experiment(Config::parse_string(text, "exp.toml"));
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("config: a valid experiment resolves with defaults", "[unit]") {
  const ExperimentSpec spec = load(kGood);
  CHECK(spec.name == "di");
  CHECK(spec.trials == 3);
  CHECK(spec.replications == 2);
  CHECK(spec.seed == 11);
  CHECK(spec.problem_name() == "double-integrator");
  CHECK(std::any_cast<const DoubleIntegratorProblem&>(spec.problem->params).dynamics.integrator == IntegratorKind::Euler);
  CHECK(std::any_cast<const DoubleIntegratorProblem&>(spec.problem->params).dynamics.substeps == 4);
  CHECK(spec.agent_name() == "zero");
  CHECK(spec.output_dir == "out/di");
  CHECK(spec.record_trials == std::vector<int>{1, 3});
  const std::string json = spec.resolved_json;
  CHECK_THAT(json, Contains("\"trials\": 3") && Contains("\"integrator\": \"euler\""));
  // Overrides from the command line win.
  ExperimentOverrides o;
  o.trials = 5;
  o.seed = 0;
  o.output_dir = "elsewhere";
  const ExperimentSpec overridden = load_experiment(Config::parse_string(kGood, "exp.toml"), o);
  CHECK(overridden.trials == 5);
  CHECK(overridden.seed == 0);
  CHECK(overridden.output_dir == "elsewhere");
  // Recorded trials beyond a shorter override are dropped, not an error.
  ExperimentOverrides shorter;
  shorter.trials = 2;
  CHECK(load_experiment(Config::parse_string(kGood, "exp.toml"), shorter).record_trials == std::vector<int>{1});
  // The manifest's resolved configuration holds the values used, overrides included.
  CHECK_THAT(overridden.resolved_json, Contains("\"trials\": 5") && Contains("\"directory\": \"elsewhere\""));
  CHECK(overridden.config_hash != spec.config_hash);
}

TEST_CASE("config: an unknown key is named with its line", "[unit]") {
  CHECK_THROWS_WITH(load(replace(kGood, "seed = 11", "seed = 11\ntrails = 4")),
                    Equals("exp.toml:7: unknown key 'experiment.trails'"));
  CHECK_THROWS_WITH(load(std::string(kGood) + "\n[agnet]\nname = \"x\"\n"),
                    Equals("exp.toml:19: unknown table [agnet]"));
  // A parameter the chosen agent does not take is unknown too.
  CHECK_THROWS_WITH(load(replace(kGood, "name = \"zero\"", "name = \"zero\"\nalpha = 0.1")),
                    Equals("exp.toml:14: unknown key 'agent.alpha'"));
}

TEST_CASE("config: a wrong type is named with key and line", "[unit]") {
  CHECK_THROWS_WITH(load(replace(kGood, "trials = 3", "trials = \"three\"")),
                    Equals("exp.toml:4: experiment.trials must be an integer, got a string"));
  CHECK_THROWS_WITH(load(replace(kGood, "record = [1, 3]", "record = [1, \"x\"]")),
                    Equals("exp.toml:17: output.record must hold integers only, found a string"));
  CHECK_THROWS_WITH(load(replace(kGood, "[problem]", "problem = 3\n[x]")),
                    Contains("problem.name is required"));
}

TEST_CASE("config: an out-of-range value is named with key, line and value", "[unit]") {
  CHECK_THROWS_WITH(load(replace(kGood, "replications = 2", "replications = 0")),
                    Equals("exp.toml:5: experiment.replications must be in [1, 100000], got 0"));
  CHECK_THROWS_WITH(load(replace(kGood, "record = [1, 3]", "record = [1, 4]")),
                    Equals("exp.toml:17: output.record entries must be in [1, 3], got 4"));
  CHECK_THROWS_WITH(load(replace(kGood, "\"euler\"", "\"leapfrog\"")),
                    Equals("exp.toml:10: problem.integrator must be one of rk4, euler, "
                           "semi-implicit-euler; got 'leapfrog'"));
  CHECK_THROWS_WITH(load(replace(kGood, "name = \"zero\"", "name = \"oracle\"")),
                    StartsWith("exp.toml:13: agent.name must be one of active-rover, automaton, belief-value-iteration, cautious, certainty-equivalence, dual, hand-cases, learning-momentum, lookahead, lqr, ") && EndsWith("got 'oracle'"));
  CHECK_THROWS_WITH(load(replace(kGood, "\"double-integrator\"", "\"moon-lander\"")),
                    Contains("exp.toml:9: problem.name must be one of double-integrator"));
}

TEST_CASE("config: a syntax error names the file and line", "[unit]") {
  CHECK_THROWS_WITH(load(replace(kGood, "seed = 11", "seed = = 11")), Contains("exp.toml:6:"));
  CHECK_THROWS_AS(load(replace(kGood, "seed = 11", "seed = = 11")), ConfigError);
  CHECK_THROWS_WITH(Config::parse_file("no/such/file.toml"),
                    Equals("no/such/file.toml: no such experiment file"));
}

TEST_CASE("config: non-ASCII text is refused outside strings and comments", "[unit]") {
  // toml++ 3.3 reaches undefined behaviour classifying such characters (found by
  // tests/fuzz/fuzz_experiment.cpp), so the reader refuses them before toml++ sees the text.
  CHECK_THROWS_WITH(Config::parse_string("a = 1\xce\xbb\n", "x.toml"),
                    Equals("x.toml:1: a non-ASCII character outside a string or comment"));
  CHECK_THROWS_WITH(Config::parse_string("a = 1\nwho\xcf\xa0s = 2\n", "x.toml"), StartsWith("x.toml:2: a non-ASCII"));
  CHECK_THROWS_WITH(Config::parse_string("a = 12x\"\xc7\xa3\"\n", "x.toml"), StartsWith("x.toml:1: a non-ASCII"));
  CHECK_THROWS_WITH(Config::parse_string(std::string("a = +\0'\xc7\xa3'\n", 11), "x.toml"),
                    StartsWith("x.toml:1: a non-ASCII"));
  CHECK_THROWS_WITH(Config::parse_string("a = 66[p.\"\"\"\xd1\xbd\"\"\"\n", "x.toml"), StartsWith("x.toml:1: a non-ASCII"));
  CHECK_THROWS_WITH(Config::parse_string("a = \"\"\"x\\\xcf\xbb\"\"\"\n", "x.toml"),
                    Equals("x.toml:1: a non-ASCII character after a backslash"));
  CHECK_THROWS_WITH(Config::parse_string("a = \"x\\\xcf\xbb\"\n", "x.toml"), EndsWith("after a backslash"));
  CHECK_THROWS_WITH(Config::parse_string("s = \"\"\"\\\n  \xc2\xa7\"\"\"\n", "x.toml"),
                    Equals("x.toml:2: a non-ASCII character right after a line-ending backslash is not supported"));
  // In comments and strings of every kind they are TOML, and read as such.
  const Config c = Config::parse_string(
      "# SARSA(\xce\xbb)\na = \"caf\xc3\xa9 \\\" \xce\xbb\"\nb = 'x\xce\xbb'\n"
      "c = \"\"\"\n\xce\xbb\\\n  x\xce\xbb\"\"\"\nd = \'\'\'\xce\xbb\'\'\'  # \xc3\xa9\n",
      "x.toml");
  CHECK(c.string("a", "") == "caf\xc3\xa9 \" \xce\xbb");
  CHECK(c.string("b", "") == "x\xce\xbb");
  CHECK(c.string("c", "") == "\xce\xbbx\xce\xbb");
  CHECK(c.string("d", "") == "\xce\xbb");
  // Quoted keys, inline tables and arrays, without spaces too.
  const Config t = Config::parse_string(
      "e=\"\xce\xbb\"\n[t.\"\xce\xbb\"]\nf = {g = \"\xce\xbb\", h = [1, \"\xce\xbb\"]} # \xce\xbb\n"
      "i = [{j = 1}, '\xce\xbb']\n",
      "x.toml");
  CHECK(t.string("e", "") == "\xce\xbb");
  CHECK(t.table("t").table("\xce\xbb").table("f").string("g", "") == "\xce\xbb");
  CHECK(t.table("t").table("\xce\xbb").has("i"));
}

TEST_CASE("config: the typed getters check numbers and arrays", "[unit]") {
  const Config c = Config::parse_string("a = 0.5\nb = 3\nc = [1.0, 2]\nd = true\ne = nan\n", "t.toml");
  CHECK(c.number("a", 0, 0, 1) == 0.5);
  CHECK(c.number("b", 0, 0, 10) == 3.0);  // an integer is a number
  CHECK(c.numbers("c", {}, 0, 5) == std::vector<double>{1.0, 2.0});
  CHECK(c.boolean("d", false));
  CHECK_THROWS_WITH(c.number("e", 0, 0, 1), Equals("t.toml:5: e must be finite, got nan"));
  CHECK_THROWS_WITH(c.number("a", 0, 0.6, 1), Equals("t.toml:1: a must be in [0.6, 1], got 0.5"));
  CHECK(c.number("missing", 0.25, 0, 1) == 0.25);
  // 'e' failed its check, so it was never accepted: finish() still names it.
  CHECK_THROWS_WITH(c.finish(), Equals("t.toml:5: unknown key 'e'"));
  const Config ok = Config::parse_string("a = 0.5\n", "t.toml");
  ok.number("a", 0, 0, 1);
  CHECK_NOTHROW(ok.finish());
}

TEST_CASE("config: the resolved hash follows the values used, defaults included", "[unit]") {
  auto hash_of = [](const std::string& text) {
    return load_experiment(Config::parse_string(text, "exp.toml")).config_hash;
  };
  CHECK(hash_of(kGood) == hash_of(kGood));
  CHECK(hash_of(kGood) != hash_of(replace(kGood, "seed = 11", "seed = 12")));
}

TEST_CASE("config: a free-form table reads as JSON with every entry in it read", "[unit]") {
  const Config c = Config::parse_string(
      "[problem]\nname = \"x\"\n[problem.kwargs]\ng = 9.5\nmode = \"fast\"\nsizes = [1, 2]\non = true\n"
      "[problem.kwargs.inner]\nk = 3\n",
      "t.toml");
  const Config problem = c.table("problem");
  problem.string("name", "");
  CHECK(problem.json_table("kwargs") == R"({"g":9.5,"inner":{"k":3},"mode":"fast","on":true,"sizes":[1,2]})");
  CHECK_NOTHROW(c.finish());  // the nested table and its keys count as read
  CHECK_THAT(c.resolved_json(), Contains("\"mode\": \"fast\""));
  CHECK(problem.json_table("absent") == "{}");
  // Not a table; a date/time (no JSON form).
  const Config bad = Config::parse_string("kwargs = 3\n[other]\nwhen = 1979-05-27\n", "b.toml");
  CHECK_THROWS_WITH(bad.json_table("kwargs"), Equals("b.toml:1: kwargs must be a table, got an integer"));
  CHECK_THROWS_WITH(bad.json_table("other"), Equals("b.toml:2: other.when is a date/time, which has no JSON form"));
}
