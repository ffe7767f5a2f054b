// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/approximator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"

namespace lara {
namespace {

// Clears `out`, gives it room for `need` entries (its capacity is kept from call to call, so
// steady-state calls never allocate), runs `fill` and checks what it left; returns fill's value.
template <class Fill>
auto fill_active_set(ActiveSet& out, std::size_t need, Fill&& fill) {
  out.clear();
  if (out.index.capacity() < need || out.weight.capacity() < need) out.reserve(need);
  if constexpr (std::is_void_v<std::invoke_result_t<Fill&>>) {
    fill();
    LARA_ASSERT(out.index.size() == out.weight.size() && out.size() <= need);
  } else {
    const auto value = fill();
    LARA_ASSERT(out.index.size() == out.weight.size() && out.size() <= need);
    return value;
  }
}

}  // namespace

double Approximator::predict(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  UnitPoint u;
  map_.map_checked(q, u, kind(), "predict");
  return do_predict(u);
}

void Approximator::predict_tails(const Eigen::Ref<const Eigen::VectorXd>& head,
                                 const Eigen::Ref<const Eigen::MatrixXd>& tails, double* out) const {
  const Eigen::Index n = input_dim(), nh = head.size();
  if (nh + tails.rows() != n || !head.allFinite() || !tails.allFinite()) {
    // Name the first bad entry of the first bad input, through the usual message.
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nh + tails.rows());
    q.head(nh) = head;
    for (Eigen::Index j = 0; j < std::max<Eigen::Index>(tails.cols(), 1); ++j) {
      if (tails.cols() > 0) q.tail(tails.rows()) = tails.col(j);
      map_.validate(q, kind(), "predict_tails");
    }
  }
  UnitPoint u(n);
  for (Eigen::Index d = 0; d < nh; ++d) u(d) = map_.map_coord(d, head(d));
  do_predict_tails(u, nh, tails, out);
}

void Approximator::do_predict_tails(UnitPoint& u, Eigen::Index head_dim, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                                    double* out) const {
  for (Eigen::Index j = 0; j < tails.cols(); ++j) {
    for (Eigen::Index r = 0; r < tails.rows(); ++r) u(head_dim + r) = map_.map_coord(head_dim + r, tails(r, j));
    out[j] = do_predict(u);
  }
}

std::unique_ptr<PreparedTails> Approximator::prepare_tails(const Eigen::Ref<const Eigen::MatrixXd>& tails) const {
  LARA_CHECK(tails.rows() >= 1 && tails.rows() <= input_dim(), kind(), " prepare_tails: tails must have 1 to ",
             input_dim(), " rows, got ", tails.rows());
  for (Eigen::Index j = 0; j < tails.cols(); ++j) {
    for (Eigen::Index r = 0; r < tails.rows(); ++r) {
      LARA_CHECK(std::isfinite(tails(r, j)), kind(), " prepare_tails: tails(", r, ", ", j, ") must be finite, got ",
                 tails(r, j));
    }
  }
  return do_prepare_tails(tails);
}

void Approximator::predict_prepared(const Eigen::Ref<const Eigen::VectorXd>& head, const PreparedTails& tails,
                                    double* out) const {
  LARA_CHECK(tails.owner_ == this, kind(), " predict_prepared: the tails were prepared by another approximator");
  const Eigen::Index n = input_dim(), nh = head.size();
  LARA_CHECK(nh + tails.tail_dim() == n, kind(), " predict_prepared: head must have ", n - tails.tail_dim(),
             " entries, got ", nh);
  if (!head.allFinite()) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
    q.head(nh) = head;
    map_.validate(q, kind(), "predict_prepared");
  }
  UnitPoint u(n);
  for (Eigen::Index d = 0; d < nh; ++d) u(d) = map_.map_coord(d, head(d));
  do_predict_prepared(u, tails, out);
}

std::unique_ptr<PreparedTails> Approximator::do_prepare_tails(const Eigen::Ref<const Eigen::MatrixXd>& tails) const {
  const Eigen::Index head_dim = input_dim() - tails.rows();
  Eigen::MatrixXd unit(tails.rows(), tails.cols());
  for (Eigen::Index j = 0; j < tails.cols(); ++j) {
    for (Eigen::Index r = 0; r < tails.rows(); ++r) unit(r, j) = map_.map_coord(head_dim + r, tails(r, j));
  }
  return std::make_unique<DefaultTails>(this, std::move(unit));
}

void Approximator::do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const {
  const auto& mapped = static_cast<const DefaultTails&>(tails).unit;
  const Eigen::Index head_dim = input_dim() - mapped.rows();
  for (Eigen::Index j = 0; j < mapped.cols(); ++j) {
    for (Eigen::Index r = 0; r < mapped.rows(); ++r) u(head_dim + r) = mapped(r, j);
    out[j] = do_predict(u);
  }
}

double Approximator::predict_mapped(const UnitPoint& u) const {
  LARA_CHECK(u.size() == input_dim(), kind(), " predict_mapped: u must have ", input_dim(), " entries, got ", u.size());
  return do_predict(u);
}

