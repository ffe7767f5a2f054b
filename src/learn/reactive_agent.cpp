// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/reactive_agent.hpp"

#include "lara/learn/registry.hpp"

LARA_REGISTRATION(agent_zero) {
  register_agent(AgentEntry::of<NoParams>(
      "zero", "applies the action 0 at every decision (the do-nothing baseline; reactive)", nullptr,
      [](const NoParams&, const Scenario&, std::uint64_t) { return std::make_unique<ReactiveAgent>(ReactiveAgent::zero()); }));
}
