// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The k-d tree case memory (SPEC section 4, "Case memory"; thesis ch. 4.3): points in R^d, each
/// under a 64-bit id chosen by the caller, with insert, remove, move, k-nearest and radius
/// queries whose results equal a brute-force scan exactly.
///
/// **Results.** Distances are *squared* Euclidean distances, accumulated in dimension order,
/// `sum_{i=0}^{d-1} (q_i - p_i)^2` in double precision; a brute-force scan computing the same
/// sum gets bit-identical numbers. Results are sorted by (squared distance, id), so ties
/// (equal coordinates under different ids, or equidistant points) come out in increasing id
/// order and every query is deterministic whatever the history of the memory.
///
/// **Design.** A k-d tree whose balanced (re)builds are done by nanoflann's static
/// `KDTreeSingleIndexAdaptor` and whose leaves are fixed-capacity blocks of `leaf_size`
/// points (coordinates and ids stored contiguously in the block):
///
/// * *insert* descends to the leaf on the point's side of every split, widening the split
///   bounds it passes so that they always enclose the subtree's points, and appends to the
///   leaf's block; a full leaf is split at the median of its widest coordinate;
/// * *remove* moves the leaf's last point into the hole (no tombstones are left in the tree);
///   *move* overwrites the point where it is stored when the new position lies within every
///   split bound above its leaf (a small move, as the case-based approximator's), and is a
///   remove followed by an insert under the same id otherwise;
/// * queries are a branch-and-bound descent over the split bounds; a subtree is skipped only
///   when its lower bound exceeds the current k-th distance (or the radius) by a relative
///   margin of 1e-9, far above the rounding of that bound, so nothing that could equal or tie
///   with a result is ever pruned.
///
/// This replaces the "static tree + linearly scanned buffer of recent inserts" design: with
/// 100k points, a buffer small enough for queries within 1.5x of a static tree forces a full
/// rebuild every few hundred inserts (17-20 us per insert), and a buffer large enough for
/// ~1.6 us inserts makes queries 1.7-3.4x slower (docs/benchmarks-memory.md).
///
/// **Rebuild policy** (measured in `docs/benchmarks-memory.md`):
///
/// * *partial* — every inner node counts the points on its two sides; when an insertion
///   makes one side hold more than `balance` (default 0.75) of a subtree of at least
///   `2 * leaf_size` points, the highest such subtree is rebuilt by nanoflann from its points
///   (the scapegoat rule), provided the subtree has seen inserts and removals of at least a
///   quarter of its size since it was built — without that, points that no split separates
///   (equal coordinates) would rebuild it at every insert. Uniform growth from empty triggers this a few times in 100k
///   inserts; adversarial orders (sorted inserts, clusters) trigger it as often as needed to
///   keep the depth O(log n);
/// * *full* — when the removals and moves out of their leaf since the last full rebuild
///   exceed `rebuild_fraction` (default 0.5) times the current size, the whole tree is rebuilt, which
///   tightens split bounds left loose by points that moved or left and compacts storage;
/// * `rebuild()` forces a full rebuild; load and from_bytes build balanced trees.
///
/// **Complexity** (n points, d dimensions, leaf size b). Insert, remove and move descend (or,
/// for a move within its leaf's bounds, climb) the tree in O(d log n) plus amortised rebuild work: full rebuilds cost O(d n log n) once per
/// `rebuild_fraction * n` removals and moves, i.e. O(d log n) each; partial rebuilds add at
/// most O(d log^2 n) per insert, and next to nothing for well-spread inserts. contains and
/// point are O(1) expected (hash map). k-nearest costs what it costs in a static k-d tree
/// (about O(d (b + k) log n) for well-spread points), O(n log n) when k >= size(); radius
/// search visits the leaves that meet the ball. Memory is O(d n) (blocks are 50-100% full).
///
/// **Thread safety** (docs/concurrency.md). Const member functions (queries) keep no scratch
/// state, so any number of threads may run them on one memory at once. A modification (insert,
/// remove, move, clear, rebuild, load) needs exclusive access: no other thread may query or
/// modify the memory meanwhile. The memory takes no lock itself (a learner's queries must not
/// pay for one); threads that share it take its `access_lock()` — shared around queries,
/// exclusive around modifications — as the Python binding does around every call.
///
/// Instantiated in the library for d = 2, 3, 6 and `Eigen::Dynamic` (dimension given at run
/// time, for Python); for other fixed dimensions include `lara/memory/case_memory-inl.hpp`.
/// The memory owns all its data and keeps no reference to arguments.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "lara/core/access_lock.hpp"
#include "lara/core/params.hpp"
#include "lara/detail/kd_build.hpp"

