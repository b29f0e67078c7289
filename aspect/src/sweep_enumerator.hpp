// The output-sensitive enumerator's state and steps (sweep.hpp), private to aspect/src:
// the scene's adjacency and bounds, σ's features, and the geometry the vertex events, edge
// walks and crossings share. The steps are defined in sweep_enumerator.cpp (driver, shaft),
// sweep_backprojection.cpp (backprojections and the surfaces they name),
// sweep_edge_walk.cpp (event roots along an edge) and sweep_crossings.cpp (where cast
// surfaces cross edges).
#pragma once
#include <tbb/combinable.h>

#include <chrono>
#include <map>
#include <utility>
#include <vector>

#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/sweep.hpp"
#include "penumbra/aspect/seconds_since.hpp"

namespace penumbra {
namespace sweep {

struct Line3 {
  Vec3 p, d;            // p + s·d
  bool segment = false;  // s ∈ [0, 1] only (scene and σ edges)
  bool valid = false;
};

inline double det3(Vec3 a, Vec3 b, Vec3 c) { return dot(a, cross(b, c)); }

// The real roots of c0 + c1 t + c2 t² in [lo, hi], appended to out.
void quadratic_roots(double c0, double c1, double c2, double lo, double hi, std::vector<double>& out);

// What a sample's backprojection says: its rings as cycles of generators (consecutive
// repeats merged), each generator with the scene edges whose images lie along it.
struct Cycle {
  std::vector<Generator> gens;
  std::vector<std::vector<int>> also;  // further scene edges collinear with gens[i]'s edge
};

}  // namespace sweep

class SweepEnumerator::Impl {
 public:
  using Line3 = sweep::Line3;
  using Cycle = sweep::Cycle;

  Impl(const Polyhedra& mesh, const LightPolygon& light);
  // Vertex events, nearest σ first (the order only matters for load balance: each
  // backprojection is computed from scratch).
  SurfaceEnumeration vertices(SweepStats& stats) const;
  // Edge walks of `edges` (nearest σ first), each cut at its forced events too (per edge,
  // parameters along the walk, sorted; may be empty).
  SurfaceEnumeration edges(std::vector<int> edges, const std::vector<std::vector<double>>& forced,
                           SweepStats& stats) const;
  // The walk's orientation of edge e: from its end nearer σ.
  std::pair<Vec3, Vec3> walk_ends(int e) const;
  // Where each generating edge crosses the surfaces of `curves` (grouped by generating
  // features): the surface's plane (EV and D1 fans) or quadric (EEE) met by the edge's
  // line inside the box of the surface's features and curves — a superset of where it
  // crosses the surface itself. Per edge, walk parameters in [0, 1], unsorted.
  std::vector<std::vector<double>> crossings(const std::vector<Curve>& curves) const;

