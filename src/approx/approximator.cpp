// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/approximator.hpp"

#include <cmath>

#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"

namespace lara {

double Approximator::predict(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  UnitPoint u;
  map_.map_checked(q, u, kind(), "predict");
  return do_predict(u);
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
