// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/experiment/scenarios.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>

#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/core/check.hpp"
#include "lara/learn/lookahead.hpp"
#include "lara/learn/perception.hpp"
#include "lara/sim/sensor.hpp"
#include "lara/learn/reactive_agent.hpp"
#include "lara/learn/sarsa.hpp"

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
  const Environment* plant = s.environment.get();
  if (const auto* sensor = dynamic_cast<const PartialSensor*>(plant)) plant = &sensor->inner();
  const auto* env = dynamic_cast<const DoubleIntegrator*>(plant);
  const auto* task = dynamic_cast<const DoubleIntegratorTask*>(s.task.get());
  if (!env || !task) return std::nullopt;
  return DoubleIntegratorParts{env, task};
}

ValueGreedyParams greedy_params(const PendulumReferenceParams& p) {
  ValueGreedyParams g;
  g.refine_iterations = p.refine_iterations;
  return g;
}

// The greedy agent on a shared reference solution, with its own scratch model (a KnownModel
// drives a simulator, so every agent needs its own).
class ReferenceGreedyAgent final : public Agent {
 public:
  ReferenceGreedyAgent(std::shared_ptr<const PendulumReference> ref, const Scenario& scenario)
      : ref_(std::move(ref)),
        scratch_(make_problem(scenario.problem, scenario.options)),
        model_(*scratch_.environment, *scratch_.task),
        greedy_(model_, *ref_->solution, greedy_params(ref_->params)) {}
  void start(const ConstVectorRef& z, VectorRef u) override { greedy_.start(z, u); }
  void step(double r, const ConstVectorRef& z, VectorRef u) override { greedy_.step(r, z, u); }
  void end(double r, const ConstVectorRef& z, Outcome o) override { greedy_.end(r, z, o); }
  std::string name() const override { return "value-iteration"; }
  double value(const ConstVectorRef& z) const { return ref_->solution->value(z, 0); }

 private:
  std::shared_ptr<const PendulumReference> ref_;
  Scenario scratch_;
  KnownModel model_;
  ValueGreedyAgent greedy_;
};

}  // namespace

std::vector<std::string> problem_names() { return {"double-integrator", "pendulum"}; }

std::vector<std::string> preset_names(std::string_view problem) {
  if (problem == "pendulum") return PendulumParams::preset_names();
  return {};
}

namespace {

// Puts the options' sensor, if any, between the plant and the agent.
Scenario with_sensor(Scenario s) {
  if (!s.options.sensor_keep.empty() || !s.options.sensor_noise.empty()) {
    s.environment = std::make_unique<PartialSensor>(std::move(s.environment), s.options.sensor_keep,
                                                    s.options.sensor_noise);
  }
  return s;
}

}  // namespace

Scenario make_problem(std::string_view name, const ProblemOptions& options) {
  LARA_CHECK(!options.preset || !preset_names(name).empty(), "problem '", name, "' has no presets (got preset '",
             options.preset.value_or(""), "')");
  if (name == "pendulum") {
    PendulumParams params = PendulumParams::preset(options.preset.value_or("swingup"));
    if (options.integrator) params.integrator = *options.integrator;
    if (options.substeps) params.substeps = *options.substeps;
    Scenario s;
    s.problem = std::string(name);
    s.options = options;
    s.environment = std::make_unique<Pendulum>(params);
    s.task = std::make_unique<PendulumTask>(params);
    return with_sensor(std::move(s));
  }
  if (name == "double-integrator") {
    DoubleIntegratorParams params;
    if (options.integrator) params.integrator = *options.integrator;
    if (options.substeps) params.substeps = *options.substeps;
    Scenario s;
    s.problem = std::string(name);
    s.options = options;
    s.environment = std::make_unique<DoubleIntegrator>(params);
    s.task = std::make_unique<DoubleIntegratorTask>(params);
    return with_sensor(std::move(s));
  }
  LARA_CHECK(false, "unknown problem '", name, "'; known problems: ", join(problem_names()));
  return {};
}

std::vector<std::string> agent_names(std::string_view problem) {
  if (problem == "double-integrator") return {"lookahead", "lqr", "sarsa", "zero"};
  return {"lookahead", "sarsa", "value-iteration", "zero"};
}

std::unique_ptr<Agent> make_agent(std::string_view name, const Scenario& scenario) {
  return make_agent(name, scenario, Config(), 0);
}

