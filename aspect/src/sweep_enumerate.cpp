// Enumeration of the surfaces that exist from backprojections at scene vertices and along
// scene edges, processed away from σ (sweep.hpp).
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/sweep.hpp"
#include "penumbra/aspect/seconds_since.hpp"

namespace penumbra {

void SweepStats::add(const SweepStats& o) {
  vertex_events += o.vertex_events; edge_walks += o.edge_walks; edge_events += o.edge_events;
  refinements += o.refinements; unresolved += o.unresolved; roots += o.roots;
  backprojection_vertices += o.backprojection_vertices;
  backprojection_max = std::max(backprojection_max, o.backprojection_max);
  shaft_edges += o.shaft_edges; rounds += o.rounds; forced_events += o.forced_events;
  seconds_vertices += o.seconds_vertices; seconds_edges += o.seconds_edges;
}

namespace {

struct Line3 {
  Vec3 p, d;            // p + s·d
  bool segment = false;  // s ∈ [0, 1] only (scene and σ edges)
  bool valid = false;
};

double det3(Vec3 a, Vec3 b, Vec3 c) { return dot(a, cross(b, c)); }

// The real roots of c0 + c1 t + c2 t² in [lo, hi].
void quadratic_roots(double c0, double c1, double c2, double lo, double hi, std::vector<double>& out) {
  const double scale = std::max({std::fabs(c0), std::fabs(c1), std::fabs(c2)});
  if (!(scale > 0)) return;
  auto keep = [&](double t) { if (t >= lo && t <= hi) out.push_back(t); };
  if (std::fabs(c2) <= 1e-14 * scale) {
    if (std::fabs(c1) > 1e-14 * scale) keep(-c0 / c1);
    return;
  }
  const double disc = c1 * c1 - 4 * c2 * c0;
  if (disc < 0) return;
  const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
  keep(q / c2);
  if (q != 0) keep(c0 / q);
}

// What a sample's backprojection says: its rings as cycles of generators (consecutive
// repeats merged), each generator with the scene edges whose images lie along it.
struct Cycle {
  std::vector<Generator> gens;
  std::vector<std::vector<int>> also;  // further scene edges collinear with gens[i]'s edge
};

}  // namespace

class SweepEnumerator::Impl {
 public:
  Impl(const Polyhedra& mesh, const LightPolygon& light)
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

  // Vertex events, nearest σ first (the order only matters for load balance: each
  // backprojection is computed from scratch).
  SurfaceEnumeration vertices(SweepStats& stats) const {
    tbb::combinable<SurfaceEnumeration> found;
    tbb::combinable<SweepStats> local;
    std::vector<int> order(mesh_.vertices.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return L_.height(mesh_.vertices[a]) < L_.height(mesh_.vertices[b]); });
    auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(0, int(order.size()), [&](int i) { vertex_event(order[i], found.local(), local.local()); });
    tbb::parallel_for(0, int(mesh_.faces.size()), [&](int f) { face_plane_fans(f, found.local()); });
    SurfaceEnumeration out = combine(found, local, stats);
    stats.seconds_vertices += seconds_since(t0);
    return out;
  }

