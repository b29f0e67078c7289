// Planes holding several features at once (sweep.hpp), where lines grazing them are
// critical lines that no backprojection shows with area:
// - a plane Π through σ's edge g that holds a scene edge e: EV fans ⟨e, v⟩ for the scene
//   vertices v in Π, and the D1 fans of parallel edge pairs in Π. Every line of such a
//   fan lies in Π and reaches σ only on g, σ's boundary: B(x) for x in Π is bounded by g's
//   image, or empty where the fan's own features cover σ;
// - a plane shared by touching faces of several solids (one box resting against another):
//   ⟨e, v⟩ and D1 pairs among the features of all of them, as face_plane_fans gives them
//   for one face. Their lines run along the faces, grazing both at the contact, so B has
//   no area there either.
// - a plane holding three or more parallel scene edges, each grazed (its solid wholly on
//   one side of the plane at the edge), with solids on both sides (the vertical planes
//   along a box stack's diagonals, through one layer's box corners and the other's): from
//   x on one of them the edges' images lie on one line, the plane's trace, and the
//   solids on either side cover both sides of it, so no vertex of B(x) shows where σ's
//   edge or another image crosses that line, yet the lines in the plane graze every
//   solid and reach σ. The D1 fans of the parallel pairs and the EV fans ⟨e, v⟩ of the
//   plane's edges and their ends are enumerated there.
// Lemmas 1 and 2 read nothing there; the fans are enumerated from the configuration itself
// (the casters decide which exist). Coplanarity is the casters' own: within eps_ (1e-9 of
// the scene's diagonal) of the plane. An exact orientation test would split planes that
// decimal coordinates (0.4, 0.7, ...) rounded to doubles leave a few ulps apart, which the
// casters, and so the reference, treat as one plane.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "penumbra/aspect/light_chord.hpp"
#include "sweep_enumerator.hpp"

