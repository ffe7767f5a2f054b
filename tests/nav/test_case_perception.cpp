// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Case-based perception (case_perception.hpp): matching against brute-force oracles (the
// library's own and one written here from the file comment's formula), the keep rule, and the
// learn rules create / extend / adapt on hand-made histories.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "lara/nav/case_perception.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (const double x : v) out(i++) = x;
  return out;
}

Eigen::MatrixXd row(std::initializer_list<double> v) { return vec(v).transpose(); }

// The best alignment by the file comment's formula, written independently of the library:
// D(c, j) = sqrt((1 / w) sum_{k < w} |h_{t-k} - in_c(max(j - k, 0))|^2), the history padded
// with its oldest entry (`history` holds every input since begin, oldest first). Ties go to
// the lower case, then the lower position.
struct OracleMatch {
  int case_index = -1;
  int position = -1;
  double distance = std::numeric_limits<double>::infinity();
};

double oracle_distance(const CasePerception& cp, const std::vector<Eigen::VectorXd>& history, int c, int j) {
  const int w = cp.params().window;
  const int t = static_cast<int>(history.size()) - 1;
  double sum = 0.0;
  for (int k = 0; k < w; ++k) {
    const Eigen::VectorXd& h = history[static_cast<std::size_t>(std::max(t - k, 0))];
    const Eigen::VectorXd in = cp.input(c, std::max(j - k, 0));
    for (Eigen::Index d = 0; d < h.size(); ++d) sum += (h(d) - in(d)) * (h(d) - in(d));
  }
  return std::sqrt(sum / w);
}

OracleMatch oracle_best(const CasePerception& cp, const std::vector<Eigen::VectorXd>& history) {
  OracleMatch best;
  for (int c = 0; c < cp.case_count(); ++c) {
    for (int j = 0; j < cp.case_length(c); ++j) {
      const double d = oracle_distance(cp, history, c, j);
      if (d < best.distance) best = OracleMatch{c, j, d};
    }
  }
  return best;
}

// A search result against both oracles: the library's brute force bit for bit, ours to 1e-12.
void check_against_oracles(const CasePerception& cp, const CaseMatch& m, const std::vector<Eigen::VectorXd>& history) {
  const CaseMatch brute = cp.best_match_brute_force();
  CHECK(m.case_index == brute.case_index);
  CHECK(m.position == brute.position);
  CHECK(m.distance == brute.distance);  // bit-identical
  CHECK(m.matched == brute.matched);
  CHECK(m.matched == (m.distance <= cp.params().match_threshold));
  const OracleMatch ours = oracle_best(cp, history);
  CHECK(m.case_index == ours.case_index);
  CHECK(m.position == ours.position);
  CHECK(m.distance == Approx(ours.distance).margin(1e-12));
}

}  // namespace

