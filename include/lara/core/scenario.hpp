// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Problems: the registry of the thesis's problems (and any a user adds) and the scenarios
/// built from it. A problem entry (registry.hpp explains registration) has a name, one line of
/// description, its parameters, a builder, the per-trial metrics it reports and, per instance,
/// the agent whose cost is the optimum. A `Scenario` is one instance: an environment, the task
/// posed in it, and the facts the problem offers agents beyond the sensation (a linear model,
/// a sensor layout), looked up by type — no agent needs to know which problem it is in.
///
/// Every problem takes the table key `sensor = { keep = [...], noise = [...] }`: a partial
/// and/or noisy sensation of the environment (PartialSensor).
#pragma once

#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <typeindex>
#include <vector>

#include <Eigen/Core>

#include "lara/core/config.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/registry.hpp"
#include "lara/core/task.hpp"
#include "lara/core/trajectory.hpp"

namespace lara {

/// A linear-quadratic view of a problem, for agents that need one (LQR, linear observers):
/// x' = A x + B u, reward -(x' Q x + u' R u) per decision, `horizon` decisions per trial.
struct LinearQuadratic {
  Eigen::MatrixXd A, B, Q, R;
  int horizon = 0;
};

/// The sensor every problem accepts: the sensation entries kept (empty: z = H(x), perfect
/// perception) and the standard deviation of the Gaussian noise added to each.
struct SensorParams {
  std::vector<int> keep;
  std::vector<double> noise;
};

template <>
struct ParamTraits<SensorParams> {
  static constexpr const char* name = "sensor";
  static auto fields() {
    using P = SensorParams;
    return std::make_tuple(
        field("keep", &P::keep).min(0).max(100000).doc("sensation entries kept (empty: all, perfect perception)"),
        field("noise", &P::noise).min(0).doc("standard deviation of the Gaussian noise on each kept entry (empty: none)"));
  }
};

/// A fact of problems whose environment cannot be put into a chosen state (a wrapped Gymnasium
/// environment starts only where its seeded reset puts it): agents that plan through a copy of
/// the environment (a known model, dynamic programming) do not act in them. `why` says so.
struct NoStateReset {
  std::string why;
};

struct ProblemEntry;

/// The validated configuration of a problem: which problem, its typed parameters and its
/// sensor. Immutable; share it between threads (a Scenario keeps it).
struct ProblemConfig {
  const ProblemEntry* entry = nullptr;
  std::any params;
  SensorParams sensor;
  /// For an entry that is a family of problems (ProblemEntry::family), the part of the name
  /// after "<entry>:" ("Pendulum-v1" in "gymnasium:Pendulum-v1"); empty otherwise.
  std::string variant;
  /// "name key=value ..." of every parameter: identifies the instance (with the seed).
  std::string canonical;
  /// The problem's full name: the entry's, with ":<variant>" for a family.
  std::string name() const;
  /// The table it was read from, to name file and line when building fails (read-only use).
  std::optional<Config> where;
};

/// One problem instance. Move-only.
struct Scenario {
  std::string problem;                          ///< the registry name, e.g. "double-integrator"
  std::shared_ptr<const ProblemConfig> config;  ///< what it was built from
  std::uint64_t seed = 0;                       ///< the seed it was built with
  std::unique_ptr<Environment> environment;     ///< what agents sense (behind the sensor, if any)
  std::unique_ptr<Task> task;
  /// The agent whose cost on this instance is its optimum ("" for none): an exact reference.
  std::string reference;
  /// True when the instance depends on the seed (e.g. a generated world).
  bool seeded = false;
  /// Called by the runner before trial t (1-based) when set: a problem whose instance changes
  /// between trials (a sequence of worlds) switches it here. A scenario used without the runner
  /// stays the instance it was built as (trial 1's).
  std::function<void(int trial)> begin_trial;
  /// When set, the per-trial metrics of this instance, replacing the entry's `metrics` (for
  /// metrics that depend on the instance's parameters, such as the Mars rover's energy costs).
  std::function<std::vector<double>(const TrajectoryRecorder&, const EpisodeResult&)> trial_metrics;
  /// Bounds no observation leaves (may be infinite; the observation space bounds where the
  /// sensation is meant to be, e.g. the double integrator's box, which the exit step leaves).
  Eigen::VectorXd observation_low, observation_high;

