// Gigus–Canny–Seidel retrieval of every region's backprojection structure (Stewart & Ghali,
// Section 4): the brute-force oracle computes one region per connected part of each face's
// arrangement; every other region's structure follows from a neighbour's by the bounded
// change that crossing the shared curve makes (a generator inserted or removed, a 3-cycle
// born or dying, two darts swapping successors: a ring pinching in two or two merging),
// chosen among the candidates as the only one geometrically valid at the region's sample
// point — or, when none or several are, from the oracle (counted as a fallback).
//
// Validation is geometric, at the region's sample point, without Booleans: the candidate's
// rings instantiated, their edges along their lines with the visible side on the left,
// vertices on their features and hidden by no occluder, no occluder edge inside, probes of
// σ inside exactly where a ray finds them visible; several fitting candidates are told
// apart by rays where they differ (aspect/README.md, "Backprojections by traversal").
//
// Storage: a compressed store of every region's structure, answered by a stabbing query
// in an interval tree over the regions' preorder (radiosity/src/structure_store.hpp;
// `bench_aspect --traversal` prints its bytes per region against the structures'
// own). The materialized structures can be kept as a cache.
//
// The parts, each in its own private file of radiosity/src: traversal_context.hpp (the
// scene seen from σ), candidate_catalogue.hpp (the candidates one crossing away),
// candidate_validator.hpp (validity at a sample, arbitration), structure_store.cpp (the
// compressed store); this class's .cpp is the walk.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "penumbra/aspect/aspect_graph.hpp"

namespace penumbra {

class StructureStore;

struct TraversalOptions {
  /// Also compute every region's brute-force structure at its sample and count mismatches.
  bool check = false;
  /// Keep every region's structure (queries as fast as before); the interval tree is
  /// always built.
  bool keep_materialized = true;
};

struct TraversalStats {
  size_t regions = 0;
  size_t roots = 0;         ///< first region of each connected part of a face: the oracle
  size_t derived = 0;       ///< retrieved from a neighbour by one valid candidate
  size_t fallbacks = 0;     ///< the oracle, because no candidate or several were valid
  size_t ambiguous = 0;     ///< fallbacks with several valid candidates
  size_t two_step = 0;      ///< derived regions that needed two changes at once (coinciding curves)
  size_t arbitrated = 0;    ///< derived regions where several candidates fitted and rays decided
  size_t contact_slivers = 0;  ///< fallbacks across the plane of faces touching at a corner (a sliver may open there)
  size_t candidates = 0;    ///< distinct candidate structures validated
  size_t checked = 0, mismatches = 0;   ///< with TraversalOptions::check
  std::vector<int> mismatched;          ///< region ids whose retrieved structure ≠ the oracle's
  size_t intervals = 0, features = 0, exceptions = 0;
  size_t bytes_traversal = 0;     ///< the sum of the five below: all a stabbing query reads
  size_t bytes_intervals = 0;     ///< the interval tree's intervals
  size_t bytes_tree_nodes = 0;    ///< its nodes and their orders by hi
  size_t bytes_features = 0;      ///< the feature table
  size_t bytes_index = 0;         ///< region id → preorder index
  size_t bytes_exceptions = 0;    ///< structures kept whole
  size_t bytes_materialized = 0;  ///< every region's Structure (vector headers + elements)
  size_t bytes_materialized_heap = 0;  ///< the same with glibc's per-allocation overhead
                                       ///< (chunks of max(32, 16⌈(n + 8)/16⌉) bytes)
  double seconds = 0;             ///< the whole retrieval (walk + tree), without the check
  double seconds_oracle = 0;      ///< of which the oracle (roots and fallbacks), thread CPU summed
  double seconds_walks = 0;       ///< the walks (oracle included), thread CPU summed
  double seconds_store = 0;       ///< the structure store (spanning forest, intervals, tree)
  double cpu_seconds = 0;         ///< CPU of the whole retrieval, both cores
  double seconds_check = 0;
  /// Fallbacks over regions that are not roots (0 when there are none).
  double fallback_fraction() const {
    return regions > roots ? double(fallbacks) / double(regions - roots) : 0.0;
  }
};

class BackprojectionTraversal {
 public:
  /// Retrieves the structure of every region of `graph` (built with or without its own
  /// brute-force structures; they are not read). The graph must outlive the traversal.
  explicit BackprojectionTraversal(const AspectGraph& graph, const TraversalOptions& options = {});
  ~BackprojectionTraversal();
  BackprojectionTraversal(BackprojectionTraversal&&) noexcept;

  const AspectGraph& graph() const { return *graph_; }

  /// Region `id`'s structure (canonical form, structure.hpp) by a stabbing query in the
  /// interval tree.
  Structure structure(int id) const;
  /// The materialized structure (only while keep_materialized).
  const Structure& materialized(int id) const { return materialized_[id]; }
  bool has_materialized() const { return !materialized_.empty(); }
  /// Region `id`'s structure: the materialized one when kept, else by a stabbing query.
  Structure region_structure(int id) const { return has_materialized() ? materialized_[id] : structure(id); }

  /// The visible rings at p (on `face`, normal n): locate p's region in the graph and
  /// instantiate its structure at p — no brute force per query. Empty for unlit faces.
  std::vector<Ring> visible_part(int face, Vec3 p, Vec3 n) const;

  /// The region's index in the walk (the preorder of the spanning tree).
  uint32_t walk_index(int id) const;
  /// The neighbour whose structure the walk changed into `id`'s, -1 for roots and fallbacks.
  int derived_from(int id) const { return derived_from_[id]; }
  const TraversalStats& stats() const { return stats_; }

 private:
  const AspectGraph* graph_;
  std::vector<int> derived_from_;     ///< diagnostics only (not part of the storage)
  std::unique_ptr<StructureStore> store_;
  std::vector<Structure> materialized_;
  TraversalStats stats_;
};

/// Bytes of a structure held in a std::vector (headers and element storage, no allocator
/// overhead).
size_t structure_bytes(const Structure& s);
/// The same counting what glibc malloc really takes per allocation.
size_t structure_heap_bytes(const Structure& s);

}  // namespace penumbra
