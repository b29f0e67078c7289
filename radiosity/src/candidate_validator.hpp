// Whether a candidate structure is the one valid at a region's sample point, decided
// geometrically without Booleans (docs/maths.md, "The traversal's invariants"), and which
// of several valid candidates the true visibility picks. Private to radiosity/src.
#pragma once
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/winding.hpp"
#include "shaft_planes.hpp"
#include "validator_memo.hpp"

namespace penumbra::traversal {

// Validation of candidate structures at one point q, with per-generator lines, per-vertex
// verdicts and per-cycle verdicts memoized across the candidates (in `memo`, cleared).
class Validator {
 public:
  Validator(const Context& C, ValidatorMemo& memo, Vec3 q, Vec3 n, int receiver, std::vector<int> local_faces)
      : C_(C), M_(memo), q_(q), n_(n), receiver_(receiver), faces_(std::move(local_faces)) {
    M_.clear();
    // Every occluder whose box meets the box of the shaft from q to σ: the local faces
    // (those of the crossing's features) first, as they are the likeliest to fail a check.
    Box3 shaft;
    shaft.lo = shaft.hi = q_;
    for (const Vec3& h : C_.L.hull) {
      shaft.lo = {std::min(shaft.lo.x, h.x), std::min(shaft.lo.y, h.y), std::min(shaft.lo.z, h.z)};
      shaft.hi = {std::max(shaft.hi.x, h.x), std::max(shaft.hi.y, h.y), std::max(shaft.hi.z, h.z)};
    }
    std::vector<char> local(C_.mesh.faces.size(), 0);
    for (int f : faces_) local[f] = 1;
    shaft_ = ShaftPlanes(C_, q_);
    for (int f = 0; f < int(C_.mesh.faces.size()); ++f) {
      if (local[f] || f == receiver_ || !C_.face_occludes[f]) continue;
      const Box3& b = C_.mesh.faces[f].bounds;
      if (b.lo.x > shaft.hi.x || b.hi.x < shaft.lo.x || b.lo.y > shaft.hi.y || b.hi.y < shaft.lo.y ||
          b.lo.z > shaft.hi.z || b.hi.z < shaft.lo.z || shaft_.misses(b))
        continue;
      faces_.push_back(f);
    }
    // Their edges projected from q onto σ's plane (the part between σ's plane and q): no
    // piece of them may lie strictly inside the visible part.
    const double hq = C_.L.height(q_);
    double bx0 = INFINITY, by0 = INFINITY, bx1 = -INFINITY, by1 = -INFINITY;
    for (const Vec2& h : C_.L.hull_2d) {
      bx0 = std::min(bx0, h.x); by0 = std::min(by0, h.y); bx1 = std::max(bx1, h.x); by1 = std::max(by1, h.y);
    }
    std::vector<int> edges;
    for (int f : faces_)
      if (f != receiver_) edges.insert(edges.end(), C_.face_edges[f].begin(), C_.face_edges[f].end());
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    for (int e : edges) {
      if (C_.mesh.edges[e].flat) continue;
      Vec3 a = C_.mesh.vertices[C_.mesh.edges[e].v0], b = C_.mesh.vertices[C_.mesh.edges[e].v1];
      double ha = C_.L.height(a), hb = C_.L.height(b);
      const double top = hq * (1 - 1e-6);
      // Clip to 0 ≤ h ≤ top.
      auto clip = [&](double level, bool keep_above) {
        const bool ia = keep_above ? ha >= level : ha <= level, ib = keep_above ? hb >= level : hb <= level;
        if (ia && ib) return true;
        if (!ia && !ib) return false;
        const double t = (level - ha) / (hb - ha);
        const Vec3 x = a + t * (b - a);
        if (!ia) { a = x; ha = level; } else { b = x; hb = level; }
        return true;
      };
      if (!(hq > 0) || !clip(0, true) || !clip(top, false)) continue;
      auto project = [&](Vec3 v, double hv) { return C_.L.to_2d(q_ + (hq / (hq - hv)) * (v - q_)); };
      const Vec2 pa = project(a, ha), pb = project(b, hb);
      if (std::max(pa.x, pb.x) < bx0 || std::min(pa.x, pb.x) > bx1 || std::max(pa.y, pb.y) < by0 ||
          std::min(pa.y, pb.y) > by1)
        continue;
      segments_.push_back({pa, pb});
    }
  }

  bool cycle_ok(const Cycle& c) { return cycle(c) != nullptr; }
  /// Whether g has a line at q: a cycle through a generator without one is never valid.
  bool line_ok(Generator g) { return line(g).ok; }

