// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/case_based.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "lara/approx/registry.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"
#include "lara/core/rng.hpp"
#include "lara/memory/case_memory-inl.hpp"  // detail::squared_distance, neighbor_less: the memory's own order

namespace lara {
namespace {

// The m with m^n == cases, or 0 when there is none.
std::size_t grid_side(std::size_t cases, Eigen::Index n) {
  const auto guess = static_cast<std::size_t>(std::llround(std::pow(static_cast<double>(cases), 1.0 / static_cast<double>(n))));
  for (std::size_t m = guess > 1 ? guess - 1 : 1; m <= guess + 1; ++m) {
    std::size_t p = 1;
    for (Eigen::Index d = 0; d < n && p <= cases; ++d) p *= m;
    if (p == cases) return m;
  }
  return 0;
}

// The limits of the description, then what depends on the input dimension n.
void validate(const CaseBasedParams& p, Eigen::Index n) {
  validate_params(p);
  LARA_CHECK(p.placement != CasePlacement::grid || grid_side(p.cases, n) != 0, "case_based.cases must be m^", n,
             " for grid placement, got ", p.cases);
}

}  // namespace

void ParamTraits<CaseBasedParams>::check(const CaseBasedParams& p) {
  LARA_CHECK(p.k <= p.cases, "case_based.k must not exceed cases = ", p.cases, ", got ", p.k);
  LARA_CHECK(std::string(enum_name(p.placement)) != "?", "case_based.placement must be random or grid, got ",
             static_cast<int>(p.placement));
}

CaseBased::CaseBased(BoxSpace bounds, CaseBasedParams params, const Skewing& skewing)
    : Approximator(std::move(bounds), skewing), params_(params) {
  const Eigen::Index n = input_dim();
  validate(params_, n);
  const auto d = static_cast<std::size_t>(n);
  stride_ = params_.learn_gradient ? 1 + d : 1;
  inv_sigma_ = 1.0 / params_.sigma;
  inv_sigma2_ = inv_sigma_ * inv_sigma_;
  positions_.resize(params_.cases * d);
  if (params_.placement == CasePlacement::grid) {
    const std::size_t m = grid_side(params_.cases, n);
    for (std::size_t i = 0; i < params_.cases; ++i) {
      std::size_t rest = i;  // dimension 0 varies fastest
      for (std::size_t j = 0; j < d; ++j, rest /= m) {
        positions_[i * d + j] = (static_cast<double>(rest % m) + 0.5) / static_cast<double>(m);
      }
    }
  } else {
    Rng rng(params_.seed, stream_id("case-based placement"));
    for (double& x : positions_) x = rng.uniform();
  }
  theta_.assign(params_.cases * stride_, 0.0);
  for (std::size_t i = 0; i < params_.cases; ++i) theta_[i * stride_] = params_.initial_value;
  memory_ = detail::UnitCaseMemoryHandle(detail::make_unit_case_memory(n));
  for (std::size_t i = 0; i < params_.cases; ++i) memory_->insert(static_cast<std::uint32_t>(i), positions_.data() + i * d);
  scratch_.reserve(params_.k);
  revisited_.reserve(params_.k);
}

double CaseBased::kernel(const double* u, ActiveSet* out) const {
  std::vector<Neighbor>& nb = detail::thread_neighbor_scratch();
  memory_->k_nearest(u, params_.k, nb);
  return kernel_of(u, nb.data(), nb.size(), out);
}

double CaseBased::kernel_of(const double* u, const Neighbor* nb, std::size_t n, ActiveSet* out) const {
  double w[detail::kMaxKernelNeighbors];
  detail::normalised_kernel_weights(nb, n, inv_sigma2_, w);
  const auto d = static_cast<std::size_t>(input_dim());
  const bool gradient = params_.learn_gradient;
  double f = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<std::uint32_t>(nb[i].id);
    const double* theta = theta_.data() + c * stride_;
    const double* pos = positions_.data() + c * d;
    const auto base = static_cast<std::uint32_t>(c * stride_);
    double local = theta[0];
    if (out) out->push_back(base, w[i]);
    if (gradient) {
      for (std::size_t j = 0; j < d; ++j) {
        const double x = (u[j] - pos[j]) * inv_sigma_;
        local += theta[1 + j] * x;
        if (out) out->push_back(base + 1 + static_cast<std::uint32_t>(j), w[i] * x);
      }
    }
    f += w[i] * local;
  }
  return f;
}

