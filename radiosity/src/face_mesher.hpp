// Private to radiosity/src: the discontinuity mesher's shared vocabulary. Per face a CGAL
// constrained Delaunay triangulation (Constrained_triangulation_plus_2 over Epeck with exact
// intersections, so crossing and overlapping constraints are split at exact points) in the
// face's frame, in units of the scene's diagonal (FaceMesher), and the global refinement
// rounds over all faces (Refiner). The files that use it:
//   face_mesher.cpp         one face's triangulation: domain marking, Steiner points, split points;
//   curve_conditioning.cpp  the face's loops and curves as constraints (snapping, clustering);
//   discontinuity_mesh.cpp  refinement: base size, light error, element shape;
//   node_splitting.cpp      the mesh's nodes, split along D0 curves, and its elements;
//   concave_edges.cpp       where two faces meet each in front of the other (grading);
//   uniform_mesh.cpp        the uniform mesh of a budget, for comparison.
#pragma once
#include "penumbra/radiosity/discontinuity_mesh.hpp"
#include "penumbra/aspect/vec2.hpp"
#include "penumbra/aspect/seconds_since.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <unordered_map>
#include <vector>

namespace penumbra::mesher {

using K = CGAL::Epeck;
using Point2 = K::Point_2;

struct VInfo {
  double value = 0;
  bool has_value = false;
  bool on_d0 = false;   // an end of a constrained edge that lies on a D0 curve
  bool on_boundary = false;  // on the face's boundary, where the light may be evaluated as 0
};
struct FInfo {
  int nesting = -1;     // boundary crossings from the infinite face; odd: inside the face
  const void* key[3] = {nullptr, nullptr, nullptr};  // the vertices the estimate below is for
  double err = 0;       // absolute interpolation error estimate
  int node[3] = {-1, -1, -1};
  bool in_domain() const { return nesting > 0 && nesting % 2 == 1; }
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VInfo, K>;
using Fb0 = CGAL::Triangulation_face_base_with_info_2<FInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fb0>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_intersections_tag>;
using CDTP = CGAL::Constrained_triangulation_plus_2<CDT>;
using FaceH = CDTP::Face_handle;
using VertexH = CDTP::Vertex_handle;

using P2 = Vec2;  // a point of a face, in the mesher's frame and units
inline P2 approx(const Point2& p) { return {CGAL::to_double(p.x()), CGAL::to_double(p.y())}; }
inline double cross2(P2 a, P2 b, P2 c) { return orient(a, b, c); }
inline double dist2(P2 a, P2 b) { return distance2(a, b); }

// Distance from p to segment ab.
inline double seg_dist(P2 p, P2 a, P2 b) {
  const double l2 = dist2(a, b);
  double t = l2 > 0 ? ((p.x - a.x) * (b.x - a.x) + (p.y - a.y) * (b.y - a.y)) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::sqrt(dist2(p, {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}));
}

enum ConstraintKind : char { kBoundary = 0, kD0 = 1, kSmooth = 2 };

// The mesher works in each face's frame in units of the scene's diagonal, every input
// coordinate rounded to a multiple of 2^-40 (9e-13 of the diagonal, far below the 1e-9 snap;
// interior nodes are off their exact place by at most half of that).
// A scene scaled, rotated or moved then gives the mesher the same numbers (its vertices differ
// from the original's by roundings, ~1e-16 of their magnitude, which this grid absorbs unless
// a coordinate straddles a grid boundary), so every exact predicate — the Delaunay
// triangulation of the many co-circular points a bisected rectangle has — and every tie
// among equal priorities goes the same way: the mesh is the same mesh. In scene units the
// Delaunay flips and the budget's cut through equal-length elements followed the roundings
// (Cornell box scaled by 1e-3: 4,628 elements against 4,621, pixels off by up to 16%).
// The grid does not reach the output: nodes at the face's corners take the corners' own
// positions and nodes on its boundary are put back onto its edges, so the elements still
// tile the face to roundings (a thin face's area would otherwise be off by its perimeter
// times the grid).
inline double on_grid(double x) { return std::ldexp(std::nearbyint(std::ldexp(x, 40)), -40); }

// Priorities to 20 significant bits, for the same reason: the light at a point of the scaled
// scene differs from the original's by roundings, and ranking by those roundings would break
// ties (uniform light, symmetric elements) differently.
inline double coarse(double x) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  int e;
  const double m = std::frexp(x, &e);
  return std::ldexp(std::nearbyint(std::ldexp(m, 20)), e - 20);
}

// One face: its triangulation and what the refinement needs to know about it.
struct FaceMesher {
  int face = -1;
  FaceFrame frame;
  CDTP cdt;
  std::unordered_map<const void*, char> kind;   // constraint (vertex list) → ConstraintKind
  double area = 0, area_tol = 0, diagonal = 1;  // in the mesher's units (diagonal = 1)
  double unit = 1;                                // the scene's diagonal: one mesher unit
  Vec3 normal;
  std::map<std::pair<double, double>, Vec3> corners3;   // grid position → the exact corner
  std::vector<std::pair<Vec3, Vec3>> edges3;             // the face's edges, exact
  size_t constraint_segments = 0, curves_dropped = 0, elements = 0;
  size_t evaluations = 0, steps = 0;
  double max_value = 0;
  std::vector<FaceH> domain;   // in-domain finite faces, after mark()
  std::vector<std::pair<P2, P2>> concave;  // the face's concave edges (concave_edges), in its frame

