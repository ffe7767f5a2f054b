// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <cmath>
#include <sstream>

#include "lara/core/episode.hpp"
#include "lara/experiment/runner.hpp"
#include "lara/learn/grid.hpp"
#include "lara/learn/sarsa.hpp"

using namespace lara;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ExperimentSpec spec_for(const std::string& agent, const std::string& dir, int reps = 5, int trials = 4,
                        const std::string& integrator = "euler") {
  const std::string text = "[experiment]\ntrials = " + std::to_string(trials) +
                           "\nreplications = " + std::to_string(reps) +
                           "\nseed = 3\n[problem]\nname = \"double-integrator\"\nintegrator = \"" +
                           integrator + "\"\n[agent]\nname = \"" + agent + "\"\n[output]\ndirectory = \"" +
                           dir + "\"\nrecord = [2]\n";
  return load_experiment(Config::parse_string(text, "test.toml"));
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("lara-test-runner-" + name);
  fs::remove_all(dir);
  return dir;
}

}  // namespace

TEST_CASE("runner: writes the documented files and columns", "[unit]") {
  const fs::path dir = fresh_dir("files");
  const RunSummary s = run_experiment(spec_for("lqr", dir.string()), RunOptions{1, false, {}, nullptr});
  CHECK(s.complete);
  CHECK(s.replications_done == 5);
  const std::string trials = slurp(dir / "trials.csv");
  CHECK(trials.rfind("replication,trial,steps,outcome,total_reward,cost,criterion,memory\n0,1,200,truncated,", 0) == 0);
  CHECK(std::count(trials.begin(), trials.end(), '\n') == 1 + 5 * 4);
  CHECK(slurp(dir / "summary.csv").rfind(
            "trial,n,steps_mean,steps_sd,steps_ci95,cost_mean,cost_sd,cost_ci95,terminated_fraction\n1,5,200,0,0,", 0) == 0);
  CHECK(slurp(dir / "timing.csv").rfind("replication,trial,wall_time_s\n", 0) == 0);
  const std::string manifest = slurp(dir / "manifest.json");
  CHECK_THAT(manifest, Contains("\"status\": \"complete\"") && Contains("\"lara_version\"") &&
                           Contains("\"replication_seeds\"") && Contains("\"compiler\""));
  CHECK(fs::exists(dir / "trajectories" / "rep-0004-trial-0002.csv"));
  CHECK_FALSE(fs::exists(dir / "trajectories" / "rep-0004-trial-0001.csv"));
  const std::vector<SummaryRow> rows = read_summary(dir.string());
  REQUIRE(rows.size() == 4);
  CHECK(rows[0].n == 5);
  CHECK(rows[0].steps_mean == 200.0);
  fs::remove_all(dir);
}