  // Edge walks of `edges` (nearest σ first), each cut at its forced events too (per edge,
  // parameters along the walk, sorted; may be empty).
  SurfaceEnumeration edges(std::vector<int> edges, const std::vector<std::vector<double>>& forced,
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

  // The walk's orientation of edge e: from its end nearer σ.
  std::pair<Vec3, Vec3> walk_ends(int e) const {
    Vec3 P = mesh_.vertices[mesh_.edges[e].v0], Q = mesh_.vertices[mesh_.edges[e].v1];
    if (L_.height(P) > L_.height(Q)) std::swap(P, Q);
    return {P, Q};
  }

  // Where each generating edge crosses the surfaces of `curves` (grouped by generating
  // features): the surface's plane (EV and D1 fans) or quadric (EEE) met by the edge's
  // line inside the box of the surface's features and curves — a superset of where it
  // crosses the surface itself. Per edge, walk parameters in [0, 1], unsorted.
  std::vector<std::vector<double>> crossings(const std::vector<Curve>& curves) const {
    struct Surface {
      const Curve* first;
      Box3 box;
    };
    std::vector<Surface> surfaces;
    for (size_t i = 0; i < curves.size();) {
      size_t j = i;
      Surface sf{&curves[i], {}};
      while (j < curves.size() && curves[j].kind == curves[i].kind && curves[j].generators == curves[i].generators) {
        sf.box.extend(curves[j].a);
        sf.box.extend(curves[j].b);
        ++j;
      }
      for (int k = 0; k < curves[i].generator_count; ++k) extend_by(sf.box, curves[i].generators[k]);
      surfaces.push_back(sf);
      i = j;
    }
    std::vector<std::vector<double>> out(mesh_.edges.size());
    tbb::parallel_for(0, int(mesh_.edges.size()), [&](int e) {
      if (!generating_edge(e)) return;
      const auto [P, Q] = walk_ends(e);
      const Vec3 D = Q - P;
      for (const Surface& sf : surfaces) {
        if (!sf.box.overlaps(edge_bounds_[e])) continue;
        const Curve& c = *sf.first;
        if (c.kind == SurfaceKind::face_crossing) continue;
        if (c.generator_count == 3 && (c.kind == SurfaceKind::eee_light_edge || c.kind == SurfaceKind::eee_scene)) {
          const Line3 A = feature_line(c.generators[0]), B = feature_line(c.generators[1]), C = feature_line(c.generators[2]);
          auto n = [](const Line3& l, Vec3 x) { return cross(l.p - x, l.d); };
          const Vec3 M = P + 0.5 * D;
          const double f0 = det3(n(A, P), n(B, P), n(C, P)), fh = det3(n(A, M), n(B, M), n(C, M)),
                       f1 = det3(n(A, Q), n(B, Q), n(C, Q));
          const double k2 = 2 * (f1 - 2 * fh + f0), k1 = f1 - f0 - k2;
          std::vector<double> roots;
          quadratic_roots(f0, k1, k2, 0, 1, roots);
          for (double t : roots) {
            const Vec3 x = P + t * D;
            const Vec3 d = cross(n(A, x), n(B, x));
            if (length(d) > 0 && plausible(x, d, A) && plausible(x, d, B) && plausible(x, d, C) && lands_on_sigma(x, d))
              out[e].push_back(t);
          }
          continue;
        }
        Vec3 m, w;
        if (!fan_plane(c, m, w)) continue;
        const double den = dot(m, D);
        if (den == 0) continue;
        const double t = dot(m, w - P) / den;
        if (!(t >= 0 && t <= 1)) continue;
        if (!fan_line_plausible(c, P + t * D)) continue;
        out[e].push_back(t);
      }
    });
    return out;
  }

 private:
  Line3 feature_line(const Feature& f) const {
    if (f.type == Feature::Type::light_edge) return line_of({Generator::Kind::light_edge, f.id});
    return line_of({Generator::Kind::scene_edge, f.id});
  }

  Vec3 feature_point(const Feature& f) const {
    return f.type == Feature::Type::light_vertex ? light_vertices_[f.id] : mesh_.vertices[f.id];
  }

  void extend_by(Box3& box, const Feature& f) const {
    switch (f.type) {
      case Feature::Type::light_vertex: box.extend(light_vertices_[f.id]); break;
      case Feature::Type::light_edge: box.extend(light_edges_[f.id].first); box.extend(light_edges_[f.id].second); break;
      case Feature::Type::scene_vertex: box.extend(mesh_.vertices[f.id]); break;
      case Feature::Type::scene_edge: box.extend(edge_bounds_[f.id]); break;
      case Feature::Type::scene_face: box.extend(mesh_.faces[f.id].bounds); break;
    }
  }

  // Can the fan's critical line through x (a point of its plane) be one: through the
  // pivot, meeting the fan's edges, landing on σ's box, x beyond the features? Loose: it
  // only drops crossings that cannot be.
  bool fan_line_plausible(const Curve& c, Vec3 x) const {
    using T = Feature::Type;
    const Feature &f0 = c.generators[0], &f1 = c.generators[1];
    Vec3 pivot;
    std::vector<Line3> edges;
    if (c.generator_count == 3) {
      const Line3 a = feature_line(c.generators[1]), b = feature_line(c.generators[2]);
      const Line3 g = feature_line(f0);
      const Vec3 m = cross(a.d, b.p - a.p);
      const double den = dot(m, g.d);
      if (den == 0) return true;
      pivot = g.p + (dot(m, a.p - g.p) / den) * g.d;
      edges = {a, b};
    } else if (f0.type == T::scene_face || f1.type == T::scene_face) {
      const Feature& other = f0.type == T::scene_face ? f1 : f0;
      if (other.type != T::scene_vertex) return true;
      pivot = mesh_.vertices[other.id];
    } else {
      const bool line0 = f0.type == T::light_edge || f0.type == T::scene_edge;
      const Feature& pf = line0 ? f1 : f0;
      pivot = feature_point(pf);
      edges = {feature_line(line0 ? f0 : f1)};
    }
    const Vec3 d = pivot - x;
    if (!(length(d) > 0)) return true;
    if (!(L_.height(pivot) < L_.height(x))) return false;
    for (const Line3& l : edges)
      if (!plausible(x, d, l)) return false;
    return lands_on_sigma(x, d);
  }

  // The plane of an EV or D1 fan (normal m through w); false for the receiver-plane
  // horizon events (lines in a receiver's own plane, no fan).
  bool fan_plane(const Curve& c, Vec3& m, Vec3& w) const {
    using T = Feature::Type;
    const Feature &f0 = c.generators[0], &f1 = c.generators[1];
    if (c.generator_count == 3) {  // ⟨g or e3, e1 ∥ e2⟩: plane(e1, e2)
      const Line3 a = feature_line(c.generators[1]), b = feature_line(c.generators[2]);
      m = cross(a.d, b.p - a.p);
      w = a.p;
      return length(m) > 0;
    }
    if (f0.type == T::scene_face || f1.type == T::scene_face) {
      const Face& face = mesh_.faces[(f0.type == T::scene_face ? f0 : f1).id];
      m = face.normal;
      w = face.normal * face.offset;
      return true;
    }
    const bool line0 = f0.type == T::light_edge || f0.type == T::scene_edge;
    const bool line1 = f1.type == T::light_edge || f1.type == T::scene_edge;
    if (line0 == line1) return false;  // two lines (horizon events) or two points
    const Line3 l = feature_line(line0 ? f0 : f1);
    w = feature_point(line0 ? f1 : f0);
    m = cross(l.p - w, l.d);
    return length(m) > 0;
  }

  SurfaceEnumeration combine(tbb::combinable<SurfaceEnumeration>& found, tbb::combinable<SweepStats>& local,
                             SweepStats& stats) const {
    SurfaceEnumeration out;
    found.combine_each([&](const SurfaceEnumeration& s) {
      out.light_vertex_edge.insert(out.light_vertex_edge.end(), s.light_vertex_edge.begin(), s.light_vertex_edge.end());
      out.light_edge_vertex.insert(out.light_edge_vertex.end(), s.light_edge_vertex.begin(), s.light_edge_vertex.end());
      out.scene_edge_vertex.insert(out.scene_edge_vertex.end(), s.scene_edge_vertex.begin(), s.scene_edge_vertex.end());
      out.light_triples.insert(out.light_triples.end(), s.light_triples.begin(), s.light_triples.end());
      out.scene_triples.insert(out.scene_triples.end(), s.scene_triples.begin(), s.scene_triples.end());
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

  double min_height(int e) const {
    return std::min(L_.height(mesh_.vertices[mesh_.edges[e].v0]), L_.height(mesh_.vertices[mesh_.edges[e].v1]));
  }

  // An edge that can bound a backprojection or generate: not flat, convex (a reflex edge
  // is never tangent to a line), something of it in front of σ.
  bool generating_edge(int e) const {
    const Edge& E = mesh_.edges[e];
    if (E.flat || !convex_[e]) return false;
    return L_.height(mesh_.vertices[E.v0]) > eps_ || L_.height(mesh_.vertices[E.v1]) > eps_;
  }

  // Scene edges that can occlude σ from some point below height `top` inside `box`
  // (which holds σ): the shaft's bounding box, and nearer σ than the farthest point.
  std::vector<int> shaft_edges(const Box3& box, double top) const {
    std::vector<int> out;
    for (int e = 0; e < int(mesh_.edges.size()); ++e)
      if (generating_edge(e) && edge_bounds_[e].overlaps(box) && min_height(e) < top) out.push_back(e);
    return out;
  }

  Line3 line_of(const Generator& g) const {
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

  // The cycles of B(x), with collinear scene edges among `candidates` attached.
  std::vector<Cycle> backprojection_at(Vec3 x, const std::vector<int>& candidates, SweepStats& st) const {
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

  // The scene edges a generator stands for (itself and the collinear ones).
  static std::vector<int> scene_edges_of(const Cycle& c, size_t i) {
    std::vector<int> out;
    if (c.gens[i].kind == Generator::Kind::scene_edge) out.push_back(c.gens[i].id);
    out.insert(out.end(), c.also[i].begin(), c.also[i].end());
    return out;
  }

  void vertex_event(int v, SurfaceEnumeration& found, SweepStats& st) const {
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

  // Fans lying in a face's plane: their lines graze the face (seen edge-on), so no
  // backprojection has area where they run — ⟨e, v⟩ for an edge and a vertex of one face,
  // ⟨s, e⟩ for a σ vertex in the plane of a face of e, ⟨g, v⟩ for a σ edge in the plane of
  // a face of v. O(face size²) per face: enumerated outright.
  void face_plane_fans(int f, SurfaceEnumeration& found) const {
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

  int shared_vertex(int a, int b) const {
    const Edge &Ea = mesh_.edges[a], &Eb = mesh_.edges[b];
    return Ea.v0 == Eb.v0 || Ea.v0 == Eb.v1 ? Ea.v0 : Ea.v1 == Eb.v0 || Ea.v1 == Eb.v1 ? Ea.v1 : -1;
  }

  // The surfaces named by the vertices of B(x), x on edge e.
  void record(int e, const std::vector<Cycle>& cycles, SurfaceEnumeration& found) const {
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
            }
          }
      }
    }
  }

  // Does the line through x with direction d pass segment l (when l is a segment) and meet
  // σ's plane within σ's bounding box? A loose test that only drops impossible events.
  bool plausible(Vec3 x, Vec3 d, const Line3& l) const {
    if (l.segment) {
      // Closest approach parameters of the two lines.
      const Vec3 w = l.p - x;
      const double a = dot(d, d), b = dot(d, l.d), c = dot(l.d, l.d), dd = dot(d, w), e = dot(l.d, w);
      const double den = a * c - b * b;
      if (den > 1e-14 * a * c) {
        const double s = (b * dd - a * e) / den;
        if (s < -1e-7 || s > 1 + 1e-7) return false;
      }
    }
    return true;
  }
  bool lands_on_sigma(Vec3 x, Vec3 d) const {
    const double nd = dot(L_.normal, d);
    if (nd == 0) return false;
    const Vec3 y = x - (L_.height(x) / nd) * d;
    const Vec2 q = L_.to_2d(y);
    return q.x >= sigma_lo_.x && q.x <= sigma_hi_.x && q.y >= sigma_lo_.y && q.y <= sigma_hi_.y;
  }

  // Candidate event parameters in (lo, hi] where B(x(t)), x(t) = P + t (Q − P), can change,
  // for a backprojection with cycles `cycles`: sorted.
  // What an edge walk's events are tested against: the shaft's edges as lines (σ's edges
  // too) with their normals at the walk's ends, and their end points (σ's vertices too).
  struct Shaft {
    std::vector<Line3> lines;
    std::vector<Vec3> normals_p, normals_q;  // (l.p − x) × l.d at x = P and x = Q
    std::vector<Vec3> points;
  };
  Shaft shaft_of(Vec3 P, Vec3 Q, const std::vector<int>& cand) const {
    Shaft sh;
    sh.lines.reserve(cand.size() + light_edges_.size());
    for (int e : cand) sh.lines.push_back(line_of({Generator::Kind::scene_edge, e}));
    for (int g = 0; g < int(light_edges_.size()); ++g) sh.lines.push_back(line_of({Generator::Kind::light_edge, g}));
    for (const Line3& l : sh.lines) {
      sh.normals_p.push_back(cross(l.p - P, l.d));
      sh.normals_q.push_back(cross(l.p - Q, l.d));
    }
    std::vector<int> vs;
    for (int e : cand) { vs.push_back(mesh_.edges[e].v0); vs.push_back(mesh_.edges[e].v1); }
    std::sort(vs.begin(), vs.end());
    vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
    for (int v : vs) sh.points.push_back(mesh_.vertices[v]);
    sh.points.insert(sh.points.end(), light_vertices_.begin(), light_vertices_.end());
    return sh;
  }

  std::vector<double> events(Vec3 P, Vec3 Q, const std::vector<Cycle>& cycles, const Shaft& shaft, double lo, double hi,
                             SweepStats& st) const {
    std::vector<double> out, roots;
    const Vec3 D = Q - P;
    auto normal_at = [](const Line3& l, Vec3 x) { return cross(l.p - x, l.d); };
    const std::vector<Vec3>& points = shaft.points;
    auto x_at = [&](double t) { return P + t * D; };
    auto linear = [&](Vec3 m, Vec3 w) -> double {  // x(t) in the plane through w with normal m
      const double den = dot(m, D);
      if (den == 0) return NAN;
      return dot(m, w - P) / den;
    };
    for (const Cycle& c : cycles) {
      const size_t m = c.gens.size();
      for (size_t i = 0; i < m; ++i) {
        const Line3 A = line_of(c.gens[i]);
        if (!A.valid) continue;
        // A point's image meets this generator's line: x in plane(w, A).
        for (const Vec3& w : points) {
          ++st.roots;
          const Vec3 mw = cross(A.p - w, A.d);
          const double t = linear(mw, w);
          if (!(t > lo && t <= hi)) continue;
          const Vec3 x = x_at(t);
          if (!(L_.height(w) < L_.height(x))) continue;
          const Vec3 d = w - x;
          if (!plausible(x, d, A) || !lands_on_sigma(x, d)) continue;
          out.push_back(t);
        }
        if (m < 2) continue;
        const Line3 B = line_of(c.gens[(i + 1) % m]);
        if (!B.valid) continue;
        // The vertex A ∩ B meets a third line: det(n_A, n_B, n_C)(x(t)) = 0, quadratic.
        const Vec3 a0 = normal_at(A, P), a1 = normal_at(A, Q), b0 = normal_at(B, P), b1 = normal_at(B, Q);
        const Vec3 ah = 0.5 * (a0 + a1), bh = 0.5 * (b0 + b1);
        for (size_t k = 0; k < shaft.lines.size(); ++k) {
          ++st.roots;
          const Line3& C = shaft.lines[k];
          const Vec3 c0 = shaft.normals_p[k], c1 = shaft.normals_q[k], ch = 0.5 * (c0 + c1);
          const double f0 = det3(a0, b0, c0), fh = det3(ah, bh, ch), f1 = det3(a1, b1, c1);
          const double k2 = 2 * (f1 - 2 * fh + f0), k1 = f1 - f0 - k2;
          roots.clear();
          quadratic_roots(f0, k1, k2, lo, hi, roots);
          for (double t : roots) {
            if (!(t > lo)) continue;
            const Vec3 x = x_at(t);
            const Vec3 d = cross(normal_at(A, x), normal_at(B, x));
            if (!(length(d) > 0)) continue;
            if (!plausible(x, d, A) || !plausible(x, d, B) || !plausible(x, d, C) || !lands_on_sigma(x, d)) continue;
            out.push_back(t);
          }
        }
        // The vertex is a scene vertex's image (A, B share it): x crosses one of its faces'
        // planes (the silhouette passes to another edge there). Two parallel edges: their
        // images coincide where x crosses their common plane.
        if (c.gens[i].kind == Generator::Kind::scene_edge && c.gens[(i + 1) % m].kind == Generator::Kind::scene_edge) {
          const Edge& Ea = mesh_.edges[c.gens[i].id];
          const Edge& Eb = mesh_.edges[c.gens[(i + 1) % m].id];
          const int w = Ea.v0 == Eb.v0 || Ea.v0 == Eb.v1 ? Ea.v0 : Ea.v1 == Eb.v0 || Ea.v1 == Eb.v1 ? Ea.v1 : -1;
          if (w >= 0) {
            for (int f : vertex_faces_[w]) {
              ++st.roots;
              const double t = linear(mesh_.faces[f].normal, mesh_.vertices[w]);
              if (t > lo && t <= hi) out.push_back(t);
            }
          } else if (length(cross(A.d, B.d)) <= 1e-9 * length(A.d) * length(B.d)) {
            ++st.roots;
            const double t = linear(cross(A.d, B.p - A.p), A.p);
            if (t > lo && t <= hi) out.push_back(t);
          }
        }
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  void walk_edge(int e, const std::vector<double>& forced, SurfaceEnumeration& found, SweepStats& st) const {
    if (!generating_edge(e)) return;
    const Edge& E = mesh_.edges[e];
    Vec3 P = mesh_.vertices[E.v0], Q = mesh_.vertices[E.v1];
    if (L_.height(P) > L_.height(Q)) std::swap(P, Q);  // walk away from σ
    const double hp = L_.height(P), hq = L_.height(Q);
    // Only the part in front of σ: t from where the edge rises above eps_.
    double t_lo = 0;
    if (hp <= eps_) t_lo = (eps_ - hp) / (hq - hp);
    const double t_hi = 1;
    if (!(t_hi > t_lo)) return;
    ++st.edge_walks;
    Box3 box = L_.bounds;
    box.extend(P);
    box.extend(Q);
    const std::vector<int> cand = shaft_edges(box, hq);
    st.shaft_edges += long(cand.size());
    const Shaft shaft = shaft_of(P, Q, cand);
    const double gap = 1e-12;  // events closer than this (in t ∈ [0, 1]) are one
    double opening = t_lo;     // the event the current segment starts at
    // The next event known before sampling. The first segment has no backprojection before
    // it to bound it, so its sample starts next to the edge's end.
    double closing = std::min(t_hi, t_lo + 1e-6 * (t_hi - t_lo));
    for (int segment = 0; segment < 100000; ++segment) {
      // Sample the open segment (opening, closing); move the sample towards `opening` while
      // the backprojection found there has an event of its own before the sample.
      double ts = 0.5 * (opening + closing);
      std::vector<Cycle> cycles;
      std::vector<double> ev;
      bool isolated = false;
      for (int k = 0; k < 60; ++k) {
        cycles = backprojection_at(P + ts * (Q - P), cand, st);
        ev = events(P, Q, cycles, shaft, opening + gap, t_hi, st);
        for (double t : forced)
          if (t > opening + gap && t <= t_hi) ev.push_back(t);
        std::sort(ev.begin(), ev.end());
        const auto before = std::find_if(ev.begin(), ev.end(), [&](double t) { return t < ts; });
        if (before == ev.end()) { isolated = true; break; }
        ++st.refinements;
        ts = 0.5 * (opening + *before);
      }
      if (!isolated) ++st.unresolved;
      record(e, cycles, found);
      // The next event after the sample, and the one after it.
      auto next = std::find_if(ev.begin(), ev.end(), [&](double t) { return t > ts; });
      if (next == ev.end()) break;
      opening = *next;
      auto after = std::find_if(next, ev.end(), [&](double t) { return t > opening + gap; });
      closing = after == ev.end() ? t_hi : *after;
      if (!(closing > opening + gap)) break;
    }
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
  Vec2 sigma_lo_, sigma_hi_;
  double sigma_size_ = 0;
};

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