namespace lara {

class BinaryWriter;
class BinaryReader;

/// The caller's id for a stored point (the payload: e.g. the index of an instance's value).
using CaseId = std::uint64_t;

/// One query result.
struct Neighbor {
  /// The id of the stored point.
  CaseId id = 0;
  /// Squared Euclidean distance from the query, summed in dimension order.
  double squared_distance = 0.0;

  /// Same id and bit-for-bit the same distance.
  friend bool operator==(const Neighbor& a, const Neighbor& b) {
    return a.id == b.id && a.squared_distance == b.squared_distance;
  }
  /// Not ==.
  friend bool operator!=(const Neighbor& a, const Neighbor& b) { return !(a == b); }
};

/// Tuning of a CaseMemory; validated by its constructor (and by load).
/// Fields and limits: the table below (leaf_size 32 is the measured choice,
/// docs/benchmarks-memory.md).
struct CaseMemoryParams {
  std::size_t leaf_size = 32;
  double balance = 0.75;
  double rebuild_fraction = 0.5;
};

template <>
struct ParamTraits<CaseMemoryParams> {
  static constexpr const char* name = "case_memory";
  static auto fields() {
    using P = CaseMemoryParams;
    return std::make_tuple(
        field("leaf_size", &P::leaf_size).min(2).max(1024)
            .doc("most points a leaf holds (balanced builds fill leaves to 3/4 of it)"),
        field("balance", &P::balance).above(0.5).below(1)
            .doc("scapegoat balance: a subtree is rebuilt when one side holds more than this fraction"),
        field("rebuild_fraction", &P::rebuild_fraction).above(0)
            .doc("removals and moves since the last full rebuild, as a fraction of the size, that trigger one"));
  }
};

/// Counters describing a memory's structure, for tests and benchmarks.
struct CaseMemoryStats {
  std::size_t size = 0;              ///< points stored
  std::size_t leaves = 0;            ///< leaf blocks in use
  std::size_t depth = 0;             ///< longest root-to-leaf path, in nodes (1 = the root is a leaf)
  std::size_t leaf_splits = 0;       ///< leaves split by insertions, since construction
  std::size_t partial_rebuilds = 0;  ///< subtrees rebuilt by the balance rule
  std::size_t full_rebuilds = 0;     ///< whole-tree rebuilds (rebuild fraction, rebuild(), load)
};

/// A k-d tree case memory over points in R^Dim (Dim > 0 fixed at compile time, or
/// `Eigen::Dynamic` with the dimension given to the constructor). See the file comment for
/// the semantics, the design and the rebuild policy.
template <int Dim>
class CaseMemory {
  static_assert(Dim > 0 || Dim == Eigen::Dynamic, "CaseMemory: Dim must be positive or Eigen::Dynamic");

 public:
  /// A point of the memory.
  using Point = Eigen::Matrix<double, Dim, 1>;
  /// Input vectors (any contiguous double vector; the size is checked at run time).
  using ConstRef = Eigen::Ref<const Eigen::VectorXd>;
  /// A read-only view of a stored point, valid until the memory is next modified.
  using PointView = Eigen::Map<const Point>;

  /// The save/load kind.
  static constexpr const char* kKind = "case-memory";
  /// The save/load format version this build writes (and the newest it reads).
  static constexpr std::uint32_t kFormatVersion = 1;
  /// The most points a memory holds (node, block and slot indices are 32-bit).
  static constexpr std::size_t kMaxSize = std::size_t{1} << 30;

  /// An empty memory of dimension Dim (fixed-size instantiations only). Throws
  /// std::invalid_argument naming the field when `params` is out of range.
  template <int D = Dim, std::enable_if_t<(D > 0), int> = 0>
  explicit CaseMemory(const CaseMemoryParams& params = {}) : CaseMemory(Eigen::Index{Dim}, params) {}
  /// An empty memory of dimension `dim` (>= 1; must equal Dim when Dim is fixed).
  explicit CaseMemory(Eigen::Index dim, const CaseMemoryParams& params = {});

