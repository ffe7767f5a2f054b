// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/rover_tasks.hpp"

#include <cmath>

#include "lara/core/check.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/scenario.hpp"

namespace lara {
namespace {

using S = RoverStateIndex;

Eigen::Vector2d position(const ConstVectorRef& x) { return {x(S::x), x(S::y)}; }

double collisions_between(const ConstVectorRef& x, const ConstVectorRef& x_next) {
  return x_next(S::collisions) - x(S::collisions);
}

}  // namespace

void NavigationTaskParams::validate() const { validate_params(*this); }

NavigationTask::NavigationTask(const RoverWorld& world, const NavigationTaskParams& params)
    : params_(params), goal_(world.layout().goal),
      start_(world.start_state(params.start_heading, -1)), dt_(world.decision_interval()) {
  params_.validate();
}

void NavigationTask::initial_state(Rng& /*rng: fixed start*/, VectorRef x0) const {
  x0 = start_;
}

double NavigationTask::distance_to_goal(const ConstVectorRef& x) const {
  return (position(x) - goal_).norm();
}

double NavigationTask::reward(const ConstVectorRef& x, const ConstVectorRef& /*u*/,
                              const ConstVectorRef& x_next) const {
  double r = params_.progress_weight * (distance_to_goal(x) - distance_to_goal(x_next)) -
             params_.time_penalty * dt_ - params_.collision_penalty * collisions_between(x, x_next);
  if (is_terminal(x_next)) r += params_.goal_reward;
  return r;
}

bool NavigationTask::is_terminal(const ConstVectorRef& x_next) const {
  return distance_to_goal(x_next) <= params_.goal_radius;
}

void RoverMissionTaskParams::validate() const { validate_params(*this); }

RoverMissionTask::RoverMissionTask(const RoverWorld& world, const RoverMissionTaskParams& params)
    : params_(params), dt_(world.decision_interval()) {
  params_.validate();
  const std::vector<TargetSite>& sites = world.layout().sites;
  LARA_CHECK(!sites.empty(), "mission_task needs a world with at least one target site");
  LARA_CHECK(params_.rock_site < static_cast<int>(sites.size()), "mission_task.rock_site ",
             params_.rock_site, " is not a site index below ", sites.size());
  double total = 0.0;
  for (const TargetSite& s : sites) total += s.prior;
  LARA_CHECK(total > 0, "mission_task needs site priors with a positive sum, got ", total);
  for (const TargetSite& s : sites) priors_.push_back(s.prior / total);
  start_ = world.start_state(params_.start_heading, 0);
}

void RoverMissionTask::initial_state(Rng& rng, VectorRef x0) const {
  x0 = start_;
  int site = params_.rock_site;
  if (site < 0) {
    // Inverse-CDF draw over the priors; the last site with a positive prior takes any
    // rounding remainder.
    const double u = rng.uniform();
    double cumulative = 0.0;
    site = -1;
    for (std::size_t k = 0; k < priors_.size(); ++k) {
      if (priors_[k] <= 0) continue;
      site = static_cast<int>(k);
      cumulative += priors_[k];
      if (u < cumulative) break;
    }
  }
  x0(S::rock_site) = site;
}

double RoverMissionTask::reward(const ConstVectorRef& x, const ConstVectorRef& /*u*/,
                                const ConstVectorRef& x_next) const {
  double r = -params_.time_penalty * dt_ -
             params_.energy_weight * (position(x_next) - position(x)).norm() -
             params_.collision_penalty * collisions_between(x, x_next);
  const double before = x(S::rock_state), after = x_next(S::rock_state);
  const double carried = static_cast<double>(RockState::Carried);
  const double delivered = static_cast<double>(RockState::Delivered);
  if (before < carried && after >= carried) r += params_.pickup_reward;
  if (before < delivered && after >= delivered) r += params_.delivery_reward;
  return r;
}

bool RoverMissionTask::is_terminal(const ConstVectorRef& x_next) const {
  return x_next(S::rock_state) == static_cast<double>(RockState::Delivered);
}

}  // namespace lara

namespace lara {
namespace {

// reached_goal: 1 when the trial ended at the goal, else 0; path_length: metres the rover drove
// (its true positions); collisions: collisions in the trial.
std::vector<double> navigation_metrics(const TrajectoryRecorder& trajectory, const EpisodeResult& result) {
  double path = 0.0;
  for (int t = 1; t <= trajectory.steps(); ++t) path += (position(trajectory.state(t)) - position(trajectory.state(t - 1))).norm();
  const auto last = trajectory.state(trajectory.steps());
  return {result.outcome == Outcome::Terminated ? 1.0 : 0.0, path, last(S::collisions) - trajectory.state(0)(S::collisions)};
}

}  // namespace
}  // namespace lara

