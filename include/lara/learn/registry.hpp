// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The agent and perception registries (core/registry.hpp explains registration). An agent
/// entry has a name, one line of description, its parameters (the keys of an [agent] table),
/// the requirement it puts on a scenario ("needs a linear model"; the agents that apply to a
/// problem are those whose requirement its instance meets, so no list of agents per problem is
/// kept anywhere), a builder and, when it is a problem's exact reference, its optimal cost. A
/// perception entry (the `perception = { kind = ... }` key of any [agent] table) builds a
/// perception function Psi that the agent then acts behind (PerceivingAgent).
#pragma once

#include <any>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lara/core/agent.hpp"
#include "lara/core/config.hpp"
#include "lara/core/registry.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/perception.hpp"

namespace lara {

/// A registered agent.
struct AgentEntry {
  std::string name;         ///< "sarsa"
  std::string description;  ///< one line
  ParamSchema params;       ///< the keys of its [agent] table (besides name and perception)
  /// Why the agent cannot act in a scenario ("" when it can), e.g. "needs a linear model".
  std::function<std::string(const Scenario&)> requirement;
  /// Builds the agent for a scenario it can act in; `seed` seeds its own random streams.
  std::function<std::unique_ptr<Agent>(const std::any& params, const Scenario&, std::uint64_t seed)> build;
  /// Optional: the exact optimal cost of a trial of the scenario (when the agent is its
  /// reference); without it the reference cost is the cost of one trial of the agent.
  std::function<double(const std::any& params, const Scenario&)> optimal_cost;

  /// An entry whose parameters are the struct P (with ParamTraits<P>).
  template <class P>
  static AgentEntry of(std::string name, std::string description, std::function<std::string(const Scenario&)> requirement,
                       std::function<std::unique_ptr<Agent>(const P&, const Scenario&, std::uint64_t)> build) {
    AgentEntry e;
    e.name = std::move(name);
    e.description = std::move(description);
    e.params = ParamSchema::of<P>();
    e.requirement = std::move(requirement);
    e.build = [build = std::move(build)](const std::any& p, const Scenario& s, std::uint64_t seed) {
      return build(std::any_cast<const P&>(p), s, seed);
    };
    return e;
  }
};

/// A registered perception function.
struct PerceptionEntry {
  std::string name;         ///< "observer"
  std::string description;  ///< one line
  ParamSchema params;       ///< the keys of a `perception` table (besides kind)
  /// Why it cannot estimate in a scenario (the sensed one) ("" when it can).
  std::function<std::string(const Scenario& sensed)> requirement;
  /// Builds Psi for the sensed scenario; `plant` is the same problem without its sensor.
  std::function<std::unique_ptr<Perception>(const std::any& params, const Scenario& sensed, const Scenario& plant)>
      build;

  template <class P>
  static PerceptionEntry of(std::string name, std::string description,
                            std::function<std::string(const Scenario&)> requirement,
                            std::function<std::unique_ptr<Perception>(const P&, const Scenario&, const Scenario&)> build) {
    PerceptionEntry e;
    e.name = std::move(name);
    e.description = std::move(description);
    e.params = ParamSchema::of<P>();
    e.requirement = std::move(requirement);
    e.build = [build = std::move(build)](const std::any& p, const Scenario& sensed, const Scenario& plant) {
      return build(std::any_cast<const P&>(p), sensed, plant);
    };
    return e;
  }
};

/// Adds an agent (std::invalid_argument for a name taken).
const AgentEntry& register_agent(AgentEntry entry);
/// The agent registry, built-ins included.
const Registry<AgentEntry>& agents();
/// Adds a perception function (std::invalid_argument for a name taken).
const PerceptionEntry& register_perception(PerceptionEntry entry);
/// The perception registry, built-ins included.
const Registry<PerceptionEntry>& perceptions();

/// The validated configuration of an agent: its entry and typed parameters, and the
/// perception function it acts behind (if any). Immutable; share it between threads.
struct AgentConfig {
  const AgentEntry* entry = nullptr;
  std::any params;
  const PerceptionEntry* perception = nullptr;  ///< nullptr: the agent acts on the sensation
  std::any perception_params;
  std::optional<Config> where;  ///< the table it was read from (messages only)
};

/// Reads agent `name`'s parameters and its optional `perception` table from `table` (a `name`
/// key there is the caller's to read). ConfigError with file and line; an unknown name lists
/// the known ones.
std::shared_ptr<const AgentConfig> read_agent(std::string_view name, const Config& table);
/// Builds the agent of `config` for `scenario` (thread-safe). An agent that cannot act there
/// (its requirement) throws std::invalid_argument saying why; with a perception function the
/// agent is built for the problem without its sensor and acts on Psi's estimate.
std::unique_ptr<Agent> make_agent(const AgentConfig& config, const Scenario& scenario, std::uint64_t seed);
/// read_agent + make_agent. When `params` is a whole document, a key no parameter reads is an
/// error (Config::finish).
std::unique_ptr<Agent> make_agent(std::string_view name, const Scenario& scenario, const Config& params = Config(),
                                  std::uint64_t seed = 0);

/// The agents that can act in a scenario, sorted.
std::vector<std::string> agent_names(const Scenario& scenario);
/// The agents that can act in the default instance of a problem.
std::vector<std::string> agent_names(std::string_view problem);

/// The requirement of agents that read the sensation as the state: "" when the scenario's
/// perception is perfect, else why not ("needs the full state: it senses a 1-entry sensation of
/// a 2-entry state; add a perception function that estimates the state").
std::string needs_full_state(const Scenario& scenario);

/// The optimal cost of a trial of the scenario, when the problem names an exact reference for
/// it (Scenario::reference): that agent's optimal_cost, or the cost of one trial of it with
/// its default parameters (stream 0 of seed 0). None otherwise.
std::optional<double> reference_cost(const Scenario& scenario);

}  // namespace lara
