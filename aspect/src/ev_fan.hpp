// Private to aspect/src: the EV fan caster shared by its three files.
//   ev_caster.cpp             the entry points, the candidate enumeration (run, run_listed)
//                             and the three generic families ⟨σ vertex, edge⟩, ⟨σ edge,
//                             vertex⟩, ⟨edge, vertex⟩;
//   ev_degenerate_families.cpp  the families that exist only in degenerate position
//                             (parallel edge pairs, faces seen edge-on, a face's plane
//                             through a vertex, horizon events in a receiver's own plane);
//   ev_fan_cast.cpp           the engine: a fan's traces, breakpoints and the walk over its
//                             elementary intervals, and the culling tests the families share.
#pragma once
#include <tbb/combinable.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "penumbra/aspect/ev_caster.hpp"
#include "penumbra/aspect/front_pieces.hpp"
#include "penumbra/aspect/plane_frame.hpp"
#include "piece_tree.hpp"

namespace penumbra::ev_fan {

constexpr double kPi = std::numbers::pi;

// An angle brought into [lo, lo + 2π).
inline double wrap(double a, double lo) {
  while (a < lo) a += 2 * kPi;
  while (a >= lo + 2 * kPi) a -= 2 * kPi;
  return a;
}

// The arc of directions from the origin to the points of segment [p, q] (not through the
// origin): [lo, hi] with hi − lo < π.
inline std::pair<double, double> arc_of(Vec2 p, Vec2 q) {
  double a = std::atan2(p.y, p.x), b = std::atan2(q.y, q.x);
  if (cross(p, q) < 0) std::swap(a, b);
  b = wrap(b, a);
  return {a, b};
}

// Intersection of two arcs [a0, a1], [b0, b1] (each shorter than π).
inline std::optional<std::pair<double, double>> intersect_arcs(std::pair<double, double> a, std::pair<double, double> b) {
  const double b0 = wrap(b.first, a.first);
  double lo = std::max(a.first, b0), hi = std::min(a.second, b0 + (b.second - b.first));
  if (hi > lo) return std::pair{lo, hi};
  // b may start before a: try b shifted down by 2π.
  const double c0 = b0 - 2 * kPi;
  lo = std::max(a.first, c0);
  hi = std::min(a.second, c0 + (b.second - b.first));
  if (hi > lo) return std::pair{lo, hi};
  return std::nullopt;
}

// Parameter t where the line {t·d} meets the line through p, q; NaN if parallel.
inline double ray_line(Vec2 d, Vec2 p, Vec2 q) {
  const Vec2 e = q - p;
  const double den = cross(d, e);
  if (den == 0) return NAN;
  return cross(p, e) / den;
}

// The same, but only where it meets the closed segment [p, q].
inline bool ray_segment(Vec2 d, Vec2 p, Vec2 q, double& t) {
  const Vec2 e = q - p;
  const double den = cross(d, e);
  if (den == 0) return false;
  t = cross(p, e) / den;
  const double u = cross(p, d) / den;
  return u >= 0 && u <= 1;
}

// A fan's plane Π, origin at the pivot: the critical line at angle φ has direction
// cos φ·u + sin φ·v.
using Frame = PlaneFrame;
inline Vec3 direction(const Frame& f, double phi) { return std::cos(phi) * f.u + std::sin(phi) * f.v; }

struct Trace {
  Vec2 a, b;
  int piece;
};

// Where the fan's features sit along each critical line t·d(φ) (pivot at t = 0).
enum class Mode {
  light_vertex_edge,   // ⟨s, e⟩: s = pivot (on σ), e beyond, generator e
  light_edge_vertex,   // ⟨g, v⟩: g behind the pivot v (generator)
  edge_then_vertex,    // ⟨e, v⟩: σ, e, v (generator = v = pivot)
  vertex_then_edge,    // ⟨e, v⟩: σ, v (pivot), e (generator)
  vertex_only,         // ⟨face plane, v⟩: σ, v (pivot, generator); no edge to cross
  light_point_pair,    // ⟨g, e1 ∥ e2⟩: pivot = where σ's edge g pierces plane(e1, e2) (on σ),
                       // then e1 and e2 in either order; generator = the farther of the two
  scene_point_pair,    // ⟨e3, e1 ∥ e2⟩: pivot = where scene edge e3 pierces plane(e1, e2);
                       // the line leaves σ, then meets e1, e2 and the pivot in height order
  light_point_face,    // ⟨g, face⟩: pivot = where σ's edge g pierces a face's plane (on σ); the
                       // line grazes across the (convex) face; generator = where it leaves it
  scene_point_face,    // ⟨e3, face⟩: pivot = where scene edge e3 pierces a face's plane; the
                       // line leaves σ, then meets the pivot and grazes across the (convex)
                       // face in height order; generator = the farther of the two
};

struct Fan {
  Mode mode;
  Frame frame;
  double phi0, phi1;
  Vec2 ea, eb;        // the scene edge's segment in the frame (modes with an edge)
  Vec2 ga, gb;        // the light edge's segment (light_edge_vertex), or e2 (light_point_pair)
  int edge = -1;      // scene edge whose tangency is tested, or -1
  bool source_at_pivot = false;  // vertex_only with the vertex on σ itself
  std::vector<std::pair<Vec2, Vec2>> chords;  // σ ∩ Π, for breakpoints (scene_point_pair)
  std::vector<Vec2> polygon;                  // the grazed face (light_point_face, scene_point_face), CCW
  std::vector<int> excluded_faces;
  int vertex = -1;    // the scene vertex every line passes through (the pivot), or -1
  Curve prototype;
};

class Caster {
 public:
  Caster(const Polyhedra& mesh, const LightPolygon& light);
  void run(std::vector<Curve>& out, CastStats& stats);
  void run_listed(const EvSurfaceList& list, std::vector<Curve>& out, CastStats& stats);