double CaseBased::do_predict(const Eigen::Ref<const Eigen::VectorXd>& u) const { return kernel(u.data(), nullptr); }

void CaseBased::do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const {
  const Eigen::MatrixXd& mapped = static_cast<const DefaultTails&>(tails).unit;
  if (mapped.rows() == input_dim()) return Approximator::do_predict_prepared(u, tails, out);
  const std::vector<Neighbor>* nb = memory_->k_nearest_tails(u.data(), mapped, params_.k);
  const Eigen::Index head_dim = input_dim() - mapped.rows();
  for (Eigen::Index j = 0; j < mapped.cols(); ++j) {
    u.segment(head_dim, mapped.rows()) = mapped.col(j);  // the gradient terms read the whole input
    out[j] = kernel_of(u.data(), nb[j].data(), nb[j].size(), nullptr);
  }
}

void CaseBased::do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const {
  kernel(u.data(), &out);
}

double CaseBased::do_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const {
  return kernel(u.data(), &out);
}

void CaseBased::do_visit(const Eigen::Ref<const Eigen::VectorXd>& u) {
  if (params_.eta == 0.0) return;
  memory_->k_nearest(u.data(), params_.k, scratch_);
  double w[detail::kMaxKernelNeighbors];
  detail::normalised_kernel_weights(scratch_.data(), scratch_.size(), inv_sigma2_, w);
  const auto d = static_cast<std::size_t>(input_dim());
  const Eigen::Index n = input_dim();
  UnitPoint moved(n);
  for (std::size_t i = 0; i < scratch_.size(); ++i) {
    const auto c = static_cast<std::size_t>(scratch_[i].id);
    double* pos = positions_.data() + c * d;
    double* theta = theta_.data() + c * stride_;
    const double rate = params_.eta * w[i];
    for (std::size_t j = 0; j < d; ++j) {
      const double step = rate * (u[static_cast<Eigen::Index>(j)] - pos[j]);
      double x = pos[j] + step;
      x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);  // a convex step; this only guards rounding
      // Keep the local model v + g^T (u - c) unchanged as a function of u.
      if (params_.learn_gradient) theta[0] += theta[1 + j] * ((x - pos[j]) * inv_sigma_);
      moved(static_cast<Eigen::Index>(j)) = x;
    }
    memory_->move(static_cast<std::uint32_t>(c), moved.data());
    std::copy(moved.data(), moved.data() + d, pos);
  }
}

double CaseBased::do_visit_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) {
  do_visit(u);
  if (params_.eta == 0.0) return kernel(u.data(), &out);
  // Before the visit, every other case came after the k-th nearest in (squared distance, id)
  // order; the visit moved only the k nearest, each towards u. So when the farthest of them,
  // measured again with the memory's own formula (detail::squared_distance: dimension order,
  // from 0), still comes no later than the old k-th, they are the k nearest a query would
  // return. Rounding could in principle move one outward past a tie; then the query runs.
  const Eigen::Index d = input_dim();
  revisited_.clear();
  for (const Neighbor& nb : scratch_) {
    const double* p = positions_.data() + static_cast<std::size_t>(nb.id) * static_cast<std::size_t>(d);
    revisited_.push_back({nb.id, detail::squared_distance<Eigen::Dynamic>(u.data(), p, d)});
  }
  std::sort(revisited_.begin(), revisited_.end(), detail::neighbor_less);
  if (revisited_.empty() || detail::neighbor_less(scratch_.back(), revisited_.back())) return kernel(u.data(), &out);
  return kernel_of(u.data(), revisited_.data(), revisited_.size(), &out);
}

void CaseBased::do_update(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta) {
  double* theta = theta_.data();
  for (std::size_t i = 0; i < n; ++i) theta[index[i]] += alpha_delta * weight[i];
}

Eigen::VectorXd CaseBased::unit_position(std::uint32_t i) const {
  LARA_CHECK(i < size(), "CaseBased::unit_position: case ", i, " is not below size() = ", size());
  return Eigen::Map<const Eigen::VectorXd>(positions_.data() + i * static_cast<std::size_t>(input_dim()), input_dim());
}

Eigen::VectorXd CaseBased::position(std::uint32_t i) const { return input_map().unmap(unit_position(i)); }

double CaseBased::value(std::uint32_t i) const {
  LARA_CHECK(i < size(), "CaseBased::value: case ", i, " is not below size() = ", size());
  return theta_[i * stride_];
}