  /// The dimension d of the points.
  Eigen::Index dim() const noexcept { return dim_; }
  /// Number of points stored.
  std::size_t size() const noexcept { return slot_of_.size(); }
  /// True when no point is stored.
  bool empty() const noexcept { return slot_of_.empty(); }
  /// The parameters in use.
  const CaseMemoryParams& params() const noexcept { return params_; }
  /// The lock that threads sharing this memory take (shared to query, exclusive to modify);
  /// the memory's own functions never take it. A copy of the memory has its own.
  AccessLock& access_lock() const noexcept { return access_lock_; }

  /// Stores `point` under `id`. Throws std::invalid_argument when `point` has the wrong size or
  /// a NaN/inf entry, when `id` is already stored (use move) or when the memory holds kMaxSize
  /// points; the memory is then unchanged.
  void insert(CaseId id, const ConstRef& point);
  /// Removes the point stored under `id`; std::invalid_argument when `id` is not stored.
  void remove(CaseId id);
  /// Replaces the point stored under `id` by `point` (same checks as insert; `id` must be
  /// stored).
  void move(CaseId id, const ConstRef& point);
  /// True when `id` is stored.
  bool contains(CaseId id) const { return slot_of_.count(id) != 0; }
  /// A copy of the point stored under `id`; std::invalid_argument when `id` is not stored.
  Point point(CaseId id) const;
  /// Removes every point (the parameters stay).
  void clear();

  /// The `k` stored points nearest to `query`, sorted by (squared distance, id); all points
  /// when k >= size(), none when k = 0. Throws std::invalid_argument for a query of the wrong
  /// size or with NaN/inf entries.
  std::vector<Neighbor> k_nearest(const ConstRef& query, std::size_t k) const;
  /// k_nearest into `out` (its previous content is replaced; its capacity is reused).
  void k_nearest(const ConstRef& query, std::size_t k, std::vector<Neighbor>& out) const;
  /// Every stored point p with squared distance <= radius * radius from `query` (the
  /// boundary is included), sorted by (squared distance, id). `radius` must be finite and
  /// >= 0.
  std::vector<Neighbor> radius_search(const ConstRef& query, double radius) const;
  /// radius_search into `out` (its previous content is replaced).
  void radius_search(const ConstRef& query, double radius, std::vector<Neighbor>& out) const;

  /// Calls `f(CaseId id, PointView point)` once for every stored point, in an order that is
  /// unspecified but deterministic (the same operations give the same order). `f` must not
  /// modify the memory.
  template <class F>
  void for_each(F&& f) const {
    const std::size_t cap = block_capacity();
    for (std::uint32_t block = 0; block < block_leaf_.size(); ++block) {
      if (block_leaf_[block] == kNone) continue;
      const std::uint32_t count = nodes_[block_leaf_[block]].right;
      for (std::uint32_t e = 0; e < count; ++e) {
        const std::size_t entry = block * cap + e;
        f(entry_ids_[entry], PointView(coords_.data() + entry * static_cast<std::size_t>(dim_), dim_));
      }
    }
  }
  /// Every stored id, ascending.
  std::vector<CaseId> ids() const;

  /// Rebuilds the whole tree, balanced (queries after it run as on a freshly built static
  /// tree). Results never depend on it.
  void rebuild();
  /// Structure counters.
  CaseMemoryStats stats() const;
  /// Checks the internal invariants (split bounds enclose their points, counts and the id
  /// index agree); throws std::logic_error naming the first violation. For tests.
  void verify_structure() const;

  /// Writes the memory (dimension, parameters, and the points in id order) to `path` through
  /// lara::save_binary, kind "case-memory"; the file is replaced atomically.
  void save(const std::string& path) const;
  /// Replaces the memory's content and parameters by those saved in `path`. A missing,
  /// truncated or corrupted file, another kind, a newer format version or a dimension other
  /// than dim() raises std::runtime_error naming the path and the problem, and leaves the
  /// memory unchanged.
  void load(const std::string& path);
  /// The bytes `save` would write (for Python pickling).
  std::string to_bytes() const;
  /// A memory from to_bytes() output (its dimension when Dim is Eigen::Dynamic; it must equal
  /// Dim otherwise). Errors as for load, naming "bytes".
  static CaseMemory from_bytes(const std::string& bytes);

