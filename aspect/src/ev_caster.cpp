#include "penumbra/aspect/ev_caster.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <tuple>

#include "ev_fan.hpp"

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

namespace ev_fan {

Caster::Caster(const Polyhedra& mesh, const LightPolygon& light)
    : mesh_(mesh), L_(light), eps_(1e-9 * std::max(mesh.diagonal(), 1e-300)) {
  pieces_ = front_pieces(mesh, light, eps_);
  tree_ = PieceTree(pieces_, eps_);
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

// Every family in full: the listed run with no list.
void Caster::run(std::vector<Curve>& out, CastStats& stats) { run_listed(EvSurfaceList{}, out, stats); }

// The same families, but ⟨σ vertex, edge⟩, ⟨σ edge, vertex⟩ and ⟨edge, vertex⟩ only for
// the listed pairs (an output-sensitive enumerator found them); a null list casts that
// family in full. The order of the families does not matter: finish() sorts the curves.
void Caster::run_listed(const EvSurfaceList& list, std::vector<Curve>& out, CastStats& stats) {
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
    tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { scene_point_face(f, curves.local(), local_stats.local()); });
    tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { horizon_events(f, curves.local(), local_stats.local()); });
    tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) {
      for (const auto& loop : mesh_.faces[f].loops)
        for (int v : loop) face_plane_vertex(f, v, curves.local(), local_stats.local());
    });
  }
  pairs(list.scene_edge_vertex, ne, nv, [&](int e, int v) { scene_edge_vertex(e, v, curves.local(), local_stats.local()); });
  finish(curves, local_stats, out, stats);
}

void Caster::finish(tbb::combinable<std::vector<Curve>>& curves, tbb::combinable<CastStats>& local_stats,
            std::vector<Curve>& out, CastStats& stats) {
  curves.combine_each([&](const std::vector<Curve>& c) { out.insert(out.end(), c.begin(), c.end()); });
  local_stats.combine_each([&](const CastStats& s) { stats.add(s); });
  // Deterministic order whatever the threads did.
  std::sort(out.begin(), out.end(), [](const Curve& x, const Curve& y) {
    return std::tie(x.face, x.kind, x.generators, x.a.x, x.a.y, x.a.z, x.b.x, x.b.y, x.b.z) <
           std::tie(y.face, y.kind, y.generators, y.a.x, y.a.y, y.a.z, y.b.x, y.b.y, y.b.z);
  });
}

void Caster::light_vertex_edge(int s, int e, std::vector<Curve>& out, CastStats& st) {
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
  fan.frame = Frame::through(S, m, a - S);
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

void Caster::light_edge_vertex(int g, int v, std::vector<Curve>& out, CastStats& st) {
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
  fan.frame = Frame::through(V, m, V - G0);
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

void Caster::scene_edge_vertex(int e, int v, std::vector<Curve>& out, CastStats& st) {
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
  if (!plane_reaches_sigma(mn, V)) return;
  if (!edge_tangent_in_plane(e, m, b - a)) return;
  // σ ∩ Π: the chords of σ's loops along the line where Π meets σ's plane.
  const Frame frame = Frame::through(V, m, a - V);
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

}  // namespace ev_fan

using ev_fan::Caster;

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
