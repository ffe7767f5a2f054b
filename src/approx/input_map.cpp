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
  // The input map does not know what it belongs to: "this one's".
  in.expect_equal("input dimension", in.u32("input dimension"), static_cast<std::uint32_t>(dim()), "one");
  const Eigen::VectorXd low = in.vec("bounds low");
  const Eigen::VectorXd high = in.vec("bounds high");
  if (low.size() != dim() || high.size() != dim()) in.fail("corrupt: bounds do not match the input dimension");
  for (Eigen::Index i = 0; i < dim(); ++i) {
    if (low(i) != bounds_.low()(i) || high(i) != bounds_.high()(i)) {
      in.fail_mismatch(detail::concat("bounds of ", bounds_.name(i)), detail::concat("[", low(i), ", ", high(i), "]"),
                       detail::concat("[", bounds_.low()(i), ", ", bounds_.high()(i), "]"), "one");
    }
  }
  const Skewing file_skew = Skewing::read(in);
  if (file_skew.dim() != dim()) in.fail("corrupt: skewing does not match the input dimension");
  for (Eigen::Index i = 0; i < dim(); ++i) {
    const SkewMap& a = file_skew[i];
    const SkewMap& b = skewing_[i];
    if (a != b) {
      const auto text = [](const SkewMap& m) {
        return detail::concat(to_string(m.kind()), "(centre ", m.centre(), ", strength ", m.strength(), ")");
      };
      in.fail_mismatch(detail::concat("skewing of ", bounds_.name(i)), text(a), text(b), "one");
    }
  }
}

}  // namespace lara