  /// Among valid candidates, the only one consistent with the true visibility (a ray cast
  /// against every face) at points inside the cycles where they differ; -1 if none is.
  int arbitrate(const std::vector<Structure>& cands) {
    std::vector<char> alive(cands.size(), 1);
    std::set<Cycle> all;
    for (const Structure& s : cands) all.insert(s.begin(), s.end());
    for (const Cycle& c : all) {
      bool everywhere = true;
      for (const Structure& s : cands) everywhere &= std::binary_search(s.begin(), s.end(), c);
      if (everywhere) continue;
      const Ring2* r = cycle(c);
      if (!r) continue;
      for (const Vec2& p : interior_points(*r)) {
        std::vector<int> says(cands.size(), 0);
        bool differ = false;
        for (size_t i = 0; i < cands.size(); ++i) {
          says[i] = inside(cands[i], p);
          if (says[i] == 0) { differ = false; break; }
          differ |= says[i] != says[0];
        }
        if (!differ) continue;
        const int truth = visibility(p);
        if (truth == 0) continue;
        for (size_t i = 0; i < cands.size(); ++i)
          if (says[i] != truth) alive[i] = 0;
      }
    }
    int winner = -1, count = 0;
    for (size_t i = 0; i < cands.size(); ++i)
      if (alive[i]) { winner = int(i); ++count; }
    return count == 1 ? winner : -1;
  }

  /// How far a structure is from valid: failed checks of its vertices and edges (+1 if
  /// its cycles pass and the structure as a whole does not). 0 exactly when valid.
  int defects(View s) {
    int d = 0;
    for (const Cycle* c : s) d += cycle_defects(*c);
    if (d == 0 && !valid(s)) d = 1;
    return d;
  }

  bool valid(View s) {
    if (s.empty()) return empty_valid();
    double area = 0;
    std::vector<const Ring2*>& rings = valid_rings_;
    rings.clear();
    for (const Cycle* c : s) {
      const Ring2* r = cycle(*c);
      if (!r) return false;
      area += r->area;
      rings.push_back(r);
    }
    const double tol = 1e-9 * C_.L.area;
    if (!(area > 0) || area > C_.L.area + tol) return false;
    // Holes inside some outer ring; the probes inside exactly where σ is visible (whether
    // inside first: the distances only matter where it disagrees). These before the
    // occluders' edges, which cost the most: the verdict does not depend on the order.
    for (const Ring2* h : rings)
      if (h->area < 0 && winding(rings, h->pts[0], h) <= 0) return false;
    probe_visibility();
    for (size_t i = 0; i < C_.probes.size(); ++i) {
      if (probe_state_[i] == 0) continue;
      const Vec2 p = C_.probes[i];
      const bool inside = winding(rings, p, nullptr) > 0;
      if (inside == (probe_state_[i] > 0)) continue;
      bool near = false;  // too near the boundary to tell
      for (const Ring2* r : rings) near |= distance_to(*r, p) < 1e-9 * C_.scale;
      if (!near) return false;
    }
    // No nearby occluder's projected edge runs through the inside: between the points where
    // the rings cross it, none inside unless within the margin of a ring. What each ring
    // contributes is computed once per ring (candidates share most of their rings); an edge
    // that no ring crosses is decided by the rings' winding at its midpoint.
    const double margin = 1e-9 * C_.scale;
    for (const Ring2* r : rings) segment_hits(*r);
    std::vector<double>& ts = ts_;
    for (size_t k = 0; k < segments_.size(); ++k) {
      size_t crossings = 0;
      int w = 0;
      for (const Ring2* r : rings) {
        const SegmentHits& h = M_.segments[r->segments + k];
        crossings += h.count;
        w += h.winding;
      }
      if (crossings == 0) {
        if (w <= 0) continue;
        bool near = false;
        for (const Ring2* r : rings) near |= near_midpoint(*r, k, margin);
        if (!near) return false;
        continue;
      }
      const auto& [p0, p1] = segments_[k];
      ts.assign({0.0, 1.0});
      for (const Ring2* r : rings) {
        const SegmentHits& h = M_.segments[r->segments + k];
        ts.insert(ts.end(), M_.hits.begin() + h.begin, M_.hits.begin() + h.begin + h.count);
      }
      std::sort(ts.begin(), ts.end());
      for (size_t j = 0; j + 1 < ts.size(); ++j) {
        const double t = 0.5 * (ts[j] + ts[j + 1]);
        const Vec2 m{p0.x + t * (p1.x - p0.x), p0.y + t * (p1.y - p0.y)};
        if (winding(rings, m, nullptr) <= 0) continue;
        bool near = false;
        for (const Ring2* r : rings) near |= distance_to(*r, m) <= margin;
        if (!near) return false;
      }
    }
    return true;
  }