TEST_CASE("case perception: the k-d search finds the best alignment of random libraries", "[unit]") {
  std::mt19937 gen(20240611);
  std::uniform_int_distribution<int> length_of(1, 12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> level(0, 2);
  int compared = 0, ties_seen = 0;
  for (int window = 1; window <= 5; ++window) {
    // Continuous inputs (no ties), and inputs on the grid {0, 0.5, 1}: exact ties everywhere, so
    // the tie rule (lower case, then lower position) decides.
    for (const bool quantised : {false, true}) {
      INFO("window " << window << (quantised ? ", quantised inputs" : ", continuous inputs"));
      const auto draw = [&] {
        Eigen::VectorXd x(3);
        for (Eigen::Index d = 0; d < 3; ++d) x(d) = quantised ? 0.5 * level(gen) : unit(gen);
        return x;
      };
      CasePerceptionParams p;
      p.window = window;
      p.max_case_length = 12;
      p.max_cases = 30;
      p.keep_threshold = 1e-9;  // mostly global searches
      CasePerception cp(3, 2, 1, p);
      for (int c = 0; c < 30; ++c) {
        const int n = length_of(gen);
        Eigen::MatrixXd in(3, n), out = Eigen::MatrixXd::Zero(2, n);
        for (int j = 0; j < n; ++j) in.col(j) = draw();
        REQUIRE(cp.add_case(in, out) == c);
      }
      REQUIRE(cp.case_count() == 30);
      for (int sequence = 0; sequence < 5; ++sequence) {
        cp.begin();
        std::vector<Eigen::VectorXd> history;
        for (int step = 0; step < 20; ++step) {
          const Eigen::VectorXd x = draw();
          history.push_back(x);
          const CaseMatch m = cp.observe(x, /*learning=*/false);
          REQUIRE(m.case_index >= 0);
          CHECK_FALSE(m.extending);
          if (!m.kept) {
            check_against_oracles(cp, m, history);
            ++compared;
            // A tie: another (case, position) at the same distance by our oracle.
            int at_best = 0;
            for (int c = 0; c < cp.case_count(); ++c)
              for (int j = 0; j < cp.case_length(c); ++j) at_best += oracle_distance(cp, history, c, j) == m.distance;
            ties_seen += at_best > 1;
          } else {
            // A kept match is the previous case's next position, within keep_threshold.
            CHECK(m.distance <= p.keep_threshold);
            CHECK(m.distance == Approx(oracle_distance(cp, history, m.case_index, m.position)).margin(1e-12));
          }
          CHECK(cp.distance(m.case_index, m.position) == Approx(m.distance).margin(1e-12));
          cp.record(Eigen::VectorXd::Zero(2));
        }
      }
    }
  }
  CHECK(compared > 900);  // of 1000 observes
  CHECK(ties_seen > 50);  // the quantised libraries did exercise the tie rule
}

TEST_CASE("case perception: ties go to the lower case, then the lower position", "[unit]") {
  CasePerceptionParams p;
  p.window = 1;
  CasePerception cp(1, 0, 0, p);
  cp.add_case(row({7.0, 5.0, 5.0}), Eigen::MatrixXd(0, 3));
  cp.add_case(row({5.0}), Eigen::MatrixXd(0, 1));
  const CaseMatch m = cp.observe(vec({5.0}), false);
  CHECK(m.case_index == 0);
  CHECK(m.position == 1);
  CHECK(m.distance == 0.0);
  CHECK(m.matched);
  CHECK_FALSE(m.kept);
  CHECK(cp.similarity(0.0) == 1.0);
  CHECK(cp.similarity(p.match_threshold) == Approx(std::exp(-1.0)));
}

TEST_CASE("case perception: a history that follows a case keeps it position by position", "[unit]") {
  CasePerceptionParams p;
  p.window = 2;
  p.match_threshold = 0.05;
  p.keep_threshold = 0.2;
  CasePerception cp(1, 1, 0, p);
  cp.add_case(row({0.0, 1.0, 2.0, 3.0}), row({0.0, 0.0, 0.0, 0.0}));
  cp.add_case(row({0.0, 1.0, 2.1}), row({0.0, 0.0, 0.0}));
  const Eigen::VectorXd out = vec({0.0});

  cp.begin();
  CaseMatch m = cp.observe(vec({0.0}), false);
  CHECK_FALSE(m.kept);  // the first step is a search: (0, 0) and (1, 0) tie, case 0 wins
  CHECK(m.case_index == 0);
  CHECK(m.position == 0);
  CHECK(m.matched);
  cp.record(out);

  m = cp.observe(vec({1.0}), false);
  CHECK(m.kept);
  CHECK(m.case_index == 0);
  CHECK(m.position == 1);
  CHECK(m.distance == 0.0);
  cp.record(out);

  // h = (1, 2.1) against case 0's (1, 2): D = sqrt(0.01 / 2), within keep_threshold though above
  // match_threshold, and case 1 matches exactly: the current case is kept all the same.
  m = cp.observe(vec({2.1}), false);
  CHECK(m.kept);
  CHECK(m.matched);
  CHECK(m.case_index == 0);
  CHECK(m.position == 2);
  CHECK(m.distance == Approx(std::sqrt(0.01 / 2)).epsilon(1e-12));
  const CaseMatch brute = cp.best_match_brute_force();
  CHECK(brute.case_index == 1);
  CHECK(brute.position == 2);
  CHECK(brute.distance == 0.0);
  cp.record(out);

  m = cp.observe(vec({3.0}), false);
  CHECK(m.kept);
  CHECK(m.position == 3);
  CHECK(m.distance == Approx(std::sqrt(0.01 / 2)).epsilon(1e-12));
  cp.record(out);

  // Case 0 ends; not learning, so no extending match: a search, and nothing within threshold.
  m = cp.observe(vec({3.9}), false);
  CHECK_FALSE(m.kept);
  CHECK_FALSE(m.extending);
  CHECK_FALSE(m.matched);
  CHECK(m.case_index == 0);
  CHECK(m.position == 3);  // (2, 3) against (3, 3.9)
  CHECK(m.distance == Approx(std::sqrt((1.0 + 0.81) / 2)).epsilon(1e-12));
  cp.record(out);

  // A history that leaves the case switches to the best alignment.
  cp.begin();
  cp.observe(vec({0.0}), false);
  cp.record(out);
  REQUIRE(cp.observe(vec({1.0}), false).kept);
  cp.record(out);
  m = cp.observe(vec({2.5}), false);  // (1, 2.5) vs case 0's (1, 2): D = sqrt(0.125) > 0.2
  CHECK_FALSE(m.kept);
  const CaseMatch best = cp.best_match_brute_force();
  CHECK(m.case_index == best.case_index);
  CHECK(m.position == best.position);
  CHECK(m.distance == best.distance);
  CHECK(m.case_index == 1);  // (1, 2.1) is closer than (1, 2)
  CHECK(m.position == 2);
  cp.record(out);

  // begin forgets the current case: the first observe searches again.
  cp.begin();
  CHECK(cp.history_size() == 0);
  CHECK(cp.match().case_index == -1);
  m = cp.observe(vec({1.0}), false);
  CHECK_FALSE(m.kept);
  CHECK(m.case_index == 0);
  // Padded history (1, 1): (0, 1), (0, 2) and (1, 1) tie at D = sqrt(1 / 2); the lowest wins.
  CHECK(m.position == 1);
  CHECK(m.distance == Approx(std::sqrt(0.5)).epsilon(1e-12));
}

TEST_CASE("case perception: create makes cases from the last min(window, steps) pairs", "[unit]") {
  CasePerceptionParams p;
  p.window = 3;
  p.max_cases = 3;
  p.initial_value = 0.5;
  CasePerception cp(2, 1, 2, p);
  CHECK(cp.case_count() == 0);

  // An empty library: no match; the first learn creates a case of one position.
  cp.begin();
  const CaseMatch& none = cp.observe(vec({0.0, 0.0}), true);
  CHECK(none.case_index == -1);
  CHECK(std::isinf(none.distance));
  CHECK_FALSE(none.matched);
  CHECK(cp.learn(vec({7.0})) == CaseEvent::Created);
  REQUIRE(cp.case_count() == 1);
  CHECK(cp.case_length(0) == 1);
  CHECK(cp.input(0, 0) == vec({0.0, 0.0}));
  CHECK(cp.output(0, 0) == vec({7.0}));
  CHECK(cp.values(0, 0) == vec({0.5, 0.5}));  // nothing to inherit from: initial_value
  CHECK(cp.match().case_index == 0);
  CHECK(cp.match().position == 0);
  CHECK(cp.match().matched);
  CHECK(cp.positions() == 1);
  cp.values(0, 0) = vec({3.0, 4.0});

  // Four steps far from case 0 (three recorded, the fourth learnt): the new case holds the last
  // three (window) inputs and outputs of the history.
  cp.begin();
  const Eigen::VectorXd a = vec({5.0, 5.0}), b = vec({6.0, 5.0}), c = vec({7.0, 5.5}), d = vec({8.0, 5.0});
  cp.observe(a, false);
  cp.record(vec({1.0}));
  cp.observe(b, false);
  cp.record(vec({2.0}));
  cp.observe(c, false);
  cp.record(vec({3.0}));
  CHECK(cp.history_size() == 3);
  CHECK_FALSE(cp.observe(d, true).matched);
  CHECK(cp.learn(vec({4.0})) == CaseEvent::Created);
  REQUIRE(cp.case_count() == 2);
  REQUIRE(cp.case_length(1) == 3);
  CHECK(cp.input(1, 0) == b);
  CHECK(cp.input(1, 1) == c);
  CHECK(cp.input(1, 2) == d);
  CHECK(cp.output(1, 0) == vec({2.0}));
  CHECK(cp.output(1, 1) == vec({3.0}));
  CHECK(cp.output(1, 2) == vec({4.0}));
  for (int j = 0; j < 3; ++j) CHECK(cp.values(1, j) == vec({3.0, 4.0}));  // the best match's values
  CHECK(cp.match().case_index == 1);
  CHECK(cp.match().position == 2);
  CHECK(cp.match().matched);
  CHECK(cp.case_length(0) == 1);  // untouched

  // A far input at the start of a sequence: a second created case of one position.
  cp.begin();
  const Eigen::VectorXd e = vec({-5.0, -5.0});
  cp.observe(e, true);
  CHECK(cp.learn(vec({9.0})) == CaseEvent::Created);
  REQUIRE(cp.case_count() == 3);
  CHECK(cp.case_length(2) == 1);
  CHECK(cp.input(2, 0) == e);
  CHECK(cp.output(2, 0) == vec({9.0}));
  CHECK(cp.positions() == 5);

  // The library is full (max_cases 3): no case is created, nothing changes, the best case is
  // used as it is.
  cp.begin();
  const CaseMatch& far = cp.observe(vec({20.0, -20.0}), true);
  CHECK_FALSE(far.matched);
  const CaseMatch best = cp.best_match_brute_force();
  CHECK(cp.learn(vec({1.0})) == CaseEvent::None);
  CHECK(cp.case_count() == 3);
  CHECK(cp.positions() == 5);
  CHECK(cp.match().case_index == best.case_index);
  CHECK(cp.match().position == best.position);
  CHECK_FALSE(cp.match().matched);
  CHECK_THROWS_WITH(cp.add_case(Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 1)),
                    Contains("library is full"));
}