namespace {

std::vector<int> to_ints(const std::vector<std::int64_t>& v) { return {v.begin(), v.end()}; }

// One number per dimension: a single value is repeated, an array must have `n` entries.
std::vector<double> per_dimension(const Config& t, const std::string& key, const std::vector<double>& fallback,
                                  double lo, double hi, Eigen::Index n) {
  std::vector<double> v;
  if (t.has(key) && !t.is_array(key)) {
    v.assign(static_cast<std::size_t>(n), t.number(key, 0.0, lo, hi));
  } else {
    v = t.numbers(key, fallback, lo, hi);
    if (static_cast<Eigen::Index>(v.size()) != n) {
      t.fail(key, "must have " + std::to_string(n) + " entries (one per input), got " + std::to_string(v.size()));
    }
  }
  return v;
}

Skewing make_skewing(const Config& t, const BoxSpace& bounds) {
  const std::string kind = t.string("kind", "identity", {"identity", "power", "sigmoid"});
  const Eigen::Index n = bounds.dim();
  // Centres are given in the input's units (e.g. the goal state) and mapped into the unit box.
  std::vector<double> mid(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) mid[static_cast<std::size_t>(i)] = 0.5 * (bounds.low()(i) + bounds.high()(i));
  const std::vector<double> centre = per_dimension(t, "centre", mid, -1e300, 1e300, n);
  const std::vector<double> strength =
      per_dimension(t, "strength", std::vector<double>(static_cast<std::size_t>(n), 2.0), 0.0, 1000.0, n);
  if (kind == "identity") return Skewing();
  std::vector<SkewMap> maps;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double c = bounds.width()(i) > 0 ? (centre[static_cast<std::size_t>(i)] - bounds.low()(i)) / bounds.width()(i) : 0.5;
    if (c < 0.0 || c > 1.0) t.fail("centre", "entry " + std::to_string(i) + " lies outside the input bounds");
    SkewParams p;
    p.kind = kind == "power" ? SkewKind::power : SkewKind::sigmoid;
    p.centre = c;
    p.strength = strength[static_cast<std::size_t>(i)];
    try {
      maps.emplace_back(p);
    } catch (const std::invalid_argument& e) {
      t.fail("strength", std::string("entry ") + std::to_string(i) + ": " + e.what());
    }
  }
  return Skewing(std::move(maps));
}

// An [agent.search] table; `exploration` is the agent's default rule.
ActionSearchParams read_search(const Config& t, ExplorationKind exploration) {
  ActionSearchParams p;
  p.candidates = parse_candidate_kind(t.string("candidates", "grid", {"grid", "random"}));
  p.count = static_cast<int>(t.integer("count", p.count, 1, 100000));
  p.refine_iterations = static_cast<int>(t.integer("refine_iterations", 0, 0, 64));
  p.exploration = parse_exploration_kind(
      t.string("exploration", to_string(exploration), {"greedy", "epsilon-greedy", "boltzmann"}));
  p.epsilon = t.number("epsilon", p.epsilon, 0.0, 1.0);
  p.temperature = t.number("temperature", p.temperature, 1e-12, 1e12);
  return p;
}

}  // namespace

