// The σ-aspect graph of one light: for every face that σ can light, the arrangement of the
// discontinuity curves on it (a CGAL Arrangement_2 on the exact kernel, in the face's plane
// coordinates), its regions with ids, and each region's backprojection structure, so that
// the visible part of σ at any point follows in closed form (structure.hpp).
//
// This is the reference construction: curves come from casting every candidate surface
// (ev_caster.hpp, eee_caster.hpp). EEE curves are polylines within the chord band of their
// conics, so a point between a chord and its conic can get the structure across the curve
// (tests assert agreement with the brute force everywhere outside the band).
#pragma once
#include <functional>
#include <memory>
#include <vector>
#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/ev_caster.hpp"
#include "penumbra/aspect/structure.hpp"
#include "penumbra/aspect/sweep.hpp"

namespace penumbra {

struct Region {
  int id = -1;
  int face = -1;
  Vec3 sample;          ///< a point strictly inside, where structures are computed
  /// The oracle's structure at `sample` when the graph was built with
  /// brute_force_structures; empty otherwise (BackprojectionTraversal retrieves them,
  /// radiosity/backprojection_traversal.hpp).
  Structure structure;
};

struct AspectStats {
  CastStats cast;
  Construction construction = Construction::reference;
  SweepStats sweep;   ///< events and backprojection sizes (construction == sweep)
  size_t lit_faces = 0, curves = 0, regions = 0, arrangement_vertices = 0, arrangement_edges = 0;
  /// Arrangement vertices with one edge: a curve that ends on nothing. In a complete graph
  /// every curve ends on another or on the face's border, so each is a gap (a junction
  /// missed by more than the snap pixel, or the curve it ends on was not cast) that joins
  /// the regions on its two sides around its end.
  size_t dangling_ends = 0;
  double seconds_cast = 0, seconds_arrange = 0;  ///< wall
  double cpu_seconds_cast = 0, cpu_seconds_arrange = 0;  ///< CPU, both cores
  /// The arrangements' parts, CPU summed over the faces: snap rounding, CGAL's insertion,
  /// the regions' sample points, the point locators.
  double seconds_snap = 0, seconds_insert = 0, seconds_samples = 0, seconds_locators = 0;
  double seconds_structures = 0;  ///< the brute-force structures (0 without them)
};

struct AspectGraphOptions {
  /// Compute every region's structure by the brute-force oracle at its sample point. Off:
  /// structures stay empty; the Gigus–Canny–Seidel traversal
  /// (radiosity/backprojection_traversal.hpp) retrieves them from one region per face.
  bool brute_force_structures = true;
  /// EEE casting: samples and the polylines' chord tolerance (tools/bench_chords measures
  /// what the tolerance costs in time and in irradiance error).
  EeeParams eee;
  Construction construction = Construction::reference;
};

/// Two regions of one face (a < b) sharing at least one arrangement edge, with the curves
/// (indices into curves(); -1 for the face's own boundary, -2 if unknown) those edges lie on.
struct RegionCrossing {
  int a = -1, b = -1;
  std::vector<int> curves;
};

class AspectGraph {
 public:
  /// Reports progress as (stage, done, total) — stages "cast", "arrangements",
  /// "structures" — from any thread; may be empty.
  using ProgressCallback = std::function<void(const char* stage, long long done, long long total)>;

  AspectGraph(const Polyhedra& mesh, const LightPolygon& light, const ProgressCallback& progress = {});
  AspectGraph(const Polyhedra& mesh, const LightPolygon& light, const AspectGraphOptions& options,
              const ProgressCallback& progress = {});
  ~AspectGraph();
  AspectGraph(AspectGraph&&) noexcept;

  /// The region of face `face` containing p (a point on the face), or -1 when the face has
  /// no arrangement (unlit) or p lies outside it.
  int locate(int face, Vec3 p) const;
  const Region& region(int id) const { return regions_[id]; }
  const std::vector<Region>& regions() const { return regions_; }
  const std::vector<Curve>& curves() const { return curves_; }
  const AspectStats& stats() const { return stats_; }
  const LightPolygon& light() const { return light_; }

  /// The visible rings at p (on `face`, normal n) from the graph's own brute-force
  /// structures: locate, then instantiate the region's structure at p. Empty for unlit
  /// faces. A graph built without them is queried through its traversal
  /// (BackprojectionTraversal::visible_part).
  std::vector<Ring> visible_part(int face, Vec3 p, Vec3 n) const;

  /// Pairs of regions (lower id first, each pair once) that share an arrangement edge: the
  /// curve between them should change the structure, or it is spurious.
  std::vector<std::pair<int, int>> neighbours() const;

  /// neighbours() with, for each pair, the curves of the arrangement edges they share:
  /// crossing from a to b crosses exactly those curves.
  std::vector<RegionCrossing> crossings() const;

  const Polyhedra& mesh() const { return mesh_; }

  /// Whether a face has an arrangement (σ can light it).
  bool lit(int face) const;

  /// The stated band around EEE curves: they are polylines within this distance (chord
  /// tolerance × diagonal) of their conics, so a point closer than this to one may get the
  /// structure of the region across it.
  double chord_band() const { return chord_band_; }
  /// Distance from p to the nearest EEE curve piece on `face` (a linear scan: for tests
  /// and diagnostics), or infinity.
  double distance_to_eee_curves(int face, Vec3 p) const;
  /// The snap band: snap rounding moves a curve by up to two pixels (2 × 2^-30 of the
  /// diagonal), so a region may straddle a curve within this distance of it (a sliver
  /// between two nearly coincident curves), and its sample there may see either side's
  /// structure.
  double snap_band() const { return snap_band_; }
  /// Distance from p to the nearest curve on `face` (a linear scan), or infinity.
  double distance_to_curves(int face, Vec3 p) const;

 private:
  struct FaceArrangement;
  const Polyhedra& mesh_;
  LightPolygon light_;
  std::vector<std::unique_ptr<FaceArrangement>> faces_;  // per mesh face; null when unlit
  std::vector<Region> regions_;
  std::vector<Curve> curves_;
  AspectStats stats_;
  double chord_band_ = 0;
  double snap_band_ = 0;
};

}  // namespace penumbra
