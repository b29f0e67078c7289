// The compressed store of every region's structure (docs/maths.md, "The traversal's
// invariants", storage): regions numbered in the preorder of a minimum spanning forest
// over the region adjacency and over regions alike in structure; each feature of a
// structure (a dart g → next, and for a generator occurring twice its predecessor too)
// lives over a few preorder intervals; a region's structure is the stabbing query at its
// index, O(log r + size). Intervals, nodes, the feature table and the index are
// bit-packed (packed_bits.hpp). Private to radiosity/src.
#pragma once
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "interval_tree.hpp"
#include "packed_bits.hpp"
#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/radiosity/backprojection_traversal.hpp"

namespace penumbra {

class StructureStore {
 public:
  /// Stores `structures` (canonical, one per region) over the graph's `crossings`; fills
  /// the storage counts of `stats` (intervals, features, exceptions, bytes).
  StructureStore(const std::vector<Structure>& structures, const std::vector<RegionCrossing>& crossings,
                 TraversalStats& stats);

  /// Region `id`'s structure, exactly as stored.
  Structure structure(int id) const;
  /// The region's index in the preorder.
  uint32_t index(int id) const { return uint32_t(preorder_[id]); }

 private:
  struct Feature {
    uint32_t a, b, c, k;  ///< packed generators (c = none for a dart a → b), occurrence k
  };
  // The feature table, bit-packed: per feature the indices of a, b and c among the distinct
  // generators (c = their count for none) and k, at the widths the largest need (a few
  // hundred generators: 4 bytes a feature instead of 16).
  std::vector<uint32_t> generators_;  ///< packed generators, sorted
  BitVector features_;
  unsigned generator_bits_ = 1, occurrence_bits_ = 1;
  PackedInts preorder_;               ///< region id → index in the preorder, log2(r) bits each
  IntervalTree tree_;
  std::unordered_map<int, Structure> exceptions_;  ///< regions the features cannot rebuild

  Feature feature(uint32_t f) const;
  /// The structure the tree's features rebuild for region `id` (exceptions not consulted);
  /// false if they do not rebuild it unambiguously.
  bool from_tree(int id, Structure& out) const;
  static bool rebuild(const std::vector<Feature>& fs, Structure& out);
};

}  // namespace penumbra
