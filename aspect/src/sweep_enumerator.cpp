// The enumerator's driver (sweep.hpp): σ's features and the scene's adjacency, vertex
// events and edge walks run over both cores, the threads' findings combined, and the shaft
// of scene edges a backprojection is culled to.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sweep_enumerator.hpp"

namespace penumbra {

void SweepStats::add(const SweepStats& o) {
  vertex_events += o.vertex_events; edge_walks += o.edge_walks; edge_events += o.edge_events;
  refinements += o.refinements; unresolved += o.unresolved; roots += o.roots; culled_events += o.culled_events;
  reused_segments += o.reused_segments; plane_events += o.plane_events; piercing_events += o.piercing_events;
  backprojection_vertices += o.backprojection_vertices;
  backprojection_max = std::max(backprojection_max, o.backprojection_max);
  shaft_edges += o.shaft_edges; rounds += o.rounds; forced_events += o.forced_events;
  seconds_vertices += o.seconds_vertices; seconds_edges += o.seconds_edges;
}

SweepEnumerator::Impl::Impl(const Polyhedra& mesh, const LightPolygon& light)
    : mesh_(mesh), L_(light), occ_(mesh, light), eps_(1e-9 * std::max(mesh.diagonal(), 1e-300)),
      convex_(convex_edges(mesh)) {
  for (const auto& loop : L_.loops) {
    const int first = int(light_vertices_.size());
    for (size_t i = 0; i < loop.size(); ++i) {
      light_vertices_.push_back(loop[i]);
      light_edges_.push_back({loop[i], loop[(i + 1) % loop.size()]});
      light_prev_.push_back(first + int((i + loop.size() - 1) % loop.size()));
    }
  }
  vertex_edges_.resize(mesh.vertices.size());
  vertex_faces_.resize(mesh.vertices.size());
  for (int e = 0; e < int(mesh.edges.size()); ++e) {
    vertex_edges_[mesh.edges[e].v0].push_back(e);
    vertex_edges_[mesh.edges[e].v1].push_back(e);
  }
  for (int f = 0; f < int(mesh.faces.size()); ++f)
    for (const auto& loop : mesh.faces[f].loops)
      for (int v : loop) vertex_faces_[v].push_back(f);
  edge_bounds_.resize(mesh.edges.size());
  for (int e = 0; e < int(mesh.edges.size()); ++e) {
    edge_bounds_[e].extend(mesh.vertices[mesh.edges[e].v0]);
    edge_bounds_[e].extend(mesh.vertices[mesh.edges[e].v1]);
  }
  // Into each face across its edges: the loops run counter-clockwise about the face's
  // normal, so normal × (w − u) points inside for the loop step u → w.
  std::vector<std::vector<Vec3>> inward(mesh.edges.size());
  for (const Face& face : mesh.faces)
    for (const auto& loop : face.loops)
      for (size_t i = 0; i < loop.size(); ++i) {
        const int u = loop[i], w = loop[(i + 1) % loop.size()];
        for (int e : vertex_edges_[u])
          if (mesh.edges[e].v0 == w || mesh.edges[e].v1 == w)
            inward[e].push_back(cross(face.normal, mesh.vertices[w] - mesh.vertices[u]));
      }
  for (int e = 0; e < int(mesh.edges.size()); ++e)
    if (inward[e].size() == 2 && mesh.edges[e].faces.size() == 2) edge_inward_.push_back(std::move(inward[e]));
    else edge_inward_.emplace_back();
  samples_.resize(mesh.edges.size());
  Vec2 lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  for (const Vec2& q : L_.hull_2d) {
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
  }
  const double pad = 1e-6 * std::max(hi.x - lo.x, hi.y - lo.y);
  sigma_lo_ = {lo.x - pad, lo.y - pad};
  sigma_hi_ = {hi.x + pad, hi.y + pad};
  sigma_size_ = std::max(hi.x - lo.x, hi.y - lo.y);
}

SurfaceEnumeration SweepEnumerator::Impl::vertices(SweepStats& stats) const {
  tbb::combinable<SurfaceEnumeration> found;
  tbb::combinable<SweepStats> local;
  std::vector<int> order(mesh_.vertices.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return L_.height(mesh_.vertices[a]) < L_.height(mesh_.vertices[b]); });
  auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(0, int(order.size()), [&](int i) { vertex_event(order[i], found.local(), local.local()); });
  tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { face_plane_fans(f, found.local()); });
  tbb::parallel_for(0, int(light_edges_.size()), [&](int g) { light_edge_planes(g, found.local()); });
  const std::vector<std::vector<int>> shared = shared_face_planes();
  tbb::parallel_for(0, int(shared.size()), [&](int i) { shared_plane_fans(shared[i], found.local()); });
  const std::vector<std::vector<int>> edge_planes = parallel_edge_planes();
  tbb::parallel_for(0, int(edge_planes.size()), [&](int i) { parallel_edge_plane_fans(edge_planes[i], found.local()); });
  // ⟨g, v⟩ and ⟨s, e⟩ are O(n) candidates (σ has a few features): every one is named, so
  // that those a degenerate B(v) or walk does not show (v on another surface's plane, lines
  // grazing several features at once) are cast too. The caster decides which exist.
  SurfaceEnumeration& all_light = found.local();
  for (int v = 0; v < int(mesh_.vertices.size()); ++v)
    if (!vertex_edges_[v].empty() && L_.height(mesh_.vertices[v]) > eps_)
      for (int g = 0; g < int(light_edges_.size()); ++g) all_light.light_edge_vertex.push_back({g, v});
  for (int e = 0; e < int(mesh_.edges.size()); ++e)
    if (generating_edge(e))
      for (int sv = 0; sv < int(light_vertices_.size()); ++sv) all_light.light_vertex_edge.push_back({sv, e});
  SurfaceEnumeration out = combine(found, local, stats);
  stats.seconds_vertices += seconds_since(t0);
  return out;
}

