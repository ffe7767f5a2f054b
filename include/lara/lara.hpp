// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Umbrella header: everything public in lara.
#pragma once

#include "lara/version.hpp"

#include "lara/core/agent.hpp"
#include "lara/core/atomic_file.hpp"
#include "lara/core/check.hpp"
#include "lara/core/criterion.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/space.hpp"
#include "lara/core/task.hpp"
#include "lara/core/trajectory.hpp"

#include "lara/sim/double_integrator.hpp"
#include "lara/sim/integrator.hpp"

#include "lara/learn/lqr.hpp"
#include "lara/learn/reactive_agent.hpp"

#include "lara/experiment/config.hpp"
#include "lara/experiment/runner.hpp"
#include "lara/experiment/scenarios.hpp"