TEST_CASE("case perception: inherit_values copies the best match's values, else initial_value", "[unit]") {
  for (const bool inherit : {true, false}) {
    INFO("inherit_values = " << inherit);
    CasePerceptionParams p;
    p.window = 2;
    p.inherit_values = inherit;
    p.initial_value = -2.0;
    CasePerception cp(1, 1, 2, p);
    Eigen::MatrixXd values(2, 2);
    values << 3.0, 30.0,
              4.0, 40.0;
    cp.add_case(row({0.0, 1.0}), row({0.0, 0.0}), values);
    CHECK(cp.values(0, 1) == vec({30.0, 40.0}));
    cp.begin();
    // Padded history (5, 5): position 1 (0, 1) is nearer than position 0 (0, 0).
    const CaseMatch& m = cp.observe(vec({5.0}), true);
    CHECK(m.case_index == 0);
    CHECK(m.position == 1);
    CHECK_FALSE(m.matched);
    REQUIRE(cp.learn(vec({1.0})) == CaseEvent::Created);
    REQUIRE(cp.case_count() == 2);
    CHECK(cp.values(1, 0) == (inherit ? vec({30.0, 40.0}) : vec({-2.0, -2.0})));
  }
}

TEST_CASE("case perception: an extending match appends to its case while learning", "[unit]") {
  CasePerceptionParams p;
  p.window = 2;
  p.match_threshold = 0.15;
  p.keep_threshold = 0.2;
  p.max_case_length = 4;
  const auto library = [&] {
    CasePerception cp(1, 1, 1, p);
    cp.add_case(row({0.0, 1.0, 2.0}), row({10.0, 11.0, 12.0}), row({5.0, 6.0, 7.0}));
    return cp;
  };

  SECTION("learning: the case grows to max_case_length, then a new case is made") {
    CasePerception cp = library();
    cp.begin();
    for (int j = 0; j < 3; ++j) {
      const CaseMatch& m = cp.observe(vec({static_cast<double>(j)}), true);
      CHECK(m.position == j);
      CHECK(m.kept == (j > 0));
      CHECK(cp.learn(vec({10.0 + j})) == CaseEvent::Adapted);  // exact matches: inputs stay put
    }
    CHECK(cp.input(0, 2) == vec({2.0}));
    // Past the end: the history without its newest input (2) matches the case's last position.
    const CaseMatch& m = cp.observe(vec({3.0}), true);
    CHECK(m.extending);
    CHECK(m.kept);
    CHECK(m.matched);
    CHECK(m.case_index == 0);
    CHECK(m.position == 3);  // == the case's length
    CHECK(m.distance == 0.0);
    CHECK(cp.learn(vec({13.0})) == CaseEvent::Extended);
    REQUIRE(cp.case_length(0) == 4);
    CHECK(cp.input(0, 3) == vec({3.0}));
    CHECK(cp.output(0, 3) == vec({13.0}));
    CHECK(cp.values(0, 3) == vec({7.0}));  // the values of the position before
    CHECK(cp.values(0, 2) == vec({7.0}));
    CHECK(cp.match().position == 3);
    CHECK_FALSE(cp.match().extending);
    CHECK(cp.positions() == 4);

    // At max_case_length: no more extension; (3, 4) is 1 from (2, 3): a new case of the last two.
    const CaseMatch& next = cp.observe(vec({4.0}), true);
    CHECK_FALSE(next.extending);
    CHECK_FALSE(next.kept);
    CHECK_FALSE(next.matched);
    CHECK(next.distance == Approx(1.0).epsilon(1e-12));
    CHECK(cp.learn(vec({14.0})) == CaseEvent::Created);
    CHECK(cp.case_length(0) == 4);
    REQUIRE(cp.case_count() == 2);
    REQUIRE(cp.case_length(1) == 2);
    CHECK(cp.input(1, 0) == vec({3.0}));
    CHECK(cp.input(1, 1) == vec({4.0}));
    CHECK(cp.output(1, 0) == vec({13.0}));
    CHECK(cp.output(1, 1) == vec({14.0}));
    CHECK(cp.values(1, 0) == vec({7.0}));  // inherited from (0, 3)
  }

  SECTION("not learning: no extending match, the case stays as it is") {
    CasePerception cp = library();
    cp.begin();
    for (int j = 0; j < 3; ++j) {
      cp.observe(vec({static_cast<double>(j)}), false);
      cp.record(vec({10.0 + j}));
    }
    const CaseMatch& m = cp.observe(vec({3.0}), false);
    CHECK_FALSE(m.extending);
    CHECK_FALSE(m.kept);
    CHECK(m.case_index == 0);
    CHECK(m.position == 2);  // (2, 3) against (1, 2): D = 1
    CHECK(m.distance == Approx(1.0).epsilon(1e-12));
    cp.record(vec({13.0}));
    CHECK(cp.case_length(0) == 3);
    CHECK(cp.positions() == 3);
    CHECK(cp.case_count() == 1);
  }
}