std::unique_ptr<Approximator> make_approximator(const Config& t, const BoxSpace& bounds) {
  const std::string kind = t.string("kind", "cmac", {"cmac", "lookup-table", "instance-based", "case-based"});
  const Skewing skewing = make_skewing(t.table("skewing"), bounds);
  try {
    if (kind == "instance-based") {
      InstanceBasedParams p;
      p.k = static_cast<std::size_t>(t.integer("k", 8, 1, 64));
      p.sigma = t.number("sigma", p.sigma, 1e-9, 10.0);
      p.rho = t.number("rho", p.rho, 0.0, 10.0);
      p.max_cases = static_cast<std::size_t>(t.integer("max_cases", 100000, 1, (1LL << 31) - 1));
      p.initial_value = t.number("initial_value", 0.0, -1e12, 1e12);
      return std::make_unique<InstanceBased>(bounds, p, skewing);
    }
    if (kind == "case-based") {
      CaseBasedParams p;
      p.cases = static_cast<std::size_t>(t.integer("cases", 1000, 1, 1LL << 26));
      p.k = static_cast<std::size_t>(t.integer("k", 8, 1, 64));
      p.sigma = t.number("sigma", p.sigma, 1e-9, 10.0);
      p.eta = t.number("eta", p.eta, 0.0, 1.0);
      p.learn_gradient = t.boolean("learn_gradient", true);
      p.placement = t.string("placement", "random", {"random", "grid"}) == "grid" ? CasePlacement::grid
                                                                                    : CasePlacement::random;
      p.seed = static_cast<std::uint64_t>(t.integer("seed", 1, 0, INT64_MAX));
      p.initial_value = t.number("initial_value", 0.0, -1e12, 1e12);
      return std::make_unique<CaseBased>(bounds, p, skewing);
    }
    if (kind == "lookup-table") {
      LookupTableParams p;
      p.resolution = to_ints(t.integers("resolution", {10}, 1, 100000));
      p.initial_value = t.number("initial_value", 0.0, -1e12, 1e12);
      return std::make_unique<LookupTable>(bounds, p, skewing);
    }
    TileCoderParams p;
    p.tilings = static_cast<int>(t.integer("tilings", 8, 1, 1024));
    p.resolution = to_ints(t.integers("resolution", {10}, 1, 100000));
    p.offsets = t.string("offsets", "asymmetric", {"asymmetric", "uniform"}) == "uniform" ? TileOffsets::uniform
                                                                                          : TileOffsets::asymmetric;
    p.storage = t.string("storage", "dense", {"dense", "hashed"}) == "hashed" ? TileStorage::hashed : TileStorage::dense;
    p.hash_size = static_cast<std::uint32_t>(t.integer("hash_size", 65536, 1, 4294967295LL));
    p.initial_value = t.number("initial_value", 0.0, -1e12, 1e12);
    return std::make_unique<Cmac>(bounds, p, skewing);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    // A combination the approximator rejects (e.g. a resolution of the wrong length).
    t.fail("kind", std::string("(") + kind + "): " + e.what());
  }
}

