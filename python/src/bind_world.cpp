// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The rover world (sim/world.hpp, sim/rover_world.hpp, sim/rover_tasks.hpp, sim/world_svg.hpp,
// sim/ray_caster.hpp) and the motor schemas (nav/motor_schemas.hpp). Not yet registered in
// module.cpp: the module calls bind_world(m) once the lead wires it.
#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "lara/core/check.hpp"
#include "lara/core/episode.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/sim/ray_caster.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/rover_world.hpp"
#include "lara/sim/world.hpp"
#include "lara/sim/world_svg.hpp"

namespace py = pybind11;

namespace lara::python {
namespace {

// The rover's state has RoverStateIndex::size entries and its actions two.
void check_transition(const Eigen::VectorXd& x, const Eigen::VectorXd& u, const Eigen::VectorXd& x_next) {
  check_vector(x, RoverStateIndex::size, "x");
  check_vector(u, 2, "u");
  check_vector(x_next, RoverStateIndex::size, "x_next");
}

}  // namespace


void bind_world(py::module_& m) {
  // --- Layout, generator, world file ---------------------------------------------------------
  py::class_<Disc>(m, "Disc", "A disc (obstacle or base station), metres.")
      .def(py::init([](const Eigen::Vector2d& c, double r) { return Disc{c, r}; }),
           py::arg("center"), py::arg("radius"))
      .def_readwrite("center", &Disc::center)
      .def_readwrite("radius", &Disc::radius);
  py::class_<TargetSite>(m, "TargetSite", "A target site with its prior weight of holding the rock.")
      .def(py::init([](const Eigen::Vector2d& c, double r, double p) { return TargetSite{c, r, p}; }),
           py::arg("center"), py::arg("radius") = 0.5, py::arg("prior") = 1.0)
      .def_readwrite("center", &TargetSite::center)
      .def_readwrite("radius", &TargetSite::radius)
      .def_readwrite("prior", &TargetSite::prior);
  py::class_<WorldLayout>(m, "WorldLayout", "Bounds, obstacles, sites, base, start and goal.")
      .def(py::init<>())
      .def_readwrite("lower", &WorldLayout::lower)
      .def_readwrite("upper", &WorldLayout::upper)
      .def_readwrite("obstacles", &WorldLayout::obstacles)
      .def_readwrite("sites", &WorldLayout::sites)
      .def_readwrite("base", &WorldLayout::base)
      .def_readwrite("start", &WorldLayout::start)
      .def_readwrite("goal", &WorldLayout::goal)
      .def("validate", &WorldLayout::validate, py::arg("free_radius") = 0.0)
      .def_property_readonly("obstacle_density", &WorldLayout::obstacle_density)
      .def("__eq__", [](const WorldLayout& a, const WorldLayout& b) { return a == b; });
  py::class_<WorldGeneratorParams>(m, "WorldGeneratorParams", "The seeded generator's parameters.")
      .def(py::init<>())
      .def_readwrite("size", &WorldGeneratorParams::size)
      .def_readwrite("clutter", &WorldGeneratorParams::clutter)
      .def_readwrite("min_obstacle_radius", &WorldGeneratorParams::min_obstacle_radius)
      .def_readwrite("max_obstacle_radius", &WorldGeneratorParams::max_obstacle_radius)
      .def_readwrite("obstacle_gap", &WorldGeneratorParams::obstacle_gap)
      .def_readwrite("sites", &WorldGeneratorParams::sites)
      .def_readwrite("site_radius", &WorldGeneratorParams::site_radius)
      .def_readwrite("base_radius", &WorldGeneratorParams::base_radius)
      .def_readwrite("start_goal_separation", &WorldGeneratorParams::start_goal_separation)
      .def_readwrite("free_radius", &WorldGeneratorParams::free_radius)
      .def_readwrite("max_attempts", &WorldGeneratorParams::max_attempts)
      .def("validate", &WorldGeneratorParams::validate);
  m.def("generate_world", &generate_world, py::arg("params"), py::arg("seed"),
        "A world from the seeded generator (same seed, same world, bit for bit).");
  m.def("world_to_json", &world_to_json, py::arg("layout"));
  m.def("world_from_json", &world_from_json, py::arg("text"));
  m.def("write_world_file", &write_world_file, py::arg("path"), py::arg("layout"));
  m.def("read_world_file", &read_world_file, py::arg("path"));

  py::class_<AnalyticRayCaster>(m, "AnalyticRayCaster",
                                "Box2D-identical ray casting against circles and walls.")
      .def(py::init<const WorldLayout&>(), py::arg("layout"))
      .def("cast", &AnalyticRayCaster::cast, py::arg("origin"), py::arg("direction"),
           py::arg("max_range"));

  // --- The rover world -------------------------------------------------------------------------
  py::enum_<DriveKind>(m, "DriveKind")
      .value("HOLONOMIC", DriveKind::Holonomic)
      .value("DIFFERENTIAL_DRIVE", DriveKind::DifferentialDrive);
  py::enum_<RayBackend>(m, "RayBackend")
      .value("BOX2D", RayBackend::Box2D)
      .value("ANALYTIC", RayBackend::Analytic);
  py::enum_<RockState>(m, "RockState")
      .value("ON_SITE", RockState::OnSite)
      .value("CARRIED", RockState::Carried)
      .value("DELIVERED", RockState::Delivered);

  py::class_<RoverParams>(m, "RoverParams")
      .def(py::init<>())
      .def_readwrite("radius", &RoverParams::radius)
      .def_readwrite("mass", &RoverParams::mass)
      .def_readwrite("max_speed", &RoverParams::max_speed)
      .def_readwrite("max_acceleration", &RoverParams::max_acceleration)
      .def_readwrite("max_turn_rate", &RoverParams::max_turn_rate)
      .def_readwrite("max_angular_acceleration", &RoverParams::max_angular_acceleration)
      .def_readwrite("friction", &RoverParams::friction)
      .def_readwrite("drive", &RoverParams::drive);
  py::class_<PhysicsParams>(m, "PhysicsParams")
      .def(py::init<>())
      .def_readwrite("decision_interval", &PhysicsParams::decision_interval)
      .def_readwrite("substeps", &PhysicsParams::substeps)
      .def_readwrite("velocity_iterations", &PhysicsParams::velocity_iterations)
      .def_readwrite("position_iterations", &PhysicsParams::position_iterations);
  py::class_<RaySensorParams>(m, "RaySensorParams")
      .def(py::init<>())
      .def_readwrite("count", &RaySensorParams::count)
      .def_readwrite("field_of_view", &RaySensorParams::field_of_view)
      .def_readwrite("max_range", &RaySensorParams::max_range)
      .def_readwrite("noise_stddev", &RaySensorParams::noise_stddev)
      .def_readwrite("backend", &RaySensorParams::backend);
  py::class_<TargetDetectorParams>(m, "TargetDetectorParams")
      .def(py::init<>())
      .def_readwrite("horizon", &TargetDetectorParams::horizon)
      .def_readwrite("p0", &TargetDetectorParams::p0)
      .def_readwrite("false_positive", &TargetDetectorParams::false_positive);
  py::class_<OdometryParams>(m, "OdometryParams")
      .def(py::init<>())
      .def_readwrite("scale_stddev", &OdometryParams::scale_stddev)
      .def_readwrite("heading_drift_stddev", &OdometryParams::heading_drift_stddev);
  py::class_<RoverWorldParams>(m, "RoverWorldParams")
      .def(py::init<>())
      .def_readwrite("rover", &RoverWorldParams::rover)
      .def_readwrite("physics", &RoverWorldParams::physics)
      .def_readwrite("rays", &RoverWorldParams::rays)
      .def_readwrite("detector", &RoverWorldParams::detector)
      .def_readwrite("odometry", &RoverWorldParams::odometry)
      .def("validate", &RoverWorldParams::validate);

  py::class_<RoverObservationLayout>(m, "RoverObservationLayout")
      .def_readonly("position", &RoverObservationLayout::position)
      .def_readonly("heading", &RoverObservationLayout::heading)
      .def_readonly("velocity", &RoverObservationLayout::velocity)
      .def_readonly("goal", &RoverObservationLayout::goal)
      .def_readonly("bump", &RoverObservationLayout::bump)
      .def_readonly("carrying", &RoverObservationLayout::carrying)
      .def_readonly("rays", &RoverObservationLayout::rays)
      .def_readonly("ray_count", &RoverObservationLayout::ray_count)
      .def_readonly("detections", &RoverObservationLayout::detections)
      .def_readonly("site_count", &RoverObservationLayout::site_count)
      .def_readonly("size", &RoverObservationLayout::size)
      .def_readonly("ray_offsets", &RoverObservationLayout::ray_offsets);
  py::class_<CollisionEvent>(m, "CollisionEvent")
      .def_readonly("time", &CollisionEvent::time)
      .def_readonly("point", &CollisionEvent::point)
      .def_readonly("impact_speed", &CollisionEvent::impact_speed)
      .def_readonly("obstacle", &CollisionEvent::obstacle);
  py::class_<RaySegment>(m, "RaySegment")
      .def(py::init<>())
      .def_readwrite("start", &RaySegment::from)
      .def_readwrite("end", &RaySegment::to)
      .def_readwrite("hit", &RaySegment::hit);

  py::class_<RoverWorld, Environment>(m, "RoverWorld", "The Box2D rover world (an Environment).")
      .def(py::init<WorldLayout, const RoverWorldParams&>(), py::arg("layout"),
           py::arg("params") = RoverWorldParams{})
      .def_property_readonly("state_space", &RoverWorld::state_space)
      .def_property_readonly("action_space", &RoverWorld::action_space)
      .def_property_readonly("observation_space", &RoverWorld::observation_space)
      .def_property_readonly("observation_layout", &RoverWorld::observation_layout)
      .def_property_readonly("layout", &RoverWorld::layout)
      .def_property_readonly("params", &RoverWorld::params)
      .def_property_readonly("decision_interval", &RoverWorld::decision_interval)
      .def_property_readonly("state", &RoverWorld::state)
      .def_property_readonly("time", &RoverWorld::time)
      .def_property_readonly("collisions", &RoverWorld::collisions)
      .def_property_readonly("odometry", &RoverWorld::odometry)
      .def("start_state", &RoverWorld::start_state, py::arg("heading") = 0.0,
           py::arg("rock_site") = -1)
      .def("reset", [](RoverWorld& w, const Eigen::VectorXd& x, std::uint64_t seed) {
        Rng rng(seed);
        w.reset(x, rng);
      }, py::arg("x"), py::arg("seed") = 0, "Start a trial at state x; noise seeded by `seed`.")
      .def("step", [](RoverWorld& w, const Eigen::VectorXd& u) {
        w.step(u);
        return w.state();
      }, py::arg("u"), "One decision under action u; returns the new state.")
      .def("observe", [](RoverWorld& w) {
        Eigen::VectorXd z(w.observation_layout().size);
        w.observe(z);
        return z;
      }, "The observation (draws sensor noise).")
      .def("true_ranges", [](const RoverWorld& w) {
        Eigen::VectorXd r(w.observation_layout().ray_count);
        w.true_ranges(r);
        return r;
      })
      .def("cast_ray", &RoverWorld::cast_ray, py::arg("origin"), py::arg("direction"),
           py::arg("max_range") = 0.0)
      .def("ray_segments", &RoverWorld::ray_segments)
      .def("detection_probability", &RoverWorld::detection_probability, py::arg("distance"));

  // --- Tasks --------------------------------------------------------------------------------
  py::class_<NavigationTaskParams>(m, "NavigationTaskParams")
      .def(py::init<>())
      .def_readwrite("goal_radius", &NavigationTaskParams::goal_radius)
      .def_readwrite("progress_weight", &NavigationTaskParams::progress_weight)
      .def_readwrite("time_penalty", &NavigationTaskParams::time_penalty)
      .def_readwrite("collision_penalty", &NavigationTaskParams::collision_penalty)
      .def_readwrite("goal_reward", &NavigationTaskParams::goal_reward)
      .def_readwrite("time_limit", &NavigationTaskParams::time_limit)
      .def_readwrite("start_heading", &NavigationTaskParams::start_heading);
  py::class_<NavigationTask, Task>(m, "NavigationTask")
      .def(py::init<const RoverWorld&, const NavigationTaskParams&>(), py::arg("world"),
           py::arg("params") = NavigationTaskParams{}, py::keep_alive<1, 2>())
      .def("reward", [](const NavigationTask& t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                        const Eigen::VectorXd& x1) {
        check_transition(x, u, x1);
        return t.reward(x, u, x1);
      }, py::arg("x"), py::arg("u"), py::arg("x_next"))
      .def("is_terminal", [](const NavigationTask& t, const Eigen::VectorXd& x) {
        check_vector(x, RoverStateIndex::size, "x");
        return t.is_terminal(x);
      }, py::arg("x"))
      .def_property_readonly("time_limit", &NavigationTask::time_limit);
  py::class_<RoverMissionTaskParams>(m, "RoverMissionTaskParams")
      .def(py::init<>())
      .def_readwrite("rock_site", &RoverMissionTaskParams::rock_site)
      .def_readwrite("time_penalty", &RoverMissionTaskParams::time_penalty)
      .def_readwrite("energy_weight", &RoverMissionTaskParams::energy_weight)
      .def_readwrite("collision_penalty", &RoverMissionTaskParams::collision_penalty)
      .def_readwrite("pickup_reward", &RoverMissionTaskParams::pickup_reward)
      .def_readwrite("delivery_reward", &RoverMissionTaskParams::delivery_reward)
      .def_readwrite("time_limit", &RoverMissionTaskParams::time_limit)
      .def_readwrite("start_heading", &RoverMissionTaskParams::start_heading);
  py::class_<RoverMissionTask, Task>(m, "RoverMissionTask")
      .def(py::init<const RoverWorld&, const RoverMissionTaskParams&>(), py::arg("world"),
           py::arg("params") = RoverMissionTaskParams{}, py::keep_alive<1, 2>())
      .def("reward", [](const RoverMissionTask& t, const Eigen::VectorXd& x,
                        const Eigen::VectorXd& u, const Eigen::VectorXd& x1) {
        check_transition(x, u, x1);
        return t.reward(x, u, x1);
      }, py::arg("x"), py::arg("u"), py::arg("x_next"))
      .def("is_terminal", [](const RoverMissionTask& t, const Eigen::VectorXd& x) {
        check_vector(x, RoverStateIndex::size, "x");
        return t.is_terminal(x);
      }, py::arg("x"))
      .def_property_readonly("site_priors", &RoverMissionTask::site_priors)
      .def_property_readonly("time_limit", &RoverMissionTask::time_limit);

  // --- Motor schemas ----------------------------------------------------------------------------
  py::class_<MotorSchemaParams>(m, "MotorSchemaParams")
      .def(py::init<>())
      .def_readwrite("goal_gain", &MotorSchemaParams::goal_gain)
      .def_readwrite("obstacle_gain", &MotorSchemaParams::obstacle_gain)
      .def_readwrite("sphere_of_influence", &MotorSchemaParams::sphere_of_influence)
      .def_readwrite("noise_gain", &MotorSchemaParams::noise_gain)
      .def_readwrite("noise_persistence", &MotorSchemaParams::noise_persistence)
      .def("validate", &MotorSchemaParams::validate);

  m.def(
      "run_navigation_trial",
      [](RoverWorld& world, const NavigationTask& task, const MotorSchemaParams& params,
         std::uint64_t agent_seed, std::uint64_t seed, bool record) {
        SchemaAgent agent(world, params, agent_seed);
        TrajectoryRecorder recorder;
        EpisodeOptions options;
        if (record) options.recorder = &recorder;
        EpisodeResult result;
        {
          py::gil_scoped_release release;
          Rng rng(seed);
          result = run_episode(world, task, agent, rng, options);
        }
        py::dict out;
        out["steps"] = result.steps;
        out["total_reward"] = result.total_reward;
        out["outcome"] = std::string(to_string(result.outcome));
        out["collisions"] = world.collisions().size();
        if (record) {
          out["states"] = recorder.states();
          out["actions"] = recorder.actions();
        }
        return out;
      },
      py::arg("world"), py::arg("task"), py::arg("params") = MotorSchemaParams{},
      py::arg("agent_seed") = 0, py::arg("seed") = 0, py::arg("record") = false,
      "One navigation trial of the fixed motor-schema agent; returns a dict.");

  // --- Rendering ------------------------------------------------------------------------------
  py::class_<WorldScene>(m, "WorldScene")
      .def(py::init<>())
      .def_readwrite("trajectory", &WorldScene::trajectory)
      .def_readwrite("estimate", &WorldScene::estimate)
      .def_readwrite("rays", &WorldScene::rays)
      .def_readwrite("collisions", &WorldScene::collisions)
      .def_readwrite("rover", &WorldScene::rover)
      .def_readwrite("rover_radius", &WorldScene::rover_radius)
      .def_readwrite("rock_site", &WorldScene::rock_site);
  py::class_<SvgOptions>(m, "SvgOptions")
      .def(py::init<>())
      .def_readwrite("pixels_per_metre", &SvgOptions::pixels_per_metre)
      .def_readwrite("margin", &SvgOptions::margin)
      .def_readwrite("title", &SvgOptions::title);
  m.def("world_svg", &world_svg, py::arg("layout"), py::arg("scene") = WorldScene{},
        py::arg("options") = SvgOptions{});
  m.def("write_world_svg", &write_world_svg, py::arg("path"), py::arg("layout"),
        py::arg("scene") = WorldScene{}, py::arg("options") = SvgOptions{});
  m.def("current_scene", &current_scene, py::arg("world"));
}

}  // namespace lara::python
