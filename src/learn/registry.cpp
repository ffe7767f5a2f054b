// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/registry.hpp"

#include "lara/core/check.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"

namespace lara {
namespace {

Registry<AgentEntry>& agent_registry() {
  static Registry<AgentEntry> r("agent");
  return r;
}

Registry<PerceptionEntry>& perception_registry() {
  static Registry<PerceptionEntry> r("perception function");
  return r;
}

// The entry's requirement on the scenario, with the agent's name in front; "" when met.
std::string unmet(const AgentEntry& entry, const Scenario& scenario) {
  const std::string why = entry.requirement ? entry.requirement(scenario) : std::string();
  return why.empty() ? why : "agent '" + entry.name + "' " + why;
}

}  // namespace

const AgentEntry& register_agent(AgentEntry entry) {
  LARA_CHECK(entry.params.read && entry.build, "agent '", entry.name, "': an entry needs params and build");
  return agent_registry().add(std::move(entry));
}

const Registry<AgentEntry>& agents() {
  detail::ensure_builtins();
  return agent_registry();
}

const PerceptionEntry& register_perception(PerceptionEntry entry) {
  LARA_CHECK(entry.params.read && entry.build, "perception '", entry.name, "': an entry needs params and build");
  return perception_registry().add(std::move(entry));
}

const Registry<PerceptionEntry>& perceptions() {
  detail::ensure_builtins();
  return perception_registry();
}

std::shared_ptr<const AgentConfig> read_agent(std::string_view name, const Config& table) {
  auto config = std::make_shared<AgentConfig>();
  config->entry = &agents().get(name);
  if (table.has("perception")) {
    const Config perception = table.table("perception");
    config->perception = &perceptions().get(perception.required_string("kind", perceptions().names()));
    config->perception_params = config->perception->params.read(perception);
  }
  config->params = config->entry->params.read(table);
  config->where = table;
  return config;
}

std::unique_ptr<Agent> make_agent(const AgentConfig& config, const Scenario& scenario, std::uint64_t seed) {
  LARA_CHECK(config.entry, "make_agent: the agent configuration is empty");
  try {
    if (!config.perception) {
      const std::string why = unmet(*config.entry, scenario);
      LARA_CHECK(why.empty(), why);
      return config.entry->build(config.params, scenario, seed);
    }
    // The agent behind the perception is built for the plant without the sensor: it sees the
    // perception's estimate of the state.
    const std::string why = config.perception->requirement ? config.perception->requirement(scenario) : "";
    LARA_CHECK(why.empty(), "perception '", config.perception->name, "' ", why);
    const Scenario plant = scenario.without_sensor();
    const std::string inner = unmet(*config.entry, plant);
    LARA_CHECK(inner.empty(), inner);
    std::unique_ptr<Perception> psi = config.perception->build(config.perception_params, scenario, plant);
    return std::make_unique<PerceivingAgent>(std::move(psi), config.entry->build(config.params, plant, seed));
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    if (config.where) config.where->fail_table(e.what());
    throw;
  }
}

std::unique_ptr<Agent> make_agent(std::string_view name, const Scenario& scenario, const Config& params,
                                  std::uint64_t seed) {
  auto config = read_agent(name, params);
  if (params.path().empty()) params.finish();
  return make_agent(*config, scenario, seed);
}

std::vector<std::string> agent_names(const Scenario& scenario) {
  std::vector<std::string> out;
  for (const AgentEntry* entry : agents().entries()) {
    if (unmet(*entry, scenario).empty()) out.push_back(entry->name);
  }
  return out;
}

std::vector<std::string> agent_names(std::string_view problem) { return agent_names(make_problem(problem)); }

std::string needs_full_state(const Scenario& scenario) {
  if (scenario.perfect_perception()) return "";
  const Environment& env = *scenario.environment;
  return detail::concat("needs the full state: it senses a ", env.observation_space().dim(), "-entry sensation of a ",
                        env.state_space().dim(), "-entry state; add a perception function that estimates the state");
}

std::optional<double> reference_cost(const Scenario& scenario) {
  if (scenario.reference.empty()) return std::nullopt;
  const AgentEntry& entry = agents().get(scenario.reference);
  const std::any params = entry.params.read(Config());
  if (entry.optimal_cost) return entry.optimal_cost(params, scenario);
  Scenario trial = scenario.remake();
  auto agent = entry.build(params, trial, 0);
  Rng rng(0);
  return run_episode(*trial.environment, *trial.task, *agent, rng).cost();
}

}  // namespace lara