TEST_CASE("runner: two jobs give the same files as one", "[unit]") {
  const fs::path a = fresh_dir("serial"), b = fresh_dir("parallel");
  run_experiment(spec_for("lqr", a.string(), 7, 3), RunOptions{1, false, {}, nullptr});
  run_experiment(spec_for("lqr", b.string(), 7, 3), RunOptions{2, false, {}, nullptr});
  CHECK(slurp(a / "trials.csv") == slurp(b / "trials.csv"));
  CHECK(slurp(a / "summary.csv") == slurp(b / "summary.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("runner: a cancelled run leaves whole files only and resume completes it", "[unit]") {
  const fs::path whole = fresh_dir("whole"), cut = fresh_dir("cut");
  run_experiment(spec_for("zero", whole.string()), RunOptions{2, false, {}, nullptr});

  // Cancelled before any replication finished: nothing but the manifest.
  std::atomic<bool> cancel{true};
  const RunSummary s = run_experiment(spec_for("zero", cut.string()), RunOptions{2, false, {}, &cancel});
  CHECK_FALSE(s.complete);
  CHECK_FALSE(fs::exists(cut / "trials.csv"));
  CHECK_THAT(slurp(cut / "manifest.json"), Contains("\"status\": \"interrupted\""));

  // The state a kill leaves after some replications: a subset of whole replication files.
  run_experiment(spec_for("zero", cut.string()), RunOptions{2, false, {}, nullptr});
  for (const char* f : {"trials.csv", "summary.csv", "timing.csv"}) fs::remove(cut / f);
  fs::remove(cut / "replications" / "rep-0001.csv");
  fs::remove(cut / "replications" / "rep-0003.csv");

  const RunSummary resumed = run_experiment(spec_for("zero", cut.string()), RunOptions{1, true, {}, nullptr});
  CHECK(resumed.complete);
  CHECK(resumed.replications_resumed == 3);
  CHECK(slurp(cut / "trials.csv") == slurp(whole / "trials.csv"));
  CHECK(slurp(cut / "summary.csv") == slurp(whole / "summary.csv"));

  // Resuming with another configuration is refused.
  CHECK_THROWS_WITH(run_experiment(spec_for("zero", cut.string(), 5, 4, "rk4"), RunOptions{1, true, {}, nullptr}),
                    Contains("holds a run of a different configuration"));
  CHECK_THROWS_WITH(run_experiment(spec_for("zero", fresh_dir("none").string()), RunOptions{1, true, {}, nullptr}),
                    Contains("--resume: no earlier run"));
  fs::remove_all(whole);
  fs::remove_all(cut);
}

TEST_CASE("runner: progress is reported and ends at the total", "[unit]") {
  const fs::path dir = fresh_dir("progress");
  RunProgress last;
  int calls = 0;
  RunOptions options{2, false, [&](const RunProgress& p) { last = p; ++calls; }, nullptr};
  run_experiment(spec_for("zero", dir.string(), 3, 2), options);
  CHECK(calls >= 1);
  CHECK(last.replications_done == 3);
  CHECK(last.trials_done == 6);
  CHECK(last.trials_total == 6);
  fs::remove_all(dir);
}

TEST_CASE("runner: summaries use the Student-t interval", "[unit]") {
  CHECK(student_t_975(1) == Approx(12.706204736));
  CHECK(student_t_975(30) == Approx(2.042272456));
  CHECK(student_t_975(40) == Approx(2.021075).epsilon(1e-6));
  CHECK(student_t_975(100) == Approx(1.983972).epsilon(1e-6));
  CHECK(student_t_975(1000) == Approx(1.962339).epsilon(1e-6));
  CHECK_THROWS(student_t_975(0));
  std::vector<TrialRecord> records(3);
  const double costs[] = {1.0, 2.0, 4.0};
  for (int i = 0; i < 3; ++i) {
    records[i].replication = i;
    records[i].trial = 1;
    records[i].steps = 10 * (i + 1);
    records[i].cost = costs[i];
    records[i].outcome = i == 0 ? Outcome::Terminated : Outcome::Truncated;
  }
  const auto rows = summarize(records);
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].n == 3);
  CHECK(rows[0].cost_mean == Approx(7.0 / 3));
  CHECK(rows[0].cost_sd == Approx(std::sqrt(7.0 / 3)));
  CHECK(rows[0].cost_ci95 == Approx(4.302652730 * std::sqrt(7.0 / 3) / std::sqrt(3.0)));
  CHECK(rows[0].steps_mean == 20.0);
  CHECK(rows[0].terminated_fraction == Approx(1.0 / 3));
}

TEST_CASE("runner: pendulum metrics come from the recorded states", "[unit]") {
  // A hand-made trial: upright (|theta| < 0.2, |theta_dot| < 1) after decisions 3, 4 and 6.
  const Scenario s = make_problem("pendulum");
  TrajectoryRecorder rec;
  rec.begin(s.environment->state_space(), s.environment->observation_space(), s.environment->action_space());
  const Eigen::Vector2d hanging(3.0, 0.0);
  rec.record_start(hanging, hanging);
  const double thetas[] = {2.0, 0.5, 0.1, -0.19, 0.1, 0.0, 0.3};
  const double speeds[] = {0.0, 0.0, 0.5, 0.9, 1.5, -0.2, 0.0};
  for (int t = 0; t < 7; ++t) {
    const Eigen::Vector2d x(thetas[t], speeds[t]);
    rec.record_step(Eigen::VectorXd::Zero(1), 0.0, x, x);
  }
  const ProblemEntry& pendulum = problems().get("pendulum");
  CHECK(pendulum.metric_names == std::vector<std::string>{"first_upright", "upright_steps"});
  CHECK(pendulum.metrics(rec, EpisodeResult{}) == std::vector<double>{3.0, 3.0});
  CHECK(problems().get("double-integrator").metric_names.empty());

  std::vector<TrialRecord> records(3);
  const double first[] = {3.0, -1.0, 7.0}, upright[] = {3.0, 0.0, 5.0};
  for (int i = 0; i < 3; ++i) {
    records[i].replication = i;
    records[i].trial = 1;
    records[i].metrics = {first[i], upright[i]};
  }
  const auto rows = summarize(records, pendulum.metric_names);
  REQUIRE(rows[0].metrics.size() == 2);
  CHECK(rows[0].metrics[0].name == "first_upright");
  CHECK(rows[0].metrics[0].n == 2);  // the replication that never got upright is left out
  CHECK(rows[0].metrics[0].mean == 5.0);
  CHECK(rows[0].metrics[0].ci95 == Approx(12.706204736 * std::sqrt(8.0) / std::sqrt(2.0)));
  CHECK(rows[0].metrics[1].n == 3);
  CHECK(rows[0].metrics[1].mean == Approx(8.0 / 3));
}