 private:
  const Context& C_;
  ValidatorMemo& M_;
  Vec3 q_, n_;
  int receiver_;
  std::vector<int> faces_;  // the local faces, then every other occluder the shaft may meet
  ShaftPlanes shaft_;
  std::vector<int> probe_state_;                    // +1 visible, -1 hidden, 0 unknown
  std::vector<std::pair<Vec2, Vec2>> segments_;
  std::vector<const Ring2*> valid_rings_;           // valid()'s buffers
  std::vector<double> ts_;
  std::vector<const Line*> build_lines_, defect_lines_;

  const Line& line(Generator g) {
    const uint64_t k = key_of(g);
    if (const uint32_t* i = M_.lines.find(k)) return M_.line_store[*i];
    M_.lines.insert(k, uint32_t(M_.line_store.size()));
    return M_.line_store.emplace_back(line_of(C_, g, q_, n_));
  }

  // Points strictly inside a ring (either orientation): its vertex average if inside, and
  // the centroids of its corners (three consecutive vertices) that are.
  static std::vector<Vec2> interior_points(const Ring2& r) {
    std::vector<Vec2> out;
    const size_t m = r.pts.size();
    std::vector<const Ring2*> one{&r};
    auto inside_ring = [&](Vec2 p) { return winding(one, p, nullptr) != 0 && distance_to(r, p) > 1e-9 * scale_of(r); };
    Vec2 c{0, 0};
    for (const Vec2& p : r.pts) { c.x += p.x / double(m); c.y += p.y / double(m); }
    if (inside_ring(c)) out.push_back(c);
    for (size_t i = 0; i < m && out.size() < 3; ++i) {
      const Vec2 a = r.pts[i], b = r.pts[(i + 1) % m], d = r.pts[(i + 2) % m];
      const Vec2 g{(a.x + b.x + d.x) / 3, (a.y + b.y + d.y) / 3};
      if (inside_ring(g)) out.push_back(g);
    }
    return out;
  }
  static double scale_of(const Ring2& r) {
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (const Vec2& p : r.pts) { x0 = std::min(x0, p.x); y0 = std::min(y0, p.y); x1 = std::max(x1, p.x); y1 = std::max(y1, p.y); }
    return std::max(x1 - x0, y1 - y0);
  }
  // +1 inside the candidate's visible part, -1 outside, 0 too near its boundary to tell.
  int inside(const Structure& s, Vec2 p) {
    std::vector<const Ring2*> rings;
    for (const Cycle& c : s) {
      const Ring2* r = cycle(c);
      if (!r) return 0;
      if (distance_to(*r, p) <= 1e-12 * C_.scale) return 0;
      rings.push_back(r);
    }
    return winding(rings, p, nullptr) > 0 ? 1 : -1;
  }

  static double distance_to(const Ring2& r, Vec2 p) {
    double best = INFINITY;
    for (size_t i = 0; i < r.pts.size(); ++i) {
      const Vec2 a = r.pts[i], b = r.pts[(i + 1) % r.pts.size()];
      const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
      const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
      const double ex = p.x - a.x - t * dx, ey = p.y - a.y - t * dy;
      best = std::min(best, ex * ex + ey * ey);
    }
    return std::sqrt(best);
  }

