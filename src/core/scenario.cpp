// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/scenario.hpp"

#include "lara/core/check.hpp"
#include "lara/core/sensor.hpp"

namespace lara {
namespace {

Registry<ProblemEntry>& registry() {
  static Registry<ProblemEntry> r("problem");
  return r;
}

}  // namespace

const ProblemEntry& register_problem(ProblemEntry entry) {
  LARA_CHECK(entry.params.read && entry.build, "problem '", entry.name, "': an entry needs params and build");
  LARA_CHECK(entry.metric_names.empty() || entry.metrics, "problem '", entry.name,
             "': metric names need a metrics function");
  return registry().add(std::move(entry));
}

const Registry<ProblemEntry>& problems() {
  detail::ensure_builtins();
  return registry();
}

std::vector<std::string> problem_names() {
  std::vector<std::string> out;
  for (const ProblemEntry* e : problems().entries()) {
    if (!e->family) out.push_back(e->name);
  }
  return out;
}

std::vector<std::string> preset_names(std::string_view problem) { return problems().get(problem).params.presets; }

std::string ProblemConfig::name() const {
  if (!entry) return variant;
  return variant.empty() ? entry->name : entry->name + ":" + variant;
}

namespace {

// The entry a problem name refers to, and the variant of a family ("" otherwise).
std::pair<const ProblemEntry*, std::string> find_problem(std::string_view name) {
  const std::size_t colon = name.find(':');
  if (colon == std::string_view::npos) {
    const ProblemEntry& entry = problems().get(name);
    if (entry.family) {
      throw std::invalid_argument("problem '" + entry.name + "' is a family: name one of its members, '" + entry.name +
                                  ":<id>'");
    }
    return {&entry, ""};
  }
  const std::string family(name.substr(0, colon));
  const std::string variant(name.substr(colon + 1));
  const ProblemEntry* entry = problems().find(family);
  if (!entry && family == "gymnasium") {
    throw std::invalid_argument("problem '" + quote_for_message(name) + "' is a Gymnasium environment, which runs through "
                                "lara's Python module: run the file with lara.run_experiment or `python -m lara run` "
                                "(pip install 'lara[gym]'); the lara command hands it to Python when it can import lara");
  }
  if (!entry || !entry->family) {
    throw std::invalid_argument("unknown problem '" + quote_for_message(name) + "': '" + quote_for_message(family) +
                                "' is not a registered family of problems");
  }
  if (variant.empty()) throw std::invalid_argument("problem '" + quote_for_message(name) + "' names no member after ':'");
  return {entry, variant};
}

}  // namespace

std::shared_ptr<const ProblemConfig> read_problem(std::string_view name, const Config& table) {
  const auto [found, variant] = find_problem(name);
  const ProblemEntry& entry = *found;
  auto config = std::make_shared<ProblemConfig>();
  config->entry = &entry;
  config->variant = variant;
  config->params = entry.params.read(table);
  read_params(table.table("sensor"), config->sensor);
  if (config->sensor.keep.empty() && !config->sensor.noise.empty()) {
    table.table("sensor").fail("noise", "needs the entries it applies to: give sensor.keep");
  }
  config->canonical = config->name() + " " + entry.params.format(config->params) + " " + format_params(config->sensor);
  config->where = table;
  return config;
}

Scenario make_problem(std::shared_ptr<const ProblemConfig> config, std::uint64_t seed) {
  LARA_CHECK(config && config->entry, "make_problem: the problem configuration is empty");
  Scenario s;
  s.problem = config->name();
  s.config = config;
  s.seed = seed;
  try {
    config->entry->build(config->params, seed, s);
    LARA_CHECK(s.environment && s.task, "problem '", s.problem, "' built no environment or task");
    if (s.observation_low.size() == 0) {
      s.observation_low = s.environment->observation_space().low();
      s.observation_high = s.environment->observation_space().high();
    }
    const SensorParams& sensor = config->sensor;
    if (!sensor.keep.empty()) {
      Eigen::VectorXd low(static_cast<Eigen::Index>(sensor.keep.size()));
      Eigen::VectorXd high(low.size());
      for (std::size_t i = 0; i < sensor.keep.size(); ++i) {
        const int k = sensor.keep[i];
        const bool inside = k >= 0 && k < s.observation_low.size();
        const bool noisy = i < sensor.noise.size() && sensor.noise[i] > 0;
        low(static_cast<Eigen::Index>(i)) = inside && !noisy ? s.observation_low(k) : -INFINITY;
        high(static_cast<Eigen::Index>(i)) = inside && !noisy ? s.observation_high(k) : INFINITY;
      }
      s.environment = std::make_unique<PartialSensor>(std::move(s.environment), sensor.keep, sensor.noise);
      s.observation_low = low;
      s.observation_high = high;
    }
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    if (config->where) config->where->fail_table(e.what());
    throw;
  }
  return s;
}

Scenario make_problem(std::string_view name, const Config& params, std::uint64_t seed) {
  auto config = read_problem(name, params);
  if (params.path().empty()) params.finish();
  return make_problem(std::move(config), seed);
}

bool Scenario::perfect_perception() const {
  const bool sensed = config && !config->sensor.keep.empty();
  return !sensed && environment && environment->observation_space() == environment->state_space();
}

Scenario Scenario::remake() const {
  LARA_CHECK(config, "Scenario::remake: the scenario has no configuration");
  return make_problem(config, seed);
}

Scenario Scenario::without_sensor() const {
  LARA_CHECK(config, "Scenario::without_sensor: the scenario has no configuration");
  auto plain = std::make_shared<ProblemConfig>(*config);
  plain->sensor = SensorParams{};
  plain->canonical = plain->name() + " " + plain->entry->params.format(plain->params) + " " +
                     format_params(plain->sensor);
  return make_problem(std::move(plain), seed);
}

}  // namespace lara
