#include "penumbra/aspect/ev_caster.hpp"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <tuple>

#include "penumbra/aspect/front_pieces.hpp"

namespace penumbra {

const char* to_string(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::ev_light_vertex: return "EV light-vertex";
    case SurfaceKind::ev_light_edge: return "EV light-edge";
    case SurfaceKind::ev_scene: return "EV scene";
    case SurfaceKind::eee_light_edge: return "EEE light-edge";
    case SurfaceKind::eee_scene: return "EEE scene";
    case SurfaceKind::face_crossing: return "face crossing";
  }
  return "?";
}

const char* to_string(Order o) { return o == Order::d0 ? "D0" : o == Order::d1 ? "D1" : "D2"; }

std::string to_string(const Feature& f) {
  const char* p = f.type == Feature::Type::light_vertex ? "LV" : f.type == Feature::Type::light_edge ? "LE"
                  : f.type == Feature::Type::scene_vertex ? "V" : f.type == Feature::Type::scene_edge ? "E" : "F";
  return p + std::to_string(f.id);
}

namespace {

constexpr double kPi = std::numbers::pi;

double cross2(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
Vec2 sub2(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }

// An angle brought into [lo, lo + 2π).
double wrap(double a, double lo) {
  while (a < lo) a += 2 * kPi;
  while (a >= lo + 2 * kPi) a -= 2 * kPi;
  return a;
}

// The arc of directions from the origin to the points of segment [p, q] (not through the
// origin): [lo, hi] with hi − lo < π.
std::pair<double, double> arc_of(Vec2 p, Vec2 q) {
  double a = std::atan2(p.y, p.x), b = std::atan2(q.y, q.x);
  if (cross2(p, q) < 0) std::swap(a, b);
  b = wrap(b, a);
  return {a, b};
}

// Intersection of two arcs [a0, a1], [b0, b1] (each shorter than π).
std::optional<std::pair<double, double>> intersect_arcs(std::pair<double, double> a, std::pair<double, double> b) {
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
double ray_line(Vec2 d, Vec2 p, Vec2 q) {
  const Vec2 e = sub2(q, p);
  const double den = cross2(d, e);
  if (den == 0) return NAN;
  return cross2(p, e) / den;
}

// The same, but only where it meets the closed segment [p, q].
bool ray_segment(Vec2 d, Vec2 p, Vec2 q, double& t) {
  const Vec2 e = sub2(q, p);
  const double den = cross2(d, e);
  if (den == 0) return false;
  t = cross2(p, e) / den;
  const double u = cross2(p, d) / den;
  return u >= 0 && u <= 1;
}

struct Frame {
  Vec3 origin, u, v, n;
  Vec2 to2(Vec3 x) const { const Vec3 d = x - origin; return {dot(d, u), dot(d, v)}; }
  Vec3 to3(Vec2 q) const { return origin + q.x * u + q.y * v; }
  Vec3 dir3(double phi) const { return std::cos(phi) * u + std::sin(phi) * v; }
};

Frame make_frame(Vec3 pivot, Vec3 normal, Vec3 along) {
  Frame f;
  f.origin = pivot;
  f.n = normalize(normal);
  f.u = normalize(along - dot(along, f.n) * f.n);
  f.v = cross(f.n, f.u);
  return f;
}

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
  std::vector<Vec2> polygon;                  // the grazed face (light_point_face), CCW
  std::vector<int> excluded_faces;
  int vertex = -1;    // the scene vertex every line passes through (the pivot), or -1
  Curve prototype;
};

class Caster {
 public:
  Caster(const Polyhedra& mesh, const LightPolygon& light)
      : mesh_(mesh), L_(light), eps_(1e-9 * std::max(mesh.diagonal(), 1e-300)) {
    pieces_ = front_pieces(mesh, light, eps_);
    vertex_faces_.resize(mesh.vertices.size());
    vertex_edges_.resize(mesh.vertices.size());
    for (int f = 0; f < int(mesh.faces.size()); ++f)
      for (const auto& loop : mesh.faces[f].loops)
        for (int v : loop) vertex_faces_[v].push_back(f);
    for (int e = 0; e < int(mesh.edges.size()); ++e) {
      vertex_edges_[mesh.edges[e].v0].push_back(e);
      vertex_edges_[mesh.edges[e].v1].push_back(e);
    }
    edge_convex_ = convex_edges(mesh);
    vertex_cones_.resize(mesh.vertices.size());
    for (int v = 0; v < int(mesh.vertices.size()); ++v) vertex_cones_[v] = solid_cones(v);
    int k = 0;
    for (const auto& loop : L_.loops) {
      for (size_t i = 0; i < loop.size(); ++i) {
        light_vertices_.push_back(loop[i]);
        light_edges_.push_back({loop[i], loop[(i + 1) % loop.size()]});
        const int first = k - int(i);
        light_prev_.push_back(first + int((i + loop.size() - 1) % loop.size()));
        ++k;
      }
    }
  }

  void run(std::vector<Curve>& out, CastStats& stats) {
    tbb::combinable<std::vector<Curve>> curves;
    tbb::combinable<CastStats> local_stats;
    const int nlv = int(light_vertices_.size()), ne = int(mesh_.edges.size()), nv = int(mesh_.vertices.size());
    // ⟨σ vertex, scene edge⟩
    tbb::parallel_for(0, nlv * ne, [&](int i) {
      light_vertex_edge(i / ne, i % ne, curves.local(), local_stats.local());
    });
    // ⟨σ edge, scene vertex⟩
    tbb::parallel_for(0, nlv * nv, [&](int i) {
      light_edge_vertex(i / nv, i % nv, curves.local(), local_stats.local());
    });
    // ⟨σ edge, e1 ∥ e2⟩: the D1 planes of parallel edge pairs, fanned from where σ's edges
    // pierce them (with the EV fans from the pair's end points these bound the D1 strip).
    tbb::parallel_for(0, ne, [&](int e1) {
      for (int e2 = e1 + 1; e2 < ne; ++e2) parallel_pair(e1, e2, curves.local(), local_stats.local());
    });
    // ⟨σ edge, face⟩: lines grazing across a face from where σ's edges pierce its plane.
    tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { light_point_face(f, curves.local(), local_stats.local()); });
    // Events in a receiver's own plane, where its horizon cuts σ.
    tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { horizon_events(f, curves.local(), local_stats.local()); });
    // ⟨face plane, vertex⟩
    tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) {
      for (const auto& loop : mesh_.faces[f].loops)
        for (int v : loop) face_plane_vertex(f, v, curves.local(), local_stats.local());
    });
    // ⟨scene edge, scene vertex⟩
    tbb::parallel_for(0, ne, [&](int e) {
      for (int v = 0; v < nv; ++v) scene_edge_vertex(e, v, curves.local(), local_stats.local());
    });
    finish(curves, local_stats, out, stats);
  }

  // The same families, but ⟨σ vertex, edge⟩, ⟨σ edge, vertex⟩ and ⟨edge, vertex⟩ only for
  // the listed pairs (an output-sensitive enumerator found them); a null list casts that
  // family in full, as run() does.
  void run_listed(const EvSurfaceList& list, std::vector<Curve>& out, CastStats& stats) {
    tbb::combinable<std::vector<Curve>> curves;
    tbb::combinable<CastStats> local_stats;
    const int nlv = int(light_vertices_.size()), ne = int(mesh_.edges.size()), nv = int(mesh_.vertices.size());
    auto pairs = [&](const std::vector<std::pair<int, int>>* listed, int n0, int n1, auto&& one) {
      if (listed)
        tbb::parallel_for(0, int(listed->size()), [&](int i) { one((*listed)[i].first, (*listed)[i].second); });
      else
        tbb::parallel_for(0, n0 * n1, [&](int i) { one(i / n1, i % n1); });
    };
    pairs(list.light_vertex_edge, nlv, ne, [&](int s, int e) { light_vertex_edge(s, e, curves.local(), local_stats.local()); });
    pairs(list.light_edge_vertex, nlv, nv, [&](int g, int v) { light_edge_vertex(g, v, curves.local(), local_stats.local()); });
    if (list.parallel_pairs)
      tbb::parallel_for(0, int(list.parallel_pairs->size()), [&](int i) {
        const auto [e1, e2] = (*list.parallel_pairs)[i];
        parallel_pair(e1, e2, curves.local(), local_stats.local());
      });
    if (list.other_families) {
      if (!list.parallel_pairs)
        tbb::parallel_for(0, ne, [&](int e1) {
          for (int e2 = e1 + 1; e2 < ne; ++e2) parallel_pair(e1, e2, curves.local(), local_stats.local());
        });
      tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { light_point_face(f, curves.local(), local_stats.local()); });
      tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { horizon_events(f, curves.local(), local_stats.local()); });
      tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) {
        for (const auto& loop : mesh_.faces[f].loops)
          for (int v : loop) face_plane_vertex(f, v, curves.local(), local_stats.local());
      });
    }
    pairs(list.scene_edge_vertex, ne, nv, [&](int e, int v) { scene_edge_vertex(e, v, curves.local(), local_stats.local()); });
    finish(curves, local_stats, out, stats);
  }

 private:
  void finish(tbb::combinable<std::vector<Curve>>& curves, tbb::combinable<CastStats>& local_stats,
              std::vector<Curve>& out, CastStats& stats) {
    curves.combine_each([&](const std::vector<Curve>& c) { out.insert(out.end(), c.begin(), c.end()); });
    local_stats.combine_each([&](const CastStats& s) { stats.add(s); });
    // Deterministic order whatever the threads did.
    std::sort(out.begin(), out.end(), [](const Curve& x, const Curve& y) {
      return std::tie(x.face, x.kind, x.generators, x.a.x, x.a.y, x.a.z, x.b.x, x.b.y, x.b.z) <
             std::tie(y.face, y.kind, y.generators, y.a.x, y.a.y, y.a.z, y.b.x, y.b.y, y.b.z);
    });
  }

  // Scene edge clipped to the front of σ; false if nothing of it is strictly in front.
  bool front_edge(int e, Vec3& a, Vec3& b) const {
    a = mesh_.vertices[mesh_.edges[e].v0];
    b = mesh_.vertices[mesh_.edges[e].v1];
    const double ha = L_.height(a), hb = L_.height(b);
    if (ha <= eps_ && hb <= eps_) return false;
    if (ha < 0) a = a + (ha / (ha - hb)) * (b - a);
    if (hb < 0) b = b + (hb / (hb - ha)) * (a - b);
    return true;
  }

  // Can a line of plane Π (normal m) cross edge e without entering its solid? The answer is
  // the same for every such line (n_i·d depends only on d's component across e).
  bool edge_tangent_in_plane(int e, Vec3 m, Vec3 edge_dir) const {
    const Edge& E = mesh_.edges[e];
    if (E.faces.size() != 2) return true;  // a sheet's border, or non-manifold: keep
    if (!edge_convex_[e]) return false;     // a line through a reflex edge enters one side
    const Vec3 w = cross(m, edge_dir);
    const double s1 = dot(mesh_.faces[E.faces[0]].normal, w), s2 = dot(mesh_.faces[E.faces[1]].normal, w);
    return s1 * s2 <= 0;
  }

  // The solids meeting at vertex v whose corner there is convex, each as the outward normals
  // of its faces at v: a line through v whose direction (either way) points strictly into
  // one of these cones passes through that solid's interior at v — not a critical line.
  // The faces at v are grouped into solids by the manifold edges at v (two faces each); a
  // group is kept only when closed around v (each face on two of its edges) and convex at
  // every one of them. Without this test such a line is dropped only when it lands on the
  // solid's far side from behind, and where that far side lies on the receiver (a block's
  // bottom on the floor) the tie between the two faces went by rounding: at 1e3 scale the
  // Cornell box's floor got a spurious stretch of a block vertex's EV curve, 15 of 30000
  // random points 36% off.
  std::vector<std::vector<Vec3>> solid_cones(int v) const {
    const std::vector<int>& faces = vertex_faces_[v];
    const int n = int(faces.size());
    std::vector<int> group(n), links(n, 0);
    for (int i = 0; i < n; ++i) group[i] = i;
    auto find = [&](int i) { while (group[i] != i) i = group[i] = group[group[i]]; return i; };
    auto slot = [&](int f) { return int(std::find(faces.begin(), faces.end(), f) - faces.begin()); };
    std::vector<char> ambiguous(n, 0), reflex(n, 0);
    for (int e : vertex_edges_[v]) {
      const Edge& E = mesh_.edges[e];
      if (E.faces.size() != 2) {
        for (int f : E.faces) if (slot(f) < n) ambiguous[slot(f)] = 1;
        continue;
      }
      const int a = slot(E.faces[0]), b = slot(E.faces[1]);
      if (a >= n || b >= n || a == b) continue;
      ++links[a];
      ++links[b];
      if (!E.flat && !edge_convex_[e]) reflex[a] = reflex[b] = 1;
      group[find(a)] = find(b);
    }
    std::vector<std::vector<Vec3>> cones;
    std::vector<char> bad(n, 0);
    for (int i = 0; i < n; ++i)
      if (ambiguous[i] || reflex[i] || links[i] != 2) bad[find(i)] = 1;
    for (int r = 0; r < n; ++r) {
      if (find(r) != r || bad[r]) continue;
      std::vector<Vec3> cone;
      for (int i = 0; i < n; ++i)
        if (find(i) == r) cone.push_back(mesh_.faces[faces[i]].normal);
      if (cone.size() >= 3) cones.push_back(std::move(cone));
    }
    return cones;
  }

  // Whether the line through vertex v with direction d passes through a solid's interior
  // there (see solid_cones). Directions and normals are unit vectors: the margin is relative.
  bool enters_solid_at(int v, Vec3 d) const {
    for (const auto& cone : vertex_cones_[v])
      for (double sense : {1.0, -1.0}) {
        bool inside = true;
        for (const Vec3& n : cone) inside &= sense * dot(n, d) < -1e-12;
        if (inside) return true;
      }
    return false;
  }

  bool parallel(Vec3 a, Vec3 b) const { return length(cross(a, b)) <= 1e-9 * length(a) * length(b); }

  void light_vertex_edge(int s, int e, std::vector<Curve>& out, CastStats& st) {
    if (mesh_.edges[e].flat) return;
    Vec3 a, b;
    if (!front_edge(e, a, b)) return;
    ++st.candidates[int(SurfaceKind::ev_light_vertex)];
    const Vec3 S = light_vertices_[s];
    const Vec3 m = cross(a - S, b - S);
    if (length(m) <= eps_ * length(b - a)) return;  // s on e's line
    if (!edge_tangent_in_plane(e, m, b - a)) return;
    Fan fan;
    fan.mode = Mode::light_vertex_edge;
    fan.frame = make_frame(S, m, a - S);
    fan.ea = fan.frame.to2(a);
    fan.eb = fan.frame.to2(b);
    std::tie(fan.phi0, fan.phi1) = arc_of(fan.ea, fan.eb);
    fan.edge = e;
    fan.excluded_faces = mesh_.edges[e].faces;
    fan.prototype.kind = SurfaceKind::ev_light_vertex;
    fan.prototype.generators = {Feature{Feature::Type::light_vertex, s}, Feature{Feature::Type::scene_edge, e}, Feature{}};
    fan.prototype.generator_count = 2;
    const auto& g0 = light_edges_[s];
    const auto& g1 = light_edges_[light_prev_[s]];
    const bool d1 = parallel(b - a, g0.second - g0.first) || parallel(b - a, g1.second - g1.first);
    fan.prototype.order = d1 ? Order::d1 : Order::d2;
    cast(fan, out, st);
  }

  void light_edge_vertex(int g, int v, std::vector<Curve>& out, CastStats& st) {
    if (vertex_edges_[v].empty()) return;
    const Vec3 V = mesh_.vertices[v];
    if (L_.height(V) <= eps_) return;
    bool casts = false;
    for (int e : vertex_edges_[v]) casts |= !mesh_.edges[e].flat;
    if (!casts) return;
    ++st.candidates[int(SurfaceKind::ev_light_edge)];
    const auto [G0, G1] = light_edges_[g];
    const Vec3 m = cross(G0 - V, G1 - V);
    if (length(m) <= eps_ * length(G1 - G0)) return;
    Fan fan;
    fan.mode = Mode::light_edge_vertex;
    fan.frame = make_frame(V, m, V - G0);
    fan.ga = fan.frame.to2(G0);
    fan.gb = fan.frame.to2(G1);
    // Beyond-directions: from points of g through v, i.e. the arc of −(g − v).
    std::tie(fan.phi0, fan.phi1) = arc_of({-fan.ga.x, -fan.ga.y}, {-fan.gb.x, -fan.gb.y});
    fan.excluded_faces = vertex_faces_[v];
    fan.vertex = v;
    fan.prototype.kind = SurfaceKind::ev_light_edge;
    fan.prototype.generators = {Feature{Feature::Type::light_edge, g}, Feature{Feature::Type::scene_vertex, v}, Feature{}};
    bool d1 = false;
    for (int e : vertex_edges_[v])
      if (!mesh_.edges[e].flat)
        d1 |= parallel(mesh_.vertices[mesh_.edges[e].v1] - mesh_.vertices[mesh_.edges[e].v0], G1 - G0);
    fan.prototype.order = d1 ? Order::d1 : Order::d2;
    cast(fan, out, st);
  }

  void scene_edge_vertex(int e, int v, std::vector<Curve>& out, CastStats& st) {
    const Edge& E = mesh_.edges[e];
    if (E.flat || v == E.v0 || v == E.v1 || vertex_edges_[v].empty()) return;
    const Vec3 V = mesh_.vertices[v];
    if (L_.height(V) <= eps_) return;
    Vec3 a, b;
    if (!front_edge(e, a, b)) return;
    // e and v on a common face: Π is that face's plane, and its critical lines graze the face
    // (seen edge-on, its projection is where the silhouette passes from one of its edges to
    // another: the structure changes though the visible polygon does not jump). The face lies
    // in Π and its neighbours only touch Π, so the traces below leave them out by themselves.
    ++st.candidates[int(SurfaceKind::ev_scene)];
    const Vec3 m = cross(a - V, b - V);
    if (length(m) <= eps_ * length(b - a)) return;
    const Vec3 mn = normalize(m);
    // Π must reach σ: σ's hull on both sides of (or touching) Π.
    bool pos = false, neg = false;
    for (const Vec3& s : L_.hull) {
      const double d = dot(mn, s - V);
      pos |= d >= -eps_;
      neg |= d <= eps_;
    }
    if (!pos || !neg) return;
    if (!edge_tangent_in_plane(e, m, b - a)) return;
    // σ ∩ Π: the chords of σ's loops along the line where Π meets σ's plane.
    const Frame frame = make_frame(V, m, a - V);
    std::vector<std::pair<Vec2, Vec2>> chords = sigma_chords(frame);
    if (chords.empty()) return;
    // Split e where it crosses v's height above σ: there the order σ, e, v flips.
    const double hv = L_.height(V), ha = L_.height(a), hb = L_.height(b);
    std::vector<std::pair<Vec3, Vec3>> parts;
    if ((ha - hv) * (hb - hv) < 0) {
      const Vec3 c = a + ((hv - ha) / (hb - ha)) * (b - a);
      parts = {{a, c}, {c, b}};
    } else {
      parts = {{a, b}};
    }
    bool d1 = false;
    for (int k : vertex_edges_[v])
      if (!mesh_.edges[k].flat)
        d1 |= parallel(mesh_.vertices[mesh_.edges[k].v1] - mesh_.vertices[mesh_.edges[k].v0], b - a);
    for (const auto& [pa, pb] : parts) {
      const double hmid = L_.height(0.5 * (pa + pb));
      if (std::fabs(hmid - hv) <= eps_) continue;  // e level with v: lines parallel to σ
      const bool v_generates = hmid < hv;            // σ, e, v
      Fan fan;
      fan.mode = v_generates ? Mode::edge_then_vertex : Mode::vertex_then_edge;
      fan.frame = frame;
      fan.ea = frame.to2(a);
      fan.eb = frame.to2(b);
      const Vec2 qa = frame.to2(pa), qb = frame.to2(pb);
      auto e_arc = v_generates ? arc_of({-qa.x, -qa.y}, {-qb.x, -qb.y}) : arc_of(qa, qb);
      fan.edge = e;
      fan.excluded_faces = E.faces;
      fan.excluded_faces.insert(fan.excluded_faces.end(), vertex_faces_[v].begin(), vertex_faces_[v].end());
      fan.vertex = v;
      fan.prototype.kind = SurfaceKind::ev_scene;
      fan.prototype.generators = {Feature{Feature::Type::scene_edge, e}, Feature{Feature::Type::scene_vertex, v}, Feature{}};
      fan.prototype.order = d1 ? Order::d1 : Order::d2;
      // The line must come from σ: its source direction −d points at a chord of σ.
      for (const auto& [c0, c1] : chords) {
        const auto s_arc = arc_of({-c0.x, -c0.y}, {-c1.x, -c1.y});
        const auto both = intersect_arcs(e_arc, s_arc);
        if (!both) continue;
        Fan f = fan;
        std::tie(f.phi0, f.phi1) = *both;
        cast(f, out, st);
      }
    }
  }

  void parallel_pair(int e1, int e2, std::vector<Curve>& out, CastStats& st) {
    const Edge& E1 = mesh_.edges[e1];
    const Edge& E2 = mesh_.edges[e2];
    if (E1.flat || E2.flat) return;
    if (E1.v0 == E2.v0 || E1.v0 == E2.v1 || E1.v1 == E2.v0 || E1.v1 == E2.v1) return;
    Vec3 a1, b1, a2, b2;
    if (!front_edge(e1, a1, b1) || !front_edge(e2, a2, b2)) return;
    const Vec3 d1 = b1 - a1;
    if (!parallel(d1, b2 - a2)) return;
    const Vec3 m = cross(d1, a2 - a1);  // plane(e1, e2); zero when collinear
    if (length(m) <= eps_ * length(d1)) return;
    const Vec3 mn = normalize(m);
    if (!edge_tangent_in_plane(e1, m, d1) || !edge_tangent_in_plane(e2, m, b2 - a2)) return;
    // Π must reach σ for any line of it to leave σ.
    bool pos = false, neg = false;
    for (const Vec3& s : L_.hull) {
      const double d = dot(mn, s - a1);
      pos |= d >= -eps_;
      neg |= d <= eps_;
    }
    if (!pos || !neg) return;
    // Scene edges piercing Π: lines through the pierce point crossing both edges.
    for (int e3 = 0; e3 < int(mesh_.edges.size()); ++e3) {
      if (e3 == e1 || e3 == e2 || mesh_.edges[e3].flat || !edge_convex_[e3]) continue;
      const Edge& E3 = mesh_.edges[e3];
      const Vec3 p = mesh_.vertices[E3.v0], q = mesh_.vertices[E3.v1];
      const double s0 = dot(mn, p - a1), s1 = dot(mn, q - a1);
      if (!((s0 > eps_ && s1 < -eps_) || (s0 < -eps_ && s1 > eps_))) continue;
      const Vec3 P = p + (s0 / (s0 - s1)) * (q - p);
      if (L_.height(P) <= eps_) continue;
      ++st.candidates[int(SurfaceKind::ev_scene)];
      Fan fan;
      fan.mode = Mode::scene_point_pair;
      fan.frame = make_frame(P, m, a1 - P);
      fan.chords = sigma_chords(fan.frame);
      if (fan.chords.empty()) continue;
      fan.ea = fan.frame.to2(a1);
      fan.eb = fan.frame.to2(b1);
      fan.ga = fan.frame.to2(a2);
      fan.gb = fan.frame.to2(b2);
      const double up = std::atan2(dot(L_.normal, fan.frame.v), dot(L_.normal, fan.frame.u));
      fan.phi0 = up - 0.5 * kPi + 1e-12;
      fan.phi1 = up + 0.5 * kPi - 1e-12;
      fan.edge = e3;
      fan.excluded_faces = E1.faces;
      fan.excluded_faces.insert(fan.excluded_faces.end(), E2.faces.begin(), E2.faces.end());
      fan.excluded_faces.insert(fan.excluded_faces.end(), E3.faces.begin(), E3.faces.end());
      fan.prototype.kind = SurfaceKind::ev_scene;
      fan.prototype.generators = {Feature{Feature::Type::scene_edge, e3}, Feature{Feature::Type::scene_edge, e1},
                                  Feature{Feature::Type::scene_edge, e2}};
      fan.prototype.generator_count = 3;
      fan.prototype.order = Order::d1;
      cast(fan, out, st);
    }
    for (int g = 0; g < int(light_edges_.size()); ++g) {
      const auto [G0, G1] = light_edges_[g];
      const double s0 = dot(mn, G0 - a1), s1 = dot(mn, G1 - a1);
      if (!((s0 > eps_ && s1 < -eps_) || (s0 < -eps_ && s1 > eps_))) continue;  // g must pierce Π
      ++st.candidates[int(SurfaceKind::ev_light_vertex)];
      const Vec3 P = G0 + (s0 / (s0 - s1)) * (G1 - G0);
      Fan fan;
      fan.mode = Mode::light_point_pair;
      fan.frame = make_frame(P, m, a1 - P);
      fan.ea = fan.frame.to2(a1);
      fan.eb = fan.frame.to2(b1);
      fan.ga = fan.frame.to2(a2);
      fan.gb = fan.frame.to2(b2);
      const auto arc1 = arc_of(fan.ea, fan.eb), arc2 = arc_of(fan.ga, fan.gb);
      const auto both = intersect_arcs(arc1, arc2);
      if (!both) continue;
      std::tie(fan.phi0, fan.phi1) = *both;
      fan.excluded_faces = E1.faces;
      fan.excluded_faces.insert(fan.excluded_faces.end(), E2.faces.begin(), E2.faces.end());
      fan.prototype.kind = SurfaceKind::ev_light_vertex;
      fan.prototype.generators = {Feature{Feature::Type::light_edge, g}, Feature{Feature::Type::scene_edge, e1},
                                  Feature{Feature::Type::scene_edge, e2}};
      fan.prototype.generator_count = 3;
      fan.prototype.order = Order::d1;
      cast(fan, out, st);
    }
  }

  // A face whose plane cuts σ sees σ ∩ its half-space, a polygon with fixed vertices q on the
  // cut (the same for the whole face). The projection of a scene edge e from a point w of
  // the face passes through q exactly when w, q and the point r where e pierces the face's
  // plane are collinear: the curve is the ray from q through r, beyond r, inside the face.
  // Likewise two pierce points r₁, r₂ whose line meets the cut: the projections of both
  // edges and the horizon are concurrent. These lines lie in the receiver's plane, so no
  // fan in another plane can produce them.
  void horizon_events(int f, std::vector<Curve>& out, CastStats& st) {
    if (f == L_.face) return;
    const Face& face = mesh_.faces[f];
    struct Cut { Vec3 q; int g; };
    std::vector<Cut> cut;
    for (int g = 0; g < int(light_edges_.size()); ++g) {
      const auto [a, b] = light_edges_[g];
      const double da = dot(face.normal, a) - face.offset, db = dot(face.normal, b) - face.offset;
      if ((da > eps_ && db < -eps_) || (da < -eps_ && db > eps_)) cut.push_back({a + (da / (da - db)) * (b - a), g});
    }
    if (cut.size() < 2) return;
    struct Pierce { Vec3 r; int e; };
    std::vector<Pierce> pierces;
    for (int e = 0; e < int(mesh_.edges.size()); ++e) {
      const Edge& E = mesh_.edges[e];
      if (E.flat || !edge_convex_[e]) continue;
      if (std::find(E.faces.begin(), E.faces.end(), f) != E.faces.end()) continue;
      const Vec3 a = mesh_.vertices[E.v0], b = mesh_.vertices[E.v1];
      const double da = dot(face.normal, a) - face.offset, db = dot(face.normal, b) - face.offset;
      if (!((da > eps_ && db < -eps_) || (da < -eps_ && db > eps_))) continue;
      const Vec3 r = a + (da / (da - db)) * (b - a);
      if (L_.height(r) <= eps_) continue;
      pierces.push_back({r, e});
    }
    // The face's polygon in its plane, for clipping rays (triangles: works for any face).
    auto emit = [&](Vec3 from, Vec3 through, Curve proto, const std::vector<int>& edges) {
      Vec3 d = through - from;
      const double dl = length(d);
      if (dl <= eps_) return;
      d = d / dl;
      for (int e : edges) {  // tangent at each pierced edge: the line must not enter its solid
        const Edge& E = mesh_.edges[e];
        if (E.faces.size() == 2 &&
            dot(mesh_.faces[E.faces[0]].normal, d) * dot(mesh_.faces[E.faces[1]].normal, d) > 0) return;
      }
      // Parameter range of the ray beyond `through` inside the face: union over triangles.
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& t : face.triangles) {
        double t0 = 0, t1 = INFINITY;
        for (int k = 0; k < 3 && t0 <= t1; ++k) {
          const Vec3 a = mesh_.vertices[t[k]], b = mesh_.vertices[t[(k + 1) % 3]];
          const Vec3 inward = cross(face.normal, b - a);
          const double s0 = dot(inward, through - a), sd = dot(inward, d);
          if (sd == 0) { if (s0 < 0) t0 = INFINITY; continue; }
          const double tt = -s0 / sd;
          if (sd > 0) t0 = std::max(t0, tt); else t1 = std::min(t1, tt);
        }
        if (t0 < t1) { lo = std::min(lo, t0); hi = std::max(hi, t1); }
      }
      if (!(hi > lo + eps_)) return;
      Curve c = proto;
      c.face = f;
      c.a = through + lo * d;
      c.b = through + hi * d;
      out.push_back(c);
      ++st.curves[int(c.kind)];
      ++st.surfaces[int(c.kind)];
    };
    for (const Cut& q : cut)
      for (const Pierce& p : pierces) {
        ++st.candidates[int(SurfaceKind::ev_light_vertex)];
        Curve proto;
        proto.kind = SurfaceKind::ev_light_vertex;
        proto.generators = {Feature{Feature::Type::light_edge, q.g}, Feature{Feature::Type::scene_edge, p.e}, Feature{}};
        emit(q.q, p.r, proto, {p.e});
      }
    const Vec3 q0 = cut[0].q, q1 = cut[1].q;
    for (size_t i = 0; i < pierces.size(); ++i)
      for (size_t j = i + 1; j < pierces.size(); ++j) {
        // Does the line r_i r_j meet the cut [q0, q1], on the side of both pierces' σ?
        const Vec3 ri = pierces[i].r, rj = pierces[j].r;
        const Vec3 n = face.normal;
        const double si = dot(cross(q1 - q0, ri - q0), n), sj = dot(cross(q1 - q0, rj - q0), n);
        if (si * sj <= 0) continue;  // the cut must lie off the segment between them
        const Vec3 d = rj - ri;
        const double den = dot(cross(q1 - q0, d), n);
        if (den == 0) continue;
        const double u = dot(cross(ri - q0, d), n) / den;  // where the line meets q0 + u (q1 − q0)
        if (u <= 0 || u >= 1) continue;
        ++st.candidates[int(SurfaceKind::ev_scene)];
        const bool i_first = std::fabs(si) < std::fabs(sj);  // nearer the cut = nearer σ
        const Vec3 from = i_first ? ri : rj, through = i_first ? rj : ri;
        Curve proto;
        proto.kind = SurfaceKind::ev_scene;
        proto.generators = {Feature{Feature::Type::scene_edge, pierces[i].e}, Feature{Feature::Type::scene_edge, pierces[j].e},
                            Feature{}};
        emit(from, through, proto, {pierces[i].e, pierces[j].e});
      }
  }

  // A convex face seen edge-on: the silhouette passes from one of its edges to another where
  // the receiver point crosses its plane, over the stretch where lines of that plane from σ
  // graze across the face. Those lines leave σ on the chord σ ∩ plane; with the fans through
  // the face's vertices, the fans from the chord's end points (where σ's edges pierce the
  // plane) bound the stretch.
  void light_point_face(int f, std::vector<Curve>& out, CastStats& st) {
    if (f == L_.face) return;
    const Face& face = mesh_.faces[f];
    if (!face.convex) return;
    std::vector<Vec3> pts;
    for (int v : face.loops[0]) pts.push_back(mesh_.vertices[v]);
    for (const Vec3& p : pts)
      if (L_.height(p) <= eps_) return;
    for (int g = 0; g < int(light_edges_.size()); ++g) {
      const auto [G0, G1] = light_edges_[g];
      const double s0 = dot(face.normal, G0) - face.offset, s1 = dot(face.normal, G1) - face.offset;
      if (!((s0 > eps_ && s1 < -eps_) || (s0 < -eps_ && s1 > eps_))) continue;
      ++st.candidates[int(SurfaceKind::ev_light_vertex)];
      const Vec3 P = G0 + (s0 / (s0 - s1)) * (G1 - G0);
      Fan fan;
      fan.mode = Mode::light_point_face;
      fan.frame = make_frame(P, face.normal, pts[0] - P);
      for (const Vec3& p : pts) fan.polygon.push_back(fan.frame.to2(p));
      // Directions from P over the polygon: the arc between its extreme vertices.
      double lo = INFINITY, hi = -INFINITY;
      const double ref = std::atan2(fan.polygon[0].y, fan.polygon[0].x);
      for (const Vec2& q : fan.polygon) {
        double a = std::atan2(q.y, q.x) - ref;
        while (a > kPi) a -= 2 * kPi;
        while (a < -kPi) a += 2 * kPi;
        lo = std::min(lo, a);
        hi = std::max(hi, a);
      }
      if (!(hi - lo < kPi)) continue;  // P inside or on the face's outline: degenerate
      fan.phi0 = ref + lo;
      fan.phi1 = ref + hi;
      fan.excluded_faces = {f};
      for (int v : face.loops[0])
        fan.excluded_faces.insert(fan.excluded_faces.end(), vertex_faces_[v].begin(), vertex_faces_[v].end());
      fan.prototype.kind = SurfaceKind::ev_light_vertex;
      fan.prototype.generators = {Feature{Feature::Type::light_edge, g}, Feature{Feature::Type::scene_face, f}, Feature{}};
      fan.prototype.generator_count = 2;
      fan.prototype.order = Order::d2;
      cast(fan, out, st);
    }
  }

  void face_plane_vertex(int f, int v, std::vector<Curve>& out, CastStats& st) {
    if (f == L_.face) return;
    const Face& face = mesh_.faces[f];
    const Vec3 V = mesh_.vertices[v];
    if (L_.height(V) < -eps_) return;
    const bool on_sigma = L_.height(V) <= eps_;
    if (on_sigma) {
      // A vertex lying on σ (an occluder touching the light's plane inside σ) sends critical
      // lines straight from σ: every direction of the face's plane into σ's front.
      if (!L_.contains(L_.to_2d(V))) return;
    }
    bool pos = false, neg = false;
    for (const Vec3& s : L_.hull) {
      const double d = dot(face.normal, s) - face.offset;
      pos |= d > eps_;
      neg |= d < -eps_;
    }
    if (!pos || !neg) return;  // the face's plane must cut σ
    ++st.candidates[int(SurfaceKind::ev_scene)];
    // Lines through v in the face's plane graze its solid (a convex vertex's solid lies on
    // one side of each of its faces' planes); at a reflex vertex a line may enter the solid,
    // and then lands on a back face and is dropped.
    const Vec3 along = std::fabs(face.normal.y) < 0.9 ? cross(face.normal, Vec3{0, 1, 0}) : cross(face.normal, Vec3{1, 0, 0});
    const Frame frame = make_frame(V, face.normal, along);
    Fan fan;
    fan.mode = Mode::vertex_only;
    fan.frame = frame;
    fan.excluded_faces = vertex_faces_[v];
    fan.vertex = v;
    fan.prototype.kind = SurfaceKind::ev_scene;
    fan.prototype.generators = {Feature{Feature::Type::scene_face, f}, Feature{Feature::Type::scene_vertex, v}, Feature{}};
    fan.prototype.order = Order::d2;
    if (on_sigma) {
      const double up = std::atan2(dot(L_.normal, frame.v), dot(L_.normal, frame.u));
      fan.source_at_pivot = true;
      fan.phi0 = up - 0.5 * kPi + 1e-12;
      fan.phi1 = up + 0.5 * kPi - 1e-12;
      cast(fan, out, st);
      return;
    }
    for (const auto& [c0, c1] : sigma_chords(frame)) {
      Fan fc = fan;
      std::tie(fc.phi0, fc.phi1) = arc_of({-c0.x, -c0.y}, {-c1.x, -c1.y});
      cast(fc, out, st);
    }
  }

  // The pieces of σ (all loops, holes removed) on the line where Π meets σ's plane.
  std::vector<std::pair<Vec2, Vec2>> sigma_chords(const Frame& frame) const {
    // Line ℓ = Π ∩ plane(σ): points x with h(x) = 0 in Π. Parametrise ℓ by s along its
    // direction; collect where σ's loop edges cross Π, sorted along ℓ, and pair them up.
    const Vec3 dir = cross(frame.n, L_.normal);
    if (length(dir) < 1e-12) return {};
    const Vec3 ld = normalize(dir);
    std::vector<std::pair<double, Vec3>> hits;
    for (const auto& loop : L_.loops)
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec3 p = loop[i], q = loop[(i + 1) % loop.size()];
        const double dp = dot(frame.n, p - frame.origin), dq = dot(frame.n, q - frame.origin);
        if ((dp > 0) == (dq > 0)) continue;  // half-open: a vertex on Π counts once
        const Vec3 x = p + (dp / (dp - dq)) * (q - p);
        hits.push_back({dot(ld, x), x});
      }
    std::sort(hits.begin(), hits.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<std::pair<Vec2, Vec2>> chords;
    for (size_t i = 0; i + 1 < hits.size(); i += 2) {
      const Vec2 c0 = frame.to2(hits[i].second), c1 = frame.to2(hits[i + 1].second);
      if (std::hypot(c1.x - c0.x, c1.y - c0.y) > eps_) chords.push_back({c0, c1});
    }
    return chords;
  }

  struct Evaluation {
    bool valid = false;
    int trace = -1;
    bool contact = false;
  };

  Evaluation evaluate(const Fan& fan, const std::vector<Trace>& traces, double phi) const {
    Evaluation ev;
    const Vec2 d{std::cos(phi), std::sin(phi)};
    const Vec3 d3 = fan.frame.dir3(phi);
    double t_src = 0, t_gen = 0;
    switch (fan.mode) {
      case Mode::light_vertex_edge:
        t_src = 0;
        t_gen = ray_line(d, fan.ea, fan.eb);
        break;
      case Mode::light_edge_vertex:
        t_src = ray_line(d, fan.ga, fan.gb);
        t_gen = 0;
        break;
      case Mode::scene_point_pair: {
        double t1, t2;
        if (!ray_segment(d, fan.ea, fan.eb, t1) || !ray_segment(d, fan.ga, fan.gb, t2)) return ev;
        const double nd = dot(L_.normal, d3);
        if (!(nd > 0)) return ev;
        t_src = -L_.height(fan.frame.origin) / nd;
        if (!(t_src < std::min({t1, t2, 0.0}) - eps_)) return ev;
        if (!L_.contains(L_.to_2d(fan.frame.origin + t_src * d3))) return ev;
        // Tangent where the line crosses e3 at the pivot.
        const Edge& E3 = mesh_.edges[fan.edge];
        if (E3.faces.size() == 2 &&
            dot(mesh_.faces[E3.faces[0]].normal, d3) * dot(mesh_.faces[E3.faces[1]].normal, d3) > 0)
          return ev;
        t_gen = std::max({t1, t2, 0.0});
        break;
      }
      case Mode::light_point_face: {
        // Where the line crosses the convex polygon: [t_in, t_out] by half-plane clipping.
        double t_in = -INFINITY, t_out = INFINITY;
        const size_t m = fan.polygon.size();
        for (size_t k = 0; k < m; ++k) {
          const Vec2 a = fan.polygon[k], b = fan.polygon[(k + 1) % m];
          const Vec2 e = sub2(b, a);
          const double s0 = cross2(e, {-a.x, -a.y}), sd = cross2(e, d);  // inside: ≥ 0
          if (sd == 0) { if (s0 < 0) return ev; continue; }
          const double t = -s0 / sd;
          if (sd > 0) t_in = std::max(t_in, t); else t_out = std::min(t_out, t);
        }
        if (!(t_out > t_in + eps_) || !(t_in > eps_)) return ev;
        t_src = 0;
        t_gen = t_out;
        break;
      }
      case Mode::light_point_pair: {
        double t1, t2;
        if (!ray_segment(d, fan.ea, fan.eb, t1) || !ray_segment(d, fan.ga, fan.gb, t2)) return ev;
        if (!(t1 > eps_) || !(t2 > eps_)) return ev;
        t_src = 0;
        t_gen = std::max(t1, t2);
        break;
      }
      case Mode::edge_then_vertex:
      case Mode::vertex_then_edge:
      case Mode::vertex_only: {
        const double nd = dot(L_.normal, d3);
        if (nd == 0) return ev;
        t_src = -L_.height(fan.frame.origin) / nd;
        t_gen = fan.mode == Mode::vertex_then_edge ? ray_line(d, fan.ea, fan.eb) : 0.0;
        break;
      }
    }
    if (fan.source_at_pivot) t_src = t_gen = 0;
    else if (!std::isfinite(t_src) || !std::isfinite(t_gen) || !(t_src < t_gen)) return ev;
    if (fan.vertex >= 0 && enters_solid_at(fan.vertex, d3)) return ev;
    auto excluded = [&](int face) {
      return std::find(fan.excluded_faces.begin(), fan.excluded_faces.end(), face) != fan.excluded_faces.end();
    };
    double best = INFINITY;
    int best_trace = -1;
    for (size_t i = 0; i < traces.size(); ++i) {
      const FacePiece& piece = pieces_[traces[i].piece];
      if (excluded(piece.face)) continue;
      double t;
      if (!ray_segment(d, traces[i].a, traces[i].b, t)) continue;
      if (t > t_src + eps_ && t < t_gen - eps_) return ev;  // blocked between σ and the generator
      if (t >= t_gen - eps_ && t < best) { best = t; best_trace = int(i); }
    }
    if (best_trace < 0) return ev;
    const FacePiece& hit = pieces_[traces[best_trace].piece];
    if (dot(hit.normal, d3) >= 0) return ev;  // seen from behind (or inside a solid): no light
    ev.valid = true;
    ev.trace = best_trace;
    ev.contact = best - t_gen <= 1e3 * eps_;
    return ev;
  }

  void cast(const Fan& fan, std::vector<Curve>& out, CastStats& st) {
    if (!(fan.phi1 > fan.phi0)) return;
    // Traces of the pieces in Π.
    std::vector<Trace> traces;
    for (int i = 0; i < int(pieces_.size()); ++i) {
      const FacePiece& piece = pieces_[i];
      double lo = INFINITY, hi = -INFINITY;
      std::vector<double> ds(piece.points.size());
      for (size_t k = 0; k < piece.points.size(); ++k) {
        ds[k] = dot(fan.frame.n, piece.points[k] - fan.frame.origin);
        lo = std::min(lo, ds[k]);
        hi = std::max(hi, ds[k]);
      }
      // Only a piece that crosses Π can block or receive a line of Π: one that lies in Π
      // or merely touches it along an edge or at a vertex is grazed, not crossed (a shadow
      // line sliding along a face and leaving it at its edge goes on past it).
      if (lo >= -eps_ || hi <= eps_) continue;
      std::vector<Vec3> xs;
      for (size_t k = 0; k < ds.size(); ++k) {
        const size_t k1 = (k + 1) % ds.size();
        if (ds[k] == 0) xs.push_back(piece.points[k]);
        else if ((ds[k] > 0) != (ds[k1] > 0) && ds[k1] != 0)
          xs.push_back(piece.points[k] + (ds[k] / (ds[k] - ds[k1])) * (piece.points[k1] - piece.points[k]));
      }
      if (xs.size() < 2) continue;
      // The two extreme points along the chord (a convex piece meets a plane in a segment).
      const Vec3 axis = xs[1] - xs[0];
      Vec3 pmin = xs[0], pmax = xs[0];
      for (const Vec3& x : xs) {
        if (dot(x - pmin, axis) < 0) pmin = x;
        if (dot(x - pmax, axis) > 0) pmax = x;
      }
      Trace tr{fan.frame.to2(pmin), fan.frame.to2(pmax), i};
      traces.push_back(tr);
    }
    // Breakpoints: directions (both senses) of trace endpoints, of the feature segments'
    // endpoints, and of crossings between any two of them.
    std::vector<std::pair<Vec2, Vec2>> segs;
    for (const Trace& t : traces) segs.push_back({t.a, t.b});
    if (fan.mode == Mode::light_edge_vertex || fan.mode == Mode::light_point_pair || fan.mode == Mode::scene_point_pair)
      segs.push_back({fan.ga, fan.gb});
    for (const auto& c : fan.chords) segs.push_back(c);
    for (size_t k = 0; k < fan.polygon.size(); ++k) segs.push_back({fan.polygon[k], fan.polygon[(k + 1) % fan.polygon.size()]});
    if (fan.mode != Mode::light_edge_vertex && fan.mode != Mode::vertex_only) segs.push_back({fan.ea, fan.eb});
    std::vector<double> cuts = {fan.phi0, fan.phi1};
    auto add_point = [&](Vec2 q) {
      if (std::hypot(q.x, q.y) <= eps_) return;
      const double a = std::atan2(q.y, q.x);
      for (double b : {a, a + kPi}) {
        const double w = wrap(b, fan.phi0);
        if (w > fan.phi0 && w < fan.phi1) cuts.push_back(w);
      }
    };
    for (const auto& [p, q] : segs) { add_point(p); add_point(q); }
    for (size_t i = 0; i < segs.size(); ++i)
      for (size_t j = i + 1; j < segs.size(); ++j) {
        const Vec2 p = segs[i].first, r = sub2(segs[i].second, p);
        const Vec2 q = segs[j].first, s = sub2(segs[j].second, q);
        const double den = cross2(r, s);
        if (den == 0) continue;
        const double t = cross2(sub2(q, p), s) / den, u = cross2(sub2(q, p), r) / den;
        if (t > 0 && t < 1 && u > 0 && u < 1) add_point({p.x + t * r.x, p.y + t * r.y});
      }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

    // Walk the elementary intervals, merging runs that hit the same trace.
    bool produced = false;
    int run_trace = -1;
    bool run_contact = false;
    double run_start = 0, run_end = 0;
    auto flush = [&]() {
      if (run_trace < 0) return;
      const Trace& tr = traces[run_trace];
      const Vec2 da{std::cos(run_start), std::sin(run_start)}, db{std::cos(run_end), std::sin(run_end)};
      const double ta = ray_line(da, tr.a, tr.b), tb = ray_line(db, tr.a, tr.b);
      if (std::isfinite(ta) && std::isfinite(tb)) {
        Curve c = fan.prototype;
        c.face = pieces_[tr.piece].face;
        c.a = fan.frame.to3({ta * da.x, ta * da.y});
        c.b = fan.frame.to3({tb * db.x, tb * db.y});
        if (run_contact) c.order = Order::d0;
        if (length(c.b - c.a) > eps_) {
          out.push_back(c);
          ++st.curves[int(c.kind)];
          produced = true;
        }
      }
      run_trace = -1;
    };
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double lo = cuts[i], hi = cuts[i + 1];
      if (hi - lo <= 1e-14) continue;
      const Evaluation ev = evaluate(fan, traces, 0.5 * (lo + hi));
      if (!ev.valid) { flush(); continue; }
      if (ev.trace == run_trace && ev.contact == run_contact) { run_end = hi; continue; }
      flush();
      run_trace = ev.trace;
      run_contact = ev.contact;
      run_start = lo;
      run_end = hi;
    }
    flush();
    if (produced) ++st.surfaces[int(fan.prototype.kind)];
  }

  const Polyhedra& mesh_;
  const LightPolygon& L_;
  double eps_;
  std::vector<FacePiece> pieces_;
  std::vector<std::vector<int>> vertex_faces_, vertex_edges_;
  std::vector<char> edge_convex_;
  std::vector<std::vector<std::vector<Vec3>>> vertex_cones_;  // solid_cones per vertex
  std::vector<Vec3> light_vertices_;
  std::vector<std::pair<Vec3, Vec3>> light_edges_;
  std::vector<int> light_prev_;   // the σ edge ending at each σ vertex
};

}  // namespace

std::vector<Curve> cast_ev_surfaces(const Polyhedra& mesh, const LightPolygon& light, CastStats* stats) {
  std::vector<Curve> curves;
  CastStats st;
  Caster(mesh, light).run(curves, st);
  if (stats) stats->add(st);
  return curves;
}

std::vector<Curve> cast_ev_surfaces_listed(const Polyhedra& mesh, const LightPolygon& light, const EvSurfaceList& list,
                                           CastStats* stats) {
  std::vector<Curve> curves;
  CastStats st;
  Caster(mesh, light).run_listed(list, curves, st);
  if (stats) stats->add(st);
  return curves;
}

}  // namespace penumbra
