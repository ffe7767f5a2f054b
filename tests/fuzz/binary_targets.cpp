// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "binary_targets.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>

#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/approx/tile_coder.hpp"
#include "lara/core/config.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"
#include "lara/learn/lookahead.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/sarsa.hpp"
#include "lara/memory/case_memory.hpp"
#include "lara/nav/case_perception.hpp"
#include "lara/nav/sins.hpp"
#include "lara/belief/dual_agent.hpp"

namespace lara::fuzz {

void inconsistent(const std::string& what) {
  std::fprintf(stderr, "lara fuzz: inconsistent load: %s\n", what.c_str());
  std::abort();
}

namespace {

using Eigen::VectorXd;

// The shape every approximator is built with: a 3-D box, like SARSA's Q over (p, v, u).
BoxSpace box(Eigen::Index dim) { return BoxSpace(VectorXd::Constant(dim, -1.0), VectorXd::Constant(dim, 1.0)); }

// A few points of the box: its centre, two corners and points from a fixed stream.
std::vector<VectorXd> probe_points(Eigen::Index dim) {
  std::vector<VectorXd> out{VectorXd::Zero(dim), VectorXd::Constant(dim, -1.0), VectorXd::Constant(dim, 1.0)};
  Rng rng(7, 0);
  for (int i = 0; i < 5; ++i) {
    VectorXd q(dim);
    for (Eigen::Index j = 0; j < dim; ++j) q(j) = rng.uniform(-1.0, 1.0);
    out.push_back(q);
  }
  return out;
}

// Loads `bytes` with `load` into a fresh object from `make`; the object's own bytes must load
// again into another fresh one and give the same bytes back (one round reaches a fixed point).
template <class T, class Make, class Load>
std::unique_ptr<T> load_checked(const Make& make, const Load& load, const std::string& bytes) {
  std::unique_ptr<T> loaded = make();
  load(*loaded, bytes);
  const std::string written = loaded->to_bytes();
  std::unique_ptr<T> again = make();
  try {
    load(*again, written);
  } catch (const std::exception& e) {
    inconsistent(std::string("its own bytes do not load again: ") + e.what());
  }
  if (again->to_bytes() != written) inconsistent("its own bytes load into another state");
  return loaded;
}

void use(Approximator& a) {
  ActiveSet set;
  for (const VectorXd& q : probe_points(a.input_dim())) {
    a.visit(q);
    const double f = a.evaluate(q, set);
    if (!(f == a.predict(q)) && !std::isnan(f)) inconsistent("evaluate() differs from predict()");
    for (std::uint32_t i : set.index) {
      if (i >= a.parameter_count()) inconsistent("an active index is out of range");
    }
    a.update(set, 0.01);
  }
}

void train(Approximator& a) {
  Rng rng(3, 0);
  ActiveSet set;
  for (int i = 0; i < 60; ++i) {
    VectorXd q(a.input_dim());
    for (Eigen::Index j = 0; j < q.size(); ++j) q(j) = rng.uniform(-1.0, 1.0);
    a.visit(q);
    const double f = a.evaluate(q, set);
    a.update(set, 0.5 * (std::sin(3.0 * q(0)) - f) * a.step_size_scale());
  }
}

using MakeApprox = std::function<std::unique_ptr<Approximator>()>;

BinaryTarget approximator(const char* name, MakeApprox make) {
  const auto load = [](Approximator& a, const std::string& bytes) { a.from_bytes(bytes); };
  return {name,
          [make, load](const std::string& bytes) { use(*load_checked<Approximator>(make, load, bytes)); },
          [make]() {
            std::unique_ptr<Approximator> a = make();
            std::vector<std::string> out{a->to_bytes()};
            train(*a);
            out.push_back(a->to_bytes());
            return out;
          }};
}

template <int D>
BinaryTarget tile_coder(const char* name, Eigen::Index dim, TileCoderParams params) {
  const auto make = [dim, params]() { return std::make_unique<TileCoder<D>>(box(dim), params); };
  const auto load = [](TileCoder<D>& c, const std::string& bytes) { c.from_bytes(bytes); };
  const auto visit_all = [dim](TileCoder<D>& c) {
    std::vector<std::uint32_t> tiles(static_cast<std::size_t>(c.tilings()));
    for (const VectorXd& q : probe_points(dim)) {
      c.visit(q);
      c.tiles(q, tiles.data());
      for (std::uint32_t i : tiles) {
        if (i >= c.parameter_count()) inconsistent("a tile index is out of range");
      }
      static_cast<void>(c.predict(q));
    }
  };
  return {name,
          [make, load, visit_all](const std::string& bytes) {
            visit_all(*load_checked<TileCoder<D>>(make, load, bytes));
          },
          [make, visit_all]() {
            auto c = make();
            std::vector<std::string> out{c->to_bytes()};
            visit_all(*c);
            out.push_back(c->to_bytes());
            return out;
          }};
}

template <int D>
BinaryTarget case_memory(const char* name, Eigen::Index seed_dim) {
  using Memory = CaseMemory<D>;
  // The loader is static and returns a new memory: wrap it so load_checked can hold it.
  struct Holder {
    Holder() : memory(D > 0 ? Eigen::Index{D} : Eigen::Index{1}) {}
    Memory memory;
    std::string to_bytes() const { return memory.to_bytes(); }
  };
  const auto make = []() { return std::make_unique<Holder>(); };
  const auto load = [](Holder& h, const std::string& bytes) { h.memory = Memory::from_bytes(bytes); };
  return {name,
          [make, load](const std::string& bytes) {
            std::unique_ptr<Holder> h = load_checked<Holder>(make, load, bytes);
            Memory& m = h->memory;
            try {
              m.verify_structure();
            } catch (const std::logic_error& e) {
              inconsistent(std::string("the loaded tree is broken: ") + e.what());
            }
            const VectorXd q = VectorXd::Zero(m.dim());
            static_cast<void>(m.k_nearest(q, 3));
            static_cast<void>(m.radius_search(q, 0.5));
            const std::vector<CaseId> ids = m.ids();
            const CaseId fresh = ids.empty() ? 0 : ids.back() + 1;
            if (fresh != 0) {  // ids.back() may be the largest id there is
              m.insert(fresh, q);
              m.remove(ids.front());
            }
            m.verify_structure();
          },
          [seed_dim]() {
            Memory m(seed_dim);
            std::vector<std::string> out{m.to_bytes()};
            Rng rng(5, 0);
            for (CaseId id = 0; id < 40; ++id) {
              VectorXd p(seed_dim);
              for (Eigen::Index j = 0; j < seed_dim; ++j) p(j) = rng.uniform(-2.0, 2.0);
              m.insert(3 * id + 1, p);
            }
            out.push_back(m.to_bytes());
            return out;
          }};
}

// The double integrator, shared by the agents (they keep no reference to it between calls
// except the known model's, which is this static scenario's).
Scenario& double_integrator() {
  static Scenario s = make_problem("double-integrator");
  return s;
}

std::unique_ptr<Agent> agent(const char* name, const char* toml, const Scenario& s = double_integrator()) {
  return make_agent(name, s, Config::parse_string(toml, ""), 1);
}

// A few decisions with a fixed observation; what matters is that nothing breaks.
void decide(Agent& a) {
  const Scenario& s = double_integrator();
  VectorXd z = VectorXd::Zero(s.environment->observation_space().dim());
  VectorXd u(s.environment->action_space().dim());
  a.start(z, u);
  for (int i = 0; i < 3; ++i) {
    z(0) += 0.1;
    a.step(-0.01, z, u);
  }
  a.end(-0.01, z, Outcome::Truncated);
}

void learn(Agent& a, int trials) {
  Scenario& s = double_integrator();
  for (int t = 1; t <= trials; ++t) {
    Rng rng(11, static_cast<std::uint64_t>(t));
    run_episode(*s.environment, *s.task, a, rng);
  }
}

// A registered agent of class A made on `scenario`: a loaded state is used by `use`, and the seeds
// are a fresh agent's bytes and its bytes after `train`.
template <class A, class Use, class Train>
BinaryTarget agent_target(const char* name, const char* registry_name, const char* toml, const Scenario& scenario,
                          Use use, Train train) {
  const auto make = [registry_name, toml, &scenario]() {
    std::unique_ptr<Agent> a = agent(registry_name, toml, scenario);
    A* typed = dynamic_cast<A*>(a.get());
    if (!typed) inconsistent(std::string("the registry's '") + registry_name + "' is not the class expected");
    a.release();
    return std::unique_ptr<A>(typed);
  };
  const auto load = [](A& a, const std::string& bytes) { a.from_bytes(bytes); };
  return {name,
          [make, load, use](const std::string& bytes) { use(*load_checked<A>(make, load, bytes)); },
          [make, train]() {
            std::unique_ptr<A> a = make();
            std::vector<std::string> out{a->to_bytes()};
            train(*a);
            out.push_back(a->to_bytes());
            return out;
          }};
}

// The same on the double integrator: a few decisions with a loaded state, seeds after 3 trials.
template <class A>
BinaryTarget agent_target(const char* name, const char* registry_name, const char* toml) {
  return agent_target<A>(name, registry_name, toml, double_integrator(), [](Agent& a) { decide(a); },
                         [](Agent& a) { learn(a, 3); });
}

constexpr const char* kSarsa = R"(
alpha = 0.3
[search]
count = 3
epsilon = 0.2
[approximator]
kind = "cmac"
tilings = 4
resolution = [6]
)";

constexpr const char* kLookaheadKnown = R"(
[search]
count = 3
[approximator]
kind = "lookup-table"
resolution = [8]
)";

