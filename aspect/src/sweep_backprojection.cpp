// Backprojections as the enumerator (sweep.hpp, Lemmas 1 and 2): B(x) from scratch as
// cycles of generators with the collinear scene edges attached, and the surfaces its
// edges (at a vertex) or its vertices (along an edge) name; the fans lying in a face's
// plane, which no backprojection shows.
#include <algorithm>
#include <cmath>

#include "sweep_enumerator.hpp"

namespace penumbra {

std::vector<sweep::Cycle> SweepEnumerator::Impl::backprojection_at(Vec3 x, const std::vector<int>& candidates,
                                                                  SweepStats& st) const {
  const Backprojection bp = occ_.backprojection(x, -1.0 * L_.normal, -1);
  std::vector<Cycle> out;
  long long size = 0;
  const double hx = L_.height(x);
  const double tol = 1e-9 * sigma_size_;
  for (size_t r = 0; r < bp.rings.size(); ++r) {
    const Ring& ring = bp.rings[r];
    const auto& gens = bp.generators[r];
    Cycle c;
    std::vector<std::pair<Vec2, Vec2>> segs;  // each merged edge in σ's frame
    for (size_t i = 0; i < ring.size(); ++i) {
      const Vec2 a = L_.to_2d(ring[i]), b = L_.to_2d(ring[(i + 1) % ring.size()]);
      if (!c.gens.empty() && c.gens.back() == gens[i]) { segs.back().second = b; continue; }
      c.gens.push_back(gens[i]);
      segs.push_back({a, b});
    }
    if (c.gens.size() > 1 && c.gens.front() == c.gens.back()) {
      segs.front().first = segs.back().first;
      c.gens.pop_back();
      segs.pop_back();
    }
    size += long(c.gens.size());
    c.also.resize(c.gens.size());
    // Collinear images: another edge whose image lies along this one (the Booleans name
    // one of them). Only edges wholly below x project to a segment.
    for (size_t i = 0; i < c.gens.size(); ++i) {
      const auto [a, b] = segs[i];
      const Vec2 dir{b.x - a.x, b.y - a.y};
      const double len = std::hypot(dir.x, dir.y);
      if (!(len > tol)) continue;
      const Vec2 u{dir.x / len, dir.y / len};
      const Vec3 a3 = L_.to_3d(a), b3 = L_.to_3d(b);
      for (int e : candidates) {
        if (c.gens[i].kind == Generator::Kind::scene_edge && c.gens[i].id == e) continue;
        Vec3 p = mesh_.vertices[mesh_.edges[e].v0], q = mesh_.vertices[mesh_.edges[e].v1];
        // Collinear images: the plane through x and e holds the edge of B(x).
        Vec3 m = cross(p - x, q - x);
        const double ml = length(m);
        if (!(ml > 0)) continue;
        m = m / ml;
        if (std::fabs(dot(m, a3 - x)) > tol || std::fabs(dot(m, b3 - x)) > tol) continue;
        // Overlapping: the part of e below x, projected (an end level with x goes far out).
        double hp = L_.height(p), hq = L_.height(q);
        const double top = hx - 1e-6 * hx;
        if (hp >= top && hq >= top) continue;
        if (hp > top) { p = p + ((hp - top) / (hp - hq)) * (q - p); hp = top; }
        if (hq > top) { q = q + ((hq - top) / (hq - hp)) * (p - q); hq = top; }
        const Vec2 pp = L_.to_2d(x + (hx / (hx - hp)) * (p - x)), qq = L_.to_2d(x + (hx / (hx - hq)) * (q - x));
        const double s0 = (pp.x - a.x) * u.x + (pp.y - a.y) * u.y, s1 = (qq.x - a.x) * u.x + (qq.y - a.y) * u.y;
        if (std::min(std::max(s0, s1), len) - std::max(std::min(s0, s1), 0.0) > tol) c.also[i].push_back(e);
      }
    }
    out.push_back(std::move(c));
  }
  ++st.edge_events;  // counted again as vertex events by the caller where it is one
  st.backprojection_vertices += size;
  st.backprojection_max = std::max(st.backprojection_max, size);
  return out;
}

void SweepEnumerator::Impl::vertex_event(int v, SurfaceEnumeration& found, SweepStats& st) const {
  if (vertex_edges_[v].empty()) return;
  const Vec3 V = mesh_.vertices[v];
  if (L_.height(V) <= eps_) return;
  ++st.vertex_events;
  --st.edge_events;
  Box3 box = L_.bounds;
  box.extend(V);
  const std::vector<int> cand = shaft_edges(box, L_.height(V));
  const std::vector<Cycle> cycles = backprojection_at(V, cand, st);
  for (const Cycle& c : cycles)
    for (size_t i = 0; i < c.gens.size(); ++i) {
      if (c.gens[i].kind == Generator::Kind::light_edge) found.light_edge_vertex.push_back({c.gens[i].id, v});
      for (int e : scene_edges_of(c, i)) found.scene_edge_vertex.push_back({e, v});
    }
}

void SweepEnumerator::Impl::face_plane_fans(int f, SurfaceEnumeration& found) const {
  if (f == L_.face) return;
  const Face& face = mesh_.faces[f];
  std::vector<int> verts, edges;
  for (const auto& loop : face.loops)
    for (size_t i = 0; i < loop.size(); ++i) {
      verts.push_back(loop[i]);
      for (int e : vertex_edges_[loop[i]]) {
        const Edge& E = mesh_.edges[e];
        if (E.v0 == loop[(i + 1) % loop.size()] || E.v1 == loop[(i + 1) % loop.size()]) edges.push_back(e);
      }
    }
  // ⟨e, v⟩ in the face's plane needs the plane to reach σ (as the caster requires).
  bool pos = false, neg = false;
  for (const Vec3& h : L_.hull) {
    const double d = dot(face.normal, h) - face.offset;
    pos |= d >= -eps_;
    neg |= d <= eps_;
  }
  if (pos && neg)
    for (int e : edges)
      for (int v : verts)
        if (v != mesh_.edges[e].v0 && v != mesh_.edges[e].v1) found.scene_edge_vertex.push_back({e, v});
  auto in_plane = [&](Vec3 x) { return std::fabs(dot(face.normal, x) - face.offset) <= eps_; };
  for (int s = 0; s < int(light_vertices_.size()); ++s)
    if (in_plane(light_vertices_[s]))
      for (int e : edges) found.light_vertex_edge.push_back({s, e});
  for (int g = 0; g < int(light_edges_.size()); ++g)
    if (in_plane(light_edges_[g].first) && in_plane(light_edges_[g].second))
      for (int v : verts) found.light_edge_vertex.push_back({g, v});
}

void SweepEnumerator::Impl::record(int e, const std::vector<Cycle>& cycles, SurfaceEnumeration& found) const {
  const Edge& E = mesh_.edges[e];
  for (const Cycle& c : cycles) {
    const size_t m = c.gens.size();
    for (size_t i = 0; i < m; ++i) {
      const size_t j = (i + 1) % m;
      const Generator &A = c.gens[i], &B = c.gens[j];
      if (m == 1) break;
      if (A.kind == Generator::Kind::light_edge && B.kind == Generator::Kind::light_edge) {
        // σ's vertex between them (σ's boundary runs edge k−1 → vertex k → edge k).
        const int s = light_prev_[B.id] == A.id ? B.id : light_prev_[A.id] == B.id ? A.id : -1;
        if (s >= 0) found.light_vertex_edge.push_back({s, e});
      }
      const std::vector<int> sa = scene_edges_of(c, i), sb = scene_edges_of(c, j);
      // Collinear images along one edge of B(x) (x in the plane of a face holding them):
      // where two of them share a vertex w, w's image lies on that line, possibly inside.
      for (size_t p = 0; p < sa.size(); ++p)
        for (size_t q = p + 1; q < sa.size(); ++q) {
          const int w = shared_vertex(sa[p], sa[q]);
          if (w >= 0 && w != E.v0 && w != E.v1) found.scene_edge_vertex.push_back({e, w});
        }
      auto light_scene = [&](int g, const std::vector<int>& scene) {
        for (int b : scene)
          if (b != e) found.light_triples.push_back({g, std::min(b, e), std::max(b, e)});
      };
      if (A.kind == Generator::Kind::light_edge) light_scene(A.id, sb);
      if (B.kind == Generator::Kind::light_edge) light_scene(B.id, sa);
      for (int a : sa)
        for (int b : sb) {
          if (a == b || a == e || b == e) continue;
          const int w = shared_vertex(a, b);
          if (w >= 0) {
            if (w != E.v0 && w != E.v1) found.scene_edge_vertex.push_back({e, w});
          } else {
            std::array<int, 3> t{e, a, b};
            std::sort(t.begin(), t.end());
            found.scene_triples.push_back(t);
            // A corner of one solid on the other's edge (hard/corner_on_edge_coplanar: box
            // 16's V20 on box 15's edge): the B vertex where the two images meet is that
            // corner's image, and the surface is ⟨e, w⟩ (Lemma 2 with a vertex), which the
            // triple does not name.
            const int u = end_on_edge(a, b);
            if (u >= 0 && u != E.v0 && u != E.v1) found.scene_edge_vertex.push_back({e, u});
          }
        }
    }
  }
}

}  // namespace penumbra