namespace {

// The agent acting on the scenario's sensation (no perception function).
std::unique_ptr<Agent> make_direct_agent(std::string_view name, const Scenario& scenario, const Config& params,
                                         std::uint64_t seed) {
  const bool full_state =
      scenario.environment->observation_space().dim() == scenario.environment->state_space().dim();
  if (name != "sarsa" && name != "zero") {
    // Planning and optimal agents read the sensation as the state.
    LARA_CHECK(full_state, "agent '", name, "' needs the full state; the sensor keeps ",
               scenario.environment->observation_space().dim(), " of ", scenario.environment->state_space().dim(),
               " entries: add an [agent.perception] that estimates it");
  }
  if (name == "sarsa") {
    const Environment& env = *scenario.environment;
    SarsaParams p;
    p.alpha = params.number("alpha", p.alpha, 0.0, 1.0);
    p.gamma = params.number("gamma", p.gamma, 0.0, 1.0);
    p.lambda = params.number("lambda", p.lambda, 0.0, 1.0);
    p.traces = parse_trace_kind(params.string("traces", "replacing", {"replacing", "accumulating"}));
    p.trace_cutoff = params.number("trace_cutoff", p.trace_cutoff, 0.0, 0.999);
    p.search = read_search(params.table("search"), ExplorationKind::EpsilonGreedy);
    const BoxSpace joint = product(env.observation_space(), env.action_space());
    auto q = make_approximator(params.table("approximator"), joint);
    try {
      return std::make_unique<SarsaAgent>(std::move(q), env.observation_space(), env.action_space(), p, seed);
    } catch (const std::invalid_argument& e) {
      params.fail("name", std::string("(sarsa): ") + e.what());
    }
  }
  if (name == "lookahead") {
    const Environment& env = *scenario.environment;
    LookaheadParams p;
    p.alpha = params.number("alpha", p.alpha, 0.0, 1.0);
    p.gamma = params.number("gamma", p.gamma, 0.0, 1.0);
    p.horizon = static_cast<int>(params.integer("horizon", p.horizon, 1, 1000));
    p.search = read_search(params.table("search"), ExplorationKind::Greedy);
    const Config model = params.table("model");
    std::unique_ptr<TransitionModel> m;
    if (model.string("kind", "known", {"known", "learned"}) == "known") {
      // The model steps a scratch copy of the problem, never the trial's own environment.
      auto scratch = std::make_shared<Scenario>(make_problem(scenario.problem, scenario.options));
      struct Owning final : TransitionModel {
        explicit Owning(std::shared_ptr<Scenario> s) : scratch(std::move(s)), known(*scratch->environment, *scratch->task) {}
        bool predict(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef xn, ModelOutcome& o) override {
          return known.predict(x, u, xn, o);
        }
        std::shared_ptr<Scenario> scratch;
        KnownTransitionModel known;
      };
      m = std::make_unique<Owning>(std::move(scratch));
    } else {
      LearnedModelParams mp;
      mp.k = static_cast<int>(model.integer("k", mp.k, 1, 64));
      mp.sigma = model.number("sigma", mp.sigma, 1e-9, 10.0);
      mp.rho = model.number("rho", mp.rho, 0.0, 10.0);
      mp.reach = model.number("reach", mp.reach, 1e-9, 10.0);
      mp.max_cases = static_cast<std::size_t>(model.integer("max_cases", 100000, 1, 1LL << 31));
      m = std::make_unique<LearnedTransitionModel>(env.state_space(), env.action_space(), mp);
    }
    auto v = make_approximator(params.table("approximator"), env.observation_space());
    try {
      return std::make_unique<LookaheadAgent>(std::move(v), std::move(m), env.observation_space(), env.action_space(),
                                              p, seed);
    } catch (const std::invalid_argument& e) {
      params.fail("name", std::string("(lookahead): ") + e.what());
    }
  }
  if (name == "value-iteration") {
    LARA_CHECK(scenario.problem == "pendulum", "agent 'value-iteration' is built for the pendulum; '",
               scenario.problem, "' is not it");
    PendulumReferenceParams p;
    p.theta_nodes = static_cast<int>(params.integer("theta_nodes", p.theta_nodes, 2, 100000));
    p.speed_nodes = static_cast<int>(params.integer("speed_nodes", p.speed_nodes, 2, 100000));
    p.actions = static_cast<int>(params.integer("actions", p.actions, 2, 10000));
    p.refine_iterations = static_cast<int>(params.integer("refine_iterations", p.refine_iterations, 0, 64));
    return std::make_unique<ReferenceGreedyAgent>(pendulum_reference(scenario.options, p), scenario);
  }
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

// [agent.perception] kind = "observer": a LinearObserver of the linear plant behind the sensor,
// with the gain L given row by row (state dimension x kept entries).
std::unique_ptr<Perception> make_perception(const Config& perception, const Scenario& scenario,
                                            const Scenario& plain) {
  perception.string("kind", "observer", {"observer"});
  const auto di = as_double_integrator(plain);
  if (!di) perception.fail("kind", "observer: needs a linear problem; '" + scenario.problem + "' is not one");
  const DiscreteLinearModel m = di->env->discrete_model();
  const Eigen::Index n = m.A.rows();
  std::vector<int> keep = scenario.options.sensor_keep;
  if (keep.empty()) {
    for (Eigen::Index i = 0; i < n; ++i) keep.push_back(static_cast<int>(i));
  }
  const auto p = static_cast<Eigen::Index>(keep.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(p, n);
  for (Eigen::Index r = 0; r < p; ++r) C(r, keep[static_cast<std::size_t>(r)]) = 1.0;
  const std::vector<double> gain = perception.numbers("gain", {}, -1e6, 1e6);
  if (static_cast<Eigen::Index>(gain.size()) != n * p) {
    perception.fail("gain", "must have " + std::to_string(n * p) + " entries (" + std::to_string(n) + " states x " +
                                std::to_string(p) + " sensed), row by row; got " + std::to_string(gain.size()));
  }
  Eigen::MatrixXd L(n, p);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < p; ++j) L(i, j) = gain[static_cast<std::size_t>(i * p + j)];
  }
  try {
    return std::make_unique<LinearObserver>(m.A, m.B, C, L, di->env->state_space());
  } catch (const std::invalid_argument& e) {
    perception.fail("gain", e.what());
  }
}

}  // namespace

