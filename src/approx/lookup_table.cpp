// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/lookup_table.hpp"

#include <cmath>
#include <memory>

#include "lara/approx/registry.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"

namespace lara {

LookupTable::LookupTable(BoxSpace bounds, LookupTableParams params, const Skewing& skewing)
    : Approximator(std::move(bounds), skewing), params_(std::move(params)) {
  const auto dim = static_cast<std::size_t>(input_dim());
  validate_params(params_);
  LARA_CHECK(params_.resolution.size() == 1 || params_.resolution.size() == dim,
             "lookup_table.resolution must have 1 or ", dim, " entries, got ", params_.resolution.size());
  if (params_.resolution.size() == 1) params_.resolution.assign(dim, params_.resolution.front());
  std::size_t cells = 1;
  for (std::size_t d = 0; d < dim; ++d) {
    const int n = params_.resolution[d];
    LARA_CHECK(static_cast<std::size_t>(n) <= kMaxCells / cells, "lookup_table.resolution ",
               "needs more than ", kMaxCells, " cells (at dimension ", d, ")");
    stride_.push_back(static_cast<std::uint32_t>(cells));
    cells *= static_cast<std::size_t>(n);
    scale_.push_back(static_cast<double>(n));
    last_.push_back(static_cast<std::uint32_t>(n - 1));
  }
  values_.assign(cells, params_.initial_value);
}

std::uint32_t LookupTable::cell(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  UnitPoint u;
  input_map().map_checked(q, u, kind(), "cell");
  return cell_of(u.data());
}

void LookupTable::do_update(const std::uint32_t* index, const double* weight, std::size_t n,
                            double alpha_delta) {
  double* v = values_.data();
  for (std::size_t i = 0; i < n; ++i) v[index[i]] += alpha_delta * weight[i];
}

std::string LookupTable::name() const {
  std::string s = "lookup-table(";
  for (std::size_t d = 0; d < params_.resolution.size(); ++d) {
    s += (d ? "x" : "") + std::to_string(params_.resolution[d]);
  }
  return s + (skewing().is_identity() ? ")" : ", skewed)");
}

void LookupTable::write_payload(BinaryWriter& out) const {
  out.u32(static_cast<std::uint32_t>(params_.resolution.size()));
  for (int n : params_.resolution) out.u32(static_cast<std::uint32_t>(n));
  out.f64(params_.initial_value);
  out.f64s(values_);
}

std::function<void()> LookupTable::read_payload(BinaryReader& in, std::uint32_t /*version*/) {
  const std::uint32_t dims = in.u32("resolution count");
  if (dims != params_.resolution.size()) in.fail("corrupt: resolution count differs from the input dimension");
  for (std::uint32_t d = 0; d < dims; ++d) {
    in.expect_equal(detail::concat("resolution[", d, "]"), in.u32("resolution"),
                    static_cast<std::uint32_t>(params_.resolution[d]), "lookup table");
  }
  in.expect_equal("initial_value", in.f64("initial value"), params_.initial_value, "lookup table");
  auto values = std::make_shared<std::vector<double>>(in.f64s("values"));
  if (values->size() != values_.size()) {
    in.fail("corrupt: " + std::to_string(values->size()) + " values for " + std::to_string(values_.size()) +
            " cells");
  }
  for (double v : *values) {
    if (!std::isfinite(v)) in.fail("corrupt: a cell value is not finite");
  }
  return [this, values]() noexcept { values_.swap(*values); };
}

}  // namespace lara

LARA_REGISTRATION(approximator_lookup_table) {
  register_approximator(ApproximatorEntry::of<LookupTableParams>(
      "lookup-table", "a regular grid with one value per cell",
      [](const LookupTableParams& p, const BoxSpace& bounds, const Skewing& skewing) {
        return std::make_unique<LookupTable>(bounds, p, skewing);
      }));
}
