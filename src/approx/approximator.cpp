// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/approximator.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"

namespace lara {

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

void Approximator::active_set(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const {
  UnitPoint u;
  map_.map_checked(q, u, kind(), "active_set");
  out.clear();
  const std::size_t need = max_active_size();
  if (out.index.capacity() < need || out.weight.capacity() < need) out.reserve(need);
  do_active_set(u, out);
  LARA_ASSERT(out.index.size() == out.weight.size() && out.size() <= need);
}

double Approximator::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const {
  UnitPoint u;
  map_.map_checked(q, u, kind(), "evaluate");
  out.clear();
  const std::size_t need = max_active_size();
  if (out.index.capacity() < need || out.weight.capacity() < need) out.reserve(need);
  const double f = do_evaluate(u, out);
  LARA_ASSERT(out.index.size() == out.weight.size() && out.size() <= need);
  return f;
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
  LARA_CHECK(std::isfinite(alpha_delta), kind(), " update: alpha_delta must be finite, got ", alpha_delta);
  // One branch-free pass for the largest index keeps the check cheap and the update atomic.
  std::uint32_t largest = 0;
  for (std::size_t i = 0; i < n; ++i) largest = index[i] > largest ? index[i] : largest;
  LARA_CHECK(n == 0 || largest < parameter_count(), kind(), " update: index ", largest,
             " is not below parameter_count() = ", parameter_count());
  do_update(index, weight, n, alpha_delta);
}

double Approximator::parameter(std::uint32_t index) const {
  LARA_CHECK(index < parameter_count(), kind(), " parameter: index ", index,
             " is not below parameter_count() = ", parameter_count());
  return do_parameter(index);
}

std::string Approximator::to_bytes() const {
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
