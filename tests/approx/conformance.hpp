// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The approximator conformance battery (SPEC section 4; STYLE "a conformance battery run over
// every approximator"). One set of checks, parameterised by a Spec — a factory and the
// properties the approximator documents — run as Catch2 SECTIONs from one TEST_CASE per
// approximator configuration:
//
//   TEST_CASE("conformance: my approximator", "[unit][conformance]") {
//     lara::conformance::Spec spec;
//     spec.label = "instance-based k=4";
//     spec.make = [] { return std::make_unique<lara::InstanceBased>(bounds(), params()); };
//     spec.make_other_shape = [] { ... same kind(), another shape ... };
//     spec.weight_sum = 1.0;             // normalised kernel weights
//     spec.visit_tolerance = 1e-12;      // a new case takes the current prediction
//     spec.make_fit = [] { ... a 2-D approximator over [-1, 1]^2 ... };
//     spec.fit_rmse_bound = 0.05;        // measured, with a margin
//     lara::conformance::run(spec);
//   }
//
// Every check follows the learner's protocol of approximator.hpp (visit, then active_set, then
// update with alpha * step_size_scale() * delta). Link alloc_counter.cpp into the executable.
#pragma once

#include <catch2/catch.hpp>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "lara/approx/approximator.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/rng.hpp"

namespace lara::conformance {

/// One approximator configuration and the properties it documents.
struct Spec {
  /// Shown in failure messages and used in temporary file names.
  std::string label;
  /// A fresh approximator; every call must give an identical one (equal to_bytes()).
  std::function<std::unique_ptr<Approximator>()> make;
  /// Optional: an approximator of the same kind() but another shape (resolution, tilings,
  /// bounds, capacity, ...). Loading make()'s bytes into it must fail with a message containing
  /// "shape mismatch" and leave it unchanged.
  std::function<std::unique_ptr<Approximator>()> make_other_shape;
  /// f(q) == sum_i w_i theta_i over the active set, theta_i = parameter(index_i).
  bool linear = true;
  /// Every active-set weight is >= 0.
  bool nonnegative_weights = true;
  /// The documented sum of the active-set weights (NaN: not fixed).
  double weight_sum = std::numeric_limits<double>::quiet_NaN();
  /// Largest change of predict(q) that visit(q) may cause (infinity: not checked; 0 for the
  /// approximators whose visit() leaves values alone).
  double visit_tolerance = 0.0;
  /// visit() may allocate (it moves cases in the memory, whose rebuilds allocate); the
  /// allocation check then measures predict, active_set, evaluate and update without it.
  bool visit_may_allocate = false;
  /// Optional: a 2-D approximator over [-1, 1]^2 to fit sin(pi x) cos(pi y).
  std::function<std::unique_ptr<Approximator>()> make_fit;
  /// The RMSE the fit must reach on a 41 x 41 grid (a measured figure plus a margin).
  double fit_rmse_bound = 0.0;
  /// Training samples (uniform, seeded), epochs over them and the step size alpha of the fit.
  int fit_samples = 2000;
  int fit_epochs = 20;
  double fit_alpha = 0.3;
};

namespace detail {

inline double target_function(const Eigen::VectorXd& q) {
  double s = 0.0;
  for (Eigen::Index d = 0; d < q.size(); ++d) s += std::sin(1.3 * q(d) + static_cast<double>(d));
  return s;
}

/// A point inside the bounds.
inline Eigen::VectorXd inside(const Approximator& a, Rng& rng) { return a.bounds().sample(rng); }

/// A point with at least one coordinate outside the bounds (by up to three widths).
inline Eigen::VectorXd outside(const Approximator& a, Rng& rng) {
  Eigen::VectorXd q = inside(a, rng);
  const BoxSpace& b = a.bounds();
  const auto forced = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(q.size())));
  for (Eigen::Index d = 0; d < q.size(); ++d) {
    if (d != forced && !rng.bernoulli(0.5)) continue;
    const double w = b.width()(d) > 0.0 ? b.width()(d) : 1.0;
    q(d) = rng.bernoulli(0.5) ? b.low()(d) - (1e-9 + 3.0 * rng.uniform()) * w
                              : b.high()(d) + (1e-9 + 3.0 * rng.uniform()) * w;
  }
  return q;
}

