// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/space.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "lara/core/check.hpp"

namespace lara {

BoxSpace::BoxSpace(Eigen::VectorXd low, Eigen::VectorXd high, std::vector<std::string> names)
    : low_(std::move(low)), high_(std::move(high)), names_(std::move(names)) {
  check_vector(low_, low_.size(), "BoxSpace.low");
  check_vector(high_, low_.size(), "BoxSpace.high");
  LARA_CHECK(names_.empty() || names_.size() == static_cast<std::size_t>(low_.size()),
             "BoxSpace.names must have ", low_.size(), " entries, got ", names_.size());
  for (Eigen::Index i = 0; i < low_.size(); ++i) {
    LARA_CHECK(low_(i) <= high_(i), "BoxSpace bounds of ", name(i), ": low ", low_(i),
               " exceeds high ", high_(i));
  }
  width_ = high_ - low_;
  inv_width_ = width_.unaryExpr([](double w) { return w > 0.0 ? 1.0 / w : 0.0; });
}

BoxSpace BoxSpace::cube(Eigen::Index n, double low, double high) {
  LARA_CHECK(n >= 0, "BoxSpace.dim must be non-negative, got ", n);
  return BoxSpace(Eigen::VectorXd::Constant(n, low), Eigen::VectorXd::Constant(n, high));
}

std::string BoxSpace::name(Eigen::Index i) const {
  if (!names_.empty()) return names_[static_cast<std::size_t>(i)];
  return "x[" + std::to_string(i) + "]";
}

bool BoxSpace::contains(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != dim()) return false;
  for (Eigen::Index i = 0; i < dim(); ++i) {
    // Written so that NaN fails the test.
    if (!(x(i) >= low_(i) && x(i) <= high_(i))) return false;
  }
  return true;
}

void BoxSpace::fail_validate(const Eigen::Ref<const Eigen::VectorXd>& x, const char* field) const {
  check_vector(x, dim(), field);
  throw std::logic_error(std::string("BoxSpace::fail_validate: ") + field + " passed its check");
}

void BoxSpace::validate_inside(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const char* field) const {
  validate(x, field);
  for (Eigen::Index i = 0; i < dim(); ++i) {
    LARA_CHECK(x(i) >= low_(i) && x(i) <= high_(i), field, "[", i, "] (", name(i), ") = ", x(i),
               " is outside [", low_(i), ", ", high_(i), "]");
  }
}

Eigen::VectorXd BoxSpace::clamped(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::VectorXd y = x;
  clamp(y);
  return y;
}

void BoxSpace::to_unit(const Eigen::Ref<const Eigen::VectorXd>& x,
                       Eigen::Ref<Eigen::VectorXd> y) const {
  LARA_ASSERT(x.size() == dim() && y.size() == dim());
  for (Eigen::Index i = 0; i < dim(); ++i) {
    y(i) = width_(i) > 0.0 ? (x(i) - low_(i)) * inv_width_(i) : 0.5;
  }
}

void BoxSpace::from_unit(const Eigen::Ref<const Eigen::VectorXd>& y,
                         Eigen::Ref<Eigen::VectorXd> x) const {
  LARA_ASSERT(x.size() == dim() && y.size() == dim());
  for (Eigen::Index i = 0; i < dim(); ++i) x(i) = low_(i) + y(i) * width_(i);
}

Eigen::VectorXd BoxSpace::sample(Rng& rng) const {
  Eigen::VectorXd x(dim());
  for (Eigen::Index i = 0; i < dim(); ++i) x(i) = rng.uniform(low_(i), high_(i));
  return x;
}

bool operator==(const BoxSpace& a, const BoxSpace& b) {
  return a.low_.size() == b.low_.size() && a.low_ == b.low_ && a.high_ == b.high_;
}

BoxSpace product(const BoxSpace& a, const BoxSpace& b) {
  Eigen::VectorXd low(a.dim() + b.dim()), high(a.dim() + b.dim());
  low << a.low(), b.low();
  high << a.high(), b.high();
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(low.size()));
  for (Eigen::Index i = 0; i < a.dim(); ++i) names.push_back(a.name(i));
  for (Eigen::Index i = 0; i < b.dim(); ++i) names.push_back(b.name(i));
  return BoxSpace(std::move(low), std::move(high), std::move(names));
}

}  // namespace lara
