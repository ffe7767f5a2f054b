// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/mars_rover.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"

namespace lara {

WorldLayout mars_rover_world(MarsScenario scenario, MarsPrior prior) {
  WorldLayout w;
  w.lower = {0.0, 0.0};
  w.upper = {20.0, 20.0};
  w.base = Disc{{10.0, 2.0}, 1.0};
  auto site = [&w](double x, double y) { w.sites.push_back(TargetSite{{x, y}, 0.5, 1.0}); };
  switch (scenario) {
    case MarsScenario::Collinear:
      site(10.0, 8.0);
      site(10.0, 15.0);
      break;
    case MarsScenario::Triangle:
      // The base at the top; site 0, lower left, is the farther one, so that the 90 % prior
      // pulls away from the nearest-first plan (docs/results-chapter7.md, "The triangle").
      w.base.center = {10.0, 18.0};
      site(6.0, 4.0);
      site(16.0, 11.0);
      break;
    case MarsScenario::Cluttered:
      site(4.0, 10.0);
      site(15.0, 11.0);
      site(9.0, 17.0);
      for (const auto& [x, y, r] : std::vector<std::array<double, 3>>{
               {7.0, 5.0, 1.0}, {13.0, 5.0, 0.8}, {6.0, 13.0, 1.0}, {11.0, 9.0, 1.2}, {17.0, 7.0, 1.0},
               {3.0, 15.0, 0.8}, {13.0, 14.0, 1.0}, {16.0, 16.0, 0.8}, {7.0, 8.0, 0.7}, {10.0, 13.0, 0.8},
               {17.0, 3.0, 0.8}, {2.0, 6.0, 0.8}, {12.0, 18.0, 0.7}, {5.0, 18.0, 0.8}})
        w.obstacles.push_back(Disc{{x, y}, r});
      break;
  }
  w.start = w.base.center;
  w.goal = w.base.center;
  if (prior == MarsPrior::LowerLeft90) {
    const double rest = 0.1 / static_cast<double>(w.sites.size() - 1);
    for (std::size_t k = 0; k < w.sites.size(); ++k) w.sites[k].prior = k == 0 ? 0.9 : rest;
  }
  w.validate(0.75);
  return w;
}

RoverMissionTaskParams mars_rover_task_defaults() {
  RoverMissionTaskParams t;
  t.time_penalty = 0.2;
  t.energy_weight = 1.0;
  t.collision_penalty = 5.0;
  t.pickup_reward = 0.0;
  t.delivery_reward = 100.0;
  t.time_limit = 3000;
  return t;
}

MarsRoverMission MarsRoverMission::of(const RoverWorld& world, const RoverMissionTask& task) {
  MarsRoverMission m;
  const WorldLayout& w = world.layout();
  for (const TargetSite& s : w.sites) {
    m.sites.push_back(s.center);
    m.site_radii.push_back(s.radius);
  }
  m.priors = task.site_priors();
  m.base = w.base.center;
  m.base_radius = w.base.radius;
  m.lower = w.lower;
  m.upper = w.upper;
  m.obstacles = w.obstacles;
  m.detector = world.params().detector;
  m.rover_radius = world.params().rover.radius;
  m.max_speed = world.params().rover.max_speed;
  m.decision_interval = world.decision_interval();
  m.energy_per_metre = task.params().energy_weight;
  m.energy_per_second = task.params().time_penalty;
  m.collision_penalty = task.params().collision_penalty;
  m.delivery_reward = task.params().delivery_reward;
  return m;
}

std::vector<double> mars_rover_metrics(const MarsRoverMission& mission, const TrajectoryRecorder& trajectory,
                                       const EpisodeResult& result) {
  using S = RoverStateIndex;
  double path = 0.0;
  for (int t = 1; t <= trajectory.steps(); ++t) {
    const auto a = trajectory.state(t - 1), b = trajectory.state(t);
    path += std::hypot(b(S::x) - a(S::x), b(S::y) - a(S::y));
  }
  const double time = trajectory.steps() * mission.decision_interval;
  const double collisions = trajectory.state(trajectory.steps())(S::collisions) - trajectory.state(0)(S::collisions);
  const double delivered = result.outcome == Outcome::Terminated ? 1.0 : 0.0;
  return {delivered, mission.energy_per_metre * path + mission.energy_per_second * time, collisions, time, path,
          trajectory.state(0)(S::rock_site)};
}

}  // namespace lara

LARA_REGISTRATION(problem_mars_rover) {
  ProblemEntry entry = ProblemEntry::of<MarsRoverProblem>(
      "mars-rover",
      "find the rock at one of the target sites, bring it to the base, spending little energy (SPEC section 9; "
      "thesis ch. 7)",
      [](const MarsRoverProblem& p, std::uint64_t /*seed: the layout is fixed*/, Scenario& s) {
        auto world = std::make_unique<RoverWorld>(
            p.world_file.empty() ? mars_rover_world(p.scenario, p.prior) : read_world_file(p.world_file), p.rover_world);
        auto task = std::make_unique<RoverMissionTask>(*world, p.task);
        MarsRoverMission mission = MarsRoverMission::of(*world, *task);
        s.trial_metrics = [mission](const TrajectoryRecorder& trajectory, const EpisodeResult& result) {
          return mars_rover_metrics(mission, trajectory, result);
        };
        s.provide(world->observation_layout());
        s.provide(std::move(mission));
        set_rover_observation_bounds(*world, s);
        s.environment = std::move(world);
        s.task = std::move(task);
      });
  entry.metric_names = {"delivered", "energy", "collisions", "time", "path_length", "rock_site"};
  entry.metrics = [](const TrajectoryRecorder&, const EpisodeResult&) -> std::vector<double> {
    throw std::logic_error("mars-rover's trial metrics depend on the instance's energy costs: use Scenario::trial_metrics");
  };
  register_problem(std::move(entry));
}