Eigen::VectorXd CaseBased::gradient(std::uint32_t i) const {
  LARA_CHECK(i < size(), "CaseBased::gradient: case ", i, " is not below size() = ", size());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(input_dim());
  if (params_.learn_gradient) {
    for (Eigen::Index j = 0; j < input_dim(); ++j) g(j) = theta_[i * stride_ + 1 + static_cast<std::size_t>(j)] * inv_sigma_;
  }
  return g;
}

std::string CaseBased::name() const {
  std::ostringstream s;
  s << "case-based(" << params_.cases << " cases, k=" << params_.k << ", sigma=" << params_.sigma
    << ", eta=" << params_.eta << (params_.learn_gradient ? ", gradients" : ", constants")
    << (params_.placement == CasePlacement::grid ? ", grid" : "") << (skewing().is_identity() ? ")" : ", skewed)");
  return s.str();
}

void CaseBased::write_payload(BinaryWriter& out) const {
  out.u64(params_.cases);
  out.u64(params_.k);
  out.f64(params_.sigma);
  out.f64(params_.eta);
  out.u8(params_.learn_gradient ? 1 : 0);
  out.u8(static_cast<std::uint8_t>(params_.placement));
  out.u64(params_.seed);
  out.f64(params_.initial_value);
  out.f64s(positions_);
  out.f64s(theta_);
}

std::function<void()> CaseBased::read_payload(BinaryReader& in, std::uint32_t /*version*/) {
  in.expect_equal("cases", in.u64("cases"), std::uint64_t{params_.cases}, "approximator");
  in.expect_equal("k", in.u64("k"), std::uint64_t{params_.k}, "approximator");
  in.expect_equal("sigma", in.f64("sigma"), params_.sigma, "approximator");
  in.expect_equal("eta", in.f64("eta"), params_.eta, "approximator");
  in.expect_equal("learn_gradient", int{in.u8("learn_gradient")}, params_.learn_gradient ? 1 : 0, "approximator");
  in.expect_equal("placement", int{in.u8("placement")}, static_cast<int>(params_.placement), "approximator");
  // The seed decided the first placement only, which the saved positions replace: it is taken
  // from the file (an agent of another seed may continue a saved one), not compared.
  const std::uint64_t seed = in.u64("seed");
  in.expect_equal("initial_value", in.f64("initial_value"), params_.initial_value, "approximator");
  const auto d = static_cast<std::size_t>(input_dim());
  struct State {
    std::vector<double> positions, theta;
    detail::UnitCaseMemoryHandle memory;
  };
  auto s = std::make_shared<State>();
  s->positions = in.f64s("positions");
  if (s->positions.size() != params_.cases * d) {
    in.fail(detail::concat("corrupt: ", s->positions.size(), " coordinates for ", params_.cases, " cases of dimension ", d));
  }
  for (double x : s->positions) {
    if (!(x >= 0.0 && x <= 1.0)) in.fail("corrupt: a case lies outside the unit box");
  }
  s->theta = in.f64s("parameters");
  if (s->theta.size() != theta_.size()) {
    in.fail(detail::concat("corrupt: ", s->theta.size(), " parameters, expected ", theta_.size()));
  }
  for (double v : s->theta) {
    if (!std::isfinite(v)) in.fail("corrupt: a case parameter is not finite");
  }
  s->memory = detail::UnitCaseMemoryHandle(detail::make_unit_case_memory(input_dim()));
  for (std::size_t i = 0; i < params_.cases; ++i) s->memory->insert(static_cast<std::uint32_t>(i), s->positions.data() + i * d);
  return [this, s, seed]() noexcept {
    params_.seed = seed;
    positions_.swap(s->positions);
    theta_.swap(s->theta);
    memory_.swap(s->memory);
  };
}

}  // namespace lara

LARA_REGISTRATION(approximator_case_based) {
  register_approximator(ApproximatorEntry::of<CaseBasedParams>(
      "case-based", "a fixed budget of self-organising cases with local linear models (thesis ch. 4.3)",
      std::function<std::unique_ptr<Approximator>(const CaseBasedParams&, const BoxSpace&, const Skewing&,
                                                  std::uint64_t)>(
          [](const CaseBasedParams& p, const BoxSpace& bounds, const Skewing& skewing, std::uint64_t owner_seed) {
            CaseBasedParams own = p;
            if (own.seed == 0) own.seed = owner_seed >> 1;  // within the field's range, [0, 2^63)
            return std::make_unique<CaseBased>(bounds, own, skewing);
          })));
}