SurfaceEnumeration SweepEnumerator::Impl::edges(std::vector<int> edges, const std::vector<std::vector<double>>& forced,
                                                SweepStats& stats) const {
  tbb::combinable<SurfaceEnumeration> found;
  tbb::combinable<SweepStats> local;
  std::sort(edges.begin(), edges.end(), [&](int a, int b) { return min_height(a) < min_height(b); });
  static const std::vector<double> none;
  auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(0, int(edges.size()), [&](int i) {
    const int e = edges[i];
    walk_edge(e, forced.empty() ? none : forced[e], found.local(), local.local());
  });
  SurfaceEnumeration out = combine(found, local, stats);
  stats.seconds_edges += seconds_since(t0);
  return out;
}

std::pair<Vec3, Vec3> SweepEnumerator::Impl::walk_ends(int e) const {
  Vec3 P = mesh_.vertices[mesh_.edges[e].v0], Q = mesh_.vertices[mesh_.edges[e].v1];
  if (L_.height(P) > L_.height(Q)) std::swap(P, Q);
  return {P, Q};
}

SurfaceEnumeration SweepEnumerator::Impl::combine(tbb::combinable<SurfaceEnumeration>& found,
                                                  tbb::combinable<SweepStats>& local, SweepStats& stats) const {
  SurfaceEnumeration out;
  found.combine_each([&](const SurfaceEnumeration& s) {
    out.light_vertex_edge.insert(out.light_vertex_edge.end(), s.light_vertex_edge.begin(), s.light_vertex_edge.end());
    out.light_edge_vertex.insert(out.light_edge_vertex.end(), s.light_edge_vertex.begin(), s.light_edge_vertex.end());
    out.scene_edge_vertex.insert(out.scene_edge_vertex.end(), s.scene_edge_vertex.begin(), s.scene_edge_vertex.end());
    out.light_triples.insert(out.light_triples.end(), s.light_triples.begin(), s.light_triples.end());
    out.scene_triples.insert(out.scene_triples.end(), s.scene_triples.begin(), s.scene_triples.end());
    out.parallel_pairs.insert(out.parallel_pairs.end(), s.parallel_pairs.begin(), s.parallel_pairs.end());
  });
  local.combine_each([&](const SweepStats& s) { stats.add(s); });
  auto unique = [](auto& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  unique(out.light_vertex_edge);
  unique(out.light_edge_vertex);
  unique(out.scene_edge_vertex);
  unique(out.light_triples);
  unique(out.scene_triples);
  // Triples with a parallel pair are D1 planes (the EEE caster leaves them).
  auto parallel = [&](int a, int b) {
    const Vec3 da = mesh_.vertices[mesh_.edges[a].v1] - mesh_.vertices[mesh_.edges[a].v0];
    const Vec3 db = mesh_.vertices[mesh_.edges[b].v1] - mesh_.vertices[mesh_.edges[b].v0];
    return length(cross(da, db)) <= 1e-9 * length(da) * length(db);
  };
  for (const auto& t : out.light_triples)
    if (parallel(t[1], t[2])) out.parallel_pairs.push_back({t[1], t[2]});
  for (const auto& t : out.scene_triples)
    for (auto [i, j] : {std::pair{0, 1}, {0, 2}, {1, 2}})
      if (parallel(t[i], t[j])) out.parallel_pairs.push_back({std::min(t[i], t[j]), std::max(t[i], t[j])});
  unique(out.parallel_pairs);
  return out;
}

bool SweepEnumerator::Impl::generating_edge(int e) const {
  const Edge& E = mesh_.edges[e];
  if (E.flat || !convex_[e]) return false;
  return L_.height(mesh_.vertices[E.v0]) > eps_ || L_.height(mesh_.vertices[E.v1]) > eps_;
}

std::vector<int> SweepEnumerator::Impl::shaft_edges(const Box3& box, double top) const {
  std::vector<int> out;
  for (int e = 0; e < int(mesh_.edges.size()); ++e)
    if (generating_edge(e) && edge_bounds_[e].overlaps(box) && min_height(e) < top) out.push_back(e);
  return out;
}

sweep::Line3 SweepEnumerator::Impl::line_of(const Generator& g) const {
  Line3 l;
  if (g.kind == Generator::Kind::light_edge) {
    l.p = light_edges_[g.id].first;
    l.d = light_edges_[g.id].second - l.p;
    l.segment = l.valid = true;
  } else if (g.kind == Generator::Kind::scene_edge) {
    l.p = mesh_.vertices[mesh_.edges[g.id].v0];
    l.d = mesh_.vertices[mesh_.edges[g.id].v1] - l.p;
    l.segment = l.valid = true;
  } else if (g.kind == Generator::Kind::face_in_light_plane) {
    const Face& f = mesh_.faces[g.id];
    const Vec3 d = cross(f.normal, L_.normal);
    const double dl = length(d);
    if (!(dl > 1e-12)) return l;
    // The point of σ's plane on f's plane nearest σ's origin.
    const Vec3 n = f.normal, N = L_.normal;
    const double c1 = f.offset, c2 = dot(N, L_.origin);
    const double nn = dot(n, N), det = 1 - nn * nn;
    const double a = (c1 - c2 * nn) / det, b = (c2 - c1 * nn) / det;
    l.p = a * n + b * N;
    l.d = d / dl;
    l.valid = true;
  }
  return l;
}


SweepEnumerator::SweepEnumerator(const Polyhedra& mesh, const LightPolygon& light)
    : impl_(std::make_unique<Impl>(mesh, light)) {}
SweepEnumerator::~SweepEnumerator() = default;
SurfaceEnumeration SweepEnumerator::vertices(SweepStats& st) const { return impl_->vertices(st); }
SurfaceEnumeration SweepEnumerator::edges(const std::vector<int>& edges, const std::vector<std::vector<double>>& forced,
                                          SweepStats& st) const {
  return impl_->edges(edges, forced, st);
}
std::vector<std::vector<double>> SweepEnumerator::crossings(const std::vector<Curve>& curves) const {
  return impl_->crossings(curves);
}

}  // namespace penumbra
