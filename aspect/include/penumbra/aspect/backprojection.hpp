// The brute-force backprojection: the part of a light σ visible from a point p, computed
// from scratch at p. This is the oracle every faster path (the σ-aspect graph, the
// Gigus–Canny–Seidel traversal) is checked against.
//
// Method: every face that can block a segment from p to σ is clipped to the shaft (the
// cone from p over σ's convex hull, in front of σ's plane) and centrally projected from p
// onto σ's plane; the visible part is σ ∩ (p's horizon) minus the union of those
// projections, computed with CGAL's exact Boolean set operations (Epeck) on the projected
// coordinates. The projections themselves are rounded to double: the Booleans are then
// exact and robust on those values, so the result is correct to the rounding of one
// central projection per vertex.
#pragma once
#include <vector>
#include "penumbra/aspect/backprojection_types.hpp"
#include "penumbra/aspect/front_pieces.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct BackprojectionStats {
  long long queries = 0;
  long long faces_tested = 0;      ///< occluder pieces that passed the bounding-box shaft test
  long long faces_projected = 0;   ///< pieces that survived clipping to the exact shaft
  long long boolean_queries = 0;   ///< queries that needed Boolean operations
  void add(const BackprojectionStats& o) {
    queries += o.queries; faces_tested += o.faces_tested;
    faces_projected += o.faces_projected; boolean_queries += o.boolean_queries;
  }
};

/// The faces that could occlude σ at all, preprocessed once per light: each clipped to
/// the half-space in front of σ (what lies on or behind σ's plane occludes nothing) and
/// split into convex pieces (convex faces stay whole, others go by their triangles).
class OccluderSet {
 public:
  OccluderSet(const Polyhedra& mesh, const LightPolygon& light);

  /// The visible part of σ from p (receiver normal n, on face `receiver`, or -1): rings
  /// whose signed sum is the visible region. Empty when p is on or behind σ's plane or σ
  /// is entirely below p's horizon. Not clipped to the horizon unless occluders are
  /// present (Lambert's formula clips anyway; see radiosity/lambert.hpp).
  std::vector<Ring> visible_part(Vec3 p, Vec3 n, int receiver, BackprojectionStats* stats = nullptr) const;

  /// The visible part with the generator of every edge: the exact Boolean path always
  /// (also when nothing blocks), so that the horizon appears as a generator where it cuts σ.
  Backprojection backprojection(Vec3 p, Vec3 n, int receiver, BackprojectionStats* stats = nullptr) const;

  const LightPolygon& light() const { return light_; }
  size_t pieces() const { return pieces_.size(); }

 private:

  struct Work;  // the exact visible set and its labelled input segments (backprojection.cpp)
  /// False when the answer is σ's own loops unchanged (nothing blocks and, unless
  /// `always_exact`, the horizon is left to Lambert); true when `work` holds the exact set.
  /// An empty answer (p behind σ, σ below the horizon) is true with an empty set.
  bool compute(Vec3 p, Vec3 n, int receiver, bool always_exact, BackprojectionStats& stats, Work& work) const;

  LightPolygon light_;
  std::vector<FacePiece> pieces_;
  double plane_eps_;            ///< a point this close to a face's plane lies in it
};

}  // namespace penumbra
