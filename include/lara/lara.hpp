// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Umbrella header: everything public in lara (tests/core/test_umbrella.cpp checks that every
/// header under include/lara/ is reachable from here).
#pragma once

#include "lara/version.hpp"

#include "lara/core/access_lock.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/atomic_file.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"
#include "lara/core/config.hpp"
#include "lara/core/criterion.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/params.hpp"
#include "lara/core/registry.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/scenario.hpp"
#include "lara/core/sensor.hpp"
#include "lara/core/space.hpp"
#include "lara/core/stepper.hpp"
#include "lara/core/task.hpp"
#include "lara/core/trajectory.hpp"

#include "lara/memory/case_memory.hpp"
#include "lara/memory/case_memory-inl.hpp"

#include "lara/approx/approximator.hpp"
#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/input_map.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/approx/registry.hpp"
#include "lara/approx/skewing.hpp"
#include "lara/approx/tile_coder.hpp"

#include "lara/sim/double_integrator.hpp"
#include "lara/sim/unknown_gain.hpp"
#include "lara/sim/unknown_mass.hpp"
#include "lara/sim/integrator.hpp"
#include "lara/sim/pendulum.hpp"
#include "lara/sim/ray_caster.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/rover_world.hpp"
#include "lara/sim/world.hpp"
#include "lara/sim/world_svg.hpp"

#include "lara/nav/adaptive_schemas.hpp"
#include "lara/nav/case_perception.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/nav/navigation_signals.hpp"
#include "lara/nav/sins.hpp"

#include "lara/belief/belief.hpp"
#include "lara/belief/belief_dp.hpp"
#include "lara/belief/belief_lqr.hpp"
#include "lara/belief/dual_agent.hpp"
#include "lara/belief/gain_dual.hpp"

#include "lara/learn/dynamic_programming.hpp"
#include "lara/learn/grid.hpp"
#include "lara/learn/lookahead.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/learn/one_step_search.hpp"
#include "lara/learn/perception.hpp"
#include "lara/learn/reactive_agent.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/sarsa.hpp"
#include "lara/learn/traces.hpp"

#include "lara/experiment/experiment.hpp"
#include "lara/experiment/results.hpp"
#include "lara/experiment/runner.hpp"
#include "lara/experiment/statistics.hpp"
