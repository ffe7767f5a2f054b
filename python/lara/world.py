# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The Box2D rover world: layouts, the seeded generator, JSON world files, the simulator, the
navigation and mission tasks, the motor-schema baseline and SVG rendering (see docs/world.md)."""

from lara._core import (
    AnalyticRayCaster,
    DetectionCurve,
    Disc,
    DriveKind,
    MotorSchemaParams,
    NavigationTask,
    NavigationTaskParams,
    OdometryParams,
    PhysicsParams,
    RayBackend,
    RaySensorParams,
    RoverMissionTask,
    RoverMissionTaskParams,
    RoverParams,
    RoverWorld,
    RoverWorldParams,
    SvgOptions,
    TargetDetectorParams,
    TargetSite,
    WorldGeneratorParams,
    WorldLayout,
    current_scene,
    generate_world,
    read_world_file,
    run_navigation_trial,
    world_from_json,
    world_svg,
    world_to_json,
    write_world_file,
    write_world_svg,
)

__all__ = [
    "AnalyticRayCaster", "DetectionCurve", "Disc", "DriveKind", "MotorSchemaParams", "NavigationTask", "NavigationTaskParams",
    "OdometryParams", "PhysicsParams", "RayBackend", "RaySensorParams", "RoverMissionTask",
    "RoverMissionTaskParams", "RoverParams", "RoverWorld", "RoverWorldParams", "SvgOptions",
    "TargetDetectorParams", "TargetSite",
    "WorldGeneratorParams", "WorldLayout", "current_scene", "generate_world", "read_world_file",
    "run_navigation_trial", "world_from_json", "world_svg", "world_to_json", "write_world_file",
    "write_world_svg",
]
