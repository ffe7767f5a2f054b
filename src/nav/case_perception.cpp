// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/nav/case_perception.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lara/core/check.hpp"

namespace lara {

void CasePerceptionParams::validate() const {
  validate_params(*this);
}

namespace {

// Adapting a case moves up to 2 * window - 1 of its windows by a fraction of a threshold at
// every step: rebuilding the tree whenever moves reach half its size (the memory's default)
// made the rebuilds three quarters of a SINS decision. The moved points stay enclosed by the
// widened split bounds, so queries remain exact with rarer rebuilds.
CaseMemoryParams index_params() {
  CaseMemoryParams p;
  p.leaf_size = 128;
  p.rebuild_fraction = 8.0;
  p.balance = 0.9;
  return p;
}

}  // namespace

CasePerception::CasePerception(Eigen::Index input_dim, Eigen::Index output_dim, int values_per_position,
                               const CasePerceptionParams& params)
    : input_dim_(input_dim),
      output_dim_(output_dim),
      values_(values_per_position),
      params_(params),
      index_(std::max<Eigen::Index>(1, input_dim) * (params.validate(), params.window), index_params()) {
  LARA_CHECK(input_dim >= 1 && input_dim <= 4096, "case_perception: input_dim must be in [1, 4096], got ", input_dim);
  LARA_CHECK(output_dim >= 0 && output_dim <= 4096, "case_perception: output_dim must be in [0, 4096], got ",
             output_dim);
  LARA_CHECK(values_per_position >= 0 && values_per_position <= 100000,
             "case_perception: values_per_position must be in [0, 100000], got ", values_per_position);
  scratch_.resize(input_dim_ * params_.window);
  query_.resize(input_dim_ * params_.window);
}

void CasePerception::set_params(const CasePerceptionParams& params) {
  params.validate();
  LARA_CHECK(params.window == params_.window, "case_perception.window cannot change (", params_.window, "), got ",
             params.window);
  LARA_CHECK(params.max_case_length == params_.max_case_length, "case_perception.max_case_length cannot change (",
             params_.max_case_length, "), got ", params.max_case_length);
  LARA_CHECK(params.shared_values == params_.shared_values, "case_perception.shared_values cannot change");
  LARA_CHECK(params.max_cases >= case_count(), "case_perception.max_cases must be at least the ", case_count(),
             " cases held, got ", params.max_cases);
  params_ = params;
}

void CasePerception::begin() {
  history_in_.clear();
  history_out_.clear();
  observed_ = false;
  match_ = CaseMatch{};
}

int CasePerception::case_length(int c) const {
  LARA_CHECK(c >= 0 && c < case_count(), "case_perception: case ", c, " out of range [0, ", case_count(), ")");
  return cases_[static_cast<std::size_t>(c)].length;
}

namespace {

void check_finite(const ConstVectorRef& v, Eigen::Index dim, const char* what) {
  LARA_CHECK(v.size() == dim, "case_perception: ", what, " must have ", dim, " entries, got ", v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    LARA_CHECK(std::isfinite(v(i)), "case_perception: ", what, "[", i, "] must be finite, got ", v(i));
  }
}

}  // namespace

void CasePerception::window_of(int c, int j, Eigen::VectorXd& out) const {
  const Case& k = cases_[static_cast<std::size_t>(c)];
  const int w = params_.window;
  // Oldest first: slot s holds position j - (w - 1 - s), padded with position 0.
  for (int s = 0; s < w; ++s) {
    const int p = std::max(0, j - (w - 1 - s));
    for (Eigen::Index d = 0; d < input_dim_; ++d) out(s * input_dim_ + d) = k.in[static_cast<std::size_t>(p * input_dim_ + d)];
  }
}

void CasePerception::history_window(Eigen::VectorXd& out) const {
  const int w = params_.window;
  const int n = static_cast<int>(history_in_.size());
  for (int s = 0; s < w; ++s) {
    // Slot s holds h_{t - (w - 1 - s)}, padded with the oldest entry kept.
    const int back = w - 1 - s;
    const int i = std::max(0, n - 1 - back);
    out.segment(s * input_dim_, input_dim_) = history_in_[static_cast<std::size_t>(i)];
  }
}

double CasePerception::distance(int c, int j) const {
  LARA_CHECK(c >= 0 && c < case_count() && j >= 0 && j < cases_[static_cast<std::size_t>(c)].length,
             "case_perception: no position ", j, " in case ", c);
  LARA_CHECK(!history_in_.empty(), "case_perception: distance needs a history (call observe first)");
  // Local vectors: const queries keep no scratch state (they may run concurrently).
  Eigen::VectorXd window(input_dim_ * params_.window), history(input_dim_ * params_.window);
  window_of(c, j, window);
  history_window(history);
  return std::sqrt((window - history).squaredNorm() / params_.window);
}

double CasePerception::similarity(double distance) const {
  const double r = distance / params_.match_threshold;
  return std::exp(-r * r);
}

// The history without its newest input against the case's last positions, as if the newest
// input were position `length` (file comment, "extending").
double CasePerception::extension_distance(int c) const {
  const Case& k = cases_[static_cast<std::size_t>(c)];
  const int n = static_cast<int>(history_in_.size());
  if (n < 2) return std::numeric_limits<double>::infinity();
  const int terms = std::max(1, params_.window - 1);
  double sum = 0.0;
  for (int back = 1; back <= terms; ++back) {
    const int i = std::max(0, n - 1 - back);
    const int p = std::max(0, k.length - back);
    const double* in = &k.in[static_cast<std::size_t>(p * input_dim_)];
    for (Eigen::Index d = 0; d < input_dim_; ++d) {
      const double e = history_in_[static_cast<std::size_t>(i)](d) - in[d];
      sum += e * e;
    }
  }
  return std::sqrt(sum / terms);
}

const CaseMatch& CasePerception::observe(const ConstVectorRef& input, bool learning) {
  check_finite(input, input_dim_, "input");
  LARA_CHECK(!observed_, "case_perception: observe called twice without learn or record in between");
  // Keep at least two inputs so that an extension of a one-input window can be checked.
  const std::size_t capacity = static_cast<std::size_t>(std::max(2, params_.window));
  if (history_in_.size() == capacity) {
    history_in_.erase(history_in_.begin());
    history_out_.erase(history_out_.begin());
  }
  history_in_.push_back(input);
  pending_ = input;
  observed_ = true;

  const CaseMatch previous = match_;
  match_ = CaseMatch{};
  if (cases_.empty()) {
    match_.distance = std::numeric_limits<double>::infinity();
    return match_;
  }
  if (previous.case_index >= 0 && previous.matched) {
    const int c = previous.case_index;
    const int next = previous.position + 1;
    const Case& k = cases_[static_cast<std::size_t>(c)];
    if (next < k.length) {
      const double d = distance(c, next);
      if (d <= params_.keep_threshold) {
        match_ = CaseMatch{c, next, d, true, true, false};
        return match_;
      }
    } else {
      // At the end: dwell there while the history still matches it; else, when learning,
      // continue past it if the history before the new input matched.
      const double here = distance(c, k.length - 1);
      if (here <= params_.keep_threshold) {
        match_ = CaseMatch{c, k.length - 1, here, true, true, false};
        return match_;
      }
      if (learning && k.length < params_.max_case_length) {
        const double d = extension_distance(c);
        if (d <= params_.keep_threshold) {
          match_ = CaseMatch{c, k.length, d, true, true, true};
          return match_;
        }
      }
    }
  }
  history_window(query_);
  index_.k_nearest(query_, 1, found_);
  const auto id = found_.front().id;
  const auto length = static_cast<std::uint64_t>(params_.max_case_length);
  match_.case_index = static_cast<int>(id / length);
  match_.position = static_cast<int>(id % length);
  match_.distance = std::sqrt(found_.front().squared_distance / params_.window);
  match_.matched = match_.distance <= params_.match_threshold;
  return match_;
}

CaseMatch CasePerception::best_match_brute_force() const {
  LARA_CHECK(!history_in_.empty(), "case_perception: best_match_brute_force needs a history (call observe first)");
  CaseMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  double best_squared = std::numeric_limits<double>::infinity();
  Eigen::VectorXd window(input_dim_ * params_.window), history(input_dim_ * params_.window);
  history_window(history);
  for (int c = 0; c < case_count(); ++c) {
    for (int j = 0; j < cases_[static_cast<std::size_t>(c)].length; ++j) {
      window_of(c, j, window);
      // Dimension order, as the case memory accumulates it: the same bits.
      double s = 0.0;
      for (Eigen::Index i = 0; i < history.size(); ++i) s += (history(i) - window(i)) * (history(i) - window(i));
      if (s < best_squared) {
        best_squared = s;
        best.case_index = c;
        best.position = j;
      }
    }
  }
  if (best.case_index >= 0) {
    best.distance = std::sqrt(best_squared / params_.window);
    best.matched = best.distance <= params_.match_threshold;
  }
  return best;
}

double CasePerception::adaptation_step(std::uint32_t adapted) const {
  const double h = params_.adaptation_half_life;
  if (h <= 0.0) return params_.adaptation_rate;
  return params_.adaptation_rate * h / (h + static_cast<double>(adapted));
}

void CasePerception::reindex(int c, int first, int last) {
  for (int j = std::max(0, first); j <= last; ++j) {
    window_of(c, j, scratch_);
    index_.move(id_of(c, j), scratch_);
  }
}

int CasePerception::append_position(int c, const double* input, const double* output, const double* values) {
  Case& k = cases_[static_cast<std::size_t>(c)];
  k.in.insert(k.in.end(), input, input + input_dim_);
  k.out.insert(k.out.end(), output, output + output_dim_);
  k.adapted.push_back(0);
  if (params_.shared_values && k.length > 0) {
    // The case's one value vector exists already.
  } else if (values) {
    k.values.insert(k.values.end(), values, values + values_);
  } else {
    k.values.insert(k.values.end(), static_cast<std::size_t>(values_), params_.initial_value);
  }
  const int j = k.length++;
  window_of(c, j, scratch_);
  index_.insert(id_of(c, j), scratch_);
  return j;
}

CaseEvent CasePerception::learn(const ConstVectorRef& output) {
  check_finite(output, output_dim_, "output");
  LARA_CHECK(observed_, "case_perception: learn needs an observe first");
  observed_ = false;
  history_out_.push_back(output);

  if (match_.extending) {
    const int c = match_.case_index;
    // The values of the position before, copied before the append reallocates.
    const Eigen::VectorXd before = values(c, match_.position - 1);
    append_position(c, pending_.data(), output.data(), before.data());
    match_.extending = false;
    return CaseEvent::Extended;
  }
  if (!match_.matched && case_count() < params_.max_cases) {
    Eigen::VectorXd inherited;
    const bool inherit = params_.inherit_values && match_.case_index >= 0;
    if (inherit) inherited = values(match_.case_index, match_.position);
    const int c = case_count();
    cases_.push_back(Case{});
    const int n = std::min({params_.window, params_.max_case_length, static_cast<int>(history_in_.size())});
    const std::size_t first = history_in_.size() - static_cast<std::size_t>(n);
    for (std::size_t i = first; i < history_in_.size(); ++i) {
      append_position(c, history_in_[i].data(), history_out_[i].data(), inherit ? inherited.data() : nullptr);
    }
    match_ = CaseMatch{c, n - 1, 0.0, true, false, false};
    return CaseEvent::Created;
  }
  if (match_.matched) {
    const int c = match_.case_index, j = match_.position;
    Case& k = cases_[static_cast<std::size_t>(c)];
    const int n = static_cast<int>(history_in_.size());
    const int span = std::min({params_.window, n, j + 1});
    for (int back = 0; back < span; ++back) {
      const auto at = static_cast<std::size_t>(j - back);
      double* in = &k.in[at * static_cast<std::size_t>(input_dim_)];
      const Eigen::VectorXd& h = history_in_[static_cast<std::size_t>(n - 1 - back)];
      const double rate = adaptation_step(k.adapted[at]);
      if (k.adapted[at] < std::numeric_limits<std::uint32_t>::max()) ++k.adapted[at];
      for (Eigen::Index d = 0; d < input_dim_; ++d) in[d] += rate * (h(d) - in[d]);
    }
    // data() + offset, not &out[offset]: with output_dim 0 the vector is empty.
    std::copy(output.data(), output.data() + output_dim_, k.out.data() + static_cast<std::size_t>(j * output_dim_));
    reindex(c, j - span + 1, std::min(k.length - 1, j + params_.window - 1));
    return CaseEvent::Adapted;
  }
  return CaseEvent::None;
}

void CasePerception::record(const ConstVectorRef& output) {
  check_finite(output, output_dim_, "output");
  LARA_CHECK(observed_, "case_perception: record needs an observe first");
  observed_ = false;
  history_out_.push_back(output);
  if (match_.extending) {
    // Nothing was appended: the case stays matched at its last position.
    match_.extending = false;
    --match_.position;
  }
}

Eigen::VectorXd CasePerception::input(int c, int j) const {
  LARA_CHECK(c >= 0 && c < case_count() && j >= 0 && j < cases_[static_cast<std::size_t>(c)].length,
             "case_perception: no position ", j, " in case ", c);
  return Eigen::Map<const Eigen::VectorXd>(&cases_[static_cast<std::size_t>(c)].in[static_cast<std::size_t>(j * input_dim_)],
                                           input_dim_);
}

Eigen::VectorXd CasePerception::output(int c, int j) const {
  LARA_CHECK(c >= 0 && c < case_count() && j >= 0 && j < cases_[static_cast<std::size_t>(c)].length,
             "case_perception: no position ", j, " in case ", c);
  return Eigen::Map<const Eigen::VectorXd>(
      cases_[static_cast<std::size_t>(c)].out.data() + static_cast<std::size_t>(j * output_dim_), output_dim_);
}

Eigen::Map<Eigen::VectorXd> CasePerception::values(int c, int j) {
  LARA_CHECK(c >= 0 && c < case_count() && j >= 0 && j < cases_[static_cast<std::size_t>(c)].length,
             "case_perception: no position ", j, " in case ", c);
  return Eigen::Map<Eigen::VectorXd>(
      cases_[static_cast<std::size_t>(c)].values.data() + static_cast<std::size_t>((params_.shared_values ? 0 : j) * values_), values_);
}

Eigen::Map<const Eigen::VectorXd> CasePerception::values(int c, int j) const {
  LARA_CHECK(c >= 0 && c < case_count() && j >= 0 && j < cases_[static_cast<std::size_t>(c)].length,
             "case_perception: no position ", j, " in case ", c);
  return Eigen::Map<const Eigen::VectorXd>(
      cases_[static_cast<std::size_t>(c)].values.data() + static_cast<std::size_t>((params_.shared_values ? 0 : j) * values_), values_);
}

int CasePerception::add_case(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs, const Eigen::MatrixXd& values) {
  LARA_CHECK(case_count() < params_.max_cases, "case_perception: the library is full (max_cases ", params_.max_cases, ")");
  LARA_CHECK(inputs.rows() == input_dim_ && inputs.cols() >= 1 && inputs.cols() <= params_.max_case_length,
             "case_perception: add_case inputs must be ", input_dim_, " x [1, ", params_.max_case_length, "], got ",
             inputs.rows(), " x ", inputs.cols());
  LARA_CHECK(outputs.rows() == output_dim_ && outputs.cols() == inputs.cols(), "case_perception: add_case outputs must be ",
             output_dim_, " x ", inputs.cols(), ", got ", outputs.rows(), " x ", outputs.cols());
  LARA_CHECK(values.size() == 0 || (values.rows() == values_ && values.cols() == inputs.cols()),
             "case_perception: add_case values must be empty or ", values_, " x ", inputs.cols(), ", got ", values.rows(),
             " x ", values.cols());
  LARA_CHECK(inputs.allFinite() && outputs.allFinite() && values.allFinite(),
             "case_perception: add_case needs finite inputs, outputs and values");
  const int c = case_count();
  cases_.push_back(Case{});
  for (Eigen::Index j = 0; j < inputs.cols(); ++j) {
    const Eigen::VectorXd in = inputs.col(j), out = outputs.col(j);
    Eigen::VectorXd v;
    if (values.size() > 0) v = values.col(j);
    append_position(c, in.data(), out.data(), values.size() > 0 ? v.data() : nullptr);
  }
  return c;
}

void CasePerception::write(BinaryWriter& out) const {
  out.u64(static_cast<std::uint64_t>(input_dim_));
  out.u64(static_cast<std::uint64_t>(output_dim_));
  out.u32(static_cast<std::uint32_t>(values_));
  out.u32(static_cast<std::uint32_t>(params_.window));
  out.u32(static_cast<std::uint32_t>(params_.max_case_length));
  out.u32(static_cast<std::uint32_t>(params_.max_cases));
  out.f64(params_.match_threshold);
  out.f64(params_.keep_threshold);
  out.f64(params_.adaptation_rate);
  out.f64(params_.adaptation_half_life);
  out.u8(params_.inherit_values ? 1 : 0);
  out.f64(params_.initial_value);
  out.u8(params_.shared_values ? 1 : 0);
  out.u32(static_cast<std::uint32_t>(cases_.size()));
  for (const Case& k : cases_) {
    out.u32(static_cast<std::uint32_t>(k.length));
    out.f64s(k.in);
    out.f64s(k.out);
    out.f64s(k.values);
    for (const std::uint32_t n : k.adapted) out.u32(n);
  }
}

CasePerception CasePerception::read(BinaryReader& in, std::uint32_t version) {
  const std::uint64_t input_dim = in.u64("input_dim"), output_dim = in.u64("output_dim");
  const std::uint32_t values = in.u32("values_per_position");
  if (input_dim < 1 || input_dim > 4096) in.fail(detail::concat("input_dim must be in [1, 4096], got ", input_dim));
  if (output_dim > 4096) in.fail(detail::concat("output_dim must be in [0, 4096], got ", output_dim));
  if (values > 100000) in.fail(detail::concat("values_per_position must be in [0, 100000], got ", values));
  CasePerceptionParams p;
  p.window = static_cast<int>(std::min<std::uint32_t>(in.u32("window"), 1u << 30));
  p.max_case_length = static_cast<int>(std::min<std::uint32_t>(in.u32("max_case_length"), 1u << 30));
  p.max_cases = static_cast<int>(std::min<std::uint32_t>(in.u32("max_cases"), 1u << 30));
  p.match_threshold = in.f64("match_threshold");
  p.keep_threshold = in.f64("keep_threshold");
  p.adaptation_rate = in.f64("adaptation_rate");
  // Version 1 had no half-life: its libraries adapted at the constant rate.
  p.adaptation_half_life = version >= 2 ? in.f64("adaptation_half_life") : 0.0;
  p.inherit_values = in.u8("inherit_values") != 0;
  p.initial_value = in.f64("initial_value");
  p.shared_values = in.u8("shared_values") != 0;
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    in.fail(e.what());
  }
  CasePerception out(static_cast<Eigen::Index>(input_dim), static_cast<Eigen::Index>(output_dim),
                     static_cast<int>(values), p);
  const std::uint32_t count = in.u32("case count");
  if (count > static_cast<std::uint32_t>(p.max_cases)) {
    in.fail(detail::concat("the library holds ", count, " cases, more than max_cases ", p.max_cases));
  }
  const auto di = static_cast<std::size_t>(input_dim), dout = static_cast<std::size_t>(output_dim);
  for (std::uint32_t c = 0; c < count; ++c) {
    const std::uint32_t length = in.u32("case length");
    if (length < 1 || length > static_cast<std::uint32_t>(p.max_case_length)) {
      in.fail(detail::concat("case ", c, " has length ", length, ", outside [1, max_case_length ", p.max_case_length,
                             "]"));
    }
    const std::vector<double> inputs = in.f64s("case inputs"), outputs = in.f64s("case outputs"),
                              stored = in.f64s("case values");
    const std::size_t n = length, value_columns = p.shared_values ? 1 : n;
    if (inputs.size() != n * di || outputs.size() != n * dout || stored.size() != value_columns * values) {
      in.fail(detail::concat("case ", c, " has ", inputs.size(), " inputs, ", outputs.size(), " outputs and ",
                             stored.size(), " values; its length ", length, " needs ", n * di, ", ", n * dout, " and ",
                             value_columns * values));
    }
    for (const std::vector<double>* v : {&inputs, &outputs, &stored}) {
      for (const double x : *v) {
        if (!std::isfinite(x)) in.fail(detail::concat("case ", c, " holds a non-finite number (", x, ")"));
      }
    }
    std::vector<std::uint32_t> adapted(n, 0);
    if (version >= 2) {
      for (std::uint32_t& a : adapted) a = in.u32("case adaptation count");
    }
    out.cases_.push_back(Case{});
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t vj = p.shared_values ? 0 : j;
      out.append_position(static_cast<int>(c), inputs.data() + j * di, outputs.data() + j * dout,
                          values > 0 ? stored.data() + vj * values : nullptr);
    }
    out.cases_.back().adapted = std::move(adapted);
  }
  return out;
}

std::string CasePerception::to_bytes() const {
  BinaryWriter w;
  write(w);
  return pack_binary(kKind, kFormatVersion, w);
}

CasePerception CasePerception::from_bytes(const std::string& bytes) {
  std::uint32_t version = 0;
  BinaryReader in = unpack_binary(bytes, kKind, kFormatVersion, &version);
  CasePerception out = read(in, version);
  in.expect_end();
  return out;
}

void CasePerception::save(const std::string& path) const {
  BinaryWriter w;
  write(w);
  save_binary(path, kKind, kFormatVersion, w);
}

CasePerception CasePerception::load(const std::string& path) {
  std::uint32_t version = 0;
  BinaryReader in = load_binary(path, kKind, kFormatVersion, &version);
  CasePerception out = read(in, version);
  in.expect_end();
  return out;
}

}  // namespace lara