/// `steps` learner steps toward target_function at random inputs.
inline void train(Approximator& a, Rng& rng, int steps, double alpha = 0.5) {
  ActiveSet set;
  for (int i = 0; i < steps; ++i) {
    const Eigen::VectorXd q = inside(a, rng);
    a.visit(q);
    a.active_set(q, set);
    a.update(set, alpha * a.step_size_scale() * (target_function(q) - a.predict(q)));
  }
}

/// Bitwise equality of doubles (distinguishes -0 and +0; NaN equals the same NaN).
inline bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

/// The pieces of a lara binary container (binary_io.hpp).
struct Container {
  std::string kind;
  std::uint32_t version = 0;
  std::string payload;
};

inline std::uint64_t read_le(const std::string& s, std::size_t pos, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint64_t{static_cast<unsigned char>(s.at(pos + static_cast<std::size_t>(i)))} << (8 * i);
  return v;
}

inline Container split(const std::string& bytes) {
  Container c;
  std::size_t pos = 8 + 4;  // magic, container version
  const auto kind_len = static_cast<std::size_t>(read_le(bytes, pos, 4));
  pos += 4;
  c.kind = bytes.substr(pos, kind_len);
  pos += kind_len;
  c.version = static_cast<std::uint32_t>(read_le(bytes, pos, 4));
  pos += 4;
  const auto len = static_cast<std::size_t>(read_le(bytes, pos, 8));
  pos += 8;
  c.payload = bytes.substr(pos, len);
  return c;
}

/// A valid container (correct lengths and checksum) around any payload.
inline std::string join(const Container& c) {
  BinaryWriter w;
  for (char ch : c.payload) w.u8(static_cast<std::uint8_t>(ch));
  return pack_binary(c.kind, c.version, w);
}

inline std::string temp_path(const std::string& label, const char* what) {
  std::string name = "lara_conformance_";
  for (char ch : label) name += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return name + "_" + what + ".bin";
}

/// Predictions of `a` and `b` agree bit for bit at inside and outside points.
inline void check_same_predictions(const Approximator& a, const Approximator& b, std::uint64_t seed) {
  Rng rng(seed, stream_id("same-predictions"));
  int differing = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = i % 3 == 2 ? outside(a, rng) : inside(a, rng);
    if (!same_bits(a.predict(q), b.predict(q))) ++differing;
  }
  CHECK(differing == 0);
}

inline double fit_rmse(const Spec& spec) {
  std::unique_ptr<Approximator> a = spec.make_fit();
  REQUIRE(a->input_dim() == 2);
  constexpr double kPi = 3.141592653589793238462643383279502884;
  const auto f = [](double x, double y) { return std::sin(kPi * x) * std::cos(kPi * y); };
  Rng rng(7, stream_id("fit"));
  std::vector<Eigen::Vector2d> xs;
  for (int i = 0; i < spec.fit_samples; ++i) xs.emplace_back(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
  ActiveSet set;
  for (int e = 0; e < spec.fit_epochs; ++e) {
    for (const Eigen::Vector2d& x : xs) {
      a->visit(x);
      a->active_set(x, set);
      a->update(set, spec.fit_alpha * a->step_size_scale() * (f(x(0), x(1)) - a->predict(x)));
    }
  }
  double sq = 0.0;
  int n = 0;
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 40; ++j) {
      const Eigen::Vector2d x(-1.0 + i / 20.0, -1.0 + j / 20.0);
      const double e = a->predict(x) - f(x(0), x(1));
      sq += e * e;
      ++n;
    }
  }
  return std::sqrt(sq / n);
}

}  // namespace detail

