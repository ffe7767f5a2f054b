// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Tile coding (CMAC), the non-virtual fast path: TileCoder<D> for a compile-time input
/// dimension D, or Eigen::Dynamic (SPEC section 4; thesis ch. 4.2). The Approximator wrapper
/// is Cmac (cmac.hpp), built on TileCoder<Eigen::Dynamic>; both read and write the same files.
///
/// ## Tilings and tile indices
///
/// T tilings cover the skewed unit box. In dimension d every tiling has tiles of width 1/n_d
/// (n_d = resolution[d]) and n_d + 1 tiles, one more than the box needs, so that a displaced
/// tiling still covers it. Tiling t is displaced by o_{t,d} tile widths, o in [0, 1):
///
/// * uniform:    o_{t,d} = t / T (every dimension alike, along the diagonal);
/// * asymmetric: o_{t,d} = ((t * (2d + 1)) mod T) / T — the displacement vector (1, 3, 5, ...)
///   of Miller & Glanz and Sutton & Barto, wrapped (T a power of two, T >= 4 * dims is the
///   usual recommendation).
///
/// For a point u of the skewed unit box, tiling t's tile has coordinates
/// c_{t,d} = floor(u_d * n_d + o_{t,d}) in [0, n_d], and its exact identity (key) is
///
///     key(t, u) = t * N + sum_d c_{t,d} * prod_{e<d} (n_e + 1),   N = prod_d (n_d + 1)
///
/// (dimension 0 varies fastest). Dense storage (the default) keeps one parameter per tile:
/// the parameter index is the key itself, T * N parameters in all. Hashed storage keeps a fixed
/// table of M = hash_size slots; tile `key` lives in slot
///
///     slot(key) = floor((mix64(key) >> 32) * M / 2^32)      (mix64 from lara/core/rng.hpp)
///
/// and tiles whose slots coincide share a parameter.
///
/// ## Values, weights, step size
///
/// f(q) = sum over tilings of the parameter of q's tile. The active set is the T parameters,
/// each with weight 1 (their sum is T), and step_size_scale() is 1/T: a learner updating with
/// alpha * (1/T) * delta moves f(q) by alpha * delta. Parameters start at initial_value / T,
/// so f starts at initial_value (up to rounding).
///
/// ## Collisions (hashed storage)
///
/// visit(q) records q's tiles: a tile whose slot is free claims it; a tile whose slot is held
/// by another tile is a collision. collisions() counts the *distinct* tiles that found their
/// slot occupied, size() the claimed slots. Tiles are recorded only by visit(), which the
/// learner calls at each visited input; predict, active_set and update never change them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include "lara/approx/approximator.hpp"
#include "lara/approx/input_map.hpp"
#include "lara/core/rng.hpp"

namespace lara {

class BinaryWriter;
class BinaryReader;

/// How the tilings are displaced against each other (thesis ch. 4.2).
enum class TileOffsets : std::uint8_t {
  uniform = 0,     ///< o_{t,d} = t / T
  asymmetric = 1,  ///< o_{t,d} = ((t (2d + 1)) mod T) / T
};

/// How tile parameters are stored.
enum class TileStorage : std::uint8_t {
  dense = 0,   ///< one parameter per tile, T * prod(n_d + 1)
  hashed = 1,  ///< a fixed table of hash_size slots; colliding tiles share a parameter
};

template <>
struct EnumNames<TileOffsets> {
  static constexpr std::array<std::pair<TileOffsets, const char*>, 2> values{
      {{TileOffsets::uniform, "uniform"}, {TileOffsets::asymmetric, "asymmetric"}}};
};
template <>
struct EnumNames<TileStorage> {
  static constexpr std::array<std::pair<TileStorage, const char*>, 2> values{
      {{TileStorage::dense, "dense"}, {TileStorage::hashed, "hashed"}}};
};

/// "uniform" / "asymmetric".
const char* to_string(TileOffsets offsets) noexcept;
/// "dense" / "hashed".
const char* to_string(TileStorage storage) noexcept;

/// Configuration of a tile coder (TileCoder<D>, Cmac); validated at construction. Fields and
/// limits: ParamTraits<TileCoderParams> below TileCoderBase.
struct TileCoderParams {
  int tilings = 8;
  std::vector<int> resolution{10};
  TileOffsets offsets = TileOffsets::asymmetric;
  TileStorage storage = TileStorage::dense;
  std::uint32_t hash_size = 65536;
  double initial_value = 0.0;
};

/// The part of a tile coder that does not depend on the input dimension: configuration,
/// storage, hashing and collision bookkeeping, serialisation. Compiled once in src/. Use it
/// through TileCoder<D> or Cmac.
class TileCoderBase {
 public:
  /// Largest dense parameter count (2^28 doubles, 2 GiB); beyond it use hashed storage.
  static constexpr std::uint64_t kMaxDenseParameters = std::uint64_t{1} << 28;
  /// Largest number of tilings.
  static constexpr int kMaxTilings = 1024;
  /// The kind of tile-coder save files (binary_io.hpp), shared with Cmac.
  static constexpr std::string_view kKind = "tile-coder";
  /// The current version of the tile-coder payload format.
  static constexpr std::uint32_t kFormatVersion = 1;
  /// The key stored in a free hashed slot (no tile has it).
  static constexpr std::uint64_t kEmptySlot = ~std::uint64_t{0};