TEST_CASE("runner: pendulum files carry the metric columns, double-integrator files do not", "[unit]") {
  const fs::path dir = fresh_dir("pendulum");
  const auto spec = [&](const std::string& agent) {
    return load_experiment(Config::parse_string(
        "[experiment]\ntrials = 2\nreplications = 2\n[problem]\nname = \"pendulum\"\n[agent]\nname = \"" + agent +
            "\"\n" + (agent == "value-iteration" ? "nodes = [41, 41]\nactions = 11\n" : "") +
            "[output]\ndirectory = \"" + dir.string() + "\"\n",
        "pendulum.toml"));
  };
  // Hanging at rest with no torque: never upright, so first_upright is -1 and its summary cells are empty.
  REQUIRE(run_experiment(spec("zero"), RunOptions{2, false, {}, nullptr}).complete);
  const std::string trials = slurp(dir / "trials.csv");
  CHECK(trials.rfind("replication,trial,steps,outcome,total_reward,cost,criterion,memory,first_upright,upright_steps\n", 0) == 0);
  CHECK_THAT(trials, Contains(",0,-1,0\n"));
  const std::string summary = slurp(dir / "summary.csv");
  CHECK_THAT(summary, Contains(",terminated_fraction,first_upright_n,first_upright_mean,first_upright_ci95,"
                               "upright_steps_n,upright_steps_mean,upright_steps_ci95\n"));
  CHECK_THAT(summary, Contains(",0,0,,,2,0,0\n"));
  auto rows = read_summary(dir.string());
  REQUIRE(rows.size() == 2);
  REQUIRE(rows[0].metrics.size() == 2);
  CHECK(rows[0].metrics[0].n == 0);
  CHECK(std::isnan(rows[0].metrics[0].mean));

  // The value-iteration policy (a coarse grid here) swings up and stays there.
  REQUIRE(run_experiment(spec("value-iteration"), RunOptions{1, false, {}, nullptr}).complete);
  rows = read_summary(dir.string());
  REQUIRE(rows[1].metrics.size() == 2);
  CHECK(rows[1].metrics[0].n == 2);
  CHECK(rows[1].metrics[0].mean > 20);   // a swing-up takes several swings
  CHECK(rows[1].metrics[0].mean < 200);
  CHECK(rows[1].metrics[1].mean > 200);  // upright for more than half of the 400 decisions
  CHECK(rows[1].metrics[0].mean + rows[1].metrics[1].mean <= 401);

  // Resuming reads the metric columns of the replication files back.
  const std::string before = slurp(dir / "trials.csv");
  fs::remove(dir / "replications" / "rep-0001.csv");
  REQUIRE(run_experiment(spec("value-iteration"), RunOptions{1, true, {}, nullptr}).complete);
  CHECK(slurp(dir / "trials.csv") == before);
  fs::remove_all(dir);
}

TEST_CASE("runner: value maps are written after recorded trials", "[unit]") {
  const fs::path dir = fresh_dir("values");
  const auto spec = [&](const std::string& agent, const std::string& map) {
    return load_experiment(Config::parse_string("[experiment]\ntrials = 2\nreplications = 1\n[problem]\nname = \"double-integrator\"\n"
                                                "[agent]\nname = \"" + agent + "\"\n[output]\ndirectory = \"" +
                                                    dir.string() + "\"\nrecord = [2]\nvalue_map = " + map + "\n",
                                                "values.toml"));
  };
  REQUIRE(run_experiment(spec("lqr", "[3, 3]"), RunOptions{1, false, {}, nullptr}).complete);
  const std::string map = slurp(dir / "values" / "rep-0000-trial-0002.csv");
  CHECK(map.rfind("p,v,value\n-1,-1,", 0) == 0);
  CHECK(std::count(map.begin(), map.end(), '\n') == 1 + 9);
  // The node (p, v) = (1, 0) holds minus the LQR cost from the start state.
  const std::size_t at = map.find("\n1,0,");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(map.substr(at + 5)) == Approx(-*reference_cost(make_problem("double-integrator"))));
  CHECK_FALSE(fs::exists(dir / "values" / "rep-0000-trial-0001.csv"));  // not a recorded trial

  // An agent without a value writes none; a bad grid is refused before anything runs.
  REQUIRE(run_experiment(spec("zero", "[3, 3]"), RunOptions{1, false, {}, nullptr}).complete);
  CHECK_FALSE(fs::exists(dir / "values"));
  CHECK_THROWS_WITH(spec("lqr", "[3, 3, 3]"), Contains("output.value_map must have 2 entries"));
  CHECK_THROWS_WITH(spec("lqr", "[1, 3]"), Contains("value_map"));
  fs::remove_all(dir);
}

