// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "agent_io.hpp"

#include "lara/core/check.hpp"

namespace lara::detail {

void write_box(BinaryWriter& out, const BoxSpace& box) {
  out.u64(static_cast<std::uint64_t>(box.dim()));
  out.vec(box.low());
  out.vec(box.high());
}

namespace {

// "[low_0, high_0] x [low_1, high_1] ...", for a shape mismatch message.
std::string box_text(const Eigen::VectorXd& low, const Eigen::VectorXd& high) {
  std::string text;
  for (Eigen::Index i = 0; i < low.size(); ++i) text += concat(i ? " x [" : "[", low(i), ", ", high(i), "]");
  return text;
}

}  // namespace

void expect_box(BinaryReader& in, const BoxSpace& mine, const char* field) {
  const std::uint64_t dim = in.u64(field);
  in.expect_equal(concat(field, " dimension"), dim, static_cast<std::uint64_t>(mine.dim()), "agent");
  const Eigen::VectorXd low = in.vec(field), high = in.vec(field);
  if (low.size() != mine.dim() || high.size() != mine.dim()) {
    in.fail(concat("corrupt: the bounds of ", field, " do not have ", dim, " entries"));
  }
  if (low != mine.low() || high != mine.high()) {
    in.fail_mismatch(concat("bounds of ", field), box_text(low, high), box_text(mine.low(), mine.high()), "agent");
  }
}

void expect_f64(BinaryReader& in, double mine, const char* field) {
  in.expect_equal(field, in.f64(field), mine, "agent");
}

void expect_i64(BinaryReader& in, std::int64_t mine, const char* field) {
  in.expect_equal(field, in.i64(field), mine, "agent");
}

void write_search(BinaryWriter& out, const ActionSearchParams& p) {
  out.i64(static_cast<std::int64_t>(p.candidates));
  out.i64(p.count);
  out.i64(p.refine_iterations);
  out.i64(static_cast<std::int64_t>(p.exploration));
  out.f64(p.epsilon);
  out.f64(p.temperature);
}

void expect_search(BinaryReader& in, const ActionSearchParams& mine, const std::string& prefix) {
  const auto field = [&prefix](const char* name) { return prefix + "." + name; };
  expect_i64(in, static_cast<std::int64_t>(mine.candidates), field("candidates").c_str());
  expect_i64(in, mine.count, field("count").c_str());
  expect_i64(in, mine.refine_iterations, field("refine_iterations").c_str());
  expect_i64(in, static_cast<std::int64_t>(mine.exploration), field("exploration").c_str());
  expect_f64(in, mine.epsilon, field("epsilon").c_str());
  expect_f64(in, mine.temperature, field("temperature").c_str());
}

void write_rng(BinaryWriter& out, const Rng& rng) {
  const Rng::State s = rng.state();
  for (std::uint64_t w : s.words) out.u64(w);
  out.u64(s.seed);
  out.u64(s.stream);
}

Rng::State read_rng(BinaryReader& in) {
  Rng::State s;
  for (std::uint64_t& w : s.words) w = in.u64("random state");
  s.seed = in.u64("random seed");
  s.stream = in.u64("random stream");
  if (!Rng::valid_state(s.words)) in.fail("corrupt: the random state is all zero");
  return s;
}

bool read_flag(BinaryReader& in, const char* field) {
  const std::uint8_t v = in.u8(field);
  if (v > 1) in.fail(concat("corrupt: ", field, " is ", static_cast<int>(v), ", not 0 or 1"));
  return v == 1;
}

void write_matrix(BinaryWriter& out, const Eigen::MatrixXd& m) {
  out.u64(static_cast<std::uint64_t>(m.rows()));
  out.u64(static_cast<std::uint64_t>(m.cols()));
  out.f64s(m.data(), static_cast<std::size_t>(m.size()));
}

Eigen::MatrixXd read_matrix(BinaryReader& in, const char* field) {
  const std::uint64_t rows = in.u64(field), cols = in.u64(field);
  const std::vector<double> data = in.f64s(field);
  if (rows > (std::uint64_t{1} << 20) || cols > (std::uint64_t{1} << 20) || rows * cols != data.size()) {
    in.fail(concat("corrupt: ", field, " is ", rows, " x ", cols, " with ", data.size(), " entries"));
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < data.size(); ++i) m.data()[i] = data[i];
  return m;
}

}  // namespace lara::detail