  /// The input map (bounds and skewing).
  const InputMap& input_map() const noexcept { return map_; }
  /// The configuration, with the resolution expanded to one entry per dimension.
  const TileCoderParams& params() const noexcept { return params_; }
  /// Number of tilings T.
  int tilings() const noexcept { return tilings_; }
  /// True for hashed storage.
  bool hashed() const noexcept { return hashed_; }
  /// N = prod_d (n_d + 1), the tiles of one tiling.
  std::uint64_t tiles_per_tiling() const noexcept { return tiles_per_tiling_; }
  /// The displacement o_{t,d} of tiling t in dimension d, in tile widths, in [0, 1).
  double offset(int t, Eigen::Index d) const;
  /// The parameter index of tile `key` (dense: the key; hashed: its slot, see the file comment).
  std::uint32_t slot(std::uint64_t key) const noexcept {
    if (!hashed_) return static_cast<std::uint32_t>(key);
    return static_cast<std::uint32_t>(((mix64(key) >> 32) * std::uint64_t{params_.hash_size}) >> 32);
  }

  /// Dense: every parameter; hashed: the slots claimed by visit().
  std::size_t size() const noexcept { return hashed_ ? used_ : theta_.size(); }
  /// The number of parameters (dense: T * N; hashed: hash_size).
  std::size_t capacity() const noexcept { return theta_.size(); }
  /// Same as capacity(): every active index is below it.
  std::size_t parameter_count() const noexcept { return theta_.size(); }
  /// Distinct tiles that visit() found in a slot held by another tile (0 for dense storage).
  std::size_t collisions() const noexcept { return collided_.size(); }
  /// The parameter at `index`; throws std::invalid_argument unless index < parameter_count().
  double parameter(std::uint32_t index) const;
  /// All parameters, by index.
  const std::vector<double>& parameters() const noexcept { return theta_; }
  /// The same, writable (Approximator::linear_parameters).
  double* mutable_parameters() noexcept { return theta_.data(); }
  /// The key held by each hashed slot (kEmptySlot when free); empty for dense storage.
  const std::vector<std::uint64_t>& slot_keys() const noexcept { return keys_; }

  /// theta_i += alpha_delta * weight_i over `set`; validated like Approximator::update().
  void update(const ActiveSet& set, double alpha_delta);
  /// The same over raw arrays of `n` entries.
  void update(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta);
  /// The same without validation: every index < parameter_count(), alpha_delta finite.
  void update_unchecked(const std::uint32_t* index, const double* weight, std::size_t n,
                        double alpha_delta) noexcept {
    double* theta = theta_.data();
    for (std::size_t i = 0; i < n; ++i) theta[index[i]] += alpha_delta * weight[i];
  }

  /// "cmac(8 tilings, asymmetric, dense, 10x10x10)".
  std::string name() const;

  /// The state parsed from a payload, not yet installed.
  struct State {
    /// The parameters, by index.
    std::vector<double> theta;
    /// Hashed: the tile key held by each slot (kEmptySlot when free); dense: empty.
    std::vector<std::uint64_t> keys;
    /// Hashed: the tiles that found their slot held by another tile.
    std::unordered_set<std::uint64_t> collided;
    /// Hashed: the number of claimed slots.
    std::size_t used = 0;
  };
  /// Appends the configuration and the state (not the InputMap header) to a payload.
  void write_state(BinaryWriter& out) const;
  /// Parses what write_state() wrote, checking that the configuration equals this one's (a
  /// mismatch fails through in.fail naming the field) and that the state is consistent.
  /// Does not modify *this.
  State parse_state(BinaryReader& in) const;
  /// Installs a parsed state (moves only).
  void install(State&& state) noexcept;

