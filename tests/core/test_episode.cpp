// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <limits>
#include <vector>

#include "lara/core/episode.hpp"

using namespace lara;

namespace {

// A walker on a line: x' = x + u, u in [-1, 1]; the task ends the trial at |x| >= 3.
class Walker final : public Environment {
 public:
  Walker() : space_(BoxSpace::cube(1, -5, 5)), actions_(BoxSpace::cube(1, -1, 1)) {}
  const BoxSpace& state_space() const override { return space_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return space_; }
  void reset(const ConstVectorRef& x, Rng&) override { x_ = x; }
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override { x_(0) += u(0); }
  double decision_interval() const override { return 1.0; }

 private:
  BoxSpace space_, actions_;
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(1);
};

class WalkTask final : public Task {
 public:
  explicit WalkTask(int limit, PerformanceCriterion c = {}) : limit_(limit), c_(c) {}
  void initial_state(Rng&, VectorRef x0) const override { x0.setZero(); }
  double reward(const ConstVectorRef&, const ConstVectorRef& u, const ConstVectorRef&) const override {
    return -1.0 - u(0);
  }
  bool is_terminal(const ConstVectorRef& x) const override { return std::abs(x(0)) >= 3.0; }
  int time_limit() const override { return limit_; }
  PerformanceCriterion criterion() const override { return c_; }

 private:
  int limit_;
  PerformanceCriterion c_;
};

// Pushes with a constant action and logs every call the loop makes.
class Pusher final : public Agent {
 public:
  explicit Pusher(double push) : push_(push) {}
  void start(const ConstVectorRef& z, VectorRef u) override {
    log.push_back("start");
    seen.push_back(z(0));
    u(0) = push_;
  }
  void step(double r, const ConstVectorRef& z, VectorRef u) override {
    log.push_back("step");
    rewards.push_back(r);
    seen.push_back(z(0));
    u(0) = push_;
  }
  void end(double r, const ConstVectorRef& z, Outcome o) override {
    log.push_back(o == Outcome::Terminated ? "end-terminated" : "end-truncated");
    rewards.push_back(r);
    seen.push_back(z(0));
  }
  std::string name() const override { return "pusher"; }
  std::vector<std::string> log;
  std::vector<double> rewards, seen;

 private:
  double push_;
};

// A walk that some outside limit stops at |x| >= 2 before the time limit: truncation, not
// termination (a wrapped Gymnasium environment's truncated flag).
class FencedWalk final : public Task {
 public:
  void initial_state(Rng&, VectorRef x0) const override { x0.setZero(); }
  double reward(const ConstVectorRef&, const ConstVectorRef&, const ConstVectorRef&) const override { return -1.0; }
  bool is_terminal(const ConstVectorRef& x) const override { return std::abs(x(0)) >= 3.0; }
  int time_limit() const override { return 10; }
  bool is_truncated(const ConstVectorRef& x) const override { return std::abs(x(0)) >= 2.0; }
};

static_assert(is_environment_v<Walker> && is_task_v<WalkTask> && is_agent_v<Pusher>);
static_assert(detail::has_truncation<FencedWalk>::value && detail::has_truncation<Task>::value);
static_assert(!is_environment_v<int> && !is_task_v<Walker> && !is_agent_v<WalkTask>);

}  // namespace

TEST_CASE("episode: reaching a terminal state terminates the trial", "[unit]") {
  Walker env;
  WalkTask task(10);
  Pusher agent(2.0);  // clamped to 1 -> |x| reaches 3 after three steps
  Rng rng(1);
  TrajectoryRecorder rec;
  EpisodeOptions options;
  options.recorder = &rec;
  const EpisodeResult r = run_episode(env, task, agent, rng, options);
  CHECK(r.outcome == Outcome::Terminated);
  CHECK(r.steps == 3);
  CHECK(agent.log == std::vector<std::string>{"start", "step", "step", "end-terminated"});
  // The clamped action (1, not 2) is the one rewarded and recorded.
  CHECK(r.total_reward == -6.0);
  CHECK(r.cost() == 6.0);
  CHECK(agent.seen == std::vector<double>{0.0, 1.0, 2.0, 3.0});
  REQUIRE(rec.steps() == 3);
  CHECK(rec.action(0)(0) == 1.0);
  CHECK(rec.state(3)(0) == 3.0);
}

TEST_CASE("episode: reaching the time limit truncates the trial", "[unit]") {
  Walker env;
  WalkTask task(4, PerformanceCriterion::discounted(0.5));
  Pusher agent(0.0);
  Rng rng(1);
  const EpisodeResult r = run_episode(env, task, agent, rng);
  CHECK(r.outcome == Outcome::Truncated);
  CHECK(r.steps == 4);
  CHECK(agent.log.back() == "end-truncated");
  CHECK(r.total_reward == -4.0);
  CHECK(r.criterion_value == -(1.0 + 0.5 + 0.25 + 0.125));
  // An explicit max_steps overrides the task's limit.
  EpisodeOptions options;
  options.max_steps = 2;
  CHECK(run_episode(env, task, agent, rng, options).steps == 2);
}

TEST_CASE("episode: the type-erased contracts run through the same loop", "[unit]") {
  Walker walker;
  WalkTask walk(5);
  Pusher pusher(-1.0);
  Environment& env = walker;
  const Task& task = walk;
  Agent& agent = pusher;
  Rng rng(3);
  const EpisodeResult r = run_episode(env, task, agent, rng);
  CHECK(r.outcome == Outcome::Terminated);
  CHECK(r.steps == 3);
  CHECK(r.total_reward == 0.0);
}

TEST_CASE("episode: a NaN or wrong-size action is rejected naming the field", "[unit]") {
  class Bad final : public Agent {
   public:
    explicit Bad(bool nan) : nan_(nan) {}
    void start(const ConstVectorRef&, VectorRef u) override {
      u(0) = nan_ ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    }
    void step(double, const ConstVectorRef&, VectorRef u) override { start(u, u); }
    void end(double, const ConstVectorRef&, Outcome) override {}
    std::string name() const override { return "bad"; }

   private:
    bool nan_;
  };
  Walker env;
  WalkTask task(3);
  Rng rng(0);
  Bad nan_agent(true);
  CHECK_THROWS_WITH(run_episode(env, task, nan_agent, rng),
                    Catch::Matchers::Contains("action[0] must be finite"));
  CHECK_THROWS_WITH(env.state_space().validate(Eigen::Vector2d(0, 0), "state"),
                    Catch::Matchers::Contains("state must have 1 entries, got 2"));
}

TEST_CASE("episode: a task that truncates stops the trial early, and termination comes first", "[unit]") {
  Walker env;
  FencedWalk fenced;
  Pusher walker(1.0);
  Rng rng(1);
  const EpisodeResult r = run_episode(env, fenced, walker, rng);
  CHECK(r.outcome == Outcome::Truncated);
  CHECK(r.steps == 2);
  CHECK(walker.log == std::vector<std::string>{"start", "step", "end-truncated"});
  // Through the type-erased Task the same override answers.
  const Task& erased = fenced;
  Pusher again(1.0);
  CHECK(run_episode(env, erased, again, rng).steps == 2);
  // A task without is_truncated never truncates before its limit (the base's default).
  WalkTask plain(10);
  CHECK_FALSE(static_cast<const Task&>(plain).is_truncated(Eigen::VectorXd::Constant(1, 2.5)));
  CHECK_FALSE(task_truncates(plain, Eigen::VectorXd::Constant(1, 2.5)));
  CHECK(task_truncates(fenced, Eigen::VectorXd::Constant(1, 2.5)));
}
