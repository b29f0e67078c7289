// The EV fan engine: a fan's lines are tested (blocked between σ and the generator, or
// landing on a face lit from the front) and its elementary angular intervals walked.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "ev_fan.hpp"

namespace penumbra::ev_fan {

// Scene edge clipped to the front of σ; false if nothing of it is strictly in front.
bool Caster::front_edge(int e, Vec3& a, Vec3& b) const {
  a = mesh_.vertices[mesh_.edges[e].v0];
  b = mesh_.vertices[mesh_.edges[e].v1];
  const double ha = L_.height(a), hb = L_.height(b);
  if (ha <= eps_ && hb <= eps_) return false;
  if (ha < 0) a = a + (ha / (ha - hb)) * (b - a);
  if (hb < 0) b = b + (hb / (hb - ha)) * (a - b);
  return true;
}

// Can a line of plane Π (normal m) cross edge e without entering its solid? The answer is
// the same for every such line (n_i·d depends only on d's component across e). A face lying
// in Π (n_i·w zero but for rounding, |n_i·w| ≤ 1e-9 |w|: Π is that face's plane, e.g. the
// D1 plane of two opposite edges of one face) counts as 0: the lines graze it; its rounding
// sign would otherwise drop the surface at one of the two edges at random.
bool Caster::edge_tangent_in_plane(int e, Vec3 m, Vec3 edge_dir) const {
  const Edge& E = mesh_.edges[e];
  if (E.faces.size() != 2) return true;  // a sheet's border, or non-manifold: keep
  if (!edge_convex_[e]) return false;     // a line through a reflex edge enters one side
  const Vec3 w = cross(m, edge_dir);
  const double in_plane = 1e-9 * length(w);
  auto side = [&](int f) {
    const double s = dot(mesh_.faces[f].normal, w);
    return std::fabs(s) <= in_plane ? 0.0 : s;
  };
  return side(E.faces[0]) * side(E.faces[1]) <= 0;
}

// Π (unit normal, through point) must reach σ: σ's hull on both sides of (or touching) Π.
bool Caster::plane_reaches_sigma(Vec3 unit_normal, Vec3 point) const {
  bool pos = false, neg = false;
  for (const Vec3& s : L_.hull) {
    const double d = dot(unit_normal, s - point);
    pos |= d >= -eps_;
    neg |= d <= eps_;
  }
  return pos && neg;
}

bool Caster::parallel(Vec3 a, Vec3 b) const { return length(cross(a, b)) <= 1e-9 * length(a) * length(b); }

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
std::vector<std::vector<Vec3>> Caster::solid_cones(int v) const {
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
bool Caster::enters_solid_at(int v, Vec3 d) const {
  for (const auto& cone : vertex_cones_[v])
    for (double sense : {1.0, -1.0}) {
      bool inside = true;
      for (const Vec3& n : cone) inside &= sense * dot(n, d) < -1e-12;
      if (inside) return true;
    }
  return false;
}

// The pieces of σ (all loops, holes removed) on the line where Π meets σ's plane.
std::vector<std::pair<Vec2, Vec2>> Caster::sigma_chords(const Frame& frame) const {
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

Caster::Evaluation Caster::evaluate(const Fan& fan, const std::vector<Trace>& traces, double phi) const {
  Evaluation ev;
  const Vec2 d{std::cos(phi), std::sin(phi)};
  const Vec3 d3 = direction(fan.frame, phi);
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
        const Vec2 e = b - a;
        const double s0 = cross(e, -a), sd = cross(e, d);  // inside: ≥ 0
        if (sd == 0) { if (s0 < 0) return ev; continue; }
        const double t = -s0 / sd;
        if (sd > 0) t_in = std::max(t_in, t); else t_out = std::min(t_out, t);
      }
      if (!(t_out > t_in + eps_) || !(t_in > eps_)) return ev;
      t_src = 0;
      t_gen = t_out;
      break;
    }
    case Mode::scene_point_face: {
      const double nd = dot(L_.normal, d3);
      if (!(nd > 0)) return ev;
      double t_in = -INFINITY, t_out = INFINITY;
      const size_t m = fan.polygon.size();
      for (size_t k = 0; k < m; ++k) {
        const Vec2 a = fan.polygon[k], b = fan.polygon[(k + 1) % m];
        const Vec2 e = b - a;
        const double s0 = cross(e, -a), sd = cross(e, d);
        if (sd == 0) { if (s0 < 0) return ev; continue; }
        const double t = -s0 / sd;
        if (sd > 0) t_in = std::max(t_in, t); else t_out = std::min(t_out, t);
      }
      if (!(t_out > t_in + eps_)) return ev;
      if (!(t_in > eps_ || t_out < -eps_)) return ev;  // the pivot on the face's span
      t_src = -L_.height(fan.frame.origin) / nd;
      if (!(t_src < std::min(t_in, 0.0) - eps_)) return ev;
      if (!L_.contains(L_.to_2d(fan.frame.origin + t_src * d3))) return ev;
      const Edge& E3 = mesh_.edges[fan.edge];  // tangent where the line crosses e3
      if (E3.faces.size() == 2 &&
          dot(mesh_.faces[E3.faces[0]].normal, d3) * dot(mesh_.faces[E3.faces[1]].normal, d3) > 0)
        return ev;
      t_gen = std::max(t_out, 0.0);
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
    // Likewise at the pivot vertex between σ and the edge (σ, v, e): a piece of another
    // solid whose boundary passes through v (a box's corner on another box's edge, their
    // faces coplanar) is touched there, not crossed; the line goes on to e. Taken as a
    // block, the EV curves of that corner were never cast and the regions beside them
    // mixed two structures (crowd 80 seed 6: corner V133 on edge E186).
    if (fan.vertex >= 0 && fan.mode == Mode::vertex_then_edge && std::fabs(t) <= 1e3 * eps_ &&
        std::min(std::hypot(traces[i].a.x, traces[i].a.y), std::hypot(traces[i].b.x, traces[i].b.y)) <= 1e3 * eps_)
      continue;
    if (t > t_src + eps_ && t < t_gen - eps_) return ev;  // blocked between σ and the generator
    // A piece whose boundary passes through the generator point (another solid's edge
    // through the vertex: a box's corner lying on another box's edge) is only touched
    // there. The line grazes it and goes on, or enters its solid and is then stopped by
    // that solid's far side, seen from behind. Taken as the hit, it ended the line on the
    // touched face, and the floor beyond got no curve.
    if (std::fabs(t - t_gen) <= 1e3 * eps_) {
      const Vec2 x{t_gen * d.x, t_gen * d.y};
      if (std::min(std::hypot(traces[i].a.x - x.x, traces[i].a.y - x.y),
                   std::hypot(traces[i].b.x - x.x, traces[i].b.y - x.y)) <= 1e3 * eps_)
        continue;
    }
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

void Caster::cast(const Fan& fan, std::vector<Curve>& out, CastStats& st) {
  if (!(fan.phi1 > fan.phi0)) return;
  // Traces of the pieces in Π.
  std::vector<Trace> traces;
  // Only the pieces whose boxes Π meets, in index order (piece_tree.hpp): every other piece
  // lies on one side of Π and is skipped below. The buffers are the thread's, reused.
  thread_local std::vector<int> near;
  thread_local std::vector<double> ds;
  tree_.crossing_plane(fan.frame.n, fan.frame.origin, near);
  for (const int i : near) {
    const FacePiece& piece = pieces_[i];
    double lo = INFINITY, hi = -INFINITY;
    ds.resize(piece.points.size());
    for (size_t k = 0; k < piece.points.size(); ++k) {
      ds[k] = dot(fan.frame.n, piece.points[k] - fan.frame.origin);
      lo = std::min(lo, ds[k]);
      hi = std::max(hi, ds[k]);
    }
    // Only a piece that crosses Π can block or receive a line of Π: one that lies in Π
    // or merely touches it along an edge or at a vertex is grazed, not crossed (a shadow
    // line sliding along a face and leaving it at its edge goes on past it).
    if (lo >= -eps_ || hi <= eps_) continue;
    thread_local std::vector<Vec3> xs;
    xs.clear();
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
      const Vec2 p = segs[i].first, r = segs[i].second - p;
      const Vec2 q = segs[j].first, s = segs[j].second - q;
      const double den = cross(r, s);
      if (den == 0) continue;
      const double t = cross(q - p, s) / den, u = cross(q - p, r) / den;
      if (t > 0 && t < 1 && u > 0 && u < 1) add_point({p.x + t * r.x, p.y + t * r.y});
    }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  // Walk the elementary intervals, merging runs that hit the same trace.
  bool produced = false;
  int run_trace = -1;
  bool run_contact = false;
  double run_start = 0, run_end = 0;
  // Where the generator is the pivot vertex itself, a contact run's lines land on the
  // receiver at that vertex: the curve is a point. Its end points, taken where the run's
  // boundary lines cross the trace, are then 0/0 whenever the trace runs through the pivot
  // (the receiver holds the vertex): a box corner on another box's side, in the plane of a
  // light edge, got a stretch of D0 curve in whatever direction the roundings of a scaled
  // scene pointed (boxes_on_floor ×1e-3: 4.6e-2 of the box's side). Nothing is cast there.
  const bool generator_is_pivot = fan.source_at_pivot || fan.mode == Mode::light_edge_vertex ||
                                  fan.mode == Mode::edge_then_vertex || fan.mode == Mode::vertex_only;
  auto flush = [&]() {
    if (run_trace < 0) return;
    if (run_contact && generator_is_pivot) { run_trace = -1; return; }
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

}  // namespace penumbra::ev_fan
