// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The stepper is run_episode's loop one decision at a time: the same rewards, the same end.
#include <catch2/catch.hpp>

#include <vector>

#include "lara/core/episode.hpp"
#include "lara/core/stepper.hpp"
#include "lara/learn/registry.hpp"

using namespace lara;

TEST_CASE("stepper: one decision at a time gives run_episode's trial", "[unit]") {
  for (const char* problem : {"double-integrator", "pendulum"}) {
    INFO(problem);
    Scenario a = make_problem(problem), b = make_problem(problem);
    auto lqr_or_zero = make_agent(std::string(problem) == "double-integrator" ? "lqr" : "zero", a);
    auto twin = make_agent(std::string(problem) == "double-integrator" ? "lqr" : "zero", b);
    Rng rng(3);
    TrajectoryRecorder rec;
    EpisodeOptions options;
    options.recorder = &rec;
    const EpisodeResult expected = run_episode(*a.environment, *a.task, *lqr_or_zero, rng, options);

    Stepper stepper(*b.environment, *b.task);
    Eigen::VectorXd z(b.environment->observation_space().dim()), u(b.environment->action_space().dim());
    stepper.reset_to(rec.state(0), 0, z);
    twin->start(z, u);
    double total = 0.0;
    StepResult r;
    for (int t = 0; t < expected.steps; ++t) {
      r = stepper.step(u, z);
      CHECK(r.reward == rec.reward(t));
      total += r.reward;
      if (r.terminated || r.truncated) break;
      twin->step(r.reward, z, u);
    }
    CHECK(stepper.steps() == expected.steps);
    CHECK(total == expected.total_reward);
    CHECK(r.truncated == (expected.outcome == Outcome::Truncated));
    CHECK(r.terminated == (expected.outcome == Outcome::Terminated));
  }
}

TEST_CASE("stepper: actions are checked and clamped, limits and order enforced", "[unit]") {
  Scenario s = make_problem("double-integrator");
  Stepper stepper(*s.environment, *s.task);
  Eigen::VectorXd z(2), u(1);
  u << 0.0;
  CHECK_THROWS_AS(stepper.step(u, z), std::logic_error);
  stepper.reset(1, 2, z);
  CHECK(z == Eigen::Vector2d(1.0, 0.0));
  u << std::nan("");
  CHECK_THROWS_WITH(stepper.step(u, z), Catch::Matchers::Contains("action"));
  u << 5.0;  // clamped to the force bound 1: the same as pushing with 1
  Scenario t = make_problem("double-integrator");
  Stepper other(*t.environment, *t.task);
  Eigen::VectorXd z2(2), one(1);
  one << 1.0;
  other.reset(1, 2, z2);
  stepper.reset(1, 2, z);
  CHECK(stepper.step(u, z).reward == other.step(one, z2).reward);
  CHECK(z == z2);
  stepper.set_max_steps(3);
  stepper.reset(1, 2, z);
  u << 0.0;
  CHECK_FALSE(stepper.step(u, z).truncated);
  CHECK_FALSE(stepper.step(u, z).truncated);
  CHECK(stepper.step(u, z).truncated);
  CHECK_THROWS_WITH(stepper.set_max_steps(-1), "max_steps must be >= 0, got -1");
}

namespace {

// The double integrator's task with an outside limit: a trial also stops once p <= 0.9.
class StopsNearStart final : public Task {
 public:
  explicit StopsNearStart(const Task& inner) : inner_(inner) {}
  void initial_state(Rng& rng, VectorRef x0) const override { inner_.initial_state(rng, x0); }
  double reward(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& xn) const override {
    return inner_.reward(x, u, xn);
  }
  bool is_terminal(const ConstVectorRef& x) const override { return inner_.is_terminal(x); }
  int time_limit() const override { return inner_.time_limit(); }
  bool is_truncated(const ConstVectorRef& x) const override { return x(0) <= 0.9; }

 private:
  const Task& inner_;
};

}  // namespace

TEST_CASE("stepper: a task's own truncation ends the trial as in run_episode", "[unit]") {
  Scenario a = make_problem("double-integrator"), b = make_problem("double-integrator");
  StopsNearStart task_a(*a.task), task_b(*b.task);
  auto agent = make_agent("lqr", a);
  Rng rng(3);
  const EpisodeResult expected = run_episode(*a.environment, task_a, *agent, rng);
  REQUIRE(expected.outcome == Outcome::Truncated);
  REQUIRE(expected.steps < a.task->time_limit());

  Stepper stepper(*b.environment, task_b);
  auto twin = make_agent("lqr", b);
  Eigen::VectorXd z(2), u(1);
  stepper.reset(0, 0, z);
  twin->start(z, u);
  StepResult r;
  while (!(r = stepper.step(u, z)).truncated && !r.terminated) twin->step(r.reward, z, u);
  CHECK(r.truncated);
  CHECK_FALSE(r.terminated);
  CHECK(stepper.steps() == expected.steps);
}
