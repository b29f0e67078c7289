// The parts of the scene that matter for one light σ: every face except σ's own, clipped to
// the half-space in front of σ (what lies on or behind σ's plane can neither be lit by σ
// nor block it) and split into convex pieces (convex faces stay whole, others go by their
// triangles). Each piece edge remembers what generates it in a backprojection.
#pragma once
#include <tuple>
#include <utility>
#include <vector>
#include "penumbra/aspect/backprojection_types.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct FacePiece {
  std::vector<Vec3> points;           ///< convex, in front of σ's plane, CCW about normal
  std::vector<Generator> generators;  ///< per edge points[i] → points[i+1]
  Vec3 normal;
  double offset = 0;
  int face = -1;
  Box3 bounds;
};

/// Pieces within `plane_eps` of σ's plane everywhere are dropped (no solid angle).
std::vector<FacePiece> front_pieces(const Polyhedra& mesh, const LightPolygon& light, double plane_eps);

/// Sutherland–Hodgman against the half-space side(x) >= 0 for a convex polygon, carrying
/// each edge's generator: an edge cut by the plane keeps its generator, and the new edge
/// along the plane gets `clip`.
template <class Side>
void clip_convex(std::vector<Vec3>& poly, std::vector<Generator>& gens, Side side, Generator clip) {
  const size_t m = poly.size();
  std::vector<Vec3> out;
  std::vector<Generator> out_gens;
  out.reserve(m + 2);
  out_gens.reserve(m + 2);
  for (size_t i = 0; i < m; ++i) {
    const Vec3 a = poly[i], b = poly[(i + 1) % m];
    const double sa = side(a), sb = side(b);
    const bool ia = sa >= 0, ib = sb >= 0;
    if (ia) { out.push_back(a); out_gens.push_back(gens[i]); }
    if (ia != ib) {
      // Interpolate from the lexicographically smaller end point, so that the two faces
      // sharing an edge (which traverse it in opposite directions) get bit-identical clip
      // points: their projections then share the edge exactly and leave no rounding slit.
      Vec3 p = a, q = b;
      double sp = sa, sq = sb;
      if (std::tie(q.x, q.y, q.z) < std::tie(p.x, p.y, p.z)) { std::swap(p, q); std::swap(sp, sq); }
      out.push_back(p + (sp / (sp - sq)) * (q - p));
      out_gens.push_back(ia ? clip : gens[i]);
    }
  }
  poly = std::move(out);
  gens = std::move(out_gens);
}

}  // namespace penumbra