/// Runs every check on `spec` as a Catch2 SECTION of the calling TEST_CASE.
inline void run(const Spec& spec) {
  using detail::inside;
  using detail::outside;
  using detail::same_bits;
  using detail::train;
  REQUIRE(spec.make);
  INFO("approximator: " << spec.label);
  std::unique_ptr<Approximator> a = spec.make();
  const Eigen::Index n = a->input_dim();
  Rng rng(1234, stream_id(spec.label));

  SECTION("reports a consistent shape, and make() is deterministic") {
    CHECK(n >= 1);
    CHECK(a->bounds().dim() == n);
    CHECK(a->skewing().dim() == n);
    CHECK(a->step_size_scale() > 0.0);
    CHECK(a->step_size_scale() <= 1.0);
    CHECK(a->size() <= a->capacity());
    CHECK(a->parameter_count() >= 1);
    CHECK(a->max_active_size() >= 1);
    CHECK_FALSE(a->name().empty());
    CHECK_FALSE(a->kind().empty());
    CHECK(spec.make()->to_bytes() == a->to_bytes());
    CHECK_THROWS_AS(a->parameter(static_cast<std::uint32_t>(a->parameter_count())), std::invalid_argument);
  }

  SECTION("active sets: valid indices, documented weights, cleared before filling") {
    train(*a, rng, 300);
    ActiveSet set;
    set.push_back(0, -123.0);  // stale contents must be discarded
    for (int i = 0; i < 200; ++i) {
      const Eigen::VectorXd q = inside(*a, rng);
      a->visit(q);
      a->active_set(q, set);
      REQUIRE(set.index.size() == set.weight.size());
      CHECK(set.size() >= 1);
      CHECK(set.size() <= a->max_active_size());
      for (std::size_t k = 0; k < set.size(); ++k) {
        CHECK(set.index[k] < a->parameter_count());
        CHECK(std::isfinite(set.weight[k]));
        if (spec.nonnegative_weights) CHECK(set.weight[k] >= 0.0);
      }
      if (!std::isnan(spec.weight_sum)) {
        CHECK(set.weight_sum() == Approx(spec.weight_sum).epsilon(1e-12));
      }
    }
  }

  SECTION("evaluate returns exactly predict and fills exactly the active set") {
    train(*a, rng, 300);
    ActiveSet set, expected;
    int differing = 0;
    for (int i = 0; i < 200; ++i) {
      const Eigen::VectorXd q = i % 4 == 3 ? outside(*a, rng) : inside(*a, rng);
      a->visit(q);
      a->active_set(q, expected);
      if (!same_bits(a->evaluate(q, set), a->predict(q))) ++differing;
      if (set.index != expected.index || set.weight != expected.weight) ++differing;
      // The mapped calls are the same calls on the input mapped once.
      UnitPoint u;
      a->map_input(q, u);
      if (!same_bits(a->predict_mapped(u), a->predict(q))) ++differing;
      a->active_set_mapped(u, set);
      if (set.index != expected.index || set.weight != expected.weight) ++differing;
    }
    CHECK(differing == 0);
    {
      // visit_evaluate_mapped is visit then evaluate, on inputs near stored cases (a memory's
      // visit then only marks them) and far from them (it stores or moves cases).
      std::unique_ptr<Approximator> b = a->clone();
      int fused_differing = 0;
      for (int i = 0; i < 200; ++i) {
        const Eigen::VectorXd q = i % 4 == 3 ? outside(*a, rng) : inside(*a, rng);
        UnitPoint u;
        a->map_input(q, u);
        a->visit(q);
        const double f = a->evaluate(q, expected);
        const double g = b->visit_evaluate_mapped(u, set);
        if (!same_bits(f, g) || set.index != expected.index || set.weight != expected.weight) ++fused_differing;
        if (i % 2 == 1) {  // a revisit
          a->visit(q);
          if (!same_bits(b->visit_evaluate_mapped(u, set), a->predict(q))) ++fused_differing;
        }
      }
      CHECK(fused_differing == 0);
      CHECK(a->to_bytes() == b->to_bytes());
      UnitPoint short_u(1);
      if (a->input_dim() > 1) CHECK_THROWS_WITH(b->visit_evaluate_mapped(short_u, set),
                                                Catch::Matchers::Contains("visit_evaluate_mapped"));
    }
    {
      std::unique_ptr<Approximator> b = a->clone();
      const Eigen::VectorXd q = inside(*a, rng);
      UnitPoint u;
      b->map_input(q, u);
      a->visit(q);
      b->visit_mapped(u);
      CHECK(a->to_bytes() == b->to_bytes());
      UnitPoint short_u(1);
      if (a->input_dim() > 1) CHECK_THROWS_WITH(a->predict_mapped(short_u), Catch::Matchers::Contains("predict_mapped"));
    }
    Eigen::VectorXd bad = inside(*a, rng);
    bad(0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(a->evaluate(bad, set), Catch::Matchers::Contains("q[0]"));
  }

  SECTION("a visit after predict_prepared equals a visit after none") {
    // A memory-based approximator remembers the candidates' neighbours of its last
    // predict_prepared for the visit of the chosen pair; the visits must come out as if
    // queried afresh, also when the memory changed in between.
    train(*a, rng, 300);
    const Eigen::Index n = a->input_dim();
    std::unique_ptr<Approximator> b = a->clone();      // the same visits, never predicting
    std::unique_ptr<Approximator> other = a->clone();  // predicts elsewhere between them
    Eigen::MatrixXd tails(1, 5);
    for (Eigen::Index j = 0; j < tails.cols(); ++j) tails(0, j) = inside(*a, rng)(n - 1);
    const std::unique_ptr<PreparedTails> prepared = a->prepare_tails(tails);
    const std::unique_ptr<PreparedTails> other_prepared = other->prepare_tails(tails);
    int differing = 0;
    ActiveSet set_a, set_b;
    for (int round = 0; round < 200; ++round) {
      const Eigen::VectorXd h = (round % 4 == 3 ? outside(*a, rng) : inside(*a, rng)).head(n - 1);
      double out[5];
      a->predict_prepared(h, *prepared, out);
      if (round % 3 == 1) {  // the memory changes between the prediction and the visit
        const Eigen::VectorXd elsewhere = outside(*a, rng);
        a->visit(elsewhere);
        b->visit(elsewhere);
      }
      Eigen::VectorXd q(n);
      q << h, tails.col(round % 5);
      a->visit(q);
      other->predict_prepared(inside(*a, rng).head(n - 1), *other_prepared, out);
      b->visit(q);
      if (!same_bits(a->evaluate(q, set_a), b->evaluate(q, set_b))) ++differing;
      if (set_a.index != set_b.index || set_a.weight != set_b.weight) ++differing;
    }
    CHECK(differing == 0);
    CHECK(a->to_bytes() == b->to_bytes());
  }

  SECTION("predict_tails equals predict on every assembled input, for every split") {
    train(*a, rng, 300);
    const Eigen::Index n = a->input_dim();
    int differing = 0;
    for (Eigen::Index head = 0; head <= n; ++head) {
      for (int round = 0; round < 20; ++round) {
        const Eigen::VectorXd h = (round % 4 == 3 ? outside(*a, rng) : inside(*a, rng)).head(head);
        Eigen::MatrixXd tails(n - head, 7);
        for (Eigen::Index j = 0; j < tails.cols(); ++j) {
          tails.col(j) = (j % 3 == 2 ? outside(*a, rng) : inside(*a, rng)).tail(n - head);
        }
        double out[7], prepared_out[7];
        a->predict_tails(h, tails, out);
        if (head < n) {
          const std::unique_ptr<PreparedTails> prepared = a->prepare_tails(tails);
          a->predict_prepared(h, *prepared, prepared_out);
        }
        for (Eigen::Index j = 0; j < tails.cols(); ++j) {
          Eigen::VectorXd q(n);
          q << h, tails.col(j);
          if (!same_bits(out[j], a->predict(q))) ++differing;
          if (head < n && !same_bits(prepared_out[j], out[j])) ++differing;
        }
      }
    }
    CHECK(differing == 0);
    const Eigen::VectorXd h = inside(*a, rng).head(n - 1);
    Eigen::MatrixXd tails = Eigen::MatrixXd::Zero(1, 3);
    tails(0, 2) = std::numeric_limits<double>::infinity();
    double out[3];
    CHECK_THROWS_WITH(a->predict_tails(h, tails, out), Catch::Matchers::Contains("predict_tails") &&
                                                         Catch::Matchers::Contains("q[" + std::to_string(n - 1) + "]"));
    CHECK_THROWS_WITH(a->predict_tails(h, Eigen::MatrixXd::Zero(2, 3), out),
                      Catch::Matchers::Contains("must have " + std::to_string(n) + " entries"));
    CHECK_THROWS_WITH(a->prepare_tails(tails), Catch::Matchers::Contains("tails(0, 2) must be finite"));
    const std::unique_ptr<PreparedTails> prepared = a->prepare_tails(Eigen::MatrixXd::Zero(1, 3));
    const std::unique_ptr<Approximator> other = a->clone();
    CHECK_THROWS_WITH(other->predict_prepared(h, *prepared, out), Catch::Matchers::Contains("another approximator"));
    Eigen::VectorXd bad_head = h;
    bad_head(0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(a->predict_prepared(bad_head, *prepared, out), Catch::Matchers::Contains("q[0]"));
    CHECK_THROWS_WITH(a->predict_prepared(h.head(n - 2), *prepared, out),
                      Catch::Matchers::Contains("head must have " + std::to_string(n - 1) + " entries"));
  }

  if (spec.linear) {
    SECTION("predict equals the weighted sum of the active parameters") {
      train(*a, rng, 500);
      ActiveSet set;
      for (int i = 0; i < 200; ++i) {
        const Eigen::VectorXd q = i % 4 == 3 ? outside(*a, rng) : inside(*a, rng);
        a->active_set(q, set);
        double sum = 0.0, scale = 1.0;
        for (std::size_t k = 0; k < set.size(); ++k) {
          sum += set.weight[k] * a->parameter(set.index[k]);
          scale += std::abs(set.weight[k] * a->parameter(set.index[k]));
        }
        CHECK(std::abs(a->predict(q) - sum) <= 1e-12 * scale);
      }
    }
  }

  SECTION("an update moves the prediction toward the target") {
    train(*a, rng, 200);
    ActiveSet set;
    for (int i = 0; i < 100; ++i) {
      const Eigen::VectorXd q = inside(*a, rng);
      a->visit(q);
      a->active_set(q, set);
      const double before = a->predict(q);
      const double target = before + (rng.bernoulli(0.5) ? 1.0 : -1.0) * rng.uniform(0.5, 2.0);
      a->update(set, 0.5 * a->step_size_scale() * (target - before));
      const double after = a->predict(q);
      CHECK(std::abs(target - after) < std::abs(target - before));
    }
  }

  SECTION("update adds alpha_delta * weight to each parameter of a traced set, and nothing else") {
    train(*a, rng, 200);
    // A replacing-trace set over the active sets of a few visited inputs.
    ActiveSet set, traces;
    double decay = 1.0;
    for (int i = 0; i < 5; ++i, decay *= 0.6) {
      const Eigen::VectorXd q = inside(*a, rng);
      a->visit(q);
      a->active_set(q, set);
      for (std::size_t k = 0; k < set.size(); ++k) {
        bool found = false;
        for (std::size_t j = 0; j < traces.size(); ++j) found = found || traces.index[j] == set.index[k];
        if (!found) traces.push_back(set.index[k], decay * set.weight[k]);
      }
    }
    std::vector<double> before(a->parameter_count());
    for (std::size_t i = 0; i < before.size(); ++i) before[i] = a->parameter(static_cast<std::uint32_t>(i));
    const double alpha_delta = 0.37;
    a->update(traces, alpha_delta);
    std::vector<char> in_set(before.size(), 0);
    for (std::size_t k = 0; k < traces.size(); ++k) {
      const std::uint32_t i = traces.index[k];
      in_set[i] = 1;
      CHECK(a->parameter(i) == Approx(before[i] + alpha_delta * traces.weight[k]).epsilon(1e-12).margin(1e-15));
    }
    std::size_t changed_outside = 0;
    for (std::size_t i = 0; i < before.size(); ++i) {
      if (!in_set[i] && !same_bits(a->parameter(static_cast<std::uint32_t>(i)), before[i])) ++changed_outside;
    }
    CHECK(changed_outside == 0);
  }

  SECTION("linear_parameters, when offered, is the array that update() changes") {
    train(*a, rng, 100);
    std::unique_ptr<Approximator> b = a->clone();
    double* theta = b->linear_parameters();
    if (theta != nullptr) {
      ActiveSet set;
      const Eigen::VectorXd q = inside(*a, rng);
      a->visit(q);
      b->visit(q);
      a->active_set(q, set);
      a->update(set, 0.3);
      for (std::size_t k = 0; k < set.size(); ++k) theta[set.index[k]] += 0.3 * set.weight[k];
      CHECK(a->to_bytes() == b->to_bytes());
      CHECK(b->linear_parameters() == theta);  // stable while the approximator lives
    }
  }

  SECTION("update rejects bad arguments and leaves the parameters unchanged") {
    train(*a, rng, 100);
    ActiveSet set;
    const Eigen::VectorXd q = inside(*a, rng);
    a->visit(q);
    a->active_set(q, set);
    const std::string before = a->to_bytes();
    CHECK_THROWS_AS(a->update(set, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
    CHECK_THROWS_AS(a->update(set, std::numeric_limits<double>::infinity()), std::invalid_argument);
    ActiveSet bad = set;
    bad.push_back(static_cast<std::uint32_t>(a->parameter_count()), 1.0);
    CHECK_THROWS_WITH(a->update(bad, 0.1), Catch::Matchers::Contains("parameter_count"));
    ActiveSet ragged = set;
    ragged.weight.push_back(1.0);
    CHECK_THROWS_AS(a->update(ragged, 0.1), std::invalid_argument);
    CHECK(a->to_bytes() == before);
    CHECK_NOTHROW(a->update(ActiveSet(), 0.1));
    CHECK(a->to_bytes() == before);
    // Finite increments that would overflow a parameter are refused before anything changes,
    // so the state stays finite and savable.
    std::string last = before;
    bool refused = false;
    for (int i = 0; i < 100 && !refused; ++i) {
      try {
        a->update(set, 1.7e308);
        last = a->to_bytes();  // still finite, so it saves
      } catch (const std::domain_error&) {
        refused = true;
      }
    }
    CHECK(refused);
    CHECK(a->to_bytes() == last);
  }

  SECTION("save and load round-trip bit for bit, and learning continues identically") {
    train(*a, rng, 600);
    const std::string path = detail::temp_path(spec.label, "roundtrip");
    a->save(path);
    std::unique_ptr<Approximator> b = spec.make();
    b->load(path);
    std::remove(path.c_str());
    CHECK(b->size() == a->size());
    CHECK(b->capacity() == a->capacity());
    CHECK(b->to_bytes() == a->to_bytes());
    detail::check_same_predictions(*a, *b, 1);
    Rng r1(99), r2(99);
    train(*a, r1, 100);
    train(*b, r2, 100);
    CHECK(b->to_bytes() == a->to_bytes());
  }

  SECTION("to_bytes and from_bytes round-trip bit for bit") {
    train(*a, rng, 600);
    std::unique_ptr<Approximator> b = spec.make();
    b->from_bytes(a->to_bytes());
    CHECK(b->size() == a->size());
    CHECK(b->to_bytes() == a->to_bytes());
    detail::check_same_predictions(*a, *b, 2);
  }

  SECTION("clone is an equal, independent copy") {
    train(*a, rng, 300);
    std::unique_ptr<Approximator> b = a->clone();
    CHECK(b->to_bytes() == a->to_bytes());
    const std::string before = a->to_bytes();
    train(*b, rng, 100);
    CHECK(a->to_bytes() == before);
    CHECK(b->to_bytes() != before);
  }

  SECTION("truncated, corrupted, foreign, newer or other-shape data is rejected, object unchanged") {
    std::unique_ptr<Approximator> good = spec.make();
    train(*good, rng, 400);
    const std::string bytes = good->to_bytes();
    train(*a, rng, 50);  // the target holds a different state, which must survive
    const std::string before = a->to_bytes();
    REQUIRE(before != bytes);
    const auto rejected = [&](const std::string& data) {
      CHECK_THROWS_AS(a->from_bytes(data), std::runtime_error);
      CHECK(a->to_bytes() == before);
    };
    std::vector<std::size_t> cuts{0, 1, 7, 8, 12, 20, bytes.size() / 2, bytes.size() - 9, bytes.size() - 8,
                                  bytes.size() - 1};
    for (int i = 0; i < 20; ++i) cuts.push_back(static_cast<std::size_t>(rng.below(bytes.size())));
    for (std::size_t cut : cuts) rejected(bytes.substr(0, cut));
    for (int i = 0; i < 40; ++i) {
      std::string bad = bytes;
      const auto at = i == 0 ? std::size_t{0} : i == 1 ? bytes.size() - 1 : static_cast<std::size_t>(rng.below(bytes.size()));
      bad[at] = static_cast<char>(bad[at] ^ (1 << (i % 8)));
      rejected(bad);
    }
    rejected(bytes + '\0');
    // A valid container of another kind, of a newer or zero version.
    detail::Container c = detail::split(bytes);
    REQUIRE(c.kind == a->kind());
    detail::Container other = c;
    other.kind = "not-" + c.kind;
    rejected(detail::join(other));
    detail::Container newer = c;
    newer.version = c.version + 1;
    CHECK_THROWS_WITH(a->from_bytes(detail::join(newer)), Catch::Matchers::Contains("not supported"));
    CHECK(a->to_bytes() == before);
    newer.version = 0;
    rejected(detail::join(newer));
    // Valid containers whose payload ends early or runs long: the payload parser itself must
    // fail before it changes anything.
    for (std::size_t cut : {std::size_t{0}, std::size_t{3}, c.payload.size() / 3, c.payload.size() / 2,
                            c.payload.size() - 8, c.payload.size() - 1}) {
      detail::Container shorter = c;
      shorter.payload = c.payload.substr(0, cut);
      rejected(detail::join(shorter));
    }
    detail::Container longer = c;
    longer.payload += std::string(8, '\0');
    rejected(detail::join(longer));
    // Files: truncated, missing.
    const std::string path = detail::temp_path(spec.label, "corrupt");
    {
      std::ofstream out(path, std::ios::binary);
      out << bytes.substr(0, bytes.size() / 2);
    }
    CHECK_THROWS_WITH(a->load(path), Catch::Matchers::Contains(path));
    CHECK(a->to_bytes() == before);
    std::remove(path.c_str());
    CHECK_THROWS_AS(a->load(path), std::runtime_error);
    CHECK(a->to_bytes() == before);
    if (spec.make_other_shape) {
      std::unique_ptr<Approximator> o = spec.make_other_shape();
      REQUIRE(o->kind() == a->kind());
      const std::string o_before = o->to_bytes();
      CHECK_THROWS_WITH(o->from_bytes(bytes), Catch::Matchers::Contains("shape mismatch"));
      CHECK(o->to_bytes() == o_before);
      CHECK_THROWS_WITH(a->from_bytes(o_before), Catch::Matchers::Contains("shape mismatch"));
      CHECK(a->to_bytes() == before);
    }
  }

  SECTION("non-finite inputs are rejected, naming the entry") {
    train(*a, rng, 50);
    const std::string before = a->to_bytes();
    ActiveSet set;
    for (Eigen::Index d = 0; d < n; ++d) {
      for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()}) {
        Eigen::VectorXd q = inside(*a, rng);
        q(d) = bad;
        const std::string entry = "q[" + std::to_string(d) + "]";
        CHECK_THROWS_WITH(a->predict(q), Catch::Matchers::Contains(entry));
        CHECK_THROWS_AS(a->predict(q), std::invalid_argument);
        CHECK_THROWS_AS(a->active_set(q, set), std::invalid_argument);
        CHECK_THROWS_WITH(a->visit(q), Catch::Matchers::Contains(entry));
      }
    }
    CHECK(a->to_bytes() == before);
  }

  SECTION("inputs of the wrong dimension are rejected") {
    const std::string before = a->to_bytes();
    ActiveSet set;
    for (Eigen::Index m : {Eigen::Index{0}, n - 1, n + 1}) {
      const Eigen::VectorXd q = Eigen::VectorXd::Constant(m, 0.0);
      CHECK_THROWS_WITH(a->predict(q), Catch::Matchers::Contains("entries"));
      CHECK_THROWS_AS(a->active_set(q, set), std::invalid_argument);
      CHECK_THROWS_AS(a->visit(q), std::invalid_argument);
    }
    CHECK(a->to_bytes() == before);
  }

  SECTION("inputs outside the bounds are clamped to the nearest point of the box") {
    train(*a, rng, 400);
    std::unique_ptr<Approximator> b = a->clone();
    ActiveSet out_set, in_set;
    int differing = 0;
    for (int i = 0; i < 200; ++i) {
      const Eigen::VectorXd q = outside(*a, rng);
      const Eigen::VectorXd c = a->bounds().clamped(q);
      REQUIRE_FALSE(a->bounds().contains(q));
      if (!same_bits(a->predict(q), a->predict(c))) ++differing;
      a->active_set(q, out_set);
      a->active_set(c, in_set);
      if (out_set.index != in_set.index || out_set.weight != in_set.weight) ++differing;
      a->visit(q);
      b->visit(c);
    }
    CHECK(differing == 0);
    CHECK(a->to_bytes() == b->to_bytes());
  }

  SECTION("visit keeps the prediction within the documented tolerance") {
    train(*a, rng, 300);
    for (int i = 0; i < 100; ++i) {
      const Eigen::VectorXd q = inside(*a, rng);
      const double before = a->predict(q);
      a->visit(q);
      if (std::isfinite(spec.visit_tolerance)) CHECK(std::abs(a->predict(q) - before) <= spec.visit_tolerance);
    }
  }

  SECTION("predict, active_set, evaluate and update allocate nothing in steady state") {
    std::vector<Eigen::VectorXd> qs;
    for (int i = 0; i < 64; ++i) qs.push_back(i % 4 == 3 ? outside(*a, rng) : inside(*a, rng));
    ActiveSet set;
    double sink = 0.0;
    const std::unique_ptr<PreparedTails> prepared = a->prepare_tails(Eigen::MatrixXd::Constant(1, 1, 0.25));
    const auto pass = [&](bool visit) {
      for (const Eigen::VectorXd& q : qs) {
        if (visit) a->visit(q);
        a->active_set(q, set);
        sink += a->predict(q);
        double tail_value = 0.0;
        a->predict_tails(q.head(q.size() - 1), q.tail(1), &tail_value);
        sink += tail_value;
        a->predict_prepared(q.head(q.size() - 1), *prepared, &tail_value);
        sink += tail_value;
        const double f = a->evaluate(q, set);
        a->update(set, 0.1 * a->step_size_scale() * (detail::target_function(q) - f));
        sink += f;
      }
    };
    pass(true);  // warm-up: the first visits may allocate cases or bookkeeping
    const std::size_t before = test::allocation_count();
    pass(!spec.visit_may_allocate);
    const std::size_t allocations = test::allocation_count() - before;
    CHECK(allocations == 0);
    CHECK(std::isfinite(sink));
  }

  if (spec.make_fit) {
    SECTION("fits sin(pi x) cos(pi y) on [-1, 1]^2 to the stated RMSE") {
      const double rmse = detail::fit_rmse(spec);
      CAPTURE(rmse, spec.fit_rmse_bound);
      CHECK(rmse <= spec.fit_rmse_bound);
    }
  }
}

}  // namespace lara::conformance