namespace lara {

void ParamTraits<RoverNavigationProblem>::check(const RoverNavigationProblem& p) {
  const Eigen::MatrixXd& q = p.world_sequence;
  if (q.size() == 0) return;
  LARA_CHECK(q.cols() == 2, "rover_navigation.world_sequence must be rows of [first seed, count], got rows of ",
             q.cols(), " entries");
  LARA_CHECK(p.world_file.empty(), "rover_navigation.world_sequence generates its worlds: leave world_file empty, got '",
             p.world_file, "'");
  LARA_CHECK(p.world_seed == -1, "rover_navigation.world_sequence gives the world seeds: leave world_seed at -1, got ",
             p.world_seed);
  double total = 0.0;
  for (Eigen::Index r = 0; r < q.rows(); ++r) {
    const double first = q(r, 0), count = q(r, 1);
    LARA_CHECK(first >= 0 && first <= 9.0e15 && first == std::floor(first), "rover_navigation.world_sequence[", r,
               "][0] (first seed) must be a whole number in [0, 9e15], got ", first);
    LARA_CHECK(count >= 1 && count <= 1.0e6 && count == std::floor(count), "rover_navigation.world_sequence[", r,
               "][1] (count) must be a whole number in [1, 1000000], got ", count);
    total += count;
  }
  LARA_CHECK(total <= 1.0e6, "rover_navigation.world_sequence holds at most 1000000 worlds, got ", total);
}

void set_rover_observation_bounds(const RoverWorld& world, Scenario& s) {
  const RoverObservationLayout& layout = world.observation_layout();
  s.observation_low = world.observation_space().low();
  s.observation_high = world.observation_space().high();
  for (Eigen::Index i : {layout.position, layout.position + 1, layout.heading, layout.goal, layout.goal + 1}) {
    s.observation_low(i) = -INFINITY;
    s.observation_high(i) = INFINITY;
  }
}

WorldLayout navigation_world(const RoverNavigationProblem& p, std::uint64_t seed) {
  switch (p.scenery) {
    case WorldScenery::BoxCanyon: return generate_trap_world(TrapKind::BoxCanyon, p.world, seed);
    case WorldScenery::NarrowGap: return generate_trap_world(TrapKind::NarrowGap, p.world, seed);
    case WorldScenery::Random: break;
  }
  return generate_world(p.world, seed);
}

namespace {

// The world seed of trial t (1-based) of a world sequence: the t-th seed of the concatenated
// ranges, cycling.
std::uint64_t sequence_seed(const Eigen::MatrixXd& q, int trial) {
  double total = q.col(1).sum();
  auto k = static_cast<double>((static_cast<long long>(trial) - 1) % static_cast<long long>(total));
  for (Eigen::Index r = 0;; ++r) {
    if (k < q(r, 1)) return static_cast<std::uint64_t>(q(r, 0) + k);
    k -= q(r, 1);
  }
}

}  // namespace
}  // namespace lara

LARA_REGISTRATION(problem_rover_navigation) {
  ProblemEntry entry = ProblemEntry::of<RoverNavigationProblem>(
      "rover-navigation",
      "a rover crosses a cluttered Box2D world from start to goal (SPEC sections 6 and 7; thesis ch. 5)",
      [](const RoverNavigationProblem& p, std::uint64_t seed, Scenario& s) {
        const bool generated = p.world_file.empty();
        const bool sequence = p.world_sequence.size() > 0;
        const std::uint64_t world_seed =
            sequence ? sequence_seed(p.world_sequence, 1)
            : p.world_seed >= 0 ? static_cast<std::uint64_t>(p.world_seed) : derive_seed(seed, stream_id("world"));
        auto world = std::make_unique<RoverWorld>(generated ? navigation_world(p, world_seed)
                                                            : read_world_file(p.world_file),
                                                  p.rover_world);
        auto task = std::make_unique<NavigationTask>(*world, p.task);
        if (sequence) {
          // Every world of the sequence has the generator's site count, so the observation
          // layout (and what agents were built for) stays the same.
          s.begin_trial = [p, w = world.get(), t = task.get()](int trial) {
            *w = RoverWorld(navigation_world(p, sequence_seed(p.world_sequence, trial)), p.rover_world);
            *t = NavigationTask(*w, p.task);
          };
        }
        s.provide(world->observation_layout());
        s.seeded = generated && p.world_seed < 0 && !sequence;
        set_rover_observation_bounds(*world, s);
        s.environment = std::move(world);
        s.task = std::move(task);
      });
  entry.metric_names = {"reached_goal", "path_length", "collisions"};
  entry.metrics = navigation_metrics;
  register_problem(std::move(entry));
}
