// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The approximator registry (core/registry.hpp explains registration): each kind ("cmac",
/// "lookup-table", "instance-based", "case-based", and any a user adds) is one entry with its
/// parameters and a builder over input bounds and a skewing. An agent's `[agent.approximator]`
/// table is an `ApproximatorSpec`: `kind = "..."`, the kind's own keys, and an optional
/// `[skewing]` sub-table.
#pragma once

#include <any>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lara/approx/approximator.hpp"
#include "lara/approx/skewing.hpp"
#include "lara/core/config.hpp"
#include "lara/core/registry.hpp"
#include "lara/core/space.hpp"

namespace lara {

/// A registered approximator kind.
struct ApproximatorEntry {
  std::string name;         ///< "cmac"
  std::string description;  ///< one line
  ParamSchema params;       ///< the kind's keys of an [approximator] table
  /// Builds one over `bounds` (its input space) with `skewing` (one map per input, or
  /// identity). `owner_seed` is the seed its owner (an agent) derives for it: a kind that makes
  /// random choices uses it unless its parameters fix a seed, so that every replication of an
  /// experiment makes its own.
  std::function<std::unique_ptr<Approximator>(const std::any& params, const BoxSpace& bounds, const Skewing& skewing,
                                              std::uint64_t owner_seed)>
      build;

  /// An entry whose parameters are the struct P (with ParamTraits<P>) and that makes no random
  /// choice.
  template <class P>
  static ApproximatorEntry of(std::string name, std::string description,
                              std::function<std::unique_ptr<Approximator>(const P&, const BoxSpace&, const Skewing&)> build) {
    return of<P>(std::move(name), std::move(description),
                 [build = std::move(build)](const P& p, const BoxSpace& bounds, const Skewing& skewing, std::uint64_t) {
                   return build(p, bounds, skewing);
                 });
  }
  /// The same for a kind that takes its owner's seed.
  template <class P>
  static ApproximatorEntry of(
      std::string name, std::string description,
      std::function<std::unique_ptr<Approximator>(const P&, const BoxSpace&, const Skewing&, std::uint64_t)> build) {
    ApproximatorEntry e;
    e.name = std::move(name);
    e.description = std::move(description);
    e.params = ParamSchema::of<P>();
    e.build = [build = std::move(build)](const std::any& p, const BoxSpace& bounds, const Skewing& skewing,
                                         std::uint64_t owner_seed) {
      return build(std::any_cast<const P&>(p), bounds, skewing, owner_seed);
    };
    return e;
  }
};

/// Adds an approximator kind (std::invalid_argument for a name taken).
const ApproximatorEntry& register_approximator(ApproximatorEntry entry);
/// The approximator registry, built-ins included.
const Registry<ApproximatorEntry>& approximators();

/// A `[skewing]` table, before the input bounds are known. Fields: the table below.
struct SkewingSpec {
  SkewKind kind = SkewKind::identity;
  std::vector<double> centre;
  std::vector<double> strength{2.0};
};

template <>
struct ParamTraits<SkewingSpec> {
  static constexpr const char* name = "skewing";
  static auto fields() {
    using P = SkewingSpec;
    return std::make_tuple(
        field("kind", &P::kind).doc("the family of every input's map (identity: uniform resolution)"),
        field("centre", &P::centre).size(0, 64).unit("input units")
            .doc("where resolution is finest (e.g. the goal): one per input, or one for all; empty: the middle of each bound"),
        field("strength", &P::strength).min(0).max(1000).size(1, 64)
            .doc("how strongly resolution concentrates at the centre (power: the exponent; sigmoid: the gain): one per input, or one for all"));
  }
};

/// The skewing of `spec` over `bounds`: one map per input, centres mapped from input units into
/// the unit box. std::invalid_argument naming "skewing.centre"/"skewing.strength" for a wrong
/// length, a centre outside the bounds or a strength the kind does not accept.
Skewing make_skewing(const SkewingSpec& spec, const BoxSpace& bounds);

/// An approximator choice: the kind, its parameters and its skewing.
struct ApproximatorSpec {
  std::string kind = "cmac";
  std::any params;        ///< read by the kind's schema; empty: the kind's defaults
  SkewingSpec skewing;
  std::optional<Config> where;  ///< the table it was read from (messages only)
};

/// Reads an [approximator] table: `kind` (default `default_kind`), the kind's keys and the
/// `skewing` sub-table.
ApproximatorSpec read_approximator(const Config& table, const std::string& default_kind = "cmac");
/// The same with `fallback` as the default: its kind when the table names none, and, when the
/// kind is fallback's, its parameters and skewing as the values the table's keys replace (an
/// agent's tuned default approximator).
ApproximatorSpec read_approximator(const Config& table, const ApproximatorSpec& fallback);
/// Builds the approximator of `spec` over `bounds`; a combination it rejects (e.g. a
/// resolution of the wrong length) names the table's file and line when it was read from one.
/// `owner_seed`: see ApproximatorEntry::build (an agent passes one derived from its own seed).
std::unique_ptr<Approximator> make_approximator(const ApproximatorSpec& spec, const BoxSpace& bounds,
                                               std::uint64_t owner_seed = 0);
/// read_approximator + make_approximator.
std::unique_ptr<Approximator> make_approximator(const Config& table, const BoxSpace& bounds);
/// "kind=\"cmac\" <the kind's parameters> skewing.kind=..." (cache keys, reports).
std::string format_approximator(const ApproximatorSpec& spec);

/// An approximator as a field of an agent's parameters: a sub-table.
template <>
struct FieldCodec<ApproximatorSpec> {
  static std::string type(const ParamLimits&) { return "table"; }
  static std::string format(const ApproximatorSpec& v) { return "{kind = \"" + v.kind + "\", ...}"; }
  static std::string range(const ParamLimits&);
  static std::string problem(const ApproximatorSpec&, const ParamLimits&) { return ""; }
  static ApproximatorSpec read(const Config& table, const std::string& key, const ApproximatorSpec& fallback,
                               const ParamLimits&) {
    return read_approximator(table.table(key), fallback);
  }
  static bool equal(const ApproximatorSpec& a, const ApproximatorSpec& b) {
    return format_approximator(a) == format_approximator(b);
  }
};

}  // namespace lara