std::unique_ptr<Agent> make_agent(std::string_view name, const Scenario& scenario, const Config& params,
                                  std::uint64_t seed) {
  if (!params.has("perception")) return make_direct_agent(name, scenario, params, seed);
  // The agent behind the perception is built for the plant without the sensor: it sees the
  // perception's estimate of the state.
  ProblemOptions options = scenario.options;
  options.sensor_keep.clear();
  options.sensor_noise.clear();
  const Scenario plain = make_problem(scenario.problem, options);
  std::unique_ptr<Perception> perception = make_perception(params.table("perception"), scenario, plain);
  return std::make_unique<PerceivingAgent>(std::move(perception), make_direct_agent(name, plain, params, seed));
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

void PendulumReferenceParams::validate() const {
  LARA_CHECK(theta_nodes >= 2, "pendulum_reference.theta_nodes must be at least 2, got ", theta_nodes);
  LARA_CHECK(speed_nodes >= 2, "pendulum_reference.speed_nodes must be at least 2, got ", speed_nodes);
  LARA_CHECK(actions >= 2, "pendulum_reference.actions must be at least 2, got ", actions);
  LARA_CHECK(refine_iterations >= 0, "pendulum_reference.refine_iterations must be >= 0, got ", refine_iterations);
}

std::shared_ptr<const PendulumReference> pendulum_reference(const ProblemOptions& options,
                                                            const PendulumReferenceParams& params) {
  params.validate();
  const std::string preset = options.preset.value_or("swingup");
  LARA_CHECK(preset == "swingup", "pendulum_reference: preset must be 'swingup' (fixed start, cost criterion), got '",
             preset, "'");
  using Key = std::tuple<int, int, int, int, int, int>;
  const Key key{options.integrator ? static_cast<int>(*options.integrator) : -1, options.substeps.value_or(-1),
                params.theta_nodes, params.speed_nodes, params.actions, params.refine_iterations};
  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const PendulumReference>> cache;
  // One solve at a time: concurrent callers of the same grid wait for it instead of repeating it.
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(key); it != cache.end()) return it->second;

  const auto t0 = std::chrono::steady_clock::now();
  Scenario model_problem = make_problem("pendulum", options);
  KnownModel model(*model_problem.environment, *model_problem.task);
  auto ref = std::make_shared<PendulumReference>();
  ref->params = params;
  {
    const TransitionTable table(model, RegularGrid(model.state_space(), {params.theta_nodes, params.speed_nodes}),
                                RegularGrid(model.action_space(), params.actions));
    FiniteHorizonParams fh;
    fh.horizon = model_problem.task->time_limit();
    fh.gamma = 1.0;
    ref->solution = std::make_shared<const DpSolution>(finite_horizon_value_iteration(table, fh));
  }
  ref->solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Scenario trial_problem = make_problem("pendulum", options);
  ref->cost = evaluate_greedy_policy(*trial_problem.environment, *trial_problem.task, model, *ref->solution,
                                     greedy_params(params))
                  .cost();
  cache.emplace(key, ref);
  return ref;
}

std::optional<double> reference_cost(const Scenario& scenario) {
  if (auto di = as_double_integrator(scenario)) {
    return double_integrator_lqr(*di->env, *di->task).cost(di->task->params().start);
  }
  if (scenario.problem == "pendulum" && scenario.options.preset.value_or("swingup") == "swingup") {
    return pendulum_reference(scenario.options)->cost;
  }
  return std::nullopt;
}

}  // namespace lara

namespace lara {

std::vector<std::string> trial_metric_names(std::string_view problem) {
  if (problem == "pendulum") return {"first_upright", "upright_steps"};
  return {};
}

std::vector<double> trial_metrics(std::string_view problem, const TrajectoryRecorder& trajectory) {
  if (problem != "pendulum") return {};
  int first = -1, upright = 0;
  if (pendulum_upright(trajectory.state(0))) first = 0;
  for (int t = 1; t <= trajectory.steps(); ++t) {
    if (!pendulum_upright(trajectory.state(t))) continue;
    ++upright;
    if (first < 0) first = t;
  }
  return {static_cast<double>(first), static_cast<double>(upright)};
}

}  // namespace lara

namespace lara {

std::optional<double> state_value(const Agent& agent, const BoxSpace& actions, const ConstVectorRef& z,
                                  int action_candidates) {
  LARA_CHECK(action_candidates >= 2, "state_value: action_candidates must be at least 2, got ", action_candidates);
  if (const auto* vi = dynamic_cast<const ReferenceGreedyAgent*>(&agent)) return vi->value(z);
  if (const auto* lqr = dynamic_cast<const LqrAgent*>(&agent)) return -lqr->lqr().cost(z);
  const auto* sarsa = dynamic_cast<const SarsaAgent*>(&agent);
  if (!sarsa) return std::nullopt;
  const RegularGrid grid(actions, action_candidates);
  Eigen::VectorXd u(actions.dim());
  double best = -std::numeric_limits<double>::infinity();
  for (Eigen::Index a = 0; a < grid.size(); ++a) {
    grid.node(a, u);
    best = std::max(best, sarsa->value(z, u));
  }
  return best;
}

}  // namespace lara
