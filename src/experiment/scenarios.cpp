// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/scenarios.hpp"

#include "lara/core/check.hpp"
#include "lara/learn/reactive_agent.hpp"

namespace lara {
namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

struct DoubleIntegratorParts {
  const DoubleIntegrator* env;
  const DoubleIntegratorTask* task;
};

std::optional<DoubleIntegratorParts> as_double_integrator(const Scenario& s) {
  const auto* env = dynamic_cast<const DoubleIntegrator*>(s.environment.get());
  const auto* task = dynamic_cast<const DoubleIntegratorTask*>(s.task.get());
  if (!env || !task) return std::nullopt;
  return DoubleIntegratorParts{env, task};
}

}  // namespace

std::vector<std::string> problem_names() { return {"double-integrator"}; }

Scenario make_problem(std::string_view name, const ProblemOptions& options) {
  if (name == "double-integrator") {
    DoubleIntegratorParams params;
    if (options.integrator) params.integrator = *options.integrator;
    if (options.substeps) params.substeps = *options.substeps;
    Scenario s;
    s.problem = std::string(name);
    s.environment = std::make_unique<DoubleIntegrator>(params);
    s.task = std::make_unique<DoubleIntegratorTask>(params);
    return s;
  }
  LARA_CHECK(false, "unknown problem '", name, "'; known problems: ", join(problem_names()));
  return {};
}

std::vector<std::string> agent_names(std::string_view problem) {
  if (problem == "double-integrator") return {"lqr", "zero"};
  return {"zero"};
}

std::unique_ptr<Agent> make_agent(std::string_view name, const Scenario& scenario) {
  if (name == "zero") return std::make_unique<ReactiveAgent>(ReactiveAgent::zero());
  if (name == "lqr") {
    auto di = as_double_integrator(scenario);
    LARA_CHECK(di.has_value(), "agent 'lqr' needs a linear problem; '", scenario.problem,
               "' is not one");
    return std::make_unique<LqrAgent>(double_integrator_lqr(*di->env, *di->task));
  }
  LARA_CHECK(false, "unknown agent '", name, "' for problem '", scenario.problem,
             "'; known agents: ", join(agent_names(scenario.problem)));
  return {};
}

FiniteHorizonLqr double_integrator_lqr(const DoubleIntegrator& env, const DoubleIntegratorTask& task) {
  const DiscreteLinearModel model = env.discrete_model();
  LqrProblem problem;
  problem.A = model.A;
  problem.B = model.B;
  problem.Q = task.state_cost();
  problem.R = task.action_cost();
  problem.horizon = task.time_limit();
  return FiniteHorizonLqr(std::move(problem));
}

std::optional<double> reference_cost(const Scenario& scenario) {
  if (auto di = as_double_integrator(scenario)) {
    return double_integrator_lqr(*di->env, *di->task).cost(di->task->params().start);
  }
  return std::nullopt;
}

}  // namespace lara