TEST_CASE("runner: a sarsa value is the largest Q over the candidate actions and reading it changes nothing", "[unit]") {
  const std::string text = "[experiment]\ntrials = 3\nreplications = 1\n[problem]\nname = \"double-integrator\"\n"
                           "[agent]\nname = \"sarsa\"\n[agent.approximator]\nkind = \"cmac\"\nresolution = [4, 4, 4]\n";
  const ExperimentSpec spec = load_experiment(Config::parse_string(text, "q.toml"));
  Scenario s = make_problem("double-integrator");
  auto agent = make_agent(*spec.agent, s, 5);
  auto twin = make_agent(*spec.agent, s, 5);
  Rng rng(1), twin_rng(1);
  run_episode(*s.environment, *s.task, *agent, rng);
  run_episode(*s.environment, *s.task, *twin, twin_rng);
  const Eigen::Vector2d z(0.5, -0.2);
  const auto v = agent->state_value(z);
  REQUIRE(v.has_value());
  const auto& sarsa = dynamic_cast<const SarsaAgent&>(*agent);
  double best = -1e300, worst = 1e300;
  const RegularGrid grid(s.environment->action_space(), 21);
  Eigen::VectorXd u(1);
  for (Eigen::Index i = 0; i < grid.size(); ++i) {
    grid.node(i, u);
    best = std::max(best, sarsa.value(z, u));
    worst = std::min(worst, sarsa.value(z, u));
  }
  CHECK(*v == best);
  CHECK(worst < 0.0);  // the first trial has lowered Q around where the car went
  // The next trial is the same with or without the reading.
  Rng r2(2), t2(2);
  CHECK(run_episode(*s.environment, *s.task, *agent, r2).total_reward ==
        run_episode(*s.environment, *s.task, *twin, t2).total_reward);
  CHECK_FALSE(make_agent("zero", s)->state_value(z).has_value());
}

TEST_CASE("runner: a sensor and a perception function from the experiment file", "[unit]") {
  const fs::path dir = fresh_dir("sensor");
  const auto spec = [&](const std::string& sensor, const std::string& agent) {
    return load_experiment(Config::parse_string("[experiment]\ntrials = 2\nreplications = 2\n[problem]\n"
                                                "name = \"double-integrator\"\n" + sensor + "\n[agent]\n" + agent +
                                                    "\n[output]\ndirectory = \"" + dir.string() + "\"\n",
                                                "sensor.toml"));
  };
  const std::string sensor = "sensor = { keep = [0], noise = [0.005] }";
  const std::string observer = "perception = { kind = \"observer\", gain = [0.5, 5.0] }";
  // Observer + LQR from noisy positions: close to the LQR's 1.4394 with perfect perception.
  REQUIRE(run_experiment(spec(sensor, "name = \"lqr\"\n" + observer), RunOptions{1, false, {}, nullptr}).complete);
  std::istringstream trials(slurp(dir / "trials.csv"));
  std::string line;
  std::getline(trials, line);  // replication,trial,steps,outcome,total_reward,cost,...
  std::size_t rows = 0;
  while (std::getline(trials, line)) {
    std::istringstream fields(line);
    std::string field;
    for (int k = 0; k <= 5; ++k) std::getline(fields, field, ',');
    const double cost = std::stod(field);
    CHECK(cost > 1.4394);
    CHECK(cost < 1.47);
    ++rows;
  }
  CHECK(rows == 4);
  // Errors name the field, before anything runs.
  CHECK_THROWS_WITH(spec("sensor = { keep = [2] }", "name = \"zero\""), Contains("sensor") && Contains("keep"));
  CHECK_THROWS_WITH(spec(sensor, "name = \"lqr\""), Contains("needs the full state") && Contains("perception function"));
  CHECK_THROWS_WITH(spec(sensor, "name = \"lqr\"\nperception = { kind = \"observer\", gain = [0.5] }"),
                    Contains("[agent] observer.gain must have 2 entries"));
  CHECK_THROWS_WITH(spec(sensor, "name = \"lqr\"\nperception = { kind = \"observer\", gain = [0.0, 0.0] }"),
                    Contains("does not make the estimation error decay"));
  CHECK_THROWS_WITH(spec("sensor = { keep = [0], noise = [0.1, 0.2] }", "name = \"zero\""), Contains("sensor.noise"));
  fs::remove_all(dir);
}