void Approximator::visit_mapped(const UnitPoint& u) {
  LARA_CHECK(u.size() == input_dim(), kind(), " visit_mapped: u must have ", input_dim(), " entries, got ", u.size());
  do_visit(u);
}

void Approximator::active_set_mapped(const UnitPoint& u, ActiveSet& out) const {
  LARA_CHECK(u.size() == input_dim(), kind(), " active_set_mapped: u must have ", input_dim(), " entries, got ",
             u.size());
  fill_active_set(out, max_active_size(), [&] { do_active_set(u, out); });
}

double Approximator::visit_evaluate_mapped(const UnitPoint& u, ActiveSet& out) {
  LARA_CHECK(u.size() == input_dim(), kind(), " visit_evaluate_mapped: u must have ", input_dim(), " entries, got ",
             u.size());
  return fill_active_set(out, max_active_size(), [&] { return do_visit_evaluate(u, out); });
}

void Approximator::active_set(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const {
  UnitPoint u;
  map_.map_checked(q, u, kind(), "active_set");
  fill_active_set(out, max_active_size(), [&] { do_active_set(u, out); });
}

double Approximator::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const {
  UnitPoint u;
  map_.map_checked(q, u, kind(), "evaluate");
  return fill_active_set(out, max_active_size(), [&] { return do_evaluate(u, out); });
}

void Approximator::visit(const Eigen::Ref<const Eigen::VectorXd>& q) {
  UnitPoint u;
  map_.map_checked(q, u, kind(), "visit");
  do_visit(u);
}

void Approximator::update(const ActiveSet& set, double alpha_delta) {
  LARA_CHECK(set.index.size() == set.weight.size(), kind(), " update: the set has ", set.index.size(),
             " indices but ", set.weight.size(), " weights");
  update(set.index.data(), set.weight.data(), set.index.size(), alpha_delta);
}

void Approximator::update(const std::uint32_t* index, const double* weight, std::size_t n,
                          double alpha_delta) {
  check_update(index, n, alpha_delta, "update");
  check_increments(index, weight, n, alpha_delta, "update");
  do_update(index, weight, n, alpha_delta);
}

void Approximator::check_update(const std::uint32_t* index, std::size_t n, double alpha_delta, const char* op) const {
  LARA_CHECK(std::isfinite(alpha_delta), kind(), " ", op, ": alpha_delta must be finite, got ", alpha_delta);
  // One branch-free (vectorisable) pass counting bad indices keeps the check cheap and the
  // update atomic; the first bad index is looked up only to report it.
  const std::size_t count = parameter_count();
  if (count <= UINT32_MAX) {
    const auto limit = static_cast<std::uint32_t>(count);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < n; ++i) bad += index[i] >= limit ? 1 : 0;
    if (bad > 0) {
      std::size_t i = 0;
      while (index[i] < limit) ++i;
      LARA_CHECK(false, kind(), " ", op, ": index ", index[i], " (entry ", i, ") is not below parameter_count() = ",
                 count);
    }
  }
}

void Approximator::check_increments(const std::uint32_t* index, const double* weight, std::size_t n,
                                    double alpha_delta, const char* op) const {
  for (std::size_t i = 0; i < n; ++i) {
    const double before = do_parameter(index[i]);
    const double after = before + alpha_delta * weight[i];
    if (!std::isfinite(after)) {
      throw std::domain_error(detail::concat(kind(), " ", op, ": parameter ", index[i], " would become ", after,
                                             " (", before, " + ", alpha_delta, " * ", weight[i],
                                             "); the update is refused and nothing changed"));
    }
  }
}

double Approximator::parameter(std::uint32_t index) const {
  LARA_CHECK(index < parameter_count(), kind(), " parameter: index ", index,
             " is not below parameter_count() = ", parameter_count());
  return do_parameter(index);
}

std::string Approximator::to_bytes() const {
  // The loaders refuse non-finite parameters, so the writer does too: what is saved loads.
  const std::size_t count = parameter_count();
  for (std::size_t i = 0; i < count; ++i) {
    const double v = do_parameter(static_cast<std::uint32_t>(i));
    if (!std::isfinite(v)) {
      throw std::domain_error(detail::concat(kind(), " to_bytes: parameter ", i, " is ", v,
                                             " (the values have diverged); a non-finite state cannot be saved"));
    }
  }
  BinaryWriter out;
  map_.write(out);
  write_payload(out);
  return pack_binary(kind(), format_version(), out);
}

void Approximator::load_from(BinaryReader in, std::uint32_t version) {
  map_.expect_same(in);
  const std::function<void()> commit = read_payload(in, version);
  in.expect_end();
  commit();
}

void Approximator::from_bytes(const std::string& bytes) {
  std::uint32_t version = 0;
  BinaryReader in = unpack_binary(bytes, kind(), format_version(), &version, "bytes");
  load_from(std::move(in), version);
}

void Approximator::save(const std::string& path) const {
  BinaryWriter out;
  map_.write(out);
  write_payload(out);
  save_binary(path, kind(), format_version(), out);
}

void Approximator::load(const std::string& path) {
  std::uint32_t version = 0;
  BinaryReader in = load_binary(path, kind(), format_version(), &version);
  load_from(std::move(in), version);
}

}  // namespace lara