 private:
  void finish(tbb::combinable<std::vector<Curve>>& curves, tbb::combinable<CastStats>& local_stats,
              std::vector<Curve>& out, CastStats& stats);

  // The families (each builds fans and casts them).
  void light_vertex_edge(int s, int e, std::vector<Curve>& out, CastStats& st);
  void light_edge_vertex(int g, int v, std::vector<Curve>& out, CastStats& st);
  void scene_edge_vertex(int e, int v, std::vector<Curve>& out, CastStats& st);
  void parallel_pair(int e1, int e2, std::vector<Curve>& out, CastStats& st);
  void horizon_events(int f, std::vector<Curve>& out, CastStats& st);
  void light_point_face(int f, std::vector<Curve>& out, CastStats& st);
  void scene_point_face(int f, std::vector<Curve>& out, CastStats& st);
  void face_plane_vertex(int f, int v, std::vector<Curve>& out, CastStats& st);

  // Culling tests the families share (ev_fan_cast.cpp).
  bool front_edge(int e, Vec3& a, Vec3& b) const;
  bool edge_tangent_in_plane(int e, Vec3 m, Vec3 edge_dir) const;
  bool parallel(Vec3 a, Vec3 b) const;
  bool plane_reaches_sigma(Vec3 unit_normal, Vec3 point) const;
  std::vector<std::vector<Vec3>> solid_cones(int v) const;
  bool enters_solid_at(int v, Vec3 d) const;
  std::vector<std::pair<Vec2, Vec2>> sigma_chords(const Frame& frame) const;

  // The engine (ev_fan_cast.cpp).
  struct Evaluation {
    bool valid = false;
    int trace = -1;
    bool contact = false;
  };
  Evaluation evaluate(const Fan& fan, const std::vector<Trace>& traces, double phi) const;
  void cast(const Fan& fan, std::vector<Curve>& out, CastStats& st);

  const Polyhedra& mesh_;
  const LightPolygon& L_;
  double eps_;
  std::vector<FacePiece> pieces_;
  PieceTree tree_;  // over pieces_
  std::vector<std::vector<int>> vertex_faces_, vertex_edges_;
  std::vector<char> edge_convex_;
  std::vector<std::vector<std::vector<Vec3>>> vertex_cones_;  // solid_cones per vertex
  std::vector<Vec3> light_vertices_;
  std::vector<std::pair<Vec3, Vec3>> light_edges_;
  std::vector<int> light_prev_;   // the σ edge ending at each σ vertex
};

}  // namespace penumbra::ev_fan
