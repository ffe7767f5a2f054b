// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Case-based perception (SPEC section 7; thesis ch. 5.1): a library of cases, each a time
/// series of (input vector, output vector) pairs with value estimates over a set of candidate
/// outputs at every position, matched against the recent history of inputs. It knows nothing
/// of rovers: any learner that sees a stream of input vectors and picks outputs can use it
/// (SINS, sins.hpp, is one).
///
/// **Matching.** The history is the last `window` inputs h_{t-w+1}, ..., h_t. Aligning case c
/// at position j puts h_t against the case's input j, h_{t-1} against j - 1, and so on. Both
/// sides are padded by repeating their first entry: a case position j < w - 1 repeats input 0,
/// a history shorter than w repeats its oldest input. The distance is the root mean square
/// over the window,
///
///   D(c, j) = sqrt( (1 / w) sum_{k < w} |h_{t-k} - in_c(max(j - k, 0))|^2 ),
///
/// in the units of the inputs, and the similarity is exp(-(D / match_threshold)^2). Every
/// (case, position) is one point (its padded window, w * input_dim numbers) of a k-d tree
/// case memory (memory/case_memory.hpp), so the best alignment over the whole library is one
/// nearest-neighbour query; ties go to the lower (case, position).
///
/// **Keeping and switching.** A matched case is kept while the history matches its next
/// position, D(c, j + 1) <= keep_threshold; otherwise the best alignment of the library is
/// taken. At its last position L - 1 a case is kept there while D(c, L - 1) <= keep_threshold
/// (the situation lasts); when it no longer is, the case may continue past its end (the
/// `extending` match, while learning and while the case is shorter than max_case_length) if
/// the history minus its newest input still matches the case's last max(w - 1, 1) positions
/// within keep_threshold: a new input after a matched past becomes the case's next position.
///
/// **Learning** (`learn`, after the output of the step is chosen), one of:
/// * *extend*: an extending match appends (input, output) to its case; the new position
///   starts with the values of the one before;
/// * *create*: when the best distance exceeds match_threshold (or the library is empty) and
///   there is room (max_cases), a new case is made of the last min(w, max_case_length, steps
///   seen) (input, output) pairs; its values start as the best match's (inherit_values) or initial_value;
/// * *adapt*: otherwise, when matched within match_threshold, the case inputs under the
///   window move towards the history, in += a_n (h - in), and the output at the aligned
///   position becomes the step's output. a_n = adaptation_rate, or with adaptation_half_life
///   h > 0, adaptation_rate h / (h + n) for a position adapted n times before: a settling
///   position tends to the mean of the histories it matched and stops drifting away from the
///   situations it was made for (a constant rate lets cases wander, and the library keeps
///   re-creating what they left).
/// With `shared_values` every position of a case reads and writes the same value vector (the
/// case's), so values generalise over a case's positions; extending copies nothing then.
/// With no room and no match the best case is used as it is. `record` is the frozen
/// counterpart: it stores the output in the history and changes nothing else.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lara/core/binary_io.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/params.hpp"
#include "lara/core/space.hpp"
#include "lara/memory/case_memory.hpp"

namespace lara {

/// Parameters of case-based perception. Fields, units and limits: the table below.
struct CasePerceptionParams {
  int window = 4;
  int max_case_length = 30;
  int max_cases = 200;
  double match_threshold = 0.15;
  double keep_threshold = 0.2;
  double adaptation_rate = 0.1;
  double adaptation_half_life = 0.0;
  bool inherit_values = true;
  double initial_value = 0.0;
  bool shared_values = false;
  /// Throws std::invalid_argument naming the first bad field and value.
  void validate() const;
};

template <>
struct ParamTraits<CasePerceptionParams> {
  static constexpr const char* name = "case_perception";
  static auto fields() {
    using P = CasePerceptionParams;
    return std::make_tuple(
        field("window", &P::window).min(1).max(64).doc("inputs of history compared with a case"),
        field("max_case_length", &P::max_case_length).min(1).max(100000).doc("positions a case may grow to"),
        field("max_cases", &P::max_cases).min(1).max(1000000).doc("cases the library may hold"),
        field("match_threshold", &P::match_threshold).above(0).unit("input units, rms")
            .doc("a best match farther than this creates a case (when there is room)"),
        field("keep_threshold", &P::keep_threshold).above(0).unit("input units, rms")
            .doc("the current case is kept while its next position is this close"),
        field("adaptation_rate", &P::adaptation_rate).min(0).max(1).doc("step of a matched case's inputs towards the history"),
        field("adaptation_half_life", &P::adaptation_half_life).min(0).unit("adaptations")
            .doc("the step at a position adapted n times before is adaptation_rate * h / (h + n); 0: constant"),
        field("inherit_values", &P::inherit_values).doc("a new case starts with the values of the best match"),
        field("initial_value", &P::initial_value).doc("values of a new case without a match to inherit from"),
        field("shared_values", &P::shared_values)
            .doc("one value vector per case, shared by its positions (false: one per position)"));
  }
};

/// The alignment of the history with the library found by `observe`.
struct CaseMatch {
  int case_index = -1;   ///< the case (-1: the library is empty)
  int position = -1;     ///< aligned position; == the case's length for an extending match
  double distance = 0.0; ///< D of the file comment (inf when the library is empty)
  bool matched = false;  ///< distance <= match_threshold (or kept, or extending)
  bool kept = false;     ///< continued the case of the previous step
  bool extending = false;  ///< continues past the case's end (learn appends to it)
};

/// What `learn` did.
enum class CaseEvent { None, Created, Extended, Adapted };

/// A library of cases and the history matched against it. Const member functions keep no
/// scratch state (concurrent queries are safe); observe, learn, record and add_case need
/// exclusive access.
class CasePerception {
 public:
  /// `values_per_position` (>= 0) value estimates are kept at every case position.
  CasePerception(Eigen::Index input_dim, Eigen::Index output_dim, int values_per_position,
                 const CasePerceptionParams& params = {});

