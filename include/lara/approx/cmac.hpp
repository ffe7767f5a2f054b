// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The CMAC (tile coding) as an Approximator (SPEC section 4; thesis ch. 4.2). The tilings,
/// offsets, tile-index formula, hashing and collision counting are documented in
/// tile_coder.hpp; the non-virtual fast path is TileCoder<D>.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "lara/approx/approximator.hpp"
#include "lara/approx/tile_coder.hpp"

namespace lara {

/// A CMAC: T tilings over the skewed unit box (thesis ch. 4.2). Active set: the T tiles of q,
/// each with weight 1 (sum T); step_size_scale() = 1/T. visit(q) records q's tiles in the
/// hashed table (a no-op for dense storage). Files are interchangeable with TileCoder<D>'s.
class Cmac final : public Approximator {
 public:
  /// A CMAC over `bounds` (1 to kMaxInputDim inputs) with `params` and `skewing` (identity by
  /// default). Throws std::invalid_argument naming the field of `params` that is out of range.
  explicit Cmac(BoxSpace bounds, TileCoderParams params = {}, const Skewing& skewing = {})
      : Approximator(bounds, skewing), coder_(std::move(bounds), std::move(params), skewing) {}

  /// The underlying tile coder (tile keys, slots, offsets, parameters).
  const TileCoder<Eigen::Dynamic>& coder() const noexcept { return coder_; }
  /// The configuration, with the resolution expanded to one entry per dimension.
  const TileCoderParams& params() const noexcept { return coder_.params(); }
  /// Number of tilings T.
  int tilings() const noexcept { return coder_.tilings(); }
  /// Distinct tiles that found their hashed slot held by another tile (0 when dense).
  std::size_t collisions() const noexcept { return coder_.collisions(); }
  /// The T parameter indices of q's tiles into `out[0..tilings())`.
  void tiles(const Eigen::Ref<const Eigen::VectorXd>& q, std::uint32_t* out) const { coder_.tiles(q, out); }

  /// The tile parameters (dense or hashed slots).
  double* linear_parameters() noexcept override { return coder_.mutable_parameters(); }
  /// 1/T: the T active weights are 1, so alpha * (1/T) * delta moves f(q) by alpha * delta.
  double step_size_scale() const noexcept override { return 1.0 / static_cast<double>(coder_.tilings()); }
  /// Dense: all T * N parameters; hashed: the slots claimed by visit().
  std::size_t size() const noexcept override { return coder_.size(); }
  /// Dense: T * N; hashed: hash_size.
  std::size_t capacity() const noexcept override { return coder_.capacity(); }
  /// Same as capacity().
  std::size_t parameter_count() const noexcept override { return coder_.parameter_count(); }
  /// T.
  std::size_t max_active_size() const noexcept override { return static_cast<std::size_t>(coder_.tilings()); }
  /// "cmac(8 tilings, asymmetric, dense, 10x10x10)".
  std::string name() const override { return coder_.name(); }
  /// "tile-coder".
  std::string_view kind() const noexcept override { return TileCoderBase::kKind; }
  /// A copy (parameters and hashed-slot bookkeeping).
  std::unique_ptr<Approximator> clone() const override { return std::make_unique<Cmac>(*this); }

 protected:
  double do_predict(const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    return coder_.predict_unit(u.data());
  }
  void do_predict_tails(UnitPoint& u, Eigen::Index head_dim, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                        double* out) const override {
    coder_.predict_tails_unit(u.data(), head_dim, tails, out);
  }
  std::unique_ptr<PreparedTails> do_prepare_tails(const Eigen::Ref<const Eigen::MatrixXd>& tails) const override;
  void do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const override;
  void do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const override;
  double do_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const override;
  void do_visit(const Eigen::Ref<const Eigen::VectorXd>& u) override { coder_.visit_unit(u.data()); }
  void do_update(const std::uint32_t* index, const double* weight, std::size_t n,
                 double alpha_delta) override {
    coder_.update_unchecked(index, weight, n, alpha_delta);
  }
  double do_parameter(std::uint32_t index) const override { return coder_.parameters()[index]; }
  std::uint32_t format_version() const noexcept override { return TileCoderBase::kFormatVersion; }
  void write_payload(BinaryWriter& out) const override { coder_.write_state(out); }
  std::function<void()> read_payload(BinaryReader& in, std::uint32_t version) override;

 private:
  TileCoder<Eigen::Dynamic> coder_;
};

}  // namespace lara