constexpr const char* kLookaheadLearned = R"(
horizon = 2
[search]
count = 3
epsilon = 0.1
[model]
kind = "learned"
max_cases = 200
[approximator]
kind = "cmac"
tilings = 2
resolution = [5]
)";

BinaryTarget learned_model() {
  const Scenario& s = double_integrator();
  const BoxSpace obs = s.environment->observation_space(), act = s.environment->action_space();
  LearnedModelParams params;
  params.max_cases = 200;  // kLookaheadLearned's
  const auto make = [obs, act, params]() { return std::make_unique<LearnedTransitionModel>(obs, act, params); };
  const auto load = [](LearnedTransitionModel& m, const std::string& bytes) { m.from_bytes(bytes); };
  return {"learned-model",
          [make, load, obs, act](const std::string& bytes) {
            std::unique_ptr<LearnedTransitionModel> m = load_checked<LearnedTransitionModel>(make, load, bytes);
            VectorXd x = VectorXd::Zero(obs.dim()), u = VectorXd::Zero(act.dim()), next(obs.dim());
            ModelOutcome out;
            static_cast<void>(m->predict(x, u, next, out));
            x(0) = 0.5;
            m->observe(x, u, -0.1, next, false);
            static_cast<void>(m->predict(x, u, next, out));
          },
          []() {
            std::unique_ptr<Agent> a = agent("lookahead", kLookaheadLearned);
            learn(*a, 3);
            const auto& la = dynamic_cast<const LookaheadAgent&>(*a);
            return std::vector<std::string>{dynamic_cast<const LearnedTransitionModel&>(la.model()).to_bytes()};
          }};
}