  /// Starts a new sequence: forgets the history and the current case (not the library).
  void begin();
  /// Appends `input` (input_dim finite numbers) to the history and finds the match (see the
  /// file comment). `learning` allows an extending match.
  const CaseMatch& observe(const ConstVectorRef& input, bool learning = true);
  /// The step's output (output_dim finite numbers) is known: stores it and applies one rule of
  /// the file comment. Requires a preceding observe.
  CaseEvent learn(const ConstVectorRef& output);
  /// As learn, without changing the library (the output enters the history only).
  void record(const ConstVectorRef& output);

  /// The match of the last observe (or after learn: the case and position now aligned).
  const CaseMatch& match() const noexcept { return match_; }
  /// The best alignment over every case and position by direct computation (no index, no
  /// keep rule): the oracle of the k-d tree search.
  CaseMatch best_match_brute_force() const;
  /// D(c, j) of the current history against case c aligned at position j.
  double distance(int c, int j) const;
  /// exp(-(distance / match_threshold)^2).
  double similarity(double distance) const;

  Eigen::Index input_dim() const noexcept { return input_dim_; }
  Eigen::Index output_dim() const noexcept { return output_dim_; }
  int values_per_position() const noexcept { return values_; }
  const CasePerceptionParams& params() const noexcept { return params_; }
  /// Changes thresholds, rates and max_cases (validated; max_cases at least case_count()); the
  /// window and max_case_length lay out the index and must stay as they are.
  void set_params(const CasePerceptionParams& params);
  /// Cases in the library.
  int case_count() const noexcept { return static_cast<int>(cases_.size()); }
  /// Positions of case c.
  int case_length(int c) const;
  /// Total positions over all cases.
  std::size_t positions() const noexcept { return index_.size(); }
  /// Input j of case c (a copy).
  Eigen::VectorXd input(int c, int j) const;
  /// Output j of case c (a copy).
  Eigen::VectorXd output(int c, int j) const;
  /// The values at position j of case c, writable (a learner's estimates).
  Eigen::Map<Eigen::VectorXd> values(int c, int j);
  /// Read-only values.
  Eigen::Map<const Eigen::VectorXd> values(int c, int j) const;
  /// Adds a case from columns of inputs and outputs (equal counts, at most max_case_length)
  /// with the values given (values_per_position x length, or empty for initial_value): hand-made
  /// libraries and tests. Throws when the library is full.
  int add_case(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs, const Eigen::MatrixXd& values = {});
  /// Steps seen since begin (history length before padding, capped at the window).
  int history_size() const noexcept { return static_cast<int>(history_in_.size()); }

  /// The kind of the library's save files and byte strings.
  static constexpr std::string_view kKind = "case-perception";
  /// The save format version this build writes (and the newest it reads).
  /// Version 2 added adaptation_half_life and the adaptation counts; version 1 files read as
  /// half-life 0 (the constant rate they were made with) and counts 0.
  static constexpr std::uint32_t kFormatVersion = 2;
  /// The library as a lara binary container of kind kKind: dimensions, parameters and every
  /// case's inputs, outputs and values. The history is not stored: a loaded library starts as
  /// after begin(), and matches, learns and writes exactly as the saved one does after begin().
  std::string to_bytes() const;
  /// A library from to_bytes(). Truncated, corrupted, foreign or newer bytes, and contents that
  /// break the library's invariants (dimensions, parameters, case lengths, array sizes,
  /// non-finite numbers), throw std::runtime_error naming what is wrong.
  static CasePerception from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  static CasePerception load(const std::string& path);
  /// The payload of to_bytes(), for containers that hold a library (SinsAgent).
  void write(BinaryWriter& out) const;
  /// Reads what write() wrote, in the layout of format `version` (1 or 2).
  static CasePerception read(BinaryReader& in, std::uint32_t version = kFormatVersion);

 private:
  struct Case {
    std::vector<double> in, out, values;  // column-major: dim x length
    std::vector<std::uint32_t> adapted;   // per position: adaptations so far
    int length = 0;
  };
  CaseId id_of(int c, int j) const {
    return static_cast<CaseId>(c) * static_cast<std::uint64_t>(params_.max_case_length) +
           static_cast<std::uint64_t>(j);
  }
  void window_of(int c, int j, Eigen::VectorXd& out) const;
  void history_window(Eigen::VectorXd& out) const;
  void reindex(int c, int first, int last);
  /// The step of an adaptation at a position adapted `adapted` times before.
  double adaptation_step(std::uint32_t adapted) const;
  double extension_distance(int c) const;
  int append_position(int c, const double* input, const double* output, const double* values);

  Eigen::Index input_dim_, output_dim_;
  int values_;
  CasePerceptionParams params_;
  std::vector<Case> cases_;
  CaseMemory<Eigen::Dynamic> index_;
  std::vector<Eigen::VectorXd> history_in_, history_out_;  // oldest first, at most window
  Eigen::VectorXd pending_;  // the input of the last observe, not yet learnt or recorded
  bool observed_ = false;
  CaseMatch match_;
  Eigen::VectorXd scratch_, query_;  // observe and learn only: const queries use their own
  std::vector<Neighbor> found_;
};

}  // namespace lara
