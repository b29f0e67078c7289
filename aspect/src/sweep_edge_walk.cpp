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

std::vector<double> SweepEnumerator::Impl::events(Vec3 P, Vec3 Q, const std::vector<Cycle>& cycles, const Shaft& shaft, double lo, double hi,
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

void SweepEnumerator::Impl::walk_edge(int e, const std::vector<double>& forced, SurfaceEnumeration& found, SweepStats& st) const {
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

}  // namespace penumbra