namespace penumbra {
namespace {

// Points about an axis by their direction (y, x) across it, modulo π (a plane through the
// axis is two opposite half-planes; the ones just below π moved next to 0 so that a plane
// at the wrap is one run): the ids in runs of nearly equal angle (consecutive ones within
// `close`), each sorted by angle.
struct Angled {
  double angle;
  int id;
};
Angled half_turn(double y, double x, int id, double close) {
  double angle = std::atan2(y, x);
  if (angle < 0) angle += M_PI;
  if (angle >= M_PI - close) angle -= M_PI;
  return {angle, id};
}
std::vector<std::vector<int>> equal_angle_runs(std::vector<Angled> items, double close) {
  std::sort(items.begin(), items.end(), [](const Angled& x, const Angled& y) { return x.angle < y.angle; });
  std::vector<std::vector<int>> runs;
  size_t i = 0;
  while (i < items.size()) {
    size_t j = i + 1;
    while (j < items.size() && items[j].angle - items[j - 1].angle <= close) ++j;
    std::vector<int> run;
    for (size_t k = i; k < j; ++k) run.push_back(items[k].id);
    runs.push_back(std::move(run));
    i = j;
  }
  return runs;
}

}  // namespace

void SweepEnumerator::Impl::light_edge_planes(int g, SurfaceEnumeration& found) const {
  const Vec3 a = light_edges_[g].first, b = light_edges_[g].second;
  const Vec3 u = b - a;
  const double ul = length(u);
  if (!(ul > 0)) return;
  // A frame perpendicular to g: each vertex's angle about g's line names its plane.
  const Vec3 w0 = normalize(std::fabs(u.x) < 0.9 * ul ? cross(u, Vec3{1, 0, 0}) : cross(u, Vec3{0, 1, 0}));
  const Vec3 w1 = normalize(cross(u, w0));
  const double close = 1e-7;  // radians: vertices within eps_ of one plane (and ≥ 0.01 diagonal off g) differ less
  std::vector<Angled> items;
  for (int v = 0; v < int(mesh_.vertices.size()); ++v) {
    if (vertex_edges_[v].empty()) continue;
    const Vec3 r = mesh_.vertices[v] - a;
    const Vec3 perp = r - (dot(r, u) / (ul * ul)) * u;
    if (!(length(perp) > eps_)) continue;  // on g's line: in every plane through g
    items.push_back(half_turn(dot(perp, w1), dot(perp, w0), v, close));
  }
  // Runs of nearly equal angle, split into planes (within eps_ of the first one's).
  std::vector<char> in_plane(mesh_.vertices.size(), 0);
  for (std::vector<int> run : equal_angle_runs(std::move(items), close)) {
    while (run.size() >= 2) {
      const Vec3 m = normalize(cross(u, mesh_.vertices[run[0]] - a));
      std::vector<int> plane{run[0]}, rest;
      for (size_t k = 1; k < run.size(); ++k)
        (std::fabs(dot(m, mesh_.vertices[run[k]] - a)) <= eps_ ? plane : rest).push_back(run[k]);
      run = std::move(rest);
      if (plane.size() < 2) continue;
      for (int v : plane) in_plane[v] = 1;
      std::vector<int> edges;
      for (int v : plane)
        for (int e : vertex_edges_[v]) {
          const Edge& E = mesh_.edges[e];
          if ((E.v0 == v && in_plane[E.v1]) || (E.v1 == v && in_plane[E.v0])) edges.push_back(e);
        }
      for (int v : plane) in_plane[v] = 0;
      std::sort(edges.begin(), edges.end());
      edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
      plane_fans(edges, plane, a, b, found);
    }
  }
}

bool SweepEnumerator::Impl::fan_lands_on(int e, int v, Vec3 y0, Vec3 y1) const {
  const Vec3 V = mesh_.vertices[v];
  const double hv = L_.height(V);
  const Vec3 p0 = mesh_.vertices[mesh_.edges[e].v0], p1 = mesh_.vertices[mesh_.edges[e].v1];
  const double d0 = L_.height(p0) - hv, d1 = L_.height(p1) - hv;
  // A line through v and e is tangent to e's solid only where e is on the silhouette seen
  // from v (both faces of e on one side of the plane through v and e, or in it): else it
  // passes into the solid at e and no part beyond both generators is unblocked.
  if (!silhouette(e, V)) return false;
  // v on or behind σ's plane, or e reaching v's height: the lines' landing is unbounded.
  if (!(hv > eps_) || !(std::fabs(d0) > eps_) || !(std::fabs(d1) > eps_) || (d0 > 0) != (d1 > 0)) return true;
  // The line through v and a point p of e meets σ's plane at v + (p − v)·hv/(hv − h(p)); over
  // e that point runs along the segment between the ends' landings.
  const Vec3 l0 = V + (-hv / d0) * (p0 - V), l1 = V + (-hv / d1) * (p1 - V);
  const Vec3 u = y1 - y0;
  const double uu = dot(u, u);
  if (!(uu > 0)) return true;
  double s0 = dot(l0 - y0, u) / uu, s1 = dot(l1 - y0, u) / uu;
  if (s0 > s1) std::swap(s0, s1);
  const double slack = 1e-9;
  if (!(s1 >= -slack && s0 <= 1 + slack)) return false;
  // Every line runs from v to its landing unblocked if it is critical; one face triangle
  // properly blocking all of them (lines in the fan's plane only graze the faces in it)
  // leaves none.
  const double a = std::max(s0, 0.0), b = std::min(s1, 1.0);
  return !blocked_fan(V, y0 + a * u, y0 + b * u);
}

void SweepEnumerator::Impl::plane_fans(const std::vector<int>& edges, const std::vector<int>& verts, Vec3 y0, Vec3 y1,
                                       SurfaceEnumeration& found) const {
  for (int e : edges) {
    if (!generating_edge(e)) continue;
    for (int v : verts)
      if (v != mesh_.edges[e].v0 && v != mesh_.edges[e].v1 && fan_lands_on(e, v, y0, y1))
        found.scene_edge_vertex.push_back({e, v});
  }
  for (size_t p = 0; p < edges.size(); ++p)
    for (size_t q = p + 1; q < edges.size(); ++q) {
      const Edge &Ep = mesh_.edges[edges[p]], &Eq = mesh_.edges[edges[q]];
      const Vec3 dp = mesh_.vertices[Ep.v1] - mesh_.vertices[Ep.v0], dq = mesh_.vertices[Eq.v1] - mesh_.vertices[Eq.v0];
      if (length(cross(dp, dq)) <= 1e-9 * length(dp) * length(dq) && shared_vertex(edges[p], edges[q]) < 0)
        found.parallel_pairs.push_back({std::min(edges[p], edges[q]), std::max(edges[p], edges[q])});
    }
}

std::vector<std::vector<int>> SweepEnumerator::Impl::shared_face_planes() const {
  // Buckets by the plane rounded (normal up to sign, offset), then planes within eps_ in
  // each: every corner of a face within eps_ of the first face's plane.
  const double diag = std::max(mesh_.diagonal(), 1e-300);
  std::map<std::tuple<long long, long long, long long, long long>, std::vector<int>> buckets;
  for (int f = 0; f < int(mesh_.faces.size()); ++f) {
    if (f == L_.face || mesh_.faces[f].loops.empty()) continue;
    Vec3 n = mesh_.faces[f].normal;
    double d = mesh_.faces[f].offset;
    const double big = std::fabs(n.x) >= std::fabs(n.y) && std::fabs(n.x) >= std::fabs(n.z) ? n.x
                       : std::fabs(n.y) >= std::fabs(n.z)                                  ? n.y
                                                                                           : n.z;
    if (big < 0) { n = -1.0 * n; d = -d; }
    buckets[{std::llround(n.x * 1e6), std::llround(n.y * 1e6), std::llround(n.z * 1e6), std::llround(d / diag * 1e6)}]
        .push_back(f);
  }
  std::vector<std::vector<int>> out;
  for (auto& [key, faces] : buckets) {
    std::vector<int> run = faces;
    while (run.size() >= 2) {
      const Face& F = mesh_.faces[run[0]];
      std::vector<int> plane{run[0]}, rest;
      for (size_t k = 1; k < run.size(); ++k) {
        bool on = true;
        for (const auto& l : mesh_.faces[run[k]].loops)
          for (int v : l) on = on && std::fabs(dot(F.normal, mesh_.vertices[v]) - F.offset) <= eps_;
        (on ? plane : rest).push_back(run[k]);
      }
      run = std::move(rest);
      // Only faces that touch (their boxes overlap within eps_), in connected groups: where
      // separate faces share a plane, B at points of the plane shows their collinear
      // images along one edge of B (Cycle::also) and the walks name those fans; where they
      // touch, the lines along the plane graze both at the contact and B has no area.
      std::vector<int> comp(plane.size());
      std::iota(comp.begin(), comp.end(), 0);
      auto root = [&](int i) { while (comp[i] != i) i = comp[i] = comp[comp[i]]; return i; };
      for (size_t p = 0; p < plane.size(); ++p) {
        Box3 bp = mesh_.faces[plane[p]].bounds;
        bp.lo = bp.lo - Vec3{eps_, eps_, eps_};
        bp.hi = bp.hi + Vec3{eps_, eps_, eps_};
        for (size_t q = p + 1; q < plane.size(); ++q)
          if (bp.overlaps(mesh_.faces[plane[q]].bounds)) comp[root(int(p))] = root(int(q));
      }
      std::map<int, std::vector<int>> groups;
      for (size_t p = 0; p < plane.size(); ++p) groups[root(int(p))].push_back(plane[p]);
      for (auto& [r, g] : groups)
        if (g.size() >= 2) out.push_back(std::move(g));
    }
  }
  return out;
}

void SweepEnumerator::Impl::shared_plane_fans(const std::vector<int>& faces, SurfaceEnumeration& found) const {
  const Face& F = mesh_.faces[faces[0]];
  Vec3 y0, y1;  // the chord of σ's hull in the plane: where its lines can land
  if (!light_chord(L_, F.normal, F.offset, eps_, y0, y1)) return;
  std::vector<int> verts, edges;
  for (int f : faces)
    for (const auto& loop : mesh_.faces[f].loops)
      for (size_t i = 0; i < loop.size(); ++i) {
        verts.push_back(loop[i]);
        const int next = loop[(i + 1) % loop.size()];
        for (int e : vertex_edges_[loop[i]])
          if (mesh_.edges[e].v0 == next || mesh_.edges[e].v1 == next) edges.push_back(e);
      }
  auto unique = [](std::vector<int>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  unique(verts);
  unique(edges);
  plane_fans(edges, verts, y0, y1, found);
}

std::vector<std::vector<int>> SweepEnumerator::Impl::parallel_edge_planes() const {
  // Edges that can be grazed (generating, between two faces), by direction class: the
  // unit direction with its largest component positive, rounded (as shared_face_planes
  // buckets planes).
  std::map<std::tuple<long long, long long, long long>, std::vector<int>> classes;
  for (int e = 0; e < int(mesh_.edges.size()); ++e) {
    if (!generating_edge(e) || edge_inward_[e].size() != 2) continue;
    Vec3 u = normalize(mesh_.vertices[mesh_.edges[e].v1] - mesh_.vertices[mesh_.edges[e].v0]);
    const double big = std::fabs(u.x) >= std::fabs(u.y) && std::fabs(u.x) >= std::fabs(u.z) ? u.x
                       : std::fabs(u.y) >= std::fabs(u.z)                                  ? u.y
                                                                                           : u.z;
    if (big < 0) u = -1.0 * u;
    classes[{std::llround(u.x * 1e6), std::llround(u.y * 1e6), std::llround(u.z * 1e6)}].push_back(e);
  }
  std::vector<std::vector<int>> out;
  const double close = 1e-7;  // radians: edges within eps_ of one plane (and ≥ 0.01 diagonal apart) differ less
  for (const auto& [key, edges] : classes) {
    if (edges.size() < 3) continue;
    const Vec3 u = normalize(mesh_.vertices[mesh_.edges[edges[0]].v1] - mesh_.vertices[mesh_.edges[edges[0]].v0]);
    const Vec3 w0 = normalize(std::fabs(u.x) < 0.9 ? cross(u, Vec3{1, 0, 0}) : cross(u, Vec3{0, 1, 0}));
    const Vec3 w1 = normalize(cross(u, w0));
    // Each edge's line as a point of the plane perpendicular to u; three edges in one
    // plane are three collinear points. About each point i, the others by angle (modulo π):
    // a run of equal angles is a line through i.
    std::vector<Vec2> pts;
    for (int e : edges) {
      const Vec3 p = mesh_.vertices[mesh_.edges[e].v0];
      pts.push_back({dot(p, w0), dot(p, w1)});
    }
    for (size_t i = 0; i < edges.size(); ++i) {
      std::vector<Angled> items;
      for (size_t j = 0; j < edges.size(); ++j) {
        const Vec2 d{pts[j].x - pts[i].x, pts[j].y - pts[i].y};
        if (!(std::hypot(d.x, d.y) > eps_)) continue;  // on i's line (i itself)
        items.push_back(half_turn(d.y, d.x, int(j), close));
      }
      for (std::vector<int> run : equal_angle_runs(std::move(items), close)) {
        while (run.size() >= 2) {
          // The plane of i and run[0]; the run's edges within eps_ of it at both ends.
          const Vec3 P = mesh_.vertices[mesh_.edges[edges[i]].v0];
          const Vec3 m = normalize(cross(u, mesh_.vertices[mesh_.edges[edges[run[0]]].v0] - P));
          std::vector<int> plane{int(i)}, rest;
          for (int k : run) {
            const Edge& E = mesh_.edges[edges[k]];
            const bool on = std::fabs(dot(m, mesh_.vertices[E.v0] - P)) <= eps_ &&
                            std::fabs(dot(m, mesh_.vertices[E.v1] - P)) <= eps_;
            (on ? plane : rest).push_back(k);
          }
          run = std::move(rest);
          // Each plane once: from its first edge.
          if (plane.size() < 3 || *std::min_element(plane.begin(), plane.end()) != int(i)) continue;
          // Grazed edges: both faces' inward directions on one side of the plane (or one
          // face in it); the side is the solid's. Both sides must be taken.
          std::vector<int> grazed;
          std::vector<Vec2> lines;  // the distinct lines among them (collinear edges are one)
          bool plus = false, minus = false;
          for (int k : plane) {
            const int e = edges[k];
            const auto& in = edge_inward_[e];
            const double s0 = dot(m, in[0]), s1 = dot(m, in[1]);
            const double tol = 1e-9 * std::max(length(in[0]), length(in[1]));
            const double a0 = std::fabs(s0) <= tol ? 0 : s0, a1 = std::fabs(s1) <= tol ? 0 : s1;
            if (a0 * a1 < 0 || (a0 == 0 && a1 == 0)) continue;  // through its solid, or a sheet
            grazed.push_back(e);
            (a0 + a1 > 0 ? plus : minus) = true;
            if (std::none_of(lines.begin(), lines.end(), [&](Vec2 q) {
                  return std::hypot(q.x - pts[k].x, q.y - pts[k].y) <= eps_;
                }))
              lines.push_back(pts[k]);
          }
          // Two lines (each holding one edge or a row of collinear ones) are the plain D1
          // plane, which the walks find; only three lines can cover both sides at once.
          if (lines.size() >= 3 && plus && minus) {
            std::sort(grazed.begin(), grazed.end());
            out.push_back(std::move(grazed));
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

void SweepEnumerator::Impl::parallel_edge_plane_fans(const std::vector<int>& edges, SurfaceEnumeration& found) const {
  const Edge& E0 = mesh_.edges[edges[0]];
  const Vec3 P = mesh_.vertices[E0.v0];
  const Vec3 u = mesh_.vertices[E0.v1] - P;
  Vec3 m{};
  for (size_t k = 1; k < edges.size() && !(length(m) > 0); ++k) m = cross(u, mesh_.vertices[mesh_.edges[edges[k]].v0] - P);
  m = normalize(m);
  Vec3 y0, y1;
  if (!light_chord(L_, m, dot(m, P), eps_, y0, y1)) return;
  // Each edge's side: where its solid lies (both inward directions, or the one not in the
  // plane). ⟨e, v⟩ for every edge and end in the plane (cheap: one fan each); D1 planes
  // only for pairs on opposite sides, by this lemma:
  //   Let ℓ be a line of the plane Π (unit normal m) from a receiver point w to a point s
  //   inside σ, crossing the lines of the plane's edges at distances d_k from w (σ's plane
  //   at D along ℓ), each edge's solid on side σ_k = ± of Π. Move w to w + δm. To first
  //   order, edge k's line is seen at s offset across Π's trace by −δ c_k, c_k = D/d_k − 1
  //   > 0 (c grows towards w), and its solid covers the side σ_k of that image (a central
  //   projection from w keeps sides). So the + edges cover θ > −δ·max c₊ for δ > 0
  //   (−δ·min c₊ for δ < 0) and the − edges θ < −δ·min c₋ (−δ·max c₋). If both sides have
  //   edges on ℓ, σ is seen next to the trace only in the sliver between them: for δ > 0
  //   iff every − edge is nearer w than every + edge, bounded by the nearest + edge and
  //   the farthest − edge; for δ < 0 iff every − edge is farther, bounded by the farthest
  //   + edge and the nearest − edge. Either way one edge of each side: two edges of one
  //   side never bound σ's visible part together there, so their D1 plane is no
  //   discontinuity along such lines (what changes across Π is the opposite pair's
  //   sliver). Where only one side has edges on ℓ, B has area on both sides of Π next to
  //   the trace, bounded by the nearest edge on one side and the farthest on the other:
  //   the ordinary D1 plane of that pair, whose images the walks see (the parallel-line
  //   planes in sweep_edge_walk.cpp), not a hidden one.
  // Naming the same-side pairs too took the 10 × 10 × 2 box stack's casts from 149,654 to
  // 788k (each D1 plane is fanned from every scene edge piercing it) and found nothing more.
  // SweepDegeneratePlanes.SameSidePairBoundsNothingNextToThePlane checks the lemma against
  // the brute force on open/same_side_parallel_edges.
  std::vector<int> side(edges.size());
  for (size_t k = 0; k < edges.size(); ++k) {
    const auto& in = edge_inward_[edges[k]];
    side[k] = dot(m, in[0]) + dot(m, in[1]) > 0 ? 1 : -1;
  }
  std::vector<int> verts;
  for (int e : edges) {
    verts.push_back(mesh_.edges[e].v0);
    verts.push_back(mesh_.edges[e].v1);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  for (int e : edges) {
    if (!generating_edge(e)) continue;
    for (int v : verts)
      if (v != mesh_.edges[e].v0 && v != mesh_.edges[e].v1 && fan_lands_on(e, v, y0, y1))
        found.scene_edge_vertex.push_back({e, v});
  }
  const Vec3 chord = y1 - y0;
  const double cc = dot(chord, chord);
  const double slack = 1e-9;
  for (size_t i = 0; i < edges.size(); ++i)
    for (size_t j = i + 1; j < edges.size(); ++j) {
      if (side[i] == side[j]) continue;
      const int e = edges[i], f = edges[j];
      // The D1 fan's lines cross both edges and reach σ on the chord. A line through
      // p ∈ e and q ∈ f lands beyond the nearer of the two, along the chord in the
      // direction from the farther to the nearer; for each direction its landings run from
      // the most extreme of the four lines through the edges' ends (a projective map in
      // each end, monotone away from where p and q are level) out to infinity.
      const Edge &E = mesh_.edges[e], &F = mesh_.edges[f];
      bool lands = false;
      for (int pv : {E.v0, E.v1})
        for (int qv : {F.v0, F.v1}) {
          const Vec3 p = mesh_.vertices[pv], q = mesh_.vertices[qv];
          const double hp = L_.height(p), hq = L_.height(q);
          if (!(std::fabs(hp - hq) > eps_)) continue;
          const Vec3 near = hp < hq ? p : q, far = hp < hq ? q : p;
          const double hn = std::min(hp, hq), hf = std::max(hp, hq);
          const double s = dot(far + (hf / (hf - hn)) * (near - far) - y0, chord) / cc;
          const double dir = dot(near - far, chord);
          // Landings from s on in direction dir: they meet [0, 1] unless s lies beyond it.
          if (dir > 0 ? s <= 1 + slack : dir < 0 ? s >= -slack : (s >= -slack && s <= 1 + slack)) lands = true;
        }
      // Level ends only (both edges at one height): lines nearly level land anywhere.
      bool level = true;
      for (int pv : {E.v0, E.v1})
        for (int qv : {F.v0, F.v1})
          level = level && !(std::fabs(L_.height(mesh_.vertices[pv]) - L_.height(mesh_.vertices[qv])) > eps_);
      if (lands || level) found.parallel_pairs.push_back({std::min(e, f), std::max(e, f)});
    }
}

}  // namespace penumbra