TEST_CASE("runner: greedy evaluation episodes at intervals leave Q alone", "[unit]") {
  const fs::path dir = fresh_dir("evaluation");
  const std::string text = "[experiment]\ntrials = 6\nreplications = 2\nseed = 4\n[problem]\nname = \"double-integrator\"\n"
                           "random_start = true\n[agent]\nname = \"sarsa\"\nsearch = { exploration = \"epsilon-greedy\", "
                           "epsilon = 0.2 }\n[agent.approximator]\nkind = \"cmac\"\nresolution = [4, 4, 4]\n"
                           "[evaluation]\nevery = 3\nepisodes = 4\n[output]\ndirectory = \"" + dir.string() + "\"\n";
  const ExperimentSpec spec = load_experiment(Config::parse_string(text, "e.toml"));
  REQUIRE(run_experiment(spec).complete);
  const auto rows = read_evaluations((dir / "evaluations.csv").string());
  REQUIRE(rows.size() == 2u * 2u * 4u);  // replications x points x episodes
  // training_steps is the sum of the trials' steps up to the point, as trials.csv has them
  const std::string trials = slurp(dir / "trials.csv");
  std::istringstream lines(trials);
  std::string line;
  std::getline(lines, line);
  long long steps_r0_t3 = 0;
  for (int k = 0; k < 3 && std::getline(lines, line); ++k) steps_r0_t3 += std::stoll(line.substr(line.find(',', 2) + 1));
  CHECK(rows[0].replication == 0);
  CHECK(rows[0].trial == 3);
  CHECK(rows[0].training_steps == steps_r0_t3);
  CHECK(rows[4].trial == 6);
  CHECK(rows[8].replication == 1);

  // The same points by hand: train three trials, then four greedy episodes change nothing in Q
  // (the training trials that follow are what they would be anyway, up to the agent's tie-breaks).
  const std::uint64_t seed = replication_seed(spec, 0);
  Scenario s = make_problem(spec.problem, seed);
  auto agent = make_agent(*spec.agent, s, derive_seed(seed, stream_id("agent")));
  for (int t = 1; t <= 3; ++t) {
    Rng rng(seed, static_cast<std::uint64_t>(t));
    run_episode(*s.environment, *s.task, *agent, rng);
  }
  const std::string q_before = dynamic_cast<SarsaAgent&>(*agent).q().to_bytes();
  REQUIRE(agent->set_learning(false));
  for (int e = 1; e <= 4; ++e) {
    Rng rng(derive_seed(seed, stream_id("evaluation")), static_cast<std::uint64_t>(e));
    CHECK(run_episode(*s.environment, *s.task, *agent, rng).total_reward == rows[static_cast<std::size_t>(e - 1)].total_reward);
  }
  CHECK(dynamic_cast<SarsaAgent&>(*agent).q().to_bytes() == q_before);
  // The summary: one point per trial multiple, over both replications.
  const auto points = summarize_evaluations(rows);
  REQUIRE(points.size() == 2);
  CHECK(points[0].n == 2);
  CHECK(points[1].trial == 6);
  CHECK(points[0].return_min <= points[0].return_mean);
  CHECK(points[0].return_mean <= points[0].return_max);

  // Agents that cannot stop learning are refused, naming the key.
  const std::string lqr = "[experiment]\ntrials = 2\n[problem]\nname = \"double-integrator\"\n[agent]\nname = \"lqr\"\n"
                          "[evaluation]\nevery = 1\n";
  CHECK_THROWS_WITH(load_experiment(Config::parse_string(lqr, "l.toml")),
                    Contains("l.toml:8: evaluation.every needs an agent that can stop learning for its evaluation episodes (sarsa, lookahead)"));
}