TEST_CASE("case perception: adapt moves the inputs under the window by adaptation_rate", "[unit]") {
  CasePerceptionParams p;
  p.window = 2;
  p.match_threshold = 0.15;
  p.keep_threshold = 0.2;
  p.adaptation_rate = 0.1;
  CasePerception cp(2, 1, 0, p);
  Eigen::MatrixXd in(2, 3);
  in << 0.0, 1.0, 2.0,
        0.0, 1.0, 2.0;
  cp.add_case(in, row({0.0, 0.0, 0.0}));
  cp.begin();

  // Padded history ((0.1, 0), (0.1, 0)) against ((0, 0), (0, 0)): D = 0.1, matched.
  const CaseMatch& m0 = cp.observe(vec({0.1, 0.0}), true);
  CHECK(m0.position == 0);
  CHECK_FALSE(m0.kept);
  CHECK(m0.matched);
  CHECK(m0.distance == Approx(0.1).epsilon(1e-12));
  CHECK(cp.learn(vec({9.0})) == CaseEvent::Adapted);
  // One step of history: only position 0 moves, by 0.1 of (0.1, 0).
  CHECK(cp.input(0, 0)(0) == Approx(0.01).margin(1e-15));
  CHECK(cp.input(0, 0)(1) == 0.0);
  CHECK(cp.input(0, 1) == vec({1.0, 1.0}));
  CHECK(cp.input(0, 2) == vec({2.0, 2.0}));
  CHECK(cp.output(0, 0) == vec({9.0}));
  CHECK(cp.output(0, 1) == vec({0.0}));

  // ((0.1, 0), (1.1, 0.9)) against ((0.01, 0), (1, 1)): kept, D = sqrt((0.0081 + 0.02) / 2).
  const CaseMatch& m1 = cp.observe(vec({1.1, 0.9}), true);
  CHECK(m1.kept);
  CHECK(m1.position == 1);
  CHECK(m1.distance == Approx(std::sqrt(0.0281 / 2)).epsilon(1e-12));
  CHECK(cp.learn(vec({5.0})) == CaseEvent::Adapted);
  CHECK(cp.input(0, 1)(0) == Approx(1.01).margin(1e-15));
  CHECK(cp.input(0, 1)(1) == Approx(0.99).margin(1e-15));
  CHECK(cp.input(0, 0)(0) == Approx(0.019).margin(1e-15));  // 0.01 + 0.1 (0.1 - 0.01)
  CHECK(cp.input(0, 0)(1) == 0.0);
  CHECK(cp.input(0, 2) == vec({2.0, 2.0}));  // not under the window
  CHECK(cp.output(0, 1) == vec({5.0}));
  CHECK(cp.output(0, 0) == vec({9.0}));
  CHECK(cp.case_count() == 1);

  // The index was moved with the inputs: a search agrees with the brute force, and the distance
  // is that of the moved inputs.
  std::vector<Eigen::VectorXd> history{vec({0.1, 0.0}), vec({1.1, 0.9}), vec({0.02, 0.0})};
  const CaseMatch& m2 = cp.observe(history.back(), false);
  CHECK_FALSE(m2.kept);
  check_against_oracles(cp, m2, history);
  CHECK(m2.position == 0);
  const double moved = std::sqrt((std::pow(1.1 - 0.019, 2) + 0.81 + std::pow(0.02 - 0.019, 2)) / 2);
  CHECK(m2.distance == Approx(moved).epsilon(1e-12));
  cp.record(vec({0.0}));
}

