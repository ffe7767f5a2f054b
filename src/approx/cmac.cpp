// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/cmac.hpp"

#include <memory>
#include <vector>

#include "lara/approx/registry.hpp"
#include "lara/core/binary_io.hpp"

namespace lara {

namespace {

// Each candidate's share of every tile key, at [t * count + j].
struct CmacTails final : PreparedTails {
  CmacTails(const Approximator* owner, Eigen::Index tail_dim, Eigen::Index count, std::vector<std::uint64_t> shares)
      : PreparedTails(owner, tail_dim, count), key_shares(std::move(shares)) {}
  std::vector<std::uint64_t> key_shares;
};

}  // namespace

std::unique_ptr<PreparedTails> Cmac::do_prepare_tails(const Eigen::Ref<const Eigen::MatrixXd>& tails) const {
  std::vector<std::uint64_t> shares(static_cast<std::size_t>(coder_.tilings() * tails.cols()));
  coder_.tail_key_shares(input_dim() - tails.rows(), tails, shares.data());
  return std::make_unique<CmacTails>(this, tails.rows(), tails.cols(), std::move(shares));
}

void Cmac::do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const {
  const auto& prepared = static_cast<const CmacTails&>(tails);
  coder_.predict_shares_unit(u.data(), input_dim() - tails.tail_dim(), prepared.key_shares.data(), tails.count(), out);
}

void Cmac::do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const {
  // Tiles go to the stack and are appended within the reserved capacity: no allocation, and
  // no zero-fill of a resize().
  const auto n = static_cast<std::size_t>(coder_.tilings());
  std::uint32_t tiles[TileCoderBase::kMaxTilings];
  coder_.tiles_unit(u.data(), tiles);
  out.index.insert(out.index.end(), tiles, tiles + n);
  out.weight.insert(out.weight.end(), n, 1.0);
}

double Cmac::do_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const {
  do_active_set(u, out);
  // The same parameters, summed in the same (tiling) order as predict_unit: bit-equal.
  const std::vector<double>& theta = coder_.parameters();
  double sum = 0.0;
  for (std::uint32_t i : out.index) sum += theta[i];
  return sum;
}

std::function<void()> Cmac::read_payload(BinaryReader& in, std::uint32_t /*version*/) {
  auto state = std::make_shared<TileCoderBase::State>(coder_.parse_state(in));
  return [this, state]() noexcept { coder_.install(std::move(*state)); };
}

}  // namespace lara

LARA_REGISTRATION(approximator_cmac) {
  register_approximator(ApproximatorEntry::of<TileCoderParams>(
      "cmac", "tile coding (CMAC): T offset tilings, one weight per tile, step size scaled by 1/T (thesis ch. 4.2)",
      [](const TileCoderParams& p, const BoxSpace& bounds, const Skewing& skewing) {
        return std::make_unique<Cmac>(bounds, p, skewing);
      }));
}
