// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/input_map.hpp"

#include <string>

#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"

namespace lara {

InputMap::InputMap(BoxSpace bounds, const Skewing& skewing) : bounds_(std::move(bounds)) {
  LARA_CHECK(bounds_.dim() >= 1 && bounds_.dim() <= kMaxInputDim,
             "approximator input dimension (bounds.dim()) must lie in [1, ", kMaxInputDim,
             "], got ", bounds_.dim());
  skewing_ = skewing.resolved(bounds_.dim());
  low_ = bounds_.low();
  high_ = bounds_.high();
  inv_width_ = bounds_.width().unaryExpr([](double w) { return w > 0.0 ? 1.0 / w : 0.0; });
}

void InputMap::fail_input(const Eigen::Ref<const Eigen::VectorXd>& q, std::string_view owner,
                          const char* op) const {
  const std::string who = std::string(owner) + " " + op + ": ";
  LARA_CHECK(q.size() == dim(), who, "q must have ", dim(), " entries, got ", q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    LARA_CHECK(std::isfinite(q(i)), who, "q[", i, "] (", bounds_.name(i), ") must be finite, got ",
               q(i), " in ", format_vector(q));
  }
  LARA_ASSERT(false);  // validate() only calls this for an invalid q
  throw std::logic_error("InputMap::fail_input called on a valid input");
}

Eigen::VectorXd InputMap::unmap(const Eigen::Ref<const Eigen::VectorXd>& u) const {
  LARA_CHECK(u.size() == dim(), "InputMap::unmap: u must have ", dim(), " entries, got ", u.size());
  Eigen::VectorXd y = u;
  skewing_.inverse(y);
  Eigen::VectorXd q(dim());
  bounds_.from_unit(y, q);
  return q;
}

void InputMap::write(BinaryWriter& out) const {
  out.u32(static_cast<std::uint32_t>(dim()));
  out.vec(bounds_.low());
  out.vec(bounds_.high());
  skewing_.write(out);
}

void InputMap::expect_same(BinaryReader& in) const {
  const std::uint32_t n = in.u32("input dimension");
  if (n != static_cast<std::uint32_t>(dim())) {
    in.fail("shape mismatch: the file's input dimension is " + std::to_string(n) + ", this one's is " +
            std::to_string(dim()));
  }
  const Eigen::VectorXd low = in.vec("bounds low");
  const Eigen::VectorXd high = in.vec("bounds high");
  if (low.size() != dim() || high.size() != dim()) in.fail("corrupt: bounds do not match the input dimension");
  for (Eigen::Index i = 0; i < dim(); ++i) {
    if (low(i) != bounds_.low()(i) || high(i) != bounds_.high()(i)) {
      in.fail(detail::concat("shape mismatch: the file's bounds of ", bounds_.name(i), " are [", low(i), ", ",
                             high(i), "], this one's are [", bounds_.low()(i), ", ", bounds_.high()(i), "]"));
    }
  }
  const Skewing file_skew = Skewing::read(in);
  if (file_skew.dim() != dim()) in.fail("corrupt: skewing does not match the input dimension");
  for (Eigen::Index i = 0; i < dim(); ++i) {
    const SkewMap& a = file_skew[i];
    const SkewMap& b = skewing_[i];
    if (a != b) {
      in.fail(detail::concat("shape mismatch: the file's skewing of ", bounds_.name(i), " is ",
                             to_string(a.kind()), "(centre ", a.centre(), ", strength ", a.strength(),
                             "), this one's is ", to_string(b.kind()), "(centre ", b.centre(),
                             ", strength ", b.strength(), ")"));
    }
  }
}

}  // namespace lara