  // Ring r against every projected occluder edge (once per ring): where it crosses each
  // and its winding number at each midpoint.
  void segment_hits(const Ring2& r) {
    if (r.segments != size_t(-1)) return;
    const_cast<Ring2&>(r).segments = M_.segments.size();
    const std::vector<const Ring2*> one{&r};
    for (const auto& [p0, p1] : segments_) {
      SegmentHits h;
      h.begin = uint32_t(M_.hits.size());
      for (size_t i = 0; i < r.pts.size(); ++i) {
        const Vec2 a = r.pts[i], b = r.pts[(i + 1) % r.pts.size()];
        const double dx = p1.x - p0.x, dy = p1.y - p0.y, ex = b.x - a.x, ey = b.y - a.y;
        const double den = dx * ey - dy * ex;
        if (den == 0) continue;
        const double t = ((a.x - p0.x) * ey - (a.y - p0.y) * ex) / den;
        const double u = ((a.x - p0.x) * dy - (a.y - p0.y) * dx) / den;
        if (t > 0 && t < 1 && u >= 0 && u <= 1) M_.hits.push_back(t);
      }
      h.count = uint32_t(M_.hits.size() - h.begin);
      h.winding = winding(one, midpoint(p0, p1), nullptr);
      M_.segments.push_back(h);
    }
  }
  // The midpoint as valid() computes it between the parameters 0 and 1.
  static Vec2 midpoint(Vec2 p0, Vec2 p1) {
    const double t = 0.5 * (0.0 + 1.0);
    return {p0.x + t * (p1.x - p0.x), p0.y + t * (p1.y - p0.y)};
  }
  bool near_midpoint(const Ring2& r, size_t k, double margin) {
    SegmentHits& h = M_.segments[r.segments + k];
    if (h.near < 0) h.near = distance_to(r, midpoint(segments_[k].first, segments_[k].second)) <= margin;
    return h.near != 0;
  }

  static int winding(const std::vector<const Ring2*>& rings, Vec2 q, const Ring2* skip) {
    int w = 0;
    for (const Ring2* r : rings) {
      if (r != skip) w += winding_number(r->pts, q);
    }
    return w;
  }

  // +1 / -1 / 0 for a point of σ's plane seen from q, by every face: for a point of σ's
  // hull those of the shaft (faces_; the others miss every segment from q to the hull),
  // else all of them.
  int visibility(Vec2 p2) const {
    const Vec3 p = C_.L.to_3d(p2);
    const double h = dot(n_, p - q_);
    if (std::fabs(h) < 1e-9 * C_.scale) return 0;
    if (h < 0) return -1;
    int state = 1;
    auto test = [&](int f) {
      if (f == receiver_ || !C_.face_occludes[f]) return true;
      const int b = C_.block_state(f, q_, p);
      if (b > 0) return false;
      if (b == 0) state = 0;
      return true;
    };
    if (shaft_.holds(p2)) {
      for (int f : faces_)
        if (!test(f)) return -1;
    } else {
      for (int f = 0; f < int(C_.mesh.faces.size()); ++f)
        if (!test(f)) return -1;
    }
    return state;
  }

  void probe_visibility() {
    if (!probe_state_.empty() || C_.probes.empty()) return;
    for (const Vec2& p : C_.probes) probe_state_.push_back(visibility(p));
  }

  bool empty_valid() {
    probe_visibility();
    bool any = false;
    for (int s : probe_state_) {
      if (s > 0) return false;
      any |= s < 0;
    }
    return any;
  }

  // The checks of one vertex: the meet of g0 (incoming edge) and g1 (outgoing) at x.
  bool vertex(Generator g0, Generator g1, Vec2 x) {
    const uint64_t key = (uint64_t(pack(g0)) << 32) | pack(g1);
    if (const uint32_t* v = M_.vertices.find(key)) return *v != 0;
    const bool v = vertex_checks(g0, g1, x);
    M_.vertices.insert(key, v);
    return v;
  }

  bool on_feature(Generator g, Vec2 x, Vec3 x3) const {
    const double tol = 1e-9;
    if (g.kind == Kind::light_edge) {
      const Vec2 a = C_.light_edges[g.id][0], b = C_.light_edges[g.id][1];
      const double dx = b.x - a.x, dy = b.y - a.y;
      const double s = ((x.x - a.x) * dx + (x.y - a.y) * dy) / (dx * dx + dy * dy);
      return s >= -tol && s <= 1 + tol;
    }
    if (g.kind == Kind::scene_edge) {
      const Vec3 a = C_.mesh.vertices[C_.mesh.edges[g.id].v0], b = C_.mesh.vertices[C_.mesh.edges[g.id].v1];
      const Vec3 d = x3 - q_, w = b - a, cw = cross(d, w);
      const double den = dot(cw, cw);
      if (!(den > 0)) return false;
      const double s = -dot(cross(d, a - q_), cw) / den;
      const Vec3 p = a + s * w;
      const double t = dot(p - q_, d) / dot(d, d);
      return s >= -tol && s <= 1 + tol && t > 0 && t <= 1 + tol;
    }
    return true;
  }