// LQR horizons above this are not loaded: FiniteHorizonLqr solves and keeps every step (a
// horizon of 2.7 10^6 takes 15 s under ASan), which is its design, not the reader's; the
// reader's own bound (lqr.horizon <= 10^8) has its test in tests/learn/test_agent_io.cpp.
constexpr std::int64_t kMaxFuzzedHorizon = 100000;

BinaryTarget lqr() {
  BinaryTarget t = agent_target<LqrAgent>("lqr", "lqr", "");
  t.load = [load = t.load](const std::string& bytes) {
    // The payload ends with the horizon and the decision counter, then the checksum.
    if (bytes.size() >= 24) {
      std::uint64_t horizon = 0;
      for (int i = 0; i < 8; ++i) {
        horizon |= std::uint64_t{static_cast<unsigned char>(bytes[bytes.size() - 24 + i])} << (8 * i);
      }
      if (static_cast<std::int64_t>(horizon) > kMaxFuzzedHorizon) return;
    }
    load(bytes);
  };
  // An LQR agent also saves during a trial: seed one mid-trial as well.
  t.seeds = []() {
    std::unique_ptr<Agent> a = agent("lqr", "");
    std::vector<std::string> out{dynamic_cast<LqrAgent&>(*a).to_bytes()};
    VectorXd z(2), u(1);
    z << 0.5, -0.2;
    a->start(z, u);
    a->step(0.0, z, u);
    out.push_back(dynamic_cast<LqrAgent&>(*a).to_bytes());
    return out;
  };
  return t;
}