 private:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  static constexpr std::size_t kNoEntry = static_cast<std::size_t>(-1);

  // A tree node (32 bytes, two per cache line). Inner nodes: split dimension, the bounds that
  // enclose the two subtrees along it, the children. Leaves: dim = -1, left = the block,
  // right = the number of points in it.
  struct Node {
    double low_max = 0.0;
    double high_min = 0.0;
    std::uint32_t left = kNone;
    std::uint32_t right = 0;
    std::uint32_t parent = kNone;
    std::int32_t dim = -1;
  };
  // Points under each side of an inner node (kept apart from Node: only modifications read them).
  struct Counts {
    std::uint32_t low = 0;
    std::uint32_t high = 0;
    // Inserts and removals below the node since it was built or split: a subtree is rebuilt
    // for balance only after changes of a quarter of its size, which bounds the rebuild work
    // per change even when the points cannot be split (many equal coordinates).
    std::uint32_t changes = 0;
  };

  template <class Collector>
  void search(std::uint32_t node, const double* query, double* gap, double lower_bound,
              Collector& collector) const;
  std::size_t block_capacity() const noexcept { return params_.leaf_size; }
  void check_point(const ConstRef& point, const char* field) const;
  std::uint32_t slot_or_throw(CaseId id, const char* op) const;
  std::uint32_t new_slot();
  std::uint32_t new_node();
  std::uint32_t new_block(std::uint32_t leaf);
  void write_entry(std::size_t entry, std::uint32_t slot, CaseId id, const double* point);
  void place(std::uint32_t slot, CaseId id, const double* point);
  void unlink(std::uint32_t slot);
  // Overwrites the point in `slot` by `point` where it is stored when no split bound above its
  // leaf excludes it (returns true); false, and nothing changed, otherwise.
  bool move_in_place(std::uint32_t slot, const double* point);
  void split_leaf(std::uint32_t leaf, std::uint32_t slot, CaseId id, const double* point);
  void rebuild_subtree(std::uint32_t root);
  void collect(std::uint32_t node);
  void reset_tree();
  std::uint32_t adopt(std::uint32_t built, std::uint32_t target, std::uint32_t parent);
  void build_scratch(std::uint32_t root, std::uint32_t parent);
  void release_scratch();
  void after_change();
  void write_payload(BinaryWriter& out) const;
  static CaseMemory parse(BinaryReader& in, Eigen::Index expected_dim);

  Eigen::Index dim_;
  CaseMemoryParams params_;

  std::vector<Node> nodes_;  // nodes_[0] is the root
  std::vector<Counts> counts_;  // per node
  std::vector<std::uint32_t> free_nodes_;
  // Leaf blocks: block b holds entries [b * cap, (b + 1) * cap), the first `count` in use.
  std::vector<double> coords_;               // per entry, dim_ values
  std::vector<CaseId> entry_ids_;            // per entry
  std::vector<std::uint32_t> entry_slots_;   // per entry: the slot of the point stored there
  std::vector<std::uint32_t> block_leaf_;    // per block: its leaf, kNone when free
  std::vector<std::uint32_t> free_blocks_;
  // Slots give each stored point a stable handle, so splits and rebuilds move entries without
  // touching the hash map.
  std::vector<std::size_t> slot_entry_;      // per slot: its entry, kNoEntry when free
  std::vector<std::uint32_t> free_slots_;
  std::unordered_map<CaseId, std::uint32_t> slot_of_;

  std::size_t changes_since_rebuild_ = 0;  // removals and moves since the last full rebuild
  std::size_t size_at_rebuild_ = 0;
  CaseMemoryStats counters_;

  mutable AccessLock access_lock_;

  // Scratch of the modifying operations (never touched by const members).
  std::vector<double> scratch_coords_;
  std::vector<CaseId> scratch_ids_;
  std::vector<std::uint32_t> scratch_slots_;
  std::vector<std::uint32_t> scratch_order_;
  std::vector<detail::KdBuildNode> build_nodes_;
  std::vector<std::uint32_t> build_order_;
};

extern template class CaseMemory<2>;
extern template class CaseMemory<3>;
extern template class CaseMemory<6>;
extern template class CaseMemory<Eigen::Dynamic>;

/// The case memory with its dimension chosen at run time (the Python binding's).
using DynamicCaseMemory = CaseMemory<Eigen::Dynamic>;

}  // namespace lara
