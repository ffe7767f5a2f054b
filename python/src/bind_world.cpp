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
#include "repr.hpp"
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
      .def_readwrite("center", &Disc::center, "The centre (x, y), metres.")
      .def_readwrite("radius", &Disc::radius, "The radius, metres; > 0.")
      .def("__repr__", attrs_repr({"center", "radius"}));
  py::class_<TargetSite>(m, "TargetSite", "A target site with its prior weight of holding the rock.")
      .def(py::init([](const Eigen::Vector2d& c, double r, double p) { return TargetSite{c, r, p}; }),
           py::arg("center"), py::arg("radius") = 0.5, py::arg("prior") = 1.0)
      .def_readwrite("center", &TargetSite::center, "The centre (x, y), metres.")
      .def_readwrite("radius", &TargetSite::radius, "The radius, metres; > 0.")
      .def_readwrite("prior", &TargetSite::prior, "The unnormalised prior weight of holding the rock; >= 0.")
      .def("__repr__", attrs_repr({"center", "radius", "prior"}));
  py::class_<WorldLayout>(m, "WorldLayout", "Bounds, obstacles, sites, base, start and goal.")
      .def(py::init<>())
      .def_readwrite("lower", &WorldLayout::lower, "The lower-left corner of the walls (x, y), metres.")
      .def_readwrite("upper", &WorldLayout::upper, "The upper-right corner of the walls (x, y), metres; > lower.")
      .def_readwrite("obstacles", &WorldLayout::obstacles,
                     "The static circular obstacles, a list of Disc (a copy: assign a whole list to change them).")
      .def_readwrite("sites", &WorldLayout::sites,
                     "The target sites, a list of TargetSite (sensor regions, never obstacles; a copy, as obstacles).")
      .def_readwrite("base", &WorldLayout::base, "The base station, a Disc (a sensor region).")
      .def_readwrite("start", &WorldLayout::start, "The start of a navigation trial (x, y), metres.")
      .def_readwrite("goal", &WorldLayout::goal, "The goal of a navigation trial (x, y), metres.")
      .def("validate", &WorldLayout::validate, py::arg("free_radius") = 0.0,
           "Raise ValueError naming the first bad field: bounds, discs inside the bounds with positive radii, "
           "priors >= 0, start and goal at least `free_radius` (metres) from every wall and obstacle, no site "
           "centre inside an obstacle.")
      .def_property_readonly("obstacle_density", &WorldLayout::obstacle_density,
                             "Total obstacle area over the area of the bounds (overlaps counted twice): the clutter.")
      .def("__eq__", [](const WorldLayout& a, const WorldLayout& b) { return a == b; })
      .def("__repr__", attrs_repr({"lower", "upper", "obstacles", "sites", "start", "goal"}));
  py::class_<WorldGeneratorParams> p_world_generator_params(m, "WorldGeneratorParams");
  def_params(p_world_generator_params, "The seeded generator's parameters.");
  m.def("generate_world", &generate_world, py::arg("params"), py::arg("seed"),
        "A world from the seeded generator (same seed, same world, bit for bit).");
  m.def("world_to_json", &world_to_json, py::arg("layout"),
        "The layout as a JSON world file (doubles read back bit for bit).");
  m.def("world_from_json", &world_from_json, py::arg("text"),
        "Parse and validate a JSON world: RuntimeError for a malformed document, ValueError for invalid "
        "contents, each naming the key.");
  m.def("write_world_file", &write_world_file, py::arg("path"), py::arg("layout"),
        "Write world_to_json(layout) to `path` atomically (complete or absent).");
  m.def("read_world_file", &read_world_file, py::arg("path"),
        "Read a world file; errors as world_from_json, and RuntimeError naming the path when it cannot be read.");

  py::class_<AnalyticRayCaster>(m, "AnalyticRayCaster",
                                "Box2D-identical ray casting against circles and walls.")
      .def(py::init<const WorldLayout&>(), py::arg("layout"))
      .def("cast", &AnalyticRayCaster::cast, py::arg("origin"), py::arg("direction"),
           py::arg("max_range"),
           "Distance, metres, from `origin` along the unit vector `direction` to the first obstacle surface or "
           "wall, or max_range (> 0, metres) when nothing is hit within it (single precision, as Box2D).")
      .def("__repr__", [](py::object self) {
        const auto& caster = self.cast<const AnalyticRayCaster&>();
        return format_repr(self, {{"obstacles", std::to_string(caster.obstacle_count())}});
      });

  // --- The rover world -------------------------------------------------------------------------
  py::enum_<DriveKind>(m, "DriveKind", "How the rover reads its actions.")
      .value("HOLONOMIC", DriveKind::Holonomic, "u = (v_x, v_y), m/s")
      .value("DIFFERENTIAL_DRIVE", DriveKind::DifferentialDrive, "u = (forward speed m/s, turn rate rad/s)");
  py::enum_<RayBackend>(m, "RayBackend", "What casts the range sensor's rays.")
      .value("BOX2D", RayBackend::Box2D, "Box2D's ray cast")
      .value("ANALYTIC", RayBackend::Analytic, "AnalyticRayCaster, identical results");
  py::enum_<DetectionCurve>(m, "DetectionCurve", "The shape of the rock detector's reliability over distance.")
      .value("QUADRATIC", DetectionCurve::Quadratic, "p0 (1 - (d / horizon)^2), false reports at false_positive")
      .value("ROCKSAMPLE", DetectionCurve::RockSample, "correct with (1 + 2^(-d / d_half)) / 2");
  py::enum_<RockState>(m, "RockState", "Where the rock of the rover mission is.")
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

  py::class_<RoverObservationLayout>(m, "RoverObservationLayout",
                                     "Where each sensor lives in the rover's observation z (indices into z), and "
                                     "the ray fan's directions.")
      .def_readonly("position", &RoverObservationLayout::position,
                    "z[position:position + 2]: odometry estimate of (x, y), metres.")
      .def_readonly("heading", &RoverObservationLayout::heading, "z[heading]: estimated heading, rad.")
      .def_readonly("velocity", &RoverObservationLayout::velocity,
                    "z[velocity:velocity + 2]: odometric velocity (world frame), m/s.")
      .def_readonly("goal", &RoverObservationLayout::goal, "z[goal:goal + 2]: goal minus estimated position, metres.")
      .def_readonly("bump", &RoverObservationLayout::bump, "z[bump]: collisions begun during the last decision.")
      .def_readonly("carrying", &RoverObservationLayout::carrying,
                    "z[carrying]: 1 while the rover carries the rock, else 0.")
      .def_readonly("rays", &RoverObservationLayout::rays, "z[rays:rays + ray_count]: the ranges, metres.")
      .def_readonly("ray_count", &RoverObservationLayout::ray_count, "Number of range rays.")
      .def_readonly("detections", &RoverObservationLayout::detections,
                    "z[detections:detections + site_count]: 1 where the rock is seen at that site.")
      .def_readonly("site_count", &RoverObservationLayout::site_count, "Number of target sites.")
      .def_readonly("size", &RoverObservationLayout::size, "The observation dimension.")
      .def_readonly("ray_offsets", &RoverObservationLayout::ray_offsets,
                    "Ray i points at heading + ray_offsets[i], rad.")
      .def("__repr__", attrs_repr({"size", "ray_count", "site_count"}));
  py::class_<CollisionEvent>(m, "CollisionEvent",
                             "A collision between the rover and an obstacle or a wall, counted once per contact.")
      .def_readonly("time", &CollisionEvent::time, "Seconds since reset (at the physics step it began).")
      .def_readonly("point", &CollisionEvent::point, "The contact point (x, y), metres.")
      .def_readonly("impact_speed", &CollisionEvent::impact_speed, "The normal approach speed, m/s.")
      .def_readonly("obstacle", &CollisionEvent::obstacle, "Index into layout.obstacles, or -1 for a wall.")
      .def("__repr__", attrs_repr({"time", "point", "impact_speed", "obstacle"}));
  py::class_<RaySegment>(m, "RaySegment",
                         "A ray of the range sensor as drawn: from the rover centre to its noise-free end.")
      .def(py::init<>())
      .def_readwrite("start", &RaySegment::from, "The rover centre (x, y), metres.")
      .def_readwrite("end", &RaySegment::to, "The hit point or the end of the range (x, y), metres.")
      .def_readwrite("hit", &RaySegment::hit, "True when the ray ended on an obstacle or wall within the range.")
      .def("__repr__", attrs_repr({"start", "end", "hit"}));

  py::class_<RoverWorld, Environment>(m, "RoverWorld", "The Box2D rover world (an Environment).")
      .def(py::init<WorldLayout, const RoverWorldParams&>(), py::arg("layout"),
           py::arg("params") = RoverWorldParams{})
      .def_property_readonly("state_space", &RoverWorld::state_space,
                             "Position within the bounds, heading in [-4 pi, 4 pi], velocity within 2 max_speed, "
                             "collisions, rock_site in [-1, sites) and rock_state (the order of the state).")
      .def_property_readonly("action_space", &RoverWorld::action_space,
                             "Holonomic: (v_x, v_y) in [-max_speed, max_speed]^2, m/s; differential drive: forward "
                             "speed (m/s) and turn rate (rad/s).")
      .def_property_readonly("observation_space", &RoverWorld::observation_space,
                             "The ranges of the observation entries (see observation_layout), named.")
      .def_property_readonly("observation_layout", &RoverWorld::observation_layout, py::return_value_policy::copy,
                             "Where each sensor lives in the observation.")
      .def_property_readonly("layout", &RoverWorld::layout, py::return_value_policy::copy,
                             "The (validated) layout the world was built from (a copy; build a new object to change it)")
      .def_property_readonly("params", &RoverWorld::params, py::return_value_policy::copy,
                             "The (validated) parameters (a copy; build a new object to change it)")
      .def_property_readonly("decision_interval", &RoverWorld::decision_interval,
                             "Seconds per decision (params.physics.decision_interval).")
      .def_property_readonly("state", &RoverWorld::state,
                             "The current state: x, y (m), heading (rad), vx, vy (m/s), omega (rad/s), collisions, "
                             "rock_site, rock_state; a read-only view that follows the world.")
      .def_property_readonly("time", &RoverWorld::time, "Seconds since the last reset.")
      .def_property_readonly("collisions", &RoverWorld::collisions,
                             "The collisions since the last reset, in order (a list of CollisionEvent).")
      .def_property_readonly("odometry", &RoverWorld::odometry, "The odometry estimate (x, y, theta), metres and rad.")
      .def("start_state", &RoverWorld::start_state, py::arg("heading") = 0.0,
           py::arg("rock_site") = -1,
           "The state a trial starts from at the layout's start: at rest, heading `heading` (rad), no collisions, "
           "the rock on site `rock_site` (-1: none).")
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
      }, "The noise-free ranges of the ray fan from the current pose (ray_count entries), metres.")
      .def("cast_ray", &RoverWorld::cast_ray, py::arg("origin"), py::arg("direction"),
           py::arg("max_range") = 0.0,
           "Distance, metres, along the unit vector `direction` from `origin` to the first obstacle or wall "
           "(Box2D's ray cast; the rover and the sensor regions are ignored), capped at max_range (the "
           "sensor's when 0).")
      .def("ray_segments", &RoverWorld::ray_segments, "The rays of the current pose (RaySegment), for rendering.")
      .def("detection_probability", &RoverWorld::detection_probability, py::arg("distance"),
           "p(d): the probability of detecting the rock at `distance` (metres) from its site centre.")
      .def("__repr__", attrs_repr({"obstacles=layout.obstacles", "sites=layout.sites", "params.rover.drive", "time",
                                   "collisions"}));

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
      .def_property_readonly("time_limit", &RoverMissionTask::time_limit, "Decisions per trial.")
      .def("__repr__", attrs_repr({"site_priors", "time_limit"}));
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
  py::class_<WorldScene>(m, "WorldScene", "What world_svg draws over the layout; positions in metres, world frame.")
      .def(py::init<>())
      .def_readwrite("trajectory", &WorldScene::trajectory, "The true path, a list of (x, y), drawn as a polyline.")
      .def_readwrite("estimate", &WorldScene::estimate,
                     "An estimated path (e.g. odometry), a list of (x, y), drawn dashed.")
      .def_readwrite("rays", &WorldScene::rays, "Sensor rays, a list of RaySegment (hits end in a dot).")
      .def_readwrite("collisions", &WorldScene::collisions, "Collision points, a list of (x, y), drawn as crosses.")
      .def_readwrite("rover", &WorldScene::rover, "The rover's position (x, y), or None to draw no rover.")
      .def_readwrite("rover_radius", &WorldScene::rover_radius, "The rover's radius as drawn, metres.")
      .def_readwrite("rock_site", &WorldScene::rock_site, "The site drawn as holding the rock, -1 for none.")
      .def("__repr__", attrs_repr({"trajectory", "estimate", "rays", "collisions", "rover", "rock_site"}));
  py::class_<SvgOptions> p_svg_options(m, "SvgOptions");
  def_params(p_svg_options, "Drawing options of world_svg.");
  m.def("world_svg", &world_svg, py::arg("layout"), py::arg("scene") = WorldScene{},
        py::arg("options") = SvgOptions{}, "The layout and scene as a standalone SVG document (options validated).");
  m.def("write_world_svg", &write_world_svg, py::arg("path"), py::arg("layout"),
        py::arg("scene") = WorldScene{}, py::arg("options") = SvgOptions{},
        "Write world_svg(layout, scene, options) to `path` atomically (complete or absent).");
  m.def("current_scene", &current_scene, py::arg("world"),
        "The world's current rover, rays, collisions and rock as a WorldScene (no trajectory).");
}

}  // namespace lara::python
