// An edge walked away from σ (sweep.hpp): the event roots where B(x) can change along the
// edge (quadratic or linear in the edge parameter), and the walk from segment to segment.
#include <algorithm>
#include <cmath>

#include "sweep_enumerator.hpp"

namespace penumbra {

using sweep::det3;
using sweep::quadratic_roots;

void sweep::quadratic_roots(double c0, double c1, double c2, double lo, double hi, std::vector<double>& out) {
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

bool SweepEnumerator::Impl::plausible(Vec3 x, Vec3 d, const Line3& l) const {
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

bool SweepEnumerator::Impl::lands_on_sigma(Vec3 x, Vec3 d) const {
  const double nd = dot(L_.normal, d);
  if (nd == 0) return false;
  const Vec3 y = x - (L_.height(x) / nd) * d;
  const Vec2 q = L_.to_2d(y);
  return q.x >= sigma_lo_.x && q.x <= sigma_hi_.x && q.y >= sigma_lo_.y && q.y <= sigma_hi_.y;
}

SweepEnumerator::Impl::Shaft SweepEnumerator::Impl::shaft_of(Vec3 P, Vec3 Q, const std::vector<int>& cand) const {
  Shaft sh;
  sh.lines.reserve(cand.size() + light_edges_.size());
  for (int e : cand) {
    sh.lines.push_back(line_of({Generator::Kind::scene_edge, e}));
    sh.line_edges.push_back(e);
  }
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
  sh.point_vertices = vs;
  sh.points.insert(sh.points.end(), light_vertices_.begin(), light_vertices_.end());
  return sh;
}

bool SweepEnumerator::Impl::silhouette(int e, Vec3 x) const {
  const auto& inward = edge_inward_[e];
  if (inward.size() != 2) return true;  // a boundary or non-manifold edge: always a candidate
  const Edge& E = mesh_.edges[e];
  const Vec3 a = mesh_.vertices[E.v0], b = mesh_.vertices[E.v1];
  const Vec3 m = cross(a - x, b - x);
  const double s0 = dot(m, inward[0]), s1 = dot(m, inward[1]);
  const double tol = 1e-9 * length(m) * std::max(length(inward[0]), length(inward[1]));
  return std::fabs(s0) <= tol || std::fabs(s1) <= tol || (s0 > 0) == (s1 > 0);
}

bool SweepEnumerator::Impl::on_silhouette(int v, Vec3 x) const {
  for (int e : vertex_edges_[v])
    if (silhouette(e, x)) return true;
  return false;
}

std::vector<double> SweepEnumerator::Impl::events(Vec3 P, Vec3 Q, const std::vector<Cycle>& cycles, const Shaft& shaft,
                                                  double lo, double hi, SweepStats& st) const {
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
      for (size_t k = 0; k < points.size(); ++k) {
        const Vec3& w = points[k];
        ++st.roots;
        const Vec3 mw = cross(A.p - w, A.d);
        const double t = linear(mw, w);
        if (!(t > lo && t <= hi)) continue;
        const Vec3 x = x_at(t);
        if (!(L_.height(w) < L_.height(x))) continue;
        const Vec3 d = w - x;
        if (!plausible(x, d, A) || !lands_on_sigma(x, d)) continue;
        if (k < shaft.point_vertices.size() && !on_silhouette(shaft.point_vertices[k], x)) {
          ++st.culled_events;
          continue;
        }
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
          if (k < shaft.line_edges.size() && !silhouette(shaft.line_edges[k], x)) {
            ++st.culled_events;
            continue;
          }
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

std::vector<double> SweepEnumerator::Impl::parallel_planes(int e, Vec3 P, Vec3 Q, const Shaft& shaft, double lo,
                                                          double hi, SurfaceEnumeration& found, SweepStats& st) const {
  std::vector<double> out;
  const Vec3 D = Q - P;
  const std::vector<Line3>& lines = shaft.lines;
  const size_t scene = shaft.line_edges.size();  // lines[k] for k >= scene are σ's edges
  std::vector<double> len(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) len[i] = length(lines[i].d);
  for (size_t i = 0; i < lines.size(); ++i)
    for (size_t j = i + 1; j < lines.size(); ++j) {
      if (i >= scene) break;  // two σ edges: σ's own plane
      const Line3 &A = lines[i], &B = lines[j];
      if (length(cross(A.d, B.d)) > 1e-9 * len[i] * len[j]) continue;
      ++st.roots;
      const Vec3 m = cross(A.d, B.p - A.p);  // the plane of both
      if (!(length(m) > 1e-9 * len[i] * length(B.p - A.p))) continue;  // collinear
      const double den = dot(m, D);
      if (den == 0) continue;
      const double t = dot(m, A.p - P) / den;
      if (!(t > lo && t <= hi)) continue;
      const Vec3 x = P + t * D;
      // The lines through x meeting a segment's part below x reach σ's plane along one
      // line, the plane's trace; both segments' images on it must overlap.
      const Vec3 trace = cross(m, L_.normal);
      if (!(length(trace) > 1e-9 * length(m))) continue;  // the plane parallel to σ's
      const double hx = L_.height(x);
      auto image = [&](const Line3& l, double& a0, double& a1) {
        Vec3 p0 = l.p, p1 = l.p + l.d;
        double h0 = L_.height(p0), h1 = L_.height(p1);
        const double top = hx - 1e-6 * hx;  // an end level with x goes far out
        if (h0 >= top && h1 >= top) return false;
        if (h0 > top) { p0 = p0 + ((h0 - top) / (h0 - h1)) * (p1 - p0); h0 = top; }
        if (h1 > top) { p1 = p1 + ((h1 - top) / (h1 - h0)) * (p0 - p1); h1 = top; }
        a0 = dot(trace, x + (hx / (hx - h0)) * (p0 - x));
        a1 = dot(trace, x + (hx / (hx - h1)) * (p1 - x));
        if (a0 > a1) std::swap(a0, a1);
        return true;
      };
      double a0, a1, b0, b1;
      if (!image(A, a0, a1) || !image(B, b0, b1)) continue;
      // Where the trace crosses σ's hull: the hull's vertices on the plane and its edges'
      // crossings, as trace coordinates (c3 one of them in 3D, at coordinate c).
      const Vec3 mh = m / length(m);
      double s_lo = INFINITY, s_hi = -INFINITY, c = 0;
      Vec3 c3;
      const double on = 1e-9 * sigma_size_;
      auto take = [&](Vec3 h) {
        const double sc = dot(trace, h);
        if (!(s_lo <= s_hi)) { c3 = h; c = sc; }
        s_lo = std::min(s_lo, sc);
        s_hi = std::max(s_hi, sc);
      };
      const size_t nh = L_.hull.size();
      for (size_t k = 0; k < nh; ++k) {
        const Vec3 h0 = L_.hull[k], h1 = L_.hull[(k + 1) % nh];
        const double d0 = dot(mh, h0 - A.p), d1 = dot(mh, h1 - A.p);
        if (std::fabs(d0) <= on) take(h0);
        else if (std::fabs(d1) > on && (d0 < 0) != (d1 < 0)) take(h0 + (d0 / (d0 - d1)) * (h1 - h0));
      }
      const double lo_s = std::max({a0, b0, s_lo}), hi_s = std::min({a1, b1, s_hi});
      const double slack = 1e-9 * length(trace) * sigma_size_;
      if (!(hi_s - lo_s >= -slack)) continue;  // no common image inside σ (or the plane misses σ)
      const double tt = dot(trace, trace);
      const Vec3 y0 = c3 + ((lo_s - c) / tt) * trace, y1 = c3 + ((hi_s - c) / tt) * trace;
      if (blocked_fan(x, y0, y1)) { ++st.culled_events; continue; }
      if (!silhouette(shaft.line_edges[i], x)) { ++st.culled_events; continue; }
      if (j < scene && !silhouette(shaft.line_edges[j], x)) { ++st.culled_events; continue; }
      out.push_back(t);
      const int a = shaft.line_edges[i];
      if (j < scene) {
        std::array<int, 3> triple{e, a, shaft.line_edges[j]};
        std::sort(triple.begin(), triple.end());
        found.scene_triples.push_back(triple);
      } else {
        found.light_triples.push_back({int(j - scene), std::min(a, e), std::max(a, e)});
      }
    }
  std::sort(out.begin(), out.end());
  st.plane_events += long(out.size());
  return out;
}

std::vector<double> SweepEnumerator::Impl::face_piercings(int e, Vec3 P, Vec3 Q, double lo, double hi) const {
  std::vector<double> out;
  const Edge& E = mesh_.edges[e];
  const Vec3 D = Q - P;
  Box3 box = edge_bounds_[e];
  box.lo = box.lo - Vec3{eps_, eps_, eps_};
  box.hi = box.hi + Vec3{eps_, eps_, eps_};
  for (int f = 0; f < int(mesh_.faces.size()); ++f) {
    if (f == L_.face || !mesh_.faces[f].bounds.overlaps(box)) continue;
    const Face& face = mesh_.faces[f];
    // A face of e (or one through an end of e) holds the walk or touches it at an end.
    if (std::find(E.faces.begin(), E.faces.end(), f) != E.faces.end()) continue;
    const double dn = dot(face.normal, D);
    if (!(std::fabs(dn) > 1e-12 * length(D))) continue;  // parallel: no single crossing
    const double t = (face.offset - dot(face.normal, P)) / dn;
    if (!(t > lo && t < hi)) continue;
    const Vec3 x = P + t * D;
    // Inside (or on the boundary of) one of the face's triangles: barycentric in its plane.
    for (const auto& tri : face.triangles) {
      const Vec3 a = mesh_.vertices[tri[0]], b = mesh_.vertices[tri[1]], c = mesh_.vertices[tri[2]];
      const Vec3 n = cross(b - a, c - a);
      const double nn = dot(n, n);
      if (!(nn > 0)) continue;
      const double u = dot(cross(c - b, x - b), n) / nn, v = dot(cross(a - c, x - c), n) / nn;
      const double tol = 1e-9;
      if (u >= -tol && v >= -tol && u + v <= 1 + tol) {
        out.push_back(t);
        break;
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

void SweepEnumerator::Impl::walk_edge(int e, const std::vector<double>& cuts, SurfaceEnumeration& found,
                                      SweepStats& st) const {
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
  // The cast surfaces' cuts and the parallel-line planes: events no B(x) shows.
  std::vector<double> forced = parallel_planes(e, P, Q, shaft, t_lo, t_hi, found, st);
  const std::vector<double> pierced = face_piercings(e, P, Q, t_lo, t_hi);
  forced.insert(forced.end(), pierced.begin(), pierced.end());
  st.piercing_events += long(pierced.size());
  forced.insert(forced.end(), cuts.begin(), cuts.end());
  std::sort(forced.begin(), forced.end());
  const double gap = 1e-12;  // events closer than this (in t ∈ [0, 1]) are one
  double opening = t_lo;     // the event the current segment starts at
  // The next event known before sampling. The first segment has no backprojection before
  // it to bound it: its sample starts mid-edge and moves towards the end while its B(x)
  // has events (or cuts) before it. (A sample next to the end would see a ring born at
  // the end vertex — growing linearly from nothing — below the Booleans' resolution, and
  // read an empty B with no events.)
  double closing = t_hi;
  auto& memo = samples_[e];
  // Is anything of `events` or `forced` in the open interval (from, to)?
  auto any_in = [](const std::vector<double>& ts, double from, double to) {
    return std::any_of(ts.begin(), ts.end(), [&](double t) { return t > from && t < to; });
  };
  // A sample stands for the segment only if no event lies between the opening and it, nor
  // at it (within gap): B(x) at an event is the degenerate one between the two sides. (Box
  // stack 10 × 10 × 2: the first sample of E718, its midpoint, lies exactly where
  // ⟨LV3, E1912⟩ crosses it — the regular grid's coordinates — and there the triangle of σ
  // seen past E1912, between σ's edges 2 and 3, has shrunk to σ's corner: B(x) was empty
  // with no events. In the next round the cut at that very point did not disqualify the
  // sample, which stood for the half where the triangle is, and ⟨LE2, E718, E1912⟩, whose
  // vertex it is, was never named.)
  auto clear_upto = [&](const std::vector<double>& times, double at) { return !any_in(times, opening + gap, at + gap); };
  for (int segment = 0; segment < 100000; ++segment) {
    // A sample of an earlier round inside this segment, with nothing between the opening
    // and it, has this segment's backprojection: reuse its events (its surfaces are known).
    double ts = 0.5 * (opening + closing);
    std::vector<double> ev;
    bool reused = false;
    for (auto it = memo.upper_bound(opening + gap); it != memo.end() && it->first < closing; ++it)
      if (it->second.lo <= opening + gap && clear_upto(it->second.own_events, it->first) &&
          clear_upto(forced, it->first)) {
        ts = it->first;
        ev = it->second.own_events;
        reused = true;
        break;
      }
    if (reused) {
      ++st.reused_segments;
    } else {
      // Sample the open segment (opening, closing); move the sample towards `opening`
      // while the backprojection found there has an event of its own before the sample.
      std::vector<Cycle> cycles;
      std::vector<double> own;
      bool isolated = false;
      for (int k = 0; k < 60; ++k) {
        cycles = backprojection_at(P + ts * (Q - P), cand, st);
        own = events(P, Q, cycles, shaft, opening + gap, t_hi, st);
        if (clear_upto(own, ts) && clear_upto(forced, ts)) { isolated = true; break; }
        ev = own;
        for (double t : forced)
          if (t > opening + gap && t <= t_hi) ev.push_back(t);
        std::sort(ev.begin(), ev.end());
        const auto before =
            std::find_if(ev.begin(), ev.end(), [&](double t) { return t > opening + gap && t < ts + gap; });
        ++st.refinements;
        ts = 0.5 * (opening + *before);
      }
      if (!isolated) ++st.unresolved;
      record(e, cycles, found);
      ev = own;
      memo[ts] = {opening + gap, std::move(own)};
    }
    for (double t : forced)
      if (t > opening + gap && t <= t_hi) ev.push_back(t);
    std::sort(ev.begin(), ev.end());
    // The next event after the sample, and the one after it.
    auto next = std::find_if(ev.begin(), ev.end(), [&](double t) { return t > ts; });
    if (next == ev.end()) break;
    opening = *next;
    auto after = std::find_if(next, ev.end(), [&](double t) { return t > opening + gap; });
    closing = after == ev.end() ? t_hi : *after;
    if (!(closing > opening + gap)) break;
  }
}

}  // namespace penumbra