TEST_CASE("case perception: with a half-life the step shrinks with a position's adaptations", "[unit]") {
  // A one-input history held at 1 against a case at 0: the n-th adaptation (n = 0, 1, ...)
  // moves the input by a h / (h + n) of what is left, so after N of them
  // in = 1 - prod_{n < N} (1 - a h / (h + n)). With half-life 0 the rate is a throughout.
  for (const double half_life : {0.0, 3.0}) {
    CAPTURE(half_life);
    CasePerceptionParams p;
    p.window = 1;
    p.match_threshold = 2.0;
    p.keep_threshold = 2.0;
    p.adaptation_rate = 0.5;
    p.adaptation_half_life = half_life;
    CasePerception cp(1, 1, 0, p);
    cp.add_case(row({0.0, 5.0}), row({0.0, 0.0}));
    cp.begin();
    double left = 1.0;
    for (int n = 0; n < 12; ++n) {
      const CaseMatch& m = cp.observe(vec({1.0}), true);
      REQUIRE(m.case_index == 0);
      REQUIRE(m.position == 0);
      REQUIRE(cp.learn(vec({0.0})) == CaseEvent::Adapted);
      left *= 1.0 - (half_life > 0 ? 0.5 * half_life / (half_life + n) : 0.5);
      CHECK(cp.input(0, 0)(0) == Approx(1.0 - left).margin(1e-14));
    }
    CHECK(cp.input(0, 1)(0) == 5.0);  // never under the window

    // The counts travel with the library: a copy through bytes adapts by the same next step.
    CasePerception copy = CasePerception::from_bytes(cp.to_bytes());
    CHECK(copy.params().adaptation_half_life == half_life);
    for (CasePerception* q : {&cp, &copy}) {
      q->begin();
      q->observe(vec({1.0}), true);
      q->learn(vec({0.0}));
    }
    CHECK(copy.input(0, 0)(0) == cp.input(0, 0)(0));
    CHECK(copy.to_bytes() == cp.to_bytes());
  }
}

