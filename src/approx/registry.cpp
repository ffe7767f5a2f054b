// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/registry.hpp"

#include "lara/core/check.hpp"

namespace lara {
namespace {

Registry<ApproximatorEntry>& registry() {
  static Registry<ApproximatorEntry> r("approximator");
  return r;
}

// One value per input: a single value is repeated, otherwise there must be n.
std::vector<double> per_input(const std::vector<double>& v, std::size_t n, const char* field) {
  if (v.size() == 1) return std::vector<double>(n, v.front());
  LARA_CHECK(v.size() == n, field, " must have 1 or ", n, " entries (one per input), got ", v.size());
  return v;
}

}  // namespace

const ApproximatorEntry& register_approximator(ApproximatorEntry entry) {
  LARA_CHECK(entry.params.read && entry.build, "approximator '", entry.name, "': an entry needs params and build");
  return registry().add(std::move(entry));
}

const Registry<ApproximatorEntry>& approximators() {
  detail::ensure_builtins();
  return registry();
}

Skewing make_skewing(const SkewingSpec& spec, const BoxSpace& bounds) {
  const auto n = static_cast<std::size_t>(bounds.dim());
  std::vector<double> centre = spec.centre;
  if (centre.empty()) {
    for (std::size_t i = 0; i < n; ++i) centre.push_back(0.5 * (bounds.low()(i) + bounds.high()(i)));
  }
  centre = per_input(centre, n, "skewing.centre");
  const std::vector<double> strength = per_input(spec.strength, n, "skewing.strength");
  if (spec.kind == SkewKind::identity) return Skewing();
  std::vector<SkewMap> maps;
  for (std::size_t i = 0; i < n; ++i) {
    const auto d = static_cast<Eigen::Index>(i);
    // Centres are given in the input's units (e.g. the goal state) and mapped into the unit box.
    const double c = bounds.width()(d) > 0 ? (centre[i] - bounds.low()(d)) / bounds.width()(d) : 0.5;
    LARA_CHECK(c >= 0.0 && c <= 1.0, "skewing.centre entry ", i, " (", centre[i], ") lies outside the bounds of ",
               bounds.name(d), " [", bounds.low()(d), ", ", bounds.high()(d), "]");
    try {
      maps.emplace_back(SkewParams{spec.kind, c, strength[i]});
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("skewing.strength entry " + std::to_string(i) + ": " + e.what());
    }
  }
  return Skewing(std::move(maps));
}

ApproximatorSpec read_approximator(const Config& table, const std::string& default_kind) {
  ApproximatorSpec spec;
  spec.kind = table.string("kind", default_kind, approximators().names());
  spec.params = approximators().get(spec.kind).params.read(table);
  read_params(table.table("skewing"), spec.skewing);
  spec.where = table;
  return spec;
}

ApproximatorSpec read_approximator(const Config& table, const ApproximatorSpec& fallback) {
  ApproximatorSpec spec;
  spec.kind = table.string("kind", fallback.kind, approximators().names());
  const ParamSchema& schema = approximators().get(spec.kind).params;
  const bool same = spec.kind == fallback.kind;
  spec.params = same && fallback.params.has_value() && schema.read_onto ? schema.read_onto(table, fallback.params) : schema.read(table);
  if (same) spec.skewing = fallback.skewing;
  read_params(table.table("skewing"), spec.skewing);
  spec.where = table;
  return spec;
}

std::unique_ptr<Approximator> make_approximator(const ApproximatorSpec& spec, const BoxSpace& bounds,
                                               std::uint64_t owner_seed) {
  const ApproximatorEntry& entry = approximators().get(spec.kind);
  try {
    const std::any params = spec.params.has_value() ? spec.params : entry.params.read(Config());
    return entry.build(params, bounds, make_skewing(spec.skewing, bounds), owner_seed);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    if (spec.where) spec.where->fail_table("(" + spec.kind + "): " + e.what());
    throw;
  }
}

std::unique_ptr<Approximator> make_approximator(const Config& table, const BoxSpace& bounds) {
  return make_approximator(read_approximator(table), bounds);
}

std::string format_approximator(const ApproximatorSpec& spec) {
  const ApproximatorEntry& entry = approximators().get(spec.kind);
  const std::any params = spec.params.has_value() ? spec.params : entry.params.read(Config());
  std::string out = "kind=\"" + spec.kind + "\" " + entry.params.format(params);
  for (const auto& row : describe_params(spec.skewing, "skewing")) out += " " + row.key + "=" + row.default_value;
  return out;
}

std::string FieldCodec<ApproximatorSpec>::range(const ParamLimits&) {
  std::string out = "kind: ";
  const auto names = approximators().names();
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? " | " : "") + names[i];
  return out;
}

}  // namespace lara
