// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The rover world (sim/world.hpp, sim/rover_world.hpp, sim/rover_tasks.hpp, sim/world_svg.hpp,
// sim/ray_caster.hpp) and the motor schemas (nav/motor_schemas.hpp). Not yet registered in
// module.cpp: the module calls bind_world(m) once the lead wires it.
#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "params.hpp"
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
  py::class_<WorldGeneratorParams> p_world_generator_params(m, "WorldGeneratorParams");
  def_params(p_world_generator_params, "The seeded generator's parameters.");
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

  py::class_<RoverParams> p_rover_params(m, "RoverParams");
  def_params(p_rover_params, "The rover's body and drive.");
  py::class_<PhysicsParams> p_physics_params(m, "PhysicsParams");
  def_params(p_physics_params, "The fixed physics step of the rover world.");
  py::class_<RaySensorParams> p_ray_sensor_params(m, "RaySensorParams");
  def_params(p_ray_sensor_params, "The range sensor (a fan of rays).");
  py::class_<TargetDetectorParams> p_target_detector_params(m, "TargetDetectorParams");
  def_params(p_target_detector_params, "The rock detector: a horizon and a detection probability falling with distance.");
  py::class_<OdometryParams> p_odometry_params(m, "OdometryParams");
  def_params(p_odometry_params, "The odometry: the noisy position estimate.");
  py::class_<RoverWorldParams> p_rover_world_params(m, "RoverWorldParams");
  def_params(p_rover_world_params, "Everything about the rover world except its layout.");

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
  py::class_<NavigationTaskParams> p_navigation_task_params(m, "NavigationTaskParams");
  def_params(p_navigation_task_params, "Navigation from start to goal (SPEC section 7).");
  py::class_<NavigationTask, Task> navigation(m, "NavigationTask", "From the world's start to its goal (SPEC section 7).");
  navigation.def(py::init<const RoverWorld&, const NavigationTaskParams&>(), py::arg("world"),
                 py::arg("params") = NavigationTaskParams{}, py::keep_alive<1, 2>())
      .def_property_readonly("time_limit", &NavigationTask::time_limit, "Decisions per trial.");
  def_task_calls<NavigationTask>(navigation, RoverStateIndex::size, 2);
  py::class_<RoverMissionTaskParams> p_rover_mission_task_params(m, "RoverMissionTaskParams");
  def_params(p_rover_mission_task_params, "The Mars-rover mission: find the rock, bring it to the base (SPEC section 9).");
  py::class_<RoverMissionTask, Task> mission(m, "RoverMissionTask",
                                             "Find the rock at a target site and bring it to the base (SPEC section 9).");
  mission.def(py::init<const RoverWorld&, const RoverMissionTaskParams&>(), py::arg("world"),
              py::arg("params") = RoverMissionTaskParams{}, py::keep_alive<1, 2>())
      .def_property_readonly("site_priors", &RoverMissionTask::site_priors, "The normalised prior over the sites.")
      .def_property_readonly("time_limit", &RoverMissionTask::time_limit, "Decisions per trial.");
  def_task_calls<RoverMissionTask>(mission, RoverStateIndex::size, 2);

  // --- Motor schemas ----------------------------------------------------------------------------
  py::class_<MotorSchemaParams> p_motor_schema_params(m, "MotorSchemaParams");
  def_params(p_motor_schema_params, "The motor-schema parameters (the output vector that SINS adapts).");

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
  py::class_<SvgOptions> p_svg_options(m, "SvgOptions");
  def_params(p_svg_options, "Drawing options of world_svg.");
  m.def("world_svg", &world_svg, py::arg("layout"), py::arg("scene") = WorldScene{},
        py::arg("options") = SvgOptions{});
  m.def("write_world_svg", &write_world_svg, py::arg("path"), py::arg("layout"),
        py::arg("scene") = WorldScene{}, py::arg("options") = SvgOptions{});
  m.def("current_scene", &current_scene, py::arg("world"));
}

}  // namespace lara::python