TEST_CASE("case perception: with adaptation_rate 0 a matched step still sets the aligned output", "[unit]") {
  // The file comment's adapt rule: "when matched within match_threshold, the case inputs under
  // the window move towards the history, in += adaptation_rate (h - in), and the output at the
  // aligned position becomes the step's output" -- nothing exempts adaptation_rate = 0 (which
  // the parameter table allows). learn() skips the whole rule when the rate is 0.
  CasePerceptionParams p;
  p.window = 1;
  p.adaptation_rate = 0.0;
  CasePerception cp(1, 1, 0, p);
  cp.add_case(row({0.0}), row({1.0}));
  cp.begin();
  REQUIRE(cp.observe(vec({0.05}), true).matched);
  const CaseEvent e = cp.learn(vec({8.0}));
  CHECK(cp.input(0, 0) == vec({0.0}));  // rate 0: the input stays
  CHECK(cp.output(0, 0) == vec({8.0}));
  CHECK(e == CaseEvent::Adapted);
}

TEST_CASE("case perception: a library without outputs adapts its inputs", "[unit]") {
  // output_dim 0 is allowed (a perception that only recognises): adapting writes no output and
  // must not index the empty output store (found by fuzzing under UBSan).
  CasePerceptionParams p;
  p.window = 1;
  p.adaptation_rate = 0.5;
  CasePerception cp(1, 0, 0, p);
  cp.add_case(row({0.0}), Eigen::MatrixXd(0, 1));
  cp.begin();
  REQUIRE(cp.observe(vec({0.1}), true).matched);
  CHECK(cp.learn(Eigen::VectorXd(0)) == CaseEvent::Adapted);
  CHECK(cp.input(0, 0)(0) == Approx(0.05).margin(1e-15));
}

