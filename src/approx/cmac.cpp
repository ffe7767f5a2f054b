// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/cmac.hpp"

#include <memory>

#include "lara/core/binary_io.hpp"

namespace lara {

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