 private:
  // Can the fan's critical line through x (a point of its plane) be one: through the
  // pivot, meeting the fan's edges, landing on σ's box, x beyond the features? Loose: it
  // only drops crossings that cannot be.
  bool fan_line_plausible(const Curve& c, Vec3 x) const;
  // Is the line from x with direction d properly blocked before σ's plane: through the
  // interior of some face triangle (touching an edge or vertex, or grazing, is not)? A
  // surface whose line through x is blocked does not reach x, so B cannot change there.
  bool blocked(Vec3 x, Vec3 d) const;
  // Does one face triangle properly block every line from x to the segment y0 y1 of σ's
  // plane (both end lines, hence all)? Other configurations are not blocked.
  bool blocked_fan(Vec3 x, Vec3 y0, Vec3 y1) const;
  // The plane of an EV or D1 fan (normal m through w); false for the receiver-plane
  // horizon events (lines in a receiver's own plane, no fan).
  bool fan_plane(const Curve& c, Vec3& m, Vec3& w) const;
  // `box` grown by feature f.
  void extend_by(Box3& box, const Feature& f) const;
  // The threads' findings, each family sorted and unique, with the D1 pairs they name.
  SurfaceEnumeration combine(tbb::combinable<SurfaceEnumeration>& found, tbb::combinable<SweepStats>& local,
                             SweepStats& stats) const;
  // An edge that can bound a backprojection or generate: not flat, convex (a reflex edge
  // is never tangent to a line), something of it in front of σ.
  bool generating_edge(int e) const;
  // Scene edges that can occlude σ from some point below height `top` inside `box`
  // (which holds σ): the shaft's bounding box, and nearer σ than the farthest point.
  std::vector<int> shaft_edges(const Box3& box, double top) const;
  // A generator's line (σ edge, scene edge, or a face's trace on σ's plane).
  Line3 line_of(const Generator& g) const;
  // The cycles of B(x), with collinear scene edges among `candidates` attached.
  std::vector<Cycle> backprojection_at(Vec3 x, const std::vector<int>& candidates, SweepStats& st) const;
  // A vertex event: the surfaces ⟨e, v⟩ and ⟨g, v⟩ read off B(v).
  void vertex_event(int v, SurfaceEnumeration& found, SweepStats& st) const;
  // Fans lying in a face's plane: their lines graze the face (seen edge-on), so no
  // backprojection has area where they run — ⟨e, v⟩ for an edge and a vertex of one face,
  // ⟨s, e⟩ for a σ vertex in the plane of a face of e, ⟨g, v⟩ for a σ edge in the plane of
  // a face of v. O(face size²) per face: enumerated outright.
  void face_plane_fans(int f, SurfaceEnumeration& found) const;
  // Fans in a plane through σ's edge g holding a scene edge: ⟨e, v⟩ for the scene edges
  // and vertices in the plane, and the D1 planes of parallel pairs in it. Their lines
  // graze σ (they reach it on g only), so no backprojection has area along them
  // (sweep_degenerate_planes.cpp).
  void light_edge_planes(int g, SurfaceEnumeration& found) const;
  // Faces in one plane (within eps_) that touch, each connected group of two or more.
  std::vector<std::vector<int>> shared_face_planes() const;
  // ⟨e, v⟩ and D1 pairs among the features of one such group, where its plane reaches σ.
  void shared_plane_fans(const std::vector<int>& faces, SurfaceEnumeration& found) const;
  // Planes holding three or more parallel generating edges (within eps_), each grazed
  // (both its faces on one side of the plane, or one in it), with solids on both sides:
  // each as its grazed edges, sorted; the planes sorted.
  std::vector<std::vector<int>> parallel_edge_planes() const;
  // Where such a plane reaches σ: ⟨e, v⟩ for its edges and the ends of its edges whose
  // solids lie on the other side, landing on its chord of σ's hull (fan_lands_on), and
  // its pairs of edges on opposite sides as D1 planes, where their lines can land there.
  void parallel_edge_plane_fans(const std::vector<int>& edges, SurfaceEnumeration& found) const;
  // ⟨e, v⟩ for e in `edges` and v in `verts` (not e's ends) whose lines can land on the
  // segment y0 y1 of σ's plane (σ's edge, or the plane's chord of σ's hull), and every
  // parallel pair of `edges` with no common vertex, as D1 planes: the fans of one plane
  // holding them all.
  void plane_fans(const std::vector<int>& edges, const std::vector<int>& verts, Vec3 y0, Vec3 y1,
                  SurfaceEnumeration& found) const;
  // Can a line through scene vertex v and a point of edge e (in one plane with the
  // segment y0 y1 of σ's plane) meet σ's plane on that segment, unblocked from v on?
  // Loose: true where the landing is unbounded; false only where one face triangle
  // blocks every such line.
  bool fan_lands_on(int e, int v, Vec3 y0, Vec3 y1) const;
  // The surfaces named by the vertices of B(x), x on edge e.
  void record(int e, const std::vector<Cycle>& cycles, SurfaceEnumeration& found) const;
  // Does the line through x with direction d pass segment l (when l is a segment) and meet
  // σ's plane within σ's bounding box? A loose test that only drops impossible events.
  bool plausible(Vec3 x, Vec3 d, const Line3& l) const;
  // Does the line through x with direction d meet σ's plane inside σ's (padded) box?
  bool lands_on_sigma(Vec3 x, Vec3 d) const;

  // What an edge walk's events are tested against: the shaft's edges as lines (σ's edges
  // too) with their normals at the walk's ends, and their end points (σ's vertices too).
  struct Shaft {
    std::vector<Line3> lines;
    std::vector<Vec3> normals_p, normals_q;  // (l.p − x) × l.d at x = P and x = Q
    std::vector<Vec3> points;
    std::vector<int> line_edges;      // lines[k]'s scene edge (σ's edges follow them)
    std::vector<int> point_vertices;  // points[k]'s scene vertex (σ's vertices follow them)
  };
  // Is scene edge e on the silhouette seen from x: both its faces on one side of the
  // plane through x and e (or x in a face's plane, or e not between exactly two faces)?
  // Only there can e's image bound B(x); an event on an edge whose image lies inside the
  // projection of its own faces changes nothing.
  bool silhouette(int e, Vec3 x) const;
  // Is vertex v the end of some silhouette edge seen from x (only then can its image be a
  // vertex of B(x))?
  bool on_silhouette(int v, Vec3 x) const;
  Shaft shaft_of(Vec3 P, Vec3 Q, const std::vector<int>& cand) const;
  // Candidate event parameters in (lo, hi] where B(x(t)), x(t) = P + t (Q − P), can change,
  // for a backprojection with cycles `cycles`: sorted.
  std::vector<double> events(Vec3 P, Vec3 Q, const std::vector<Cycle>& cycles, const Shaft& shaft, double lo, double hi,
                             SweepStats& st) const;
  // Where x(t) crosses the plane of two parallel lines of the shaft (scene edges, σ's
  // edges), in (lo, hi], sorted: their images coincide there and part, so a sliver of σ
  // can open between them inside the occluded part, where no vertex of B(x) shows it.
  // Independent of B: computed once per walk and treated as cuts. Loose: only pairs
  // whose images from x overlap inside σ, with scene edges on the silhouette from x and
  // the lines from x to the overlap not all blocked by one face triangle, are kept. Each kept crossing names the triple of the walked edge
  // e and the pair (the D1 plane of two scene edges pierced by e, or the EEE surface of
  // a σ edge, a scene edge parallel to it and e) in `found`.
  std::vector<double> parallel_planes(int e, Vec3 P, Vec3 Q, const Shaft& shaft, double lo, double hi,
                                      SurfaceEnumeration& found, SweepStats& st) const;
  // Where edge e, walked from P to Q, passes through the interior or boundary of a face
  // not its own, in (lo, hi), sorted: interpenetrating solids. x enters (or leaves) a
  // solid there and B(x) changes at once (empty inside), with no vertex of B(x) before
  // it meeting anything: cuts of the walk, as forced as a cast surface's crossing.
  std::vector<double> face_piercings(int e, Vec3 P, Vec3 Q, double lo, double hi) const;
  // Walks edge e away from σ from event to event, recording what each segment's B names.
  void walk_edge(int e, const std::vector<double>& forced, SurfaceEnumeration& found, SweepStats& st) const;