TEST_CASE("case perception: after many adaptations the index still agrees with brute force", "[unit]") {
  CasePerceptionParams p;
  p.window = 3;
  p.max_cases = 25;
  p.max_case_length = 8;
  p.match_threshold = 0.12;
  p.keep_threshold = 0.05;
  p.adaptation_rate = 0.3;
  CasePerception cp(2, 1, 1, p);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> step(0.0, 0.08);
  int created = 0, extended = 0, adapted = 0, none = 0, compared = 0;
  for (int sequence = 0; sequence < 60; ++sequence) {
    cp.begin();
    std::vector<Eigen::VectorXd> history;
    Eigen::VectorXd x = vec({unit(gen), unit(gen)});
    for (int t = 0; t < 40; ++t) {
      // A random walk: histories that come back near earlier cases, so adapt happens often.
      x(0) = std::clamp(x(0) + step(gen), 0.0, 1.0);
      x(1) = std::clamp(x(1) + step(gen), 0.0, 1.0);
      history.push_back(x);
      const CaseMatch m = cp.observe(x, true);
      if (!m.kept && m.case_index >= 0) {
        check_against_oracles(cp, m, history);
        ++compared;
      }
      switch (cp.learn(vec({unit(gen)}))) {
        case CaseEvent::Created: ++created; break;
        case CaseEvent::Extended: ++extended; break;
        case CaseEvent::Adapted: ++adapted; break;
        case CaseEvent::None: ++none; break;
      }
      for (int c = 0; c < cp.case_count(); ++c) REQUIRE(cp.case_length(c) <= p.max_case_length);
    }
  }
  CHECK(created == 25);  // the library filled up
  CHECK(extended > 50);
  CHECK(adapted > 300);
  CHECK(compared > 300);
  std::size_t total = 0;
  for (int c = 0; c < cp.case_count(); ++c) total += static_cast<std::size_t>(cp.case_length(c));
  CHECK(cp.positions() == total);

  // Frozen queries over the final library.
  for (int sequence = 0; sequence < 20; ++sequence) {
    cp.begin();
    std::vector<Eigen::VectorXd> history;
    for (int t = 0; t < 5; ++t) {
      history.push_back(vec({unit(gen), unit(gen)}));
      const CaseMatch m = cp.observe(history.back(), false);
      if (!m.kept) check_against_oracles(cp, m, history);
      cp.record(vec({0.0}));
    }
  }
}

TEST_CASE("case perception: a created case respects max_case_length when the window is longer", "[unit]") {
  // window 4 > max_case_length 2 passes validation, and create takes the last min(window,
  // steps) = 3 pairs: a case longer than max_case_length, whose ids c * 2 + j (j >= 2) collide
  // with those of the next case in the k-d index.
  CasePerceptionParams p;
  p.window = 4;
  p.max_case_length = 2;
  CasePerception cp(1, 1, 0, p);
  cp.begin();
  cp.observe(vec({0.0}), true);
  REQUIRE(cp.learn(vec({0.0})) == CaseEvent::Created);
  REQUIRE(cp.observe(vec({10.0}), true).extending);  // right after create the case continues
  REQUIRE(cp.learn(vec({0.0})) == CaseEvent::Extended);
  REQUIRE(cp.case_length(0) == 2);
  cp.observe(vec({20.0}), true);  // at max_case_length: far from everything
  REQUIRE(cp.learn(vec({0.0})) == CaseEvent::Created);
  REQUIRE(cp.case_count() == 2);
  CHECK(cp.case_length(1) <= p.max_case_length);
  // One more case: its first position's id must not be taken already.
  cp.begin();
  cp.observe(vec({-50.0}), true);
  CHECK_NOTHROW(cp.learn(vec({0.0})));
  CHECK(cp.case_count() == 3);
}