  /// True when agents sense the state exactly (no sensor, and the environment observes x).
  bool perfect_perception() const;
  /// A fresh instance of the same problem and seed.
  Scenario remake() const;
  /// The same problem and seed without the sensor (what a perception function estimates).
  Scenario without_sensor() const;

  /// Offers a fact to agents (replacing one of the same type).
  template <class Fact>
  void provide(Fact fact) {
    facts_[std::type_index(typeid(Fact))] = std::make_shared<const Fact>(std::move(fact));
  }
  /// The fact of type Fact the problem offers, or nullptr.
  template <class Fact>
  const Fact* find() const {
    auto it = facts_.find(std::type_index(typeid(Fact)));
    return it == facts_.end() ? nullptr : static_cast<const Fact*>(it->second.get());
  }

 private:
  std::map<std::type_index, std::shared_ptr<const void>> facts_;
};

/// A registered problem.
struct ProblemEntry {
  std::string name;         ///< "double-integrator"
  std::string description;  ///< one line
  ParamSchema params;       ///< the keys of its [problem] table (besides name and sensor)
  /// True for a family of problems named "<name>:<variant>" (the build reads the variant from
  /// out.config->variant), such as "gymnasium:Pendulum-v1"; the bare name is then not a problem.
  bool family = false;
  /// Fills environment, task, facts, reference, seeded and observation bounds of `out` from
  /// parameters read by params.read; `seed` may draw the instance (a world).
  std::function<void(const std::any& params, std::uint64_t seed, Scenario& out)> build;
  /// Per-trial metrics (columns of trials.csv) from a trial's recorded states and its result;
  /// a negative value means "did not happen".
  std::vector<std::string> metric_names;
  std::function<std::vector<double>(const TrajectoryRecorder&, const EpisodeResult&)> metrics;

  /// An entry whose parameters are the struct P (with ParamTraits<P>), optionally with presets.
  template <class P>
  static ProblemEntry of(std::string name, std::string description,
                         std::function<void(const P&, std::uint64_t, Scenario&)> build,
                         std::vector<std::pair<std::string, P>> presets = {}) {
    ProblemEntry e;
    e.name = std::move(name);
    e.description = std::move(description);
    e.params = presets.empty() ? ParamSchema::of<P>() : ParamSchema::of<P>(std::move(presets));
    e.build = [build = std::move(build)](const std::any& p, std::uint64_t seed, Scenario& out) {
      build(std::any_cast<const P&>(p), seed, out);
    };
    return e;
  }
};

/// Adds a problem to the registry (std::invalid_argument for a name taken).
const ProblemEntry& register_problem(ProblemEntry entry);
/// The problem registry, built-ins included.
const Registry<ProblemEntry>& problems();
/// The registered problem names, sorted (families, which are no problem by themselves, left out).
std::vector<std::string> problem_names();
/// The presets of a problem (empty when it has none).
std::vector<std::string> preset_names(std::string_view problem);

/// Reads the parameters of problem `name` from `table` (its keys and `sensor`; a `name` key
/// there is the caller's to read). "<family>:<variant>" names a member of a family entry; a
/// "gymnasium:<id>" name while no "gymnasium" entry is registered (the C++ library alone, without
/// lara's Python module) is std::invalid_argument saying so. Errors are ConfigError with file and line; an unknown name
/// is std::invalid_argument listing the known ones.
std::shared_ptr<const ProblemConfig> read_problem(std::string_view name, const Config& table);
/// Builds an instance (thread-safe; `config` is shared by the scenario). A parameter
/// combination the simulator rejects throws std::invalid_argument, with the table's file and
/// line when the configuration was read from one.
Scenario make_problem(std::shared_ptr<const ProblemConfig> config, std::uint64_t seed = 0);
/// read_problem + make_problem. When `params` is a whole document (not a table of one), a key
/// no parameter reads is an error (Config::finish).
Scenario make_problem(std::string_view name, const Config& params = Config(), std::uint64_t seed = 0);

}  // namespace lara