  // Whether the ring edge x0 → x1 labelled g has another canonical label: a collinear
  // partner of g with a lower id holding it too (both ends on its segment). The oracle
  // labels such an edge by the lower id (backprojection.cpp, canonical_label); g's own
  // segment holds the edge once both vertices pass on_feature(g).
  bool lower_partner_holds(Generator g, Vec2 x0, Vec2 x1) const {
    if (g.kind != Kind::scene_edge) return false;
    for (int h : C_.collinear_partners[g.id]) {
      if (h >= g.id) break;
      const Generator p{Kind::scene_edge, h};
      if (on_feature(p, x0, C_.L.to_3d(x0)) && on_feature(p, x1, C_.L.to_3d(x1))) return true;
    }
    return false;
  }

  bool vertex_checks(Generator g0, Generator g1, Vec2 x) {
    const Vec3 x3 = C_.L.to_3d(x);
    if (!on_feature(g0, x, x3) || !on_feature(g1, x, x3)) return false;
    const bool on_light = g0.kind == Kind::light_edge || g1.kind == Kind::light_edge;
    if (!on_light && !C_.L.contains(x)) return false;
    const bool on_horizon = g0.kind == Kind::horizon || g1.kind == Kind::horizon;
    if (!on_horizon && dot(n_, x3 - q_) < -1e-12 * C_.scale) return false;
    // Not hidden behind a nearby face other than those of its own generators.
    auto own = [&](int f) {
      for (Generator g : {g0, g1}) {
        if (g.kind == Kind::face_in_light_plane && g.id == f) return true;
        if (g.kind == Kind::scene_edge)
          for (int h : C_.mesh.edges[g.id].faces)
            if (h == f) return true;
      }
      return false;
    };
    for (int f : faces_)
      if (f != receiver_ && !own(f) && C_.blocks(f, q_, x3)) return false;
    return true;
  }

  // The mesh vertex that scene edges g0 and g1 share, or -1.
  int shared_vertex(Generator g0, Generator g1) const {
    if (g0.kind != Kind::scene_edge || g1.kind != Kind::scene_edge || g0.id == g1.id) return -1;
    const Edge &a = C_.mesh.edges[g0.id], &b = C_.mesh.edges[g1.id];
    if (a.v0 == b.v0 || a.v0 == b.v1) return a.v0;
    if (a.v1 == b.v0 || a.v1 == b.v1) return a.v1;
    return -1;
  }
  // Where the lines of consecutive generators g0, g1 meet in σ's plane. Two scene edges
  // with a common vertex meet at its projection from q, also when their lines coincide
  // (the two pieces of an edge split at a vertex of another solid lying on it): the
  // lines' meet is then 0/0, or a rounding away from the projection when they are
  // nearly one line. False when there is no meet.
  bool meet(Generator g0, Generator g1, const Line& l0, const Line& l1, Vec2& out) const {
    if (const int v = shared_vertex(g0, g1); v >= 0) {
      const double hq = C_.L.height(q_), hv = C_.L.height(C_.mesh.vertices[v]);
      if (!(hq - hv != 0)) return false;
      out = C_.L.to_2d(q_ + (hq / (hq - hv)) * (C_.mesh.vertices[v] - q_));
      return true;
    }
    const double w = l0.a * l1.b - l0.b * l1.a;
    if (std::fabs(w) < 1e-12) return false;
    out = {(l0.b * l1.c - l0.c * l1.b) / w, (l0.c * l1.a - l0.a * l1.c) / w};
    return true;
  }
  // Whether some edge of c is a point: three consecutive scene edges through one mesh
  // vertex, whose middle one starts and ends at that vertex's projection. The oracle never
  // lists such an edge; a candidate with one has the geometry of the cycle without it, so
  // the geometric checks cannot reject it (it passed where the oracle has the two outer
  // edges meeting at a vertex where two solids' edges cross).
  bool zero_length_edge(const Cycle& c) const {
    const size_t m = c.size();
    for (size_t i = 0; i < m; ++i) {
      const int v = shared_vertex(c[(i + m - 1) % m], c[i]);
      if (v >= 0 && v == shared_vertex(c[i], c[(i + 1) % m])) return true;
    }
    return false;
  }

  const Ring2* cycle(const Cycle& c) { return cycle(c, hash_of(c)); }
  const Ring2* cycle(const Cycle& c, uint64_t h) {
    int r;
    if (const int* v = M_.cycles.find(c, h)) r = *v;
    else M_.cycles.insert(c, h, r = build(c));
    return r < 0 ? nullptr : &M_.rings[size_t(r)];
  }