  /// The tile coder as a binary container of kind "tile-coder" (the format Cmac uses too).
  std::string to_bytes() const;
  /// Restores a state written by to_bytes() (or by a Cmac) of the same shape; throws
  /// std::runtime_error, leaving *this unchanged, otherwise.
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`.
  void load(const std::string& path);

 protected:
  /// Validates `params` (std::invalid_argument naming the field) and allocates the storage.
  TileCoderBase(BoxSpace bounds, TileCoderParams params, const Skewing& skewing);

  /// Records the T tiles `keys` of a visited point (hashed storage; see the file comment).
  void claim(const std::uint64_t* keys);

  InputMap map_;
  TileCoderParams params_;
  int tilings_ = 0;
  bool hashed_ = false;
  std::uint64_t tiles_per_tiling_ = 0;
  std::array<double, kMaxInputDim> scale_{};          // n_d
  std::array<std::uint64_t, kMaxInputDim> stride_{};  // prod_{e<d} (n_e + 1)
  std::vector<double> offsets_;                       // o_{t,d} at [t * dims + d]
  std::vector<double> theta_;
  std::vector<std::uint64_t> keys_;                   // hashed: the tile holding each slot
  std::unordered_set<std::uint64_t> collided_;        // hashed: tiles that found their slot taken
  std::size_t used_ = 0;                              // hashed: claimed slots
};

template <>
struct ParamTraits<TileCoderParams> {
  static constexpr const char* name = "tile_coder";
  static auto fields() {
    using P = TileCoderParams;
    return std::make_tuple(
        field("tilings", &P::tilings).min(1).max(TileCoderBase::kMaxTilings).doc("number of tilings T"),
        field("resolution", &P::resolution).min(1).max(1 << 24).size(1, 64)
            .doc("tiles across the unit interval per tiling: one per input dimension, or one for all"),
        field("offsets", &P::offsets).doc("displacement of the tilings: uniform t/T, or asymmetric ((t (2d + 1)) mod T)/T"),
        field("storage", &P::storage).doc("dense (one parameter per tile) or hashed into hash_size slots"),
        field("hash_size", &P::hash_size).min(1).doc("slots of the hashed table (hashed storage only)"),
        field("initial_value", &P::initial_value).doc("the prediction before learning (each parameter starts at it / T)"));
  }
};

/// A tile coder with a compile-time input dimension D (1..kMaxInputDim) or Eigen::Dynamic:
/// the non-virtual fast path of the CMAC (thesis ch. 4.2). The loops over dimensions and
/// tilings are inline, with D known to the compiler; everything else is in TileCoderBase.
/// Inputs are validated, clamped and skewed exactly as by an Approximator.
///
/// Common instantiations (2, 3, 4, Dynamic) are compiled into the library; others are
/// instantiated from tile_coder-inl.hpp where used.
template <int D = Eigen::Dynamic>
class TileCoder : public TileCoderBase {
  static_assert(D == Eigen::Dynamic || (D >= 1 && D <= kMaxInputDim),
                "TileCoder<D>: D must be Eigen::Dynamic or in [1, kMaxInputDim]");

 public:
  /// Largest number of dimensions held on the stack during an evaluation.
  static constexpr int kBuffer = D == Eigen::Dynamic ? static_cast<int>(kMaxInputDim) : D;

  /// A tile coder over `bounds` (D inputs when D is fixed) with `params` and `skewing`
  /// (identity by default). Throws std::invalid_argument naming the offending field.
  explicit TileCoder(BoxSpace bounds, TileCoderParams params = {}, const Skewing& skewing = {});

  /// Number of inputs (D when fixed).
  Eigen::Index dim() const noexcept {
    if constexpr (D == Eigen::Dynamic) {
      return map_.dim();
    } else {
      return D;
    }
  }

  /// f(q); validated like Approximator::predict.
  double predict(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// The T parameter indices of q's tiles into `out[0..tilings())`.
  void tiles(const Eigen::Ref<const Eigen::VectorXd>& q, std::uint32_t* out) const;
  /// The active set of q: its T parameter indices, each with weight 1.
  void active_set(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const;
  /// Records q's tiles (hashed storage; a no-op for dense storage).
  void visit(const Eigen::Ref<const Eigen::VectorXd>& q);

  /// f at a point u[0..dim()) of the skewed unit box (not validated).
  double predict_unit(const double* u) const noexcept;
  /// f at [u_head; map(tails.col(j))] into out[j] for every column j, for one point of the
  /// skewed unit box whose first `head_dim` entries u_head are shared (already mapped) and whose
  /// remaining entries come from the validated, unmapped `tails`: the head's contribution to
  /// every tile key is computed once. Equals predict_unit of each point bit for bit (tile keys
  /// are integers, and the tilings are summed in the same order).
  void predict_tails_unit(const double* u_head, Eigen::Index head_dim, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                          double* out) const noexcept;
  /// The share of the validated, unmapped tails (input dimensions head_dim..dim()) in every
  /// tile key: for tiling t and tail j, sum over those dimensions of c_{t,d} * stride_d, into
  /// out[t * tails.cols() + j]. Work predict_shares_unit() then skips.
  void tail_key_shares(Eigen::Index head_dim, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                       std::uint64_t* out) const noexcept;
  /// predict_tails_unit() for tails given by their key shares (tail_key_shares()): `count`
  /// values into out, bit for bit the same.
  void predict_shares_unit(const double* u_head, Eigen::Index head_dim, const std::uint64_t* shares,
                           Eigen::Index count, double* out) const noexcept;
  /// The exact tile keys of u, one per tiling, into `out[0..tilings())`.
  void keys_unit(const double* u, std::uint64_t* out) const noexcept;
  /// The parameter indices of u's tiles into `out[0..tilings())`.
  void tiles_unit(const double* u, std::uint32_t* out) const noexcept;
  /// visit() at u.
  void visit_unit(const double* u);
  /// Each tiling's share of the key of a point whose first `head_dim` entries (of the skewed
  /// unit box) are u_head: for tiling t, t * tiles_per_tiling() plus the head dimensions' terms,
  /// into base[0..tilings()). A tile key is base[t] plus its tail's share (tail_key_shares()).
  void head_keys(const double* u_head, Eigen::Index head_dim, std::uint64_t* base) const noexcept;
  /// predict_shares_unit() with the head's shares already computed by head_keys(): `count`
  /// values into out, bit for bit the same. (Dense or hashed, as the coder is.)
  void predict_keyed(const std::uint64_t* base, const std::uint64_t* shares, Eigen::Index count,
                     double* out) const noexcept;

 private:
  // The hot loops, for a compile-time dimension N (D, or for D = Dynamic the fixed N in 1..4
  // that equals dim(), so that the Approximator path runs unrolled loops too) or N = Dynamic.
  template <int N>
  double predict_n(const double* u) const noexcept;
  template <int N>
  void keys_n(const double* u, std::uint64_t* out) const noexcept;
  template <int H, int T>
  void head_keys_n(const double* u_head, Eigen::Index head_dim, std::uint64_t* base) const noexcept;
  template <bool Hashed, int T>
  void predict_keyed_as(const std::uint64_t* base, const std::uint64_t* shares, Eigen::Index count,
                        double* out) const noexcept;
  template <int N, bool Hashed>
  void predict_tails_n(const double* u_head, Eigen::Index head_dim, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                       double* out) const noexcept;
  template <int N>
  void tiles_n(const double* u, std::uint32_t* out) const noexcept;
  // Calls f(std::integral_constant<int, T>{}) with T = tilings() when it is 4, 8 or 16,
  // Eigen::Dynamic otherwise.
  template <class F>
  decltype(auto) with_tilings(F&& f) const noexcept;
  // Calls f(std::integral_constant<int, N>{}) with the N above.
  template <class F>
  decltype(auto) with_dim(F&& f) const noexcept;

  // key(t) of the file comment, with `off` pointing at tiling t's displacements. u_d * n_d is
  // recomputed per tiling rather than staged in a buffer: the caller has just written u with
  // scalar stores, and a vectorised read of such a buffer stalls on store forwarding.
  template <int N>
  std::uint64_t key_of(int t, const double* u, const double* off) const noexcept {
    const Eigen::Index n = N == Eigen::Dynamic ? map_.dim() : N;
    std::uint64_t key = static_cast<std::uint64_t>(t) * tiles_per_tiling_;
    for (Eigen::Index d = 0; d < n; ++d) {
      const auto k = static_cast<std::size_t>(d);
      // u_d n_d + o >= 0, so truncation is floor (and much cheaper than std::floor).
      const auto c = static_cast<std::uint64_t>(static_cast<std::int64_t>(u[d] * scale_[k] + off[d]));
      key += c * stride_[k];
    }
    return key;
  }
};

}  // namespace lara

#include "lara/approx/tile_coder-inl.hpp"

namespace lara {
extern template class TileCoder<2>;
extern template class TileCoder<3>;
extern template class TileCoder<4>;
extern template class TileCoder<Eigen::Dynamic>;
}  // namespace lara
