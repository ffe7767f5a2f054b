// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The lookup table: a regular grid over the skewed unit box, one value per cell (SPEC
/// section 4; thesis ch. 4.2).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lara/approx/approximator.hpp"

namespace lara {

/// Configuration of a LookupTable; validated by its constructor.
/// Fields and limits: ParamTraits<LookupTableParams> below LookupTable.
struct LookupTableParams {
  std::vector<int> resolution{10};
  double initial_value = 0.0;
};

/// A regular grid with per-dimension resolution over the skewed unit box, one value per cell
/// (thesis ch. 4.2).
///
/// Cell of a point u of the skewed unit box: c_d = min(floor(u_d * n_d), n_d - 1), flat index
/// sum_d c_d * prod_{e<d} n_e (dimension 0 varies fastest). The active set is that one cell
/// with weight 1, so f(q) = theta_cell; step_size_scale() is 1. size() == capacity() ==
/// parameter_count() == the number of cells.
class LookupTable final : public Approximator {
 public:
  /// The largest number of cells.
  static constexpr std::size_t kMaxCells = std::size_t{1} << 28;

  /// A table over `bounds` (1 to kMaxInputDim inputs) skewed by `skewing` (identity by
  /// default). Throws std::invalid_argument naming the field of `params` that is out of range.
  explicit LookupTable(BoxSpace bounds, LookupTableParams params = {}, const Skewing& skewing = {});

  /// The configuration, with the resolution expanded to one entry per dimension.
  const LookupTableParams& params() const noexcept { return params_; }
  /// The flat index of the cell holding q (validated and clamped like predict()).
  std::uint32_t cell(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// All cell values, by flat index.
  const std::vector<double>& values() const noexcept { return values_; }
  /// The cell values.
  double* linear_parameters() noexcept override { return values_.data(); }

  /// The number of cells (all are in use).
  std::size_t size() const noexcept override { return values_.size(); }
  /// The number of cells.
  std::size_t capacity() const noexcept override { return values_.size(); }
  /// The number of cells.
  std::size_t parameter_count() const noexcept override { return values_.size(); }
  /// 1: one cell per input.
  std::size_t max_active_size() const noexcept override { return 1; }
  /// "lookup-table(10x10)".
  std::string name() const override;
  /// "lookup-table".
  std::string_view kind() const noexcept override { return "lookup-table"; }
  /// A copy.
  std::unique_ptr<Approximator> clone() const override { return std::make_unique<LookupTable>(*this); }

 protected:
  double do_predict(const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    return values_[cell_of(u.data())];
  }
  void do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const override {
    out.push_back(cell_of(u.data()), 1.0);
  }
  void do_update(const std::uint32_t* index, const double* weight, std::size_t n,
                 double alpha_delta) override;
  double do_parameter(std::uint32_t index) const override { return values_[index]; }
  std::uint32_t format_version() const noexcept override { return 1; }
  void write_payload(BinaryWriter& out) const override;
  std::function<void()> read_payload(BinaryReader& in, std::uint32_t version) override;

 private:
  std::uint32_t cell_of(const double* u) const noexcept {
    std::uint32_t index = 0;
    for (std::size_t d = 0; d < scale_.size(); ++d) {
      const std::uint32_t c = static_cast<std::uint32_t>(u[d] * scale_[d]);  // u >= 0: truncation = floor
      index += (c < last_[d] ? c : last_[d]) * stride_[d];
    }
    return index;
  }

  LookupTableParams params_;
  std::vector<double> scale_;        // n_d
  std::vector<std::uint32_t> last_;  // n_d - 1
  std::vector<std::uint32_t> stride_;
  std::vector<double> values_;
};

template <>
struct ParamTraits<LookupTableParams> {
  static constexpr const char* name = "lookup_table";
  static auto fields() {
    using P = LookupTableParams;
    return std::make_tuple(
        field("resolution", &P::resolution).min(1).size(1, 64)
            .doc("cells per input dimension: one per dimension, or one for all; at most 2^28 cells in all"),
        field("initial_value", &P::initial_value).doc("the value of every cell before learning"));
  }
};

}  // namespace lara