  int cycle_defects(const Cycle& c) {
    const uint64_t h = hash_of(c);
    if (const int* v = M_.defects.find(c, h)) return *v;
    int d = 0;
    const size_t m = c.size();
    if (cycle(c, h)) {
      d = 0;
    } else if (m < 3) {
      d = 3;
    } else {
      std::vector<const Line*>& ls = defect_lines_;
      ls.clear();
      for (const Generator& g : c) {
        const Line& l = line(g);
        if (!l.ok) ++d;
        ls.push_back(&l);
      }
      if (d > 0) {
        d += int(m);
      } else {
        std::vector<Vec2> pts(m);
        std::vector<char> ok(m, 1);
        if (zero_length_edge(c)) ++d;
        for (size_t i = 0; i < m; ++i)
          if (!meet(c[(i + m - 1) % m], c[i], *ls[(i + m - 1) % m], *ls[i], pts[i])) { ok[i] = 0; ++d; }
        for (size_t i = 0; i < m; ++i) {
          if (!ok[i] || !ok[(i + 1) % m]) continue;
          const Vec2 a = pts[i], b = pts[(i + 1) % m];
          const double along = (b.x - a.x) * ls[i]->b - (b.y - a.y) * ls[i]->a;
          if (ls[i]->oriented ? !(along > 0) : !(std::fabs(along) > 0)) ++d;
        }
        for (size_t i = 0; i < m; ++i)
          if (ok[i] && !vertex(c[(i + m - 1) % m], c[i], pts[i])) ++d;
        for (size_t i = 0; i < m; ++i)
          if (ok[i] && ok[(i + 1) % m] && lower_partner_holds(c[i], pts[i], pts[(i + 1) % m])) ++d;
        for (size_t i = 0; i < m; ++i)
          for (size_t j = i + 2; j < m; ++j) {
            if (i == 0 && j == m - 1) continue;
            if (ok[i] && ok[(i + 1) % m] && ok[j] && ok[(j + 1) % m] &&
                segments_cross(pts[i], pts[(i + 1) % m], pts[j], pts[(j + 1) % m]))
              ++d;
          }
        d = std::max(d, 1);
      }
    }
    M_.defects.insert(c, h, d);
    return d;
  }

  // The ring of c in the memo's next free slot and its index, or -1 if c is not valid.
  int build(const Cycle& c) {
    const int fail = -1;
    const size_t m = c.size();
    if (m < 3) return fail;
    std::vector<const Line*>& ls = build_lines_;
    ls.clear();
    for (const Generator& g : c) {
      const Line& l = line(g);
      if (!l.ok) return fail;
      ls.push_back(&l);
    }
    if (M_.used_rings == M_.rings.size()) M_.rings.emplace_back();
    Ring2* r = &M_.rings[M_.used_rings];
    r->segments = size_t(-1);
    r->pts.resize(m);
    if (zero_length_edge(c)) return fail;
    for (size_t i = 0; i < m; ++i) {  // vertex i starts edge i: the meet of edges i−1 and i
      if (!meet(c[(i + m - 1) % m], c[i], *ls[(i + m - 1) % m], *ls[i], r->pts[i])) return fail;
      if (!std::isfinite(r->pts[i].x) || !std::isfinite(r->pts[i].y)) return fail;
    }
    // Every edge runs along its line with the visible side on its left, with positive length.
    for (size_t i = 0; i < m; ++i) {
      const Vec2 a = r->pts[i], b = r->pts[(i + 1) % m];
      const double along = (b.x - a.x) * ls[i]->b - (b.y - a.y) * ls[i]->a;
      if (ls[i]->oriented ? !(along > 0) : !(std::fabs(along) > 0)) return fail;
    }
    for (size_t i = 0; i < m; ++i)
      for (size_t j = i + 2; j < m; ++j) {
        if (i == 0 && j == m - 1) continue;
        if (segments_cross(r->pts[i], r->pts[(i + 1) % m], r->pts[j], r->pts[(j + 1) % m])) return fail;
      }
    for (size_t i = 0; i < m; ++i)
      if (!vertex(c[(i + m - 1) % m], c[i], r->pts[i])) return fail;
    for (size_t i = 0; i < m; ++i)
      if (lower_partner_holds(c[i], r->pts[i], r->pts[(i + 1) % m])) return fail;
    double a2 = 0;
    for (size_t i = 0; i < m; ++i) {
      const Vec2 a = r->pts[i], b = r->pts[(i + 1) % m];
      a2 += a.x * b.y - a.y * b.x;
    }
    r->area = 0.5 * a2;
    return int(M_.used_rings++);
  }
};

}  // namespace penumbra::traversal