  Line3 feature_line(const Feature& f) const {
    if (f.type == Feature::Type::light_edge) return line_of({Generator::Kind::light_edge, f.id});
    return line_of({Generator::Kind::scene_edge, f.id});
  }
  Vec3 feature_point(const Feature& f) const {
    return f.type == Feature::Type::light_vertex ? light_vertices_[f.id] : mesh_.vertices[f.id];
  }
  double min_height(int e) const {
    return std::min(L_.height(mesh_.vertices[mesh_.edges[e].v0]), L_.height(mesh_.vertices[mesh_.edges[e].v1]));
  }
  // The scene edges a generator stands for (itself and the collinear ones).
  static std::vector<int> scene_edges_of(const Cycle& c, size_t i) {
    std::vector<int> out;
    if (c.gens[i].kind == Generator::Kind::scene_edge) out.push_back(c.gens[i].id);
    out.insert(out.end(), c.also[i].begin(), c.also[i].end());
    return out;
  }
  int shared_vertex(int a, int b) const {
    const Edge &Ea = mesh_.edges[a], &Eb = mesh_.edges[b];
    return Ea.v0 == Eb.v0 || Ea.v0 == Eb.v1 ? Ea.v0 : Ea.v1 == Eb.v0 || Ea.v1 == Eb.v1 ? Ea.v1 : -1;
  }
  // An end of a or b lying on the other edge, within eps_ (a solid's corner on another
  // solid's edge): the two images meet at that vertex's image, as at a shared vertex; or -1.
  int end_on_edge(int a, int b) const {
    for (auto [x, y] : {std::pair{a, b}, std::pair{b, a}}) {
      const Vec3 p = mesh_.vertices[mesh_.edges[y].v0], d = mesh_.vertices[mesh_.edges[y].v1] - p;
      const double dd = dot(d, d);
      if (!(dd > 0)) continue;
      for (int w : {mesh_.edges[x].v0, mesh_.edges[x].v1}) {
        const Vec3 r = mesh_.vertices[w] - p;
        const double t = dot(r, d) / dd;
        if (t >= 0 && t <= 1 && length(r - t * d) <= eps_) return w;
      }
    }
    return -1;
  }

  const Polyhedra& mesh_;
  const LightPolygon& L_;
  OccluderSet occ_;
  double eps_;
  std::vector<char> convex_;
  std::vector<Vec3> light_vertices_;
  std::vector<std::pair<Vec3, Vec3>> light_edges_;
  std::vector<int> light_prev_;
  std::vector<std::vector<int>> vertex_edges_, vertex_faces_;
  std::vector<Box3> edge_bounds_;
  // Per edge between two faces, the direction into each face across the edge (in the
  // face's plane, perpendicular to the edge); empty for other edges.
  std::vector<std::vector<Vec3>> edge_inward_;
  // Per edge, the samples whose backprojections were computed so far, by sample
  // parameter: the events of B(x(sample)) after `lo` (its own, not the forced cuts). A
  // later segment whose opening is at or after `lo`, with no own event and no forced cut
  // between its opening and the sample, has that backprojection (B is constant from the
  // opening to the sample): its surfaces are known and its events are these. So a re-walked
  // edge computes a backprojection only on the side of a new cut that no earlier sample
  // covers. Each edge is walked by one thread at a time.
  struct WalkedSample {
    double lo = 0;
    std::vector<double> own_events;
  };
  mutable std::vector<std::map<double, WalkedSample>> samples_;
  Vec2 sigma_lo_, sigma_hi_;
  double sigma_size_ = 0;
};

}  // namespace penumbra