TEST_CASE("case perception: bad input is refused with a message naming the problem", "[unit]") {
  CasePerception cp(3, 1, 0);
  CHECK_THROWS_AS(cp.observe(vec({1.0, 2.0})), std::invalid_argument);
  CHECK_THROWS_WITH(cp.observe(vec({1.0, 2.0})), Contains("input must have 3 entries, got 2"));
  CHECK_THROWS_AS(cp.observe(vec({1.0, std::nan(""), 2.0})), std::invalid_argument);
  CHECK_THROWS_WITH(cp.observe(vec({1.0, std::nan(""), 2.0})), Contains("input[1] must be finite"));
  CHECK_THROWS_WITH(cp.observe(vec({1.0, 2.0, INFINITY})), Contains("input[2] must be finite"));
  CHECK(cp.history_size() == 0);  // refused inputs leave no trace

  CHECK_THROWS_AS(cp.learn(vec({0.0})), std::invalid_argument);
  CHECK_THROWS_WITH(cp.learn(vec({0.0})), Contains("learn needs an observe first"));
  CHECK_THROWS_WITH(cp.record(vec({0.0})), Contains("record needs an observe first"));
  CHECK_THROWS_WITH(cp.distance(0, 0), Contains("no position 0 in case 0"));

  cp.observe(vec({1.0, 2.0, 3.0}));
  CHECK(cp.history_size() == 1);
  CHECK_THROWS_AS(cp.observe(vec({1.0, 2.0, 3.0})), std::invalid_argument);
  CHECK_THROWS_WITH(cp.observe(vec({1.0, 2.0, 3.0})), Contains("observe called twice"));
  CHECK(cp.history_size() == 1);
  CHECK_THROWS_WITH(cp.learn(vec({0.0, 0.0})), Contains("output must have 1 entries, got 2"));
  CHECK_THROWS_WITH(cp.learn(vec({std::nan("")})), Contains("output[0] must be finite"));
  CHECK(cp.learn(vec({0.0})) == CaseEvent::Created);  // still pending after the refusals
  CHECK_THROWS_WITH(cp.learn(vec({0.0})), Contains("learn needs an observe first"));

  CHECK_THROWS_WITH(cp.values(0, 1), Contains("no position 1 in case 0"));
  CHECK_THROWS_WITH(cp.case_length(1), Contains("case 1 out of range"));
  CHECK_THROWS_WITH(cp.add_case(Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 1)),
                    Contains("add_case inputs must be 3 x"));
  CHECK_THROWS_WITH(cp.add_case(Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(1, 1)),
                    Contains("add_case outputs must be 1 x 2"));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(3, 1);
  bad(1, 0) = std::nan("");
  CHECK_THROWS_WITH(cp.add_case(bad, Eigen::MatrixXd::Zero(1, 1)), Contains("finite"));
  CHECK(cp.case_count() == 1);

  CHECK_THROWS_WITH(CasePerception(0, 1, 0), Contains("input_dim"));
  CasePerceptionParams p;
  p.match_threshold = 0.0;
  CHECK_THROWS_WITH(CasePerception(3, 1, 0, p), Contains("match_threshold"));
  p = CasePerceptionParams{};
  p.adaptation_rate = 1.5;
  CHECK_THROWS_WITH(CasePerception(3, 1, 0, p), Contains("adaptation_rate"));
  p = CasePerceptionParams{};
  p.adaptation_half_life = -1.0;
  CHECK_THROWS_WITH(CasePerception(3, 1, 0, p), Contains("adaptation_half_life"));
  p.adaptation_half_life = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(CasePerception(3, 1, 0, p), Contains("adaptation_half_life"));
}

TEST_CASE("case perception: a bad window is named in the error", "[unit]") {
  // CasePerceptionParams::validate (run in the constructor's body) names the field, but the
  // k-d index member is built first with dimension input_dim * window and refuses 0 itself.
  CasePerceptionParams p;
  p.window = 0;
  CHECK_THROWS_AS(CasePerception(3, 1, 0, p), std::invalid_argument);
  CHECK_THROWS_WITH(CasePerception(3, 1, 0, p), Contains("window"));
  CHECK_THROWS_WITH(p.validate(), Contains("window"));
}