// Checks a match of `cp` against the library: indices in range and, for a search (not a kept
// case), the brute-force oracle bit for bit. The oracle finds nothing when every squared
// distance overflows; the search then still answers, so only a finite best is compared.
void check_match(const CasePerception& cp, const CaseMatch& m) {
  if (m.case_index < -1 || m.case_index >= cp.case_count()) inconsistent("a matched case is out of range");
  if (m.case_index < 0) {
    if (cp.case_count() > 0) inconsistent("no match in a library that holds cases");
    return;
  }
  const int length = cp.case_length(m.case_index);
  if (m.position < 0 || m.position > length || (m.position == length && !m.extending)) {
    inconsistent("a matched position is out of range");
  }
  if (m.kept) return;
  const CaseMatch best = cp.best_match_brute_force();
  if (std::isfinite(best.distance) &&
      (m.case_index != best.case_index || m.position != best.position || !(m.distance == best.distance))) {
    inconsistent("the search differs from the brute-force oracle");
  }
}

// A walk of fixed inputs through the library: observe, then learn (or, every fourth step, record).
void perceive(CasePerception& cp) {
  cp.begin();
  VectorXd x(cp.input_dim());
  const VectorXd y = VectorXd::Constant(cp.output_dim(), 0.5);
  for (int t = 0; t < 8; ++t) {
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = 0.5 * std::sin(0.7 * t + static_cast<double>(i));
    const bool learning = t % 4 != 3;
    check_match(cp, cp.observe(x, learning));
    if (learning) {
      cp.learn(y);
    } else {
      cp.record(y);
    }
    const CaseMatch& m = cp.match();
    if (m.case_index >= 0) {
      if (m.position < 0 || m.position >= cp.case_length(m.case_index)) {
        inconsistent("the position after learning is out of range");
      }
      cp.values(m.case_index, m.position).array() += 0.5;
    }
  }
}

BinaryTarget case_perception() {
  // The loader is static and returns a new library: held as case_memory's are.
  struct Holder {
    Holder() : perception(1, 0, 0) {}
    CasePerception perception;
    std::string to_bytes() const { return perception.to_bytes(); }
  };
  const auto make = []() { return std::make_unique<Holder>(); };
  const auto load = [](Holder& h, const std::string& bytes) { h.perception = CasePerception::from_bytes(bytes); };
  return {"case-perception",
          [make, load](const std::string& bytes) { perceive(load_checked<Holder>(make, load, bytes)->perception); },
          []() {
            CasePerceptionParams p;
            p.window = 3;
            p.max_case_length = 6;
            p.max_cases = 12;
            p.match_threshold = 0.3;
            p.keep_threshold = 0.3;
            p.adaptation_half_life = 2.0;  // so that the seeds hold adaptation counts
            CasePerception cp(2, 1, 3, p);
            std::vector<std::string> out{cp.to_bytes()};
            Rng rng(4, 0);
            cp.begin();
            VectorXd x = VectorXd::Zero(2);
            for (int t = 0; t < 60; ++t) {
              for (Eigen::Index i = 0; i < 2; ++i) x(i) += rng.uniform(-0.3, 0.3);
              cp.observe(x);
              cp.learn(VectorXd::Constant(1, static_cast<double>(t % 5)));
              if (cp.match().case_index >= 0) cp.values(cp.match().case_index, cp.match().position)(t % 3) += 0.5;
            }
            out.push_back(cp.to_bytes());
            return out;
          }};
}

// The rover problem's default instance (a generated world), for SINS.
Scenario& rover_navigation() {
  static Scenario s = make_problem("rover-navigation");
  return s;
}

// Trials cut short at 30 decisions (the task's limit is 600); SINS chooses every 5.
void drive(Agent& a, int first_trial, int trials) {
  Scenario& s = rover_navigation();
  EpisodeOptions options;
  options.max_steps = 30;
  for (int t = first_trial; t < first_trial + trials; ++t) {
    Rng rng(13, static_cast<std::uint64_t>(t));
    run_episode(*s.environment, *s.task, a, rng, options);
  }
}