  // The distance from the nearest vertex of f to the face's concave edges (INFINITY: none).
  double concave_distance(FaceH f) const {
    double d = INFINITY;
    for (int i = 0; i < 3; ++i)
      for (const auto& [a, b] : concave) d = std::min(d, seg_dist(pt(f, i), a, b));
    return d;
  }

  // Odd count of boundary constraints through the edge (overlapping loops cancel), and
  // whether a D0 curve runs along it.
  void classify(FaceH f, int i, bool& toggles, bool& d0);
  bool is_d0(FaceH f, int i);
  // Flood fill from the infinite face, counting boundary crossings; D0 flags on vertices.
  void mark();
  // A refinement point, kept off vertices and put onto constrained edges within `snap`.
  void insert_steiner(Point2 p, double snap);

  P2 pt(FaceH f, int i) const { return approx(f->vertex(i)->point()); }
  double area_of(FaceH f) const { return 0.5 * cross2(pt(f, 0), pt(f, 1), pt(f, 2)); }
  double scene_area(FaceH f) const { return area_of(f) * unit * unit; }
  P2 local(Vec3 x) const {
    const Vec2 q = frame.to2(x);
    return {on_grid(q.x / unit), on_grid(q.y / unit)};
  }
  Vec3 to3(P2 q) const { return frame.to3({q.x * unit, q.y * unit}); }
  // Where a vertex of the triangulation goes in the scene (see on_grid).
  Vec3 place(VertexH v) const {
    const P2 q = approx(v->point());
    if (auto c = corners3.find({q.x, q.y}); c != corners3.end()) return c->second;
    const Vec3 p = to3(q);
    if (!v->info().on_boundary) return p;
    double best = INFINITY;
    Vec3 out = p;
    for (const auto& [a, b] : edges3) {
      const Vec3 ab = b - a;
      const double l2 = dot(ab, ab);
      const double t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
      const Vec3 x = a + t * ab;
      if (const double d = length(p - x); d < best) { best = d; out = x; }
    }
    return out;
  }
};

struct Candidate {
  double priority;
  int face;
  Point2 split;
};

// The split point of a triangle: the midpoint of its longest edge, exact on constrained
// edges (so it splits the constraint instead of landing a rounding beside it).
Point2 split_point(FaceMesher& fm, FaceH f, double& longest);

struct Refiner {
  const Polyhedra& mesh;
  std::vector<FaceMesher> faces;
  double diagonal = 1;  // in the mesher's units
  double snap = 0;
  double unit = 1;      // the scene's diagonal

  // Rounds of global selection: every face lists its candidates (in parallel), the best
  // `batch` over all faces are inserted (in parallel per face), until no candidate is left
  // or the element budget is spent.
  template <class Priority>
  size_t rounds(size_t budget, const Priority& priority) {
    return rounds(budget, priority, [](FaceMesher& fm, FaceH f) { double l; return split_point(fm, f, l); });
  }
  template <class Priority, class Split>
  size_t rounds(size_t budget, const Priority& priority, const Split& split) {
    size_t steps = 0, last_elements = 0;
    for (int round = 0; round < 10000; ++round) {
      std::vector<std::vector<Candidate>> per_face(faces.size());
      tbb::parallel_for(size_t(0), faces.size(), [&](size_t k) {
        FaceMesher& fm = faces[k];
        for (FaceH f : fm.domain) {
          const double pr = coarse(priority(fm, f));
          if (pr <= 1) continue;
          per_face[k].push_back({pr, int(k), split(fm, f)});
        }
      });
      std::vector<Candidate> all;
      for (auto& v : per_face) for (auto& c : v) all.push_back(std::move(c));
      size_t elements = 0;
      for (const FaceMesher& fm : faces) elements += fm.elements;
      // Stop when nothing is left to split, the budget is spent, or the last round changed
      // nothing (every split point already a vertex).
      if (all.empty() || elements + 2 > budget || elements == last_elements) break;
      last_elements = elements;
      const size_t batch = std::min({all.size(), std::max<size_t>(1, (budget - elements) / 2),
                                     std::max<size_t>(32, elements / 5)});
      std::nth_element(all.begin(), all.begin() + (batch - 1), all.end(),
                       [](const Candidate& a, const Candidate& b) { return a.priority > b.priority; });
      all.resize(batch);
      std::vector<std::vector<Point2>> inserts(faces.size());
      for (auto& c : all) inserts[c.face].push_back(std::move(c.split));
      steps += batch;
      tbb::parallel_for(size_t(0), faces.size(), [&](size_t k) {
        if (inserts[k].empty()) return;
        for (const Point2& p : inserts[k]) faces[k].insert_steiner(p, snap);
        faces[k].steps += inserts[k].size();
        faces[k].mark();
      });
    }
    return steps;
  }
};
// The concave edges of the scene (concave_edges.cpp), per face: segments of a face's edge
// along which another face meets it, each in front of the other, listed on both faces.
std::vector<std::vector<std::pair<Vec3, Vec3>>> concave_edges(const Polyhedra& mesh);

// Triangulates every face: loops, and (when given) its curves, snapped and as constraints.
void triangulate(Refiner& r, const std::vector<Curve>& curves, const MeshParams& params);

// The mesh of the refined triangulations: nodes (one per fan of elements between D0 curves
// around each vertex) and elements; stats, and the time since t0.
DiscontinuityMesh assemble(Refiner& r, std::chrono::steady_clock::time_point t0);

}  // namespace penumbra::mesher