// Learns in its first two trials: the fresh seed loads into a learning trial, the used one
// (after two) into a frozen one.
constexpr const char* kSins = R"(
learning_trials = 2
)";

BinaryTarget sins() {
  return agent_target<SinsAgent>("sins", "sins", kSins, rover_navigation(), [](Agent& a) { drive(a, 1, 1); },
                                 [](Agent& a) { drive(a, 1, 2); });
}

// The unknown-mass problem with a short horizon, for the dual agent.
Scenario& unknown_mass() {
  static Scenario s = make_problem("double-integrator-unknown-mass", Config::parse_string("time_limit = 12\n", ""));
  return s;
}

// A small library and few forces: a trial is cheap, and loaded states run one.
constexpr const char* kDual = R"(
forces = 3
quadrature = 3
[approximator]
kind = "case-based"
cases = 20
)";

// Trials of the unknown-mass problem from trial `first` on.
void run_unknown_mass(Agent& a, int first, int trials) {
  Scenario& s = unknown_mass();
  for (int t = first; t < first + trials; ++t) {
    Rng rng(17, static_cast<std::uint64_t>(t));
    run_episode(*s.environment, *s.task, a, rng);
  }
}

BinaryTarget dual() {
  return agent_target<DualAgent>("dual", "dual", kDual, unknown_mass(), [](Agent& a) { run_unknown_mass(a, 1, 1); },
                                 [](Agent& a) { run_unknown_mass(a, 1, 2); });
}

std::vector<BinaryTarget> make_targets() {
  const BoxSpace b3 = box(3);
  LookupTableParams table;
  table.resolution = {4};
  SkewParams skew;
  skew.kind = SkewKind::power;
  skew.centre = 0.5;  // of the unit box: the middle
  skew.strength = 2.0;
  const Skewing skewed(std::vector<SkewMap>(3, SkewMap(skew)));
  TileCoderParams dense;
  dense.tilings = 4;
  dense.resolution = {6};
  TileCoderParams hashed = dense;
  hashed.storage = TileStorage::hashed;
  hashed.hash_size = 64;  // collisions on purpose
  InstanceBasedParams instances;
  instances.max_cases = 64;
  instances.rho = 0.2;
  CaseBasedParams cases;
  cases.cases = 50;
  cases.k = 4;

  std::vector<BinaryTarget> t;
  t.push_back(approximator("lookup-table", [=]() { return std::make_unique<LookupTable>(b3, table, skewed); }));
  t.push_back(approximator("cmac-dense", [=]() { return std::make_unique<Cmac>(b3, dense); }));
  t.push_back(approximator("cmac-hashed", [=]() { return std::make_unique<Cmac>(b3, hashed); }));
  t.push_back(approximator("instance-based", [=]() { return std::make_unique<InstanceBased>(b3, instances); }));
  t.push_back(approximator("case-based", [=]() { return std::make_unique<CaseBased>(b3, cases); }));
  t.push_back(tile_coder<2>("tile-coder-2", 2, hashed));
  t.push_back(tile_coder<Eigen::Dynamic>("tile-coder-dynamic", 3, dense));
  t.push_back(case_memory<2>("case-memory-2", 2));
  t.push_back(case_memory<3>("case-memory-3", 3));
  t.push_back(case_memory<Eigen::Dynamic>("case-memory-dynamic", 4));
  t.push_back(agent_target<SarsaAgent>("sarsa", "sarsa", kSarsa));
  t.push_back(agent_target<LookaheadAgent>("lookahead-known", "lookahead", kLookaheadKnown));
  t.push_back(agent_target<LookaheadAgent>("lookahead-learned", "lookahead", kLookaheadLearned));
  t.push_back(learned_model());
  t.push_back(lqr());
  t.push_back(case_perception());  // appended: the selectors above keep their loaders
  t.push_back(sins());
  t.push_back(dual());
  return t;
}

}  // namespace

const std::vector<BinaryTarget>& binary_targets() {
  static const std::vector<BinaryTarget> targets = make_targets();
  return targets;
}

}  // namespace lara::fuzz
