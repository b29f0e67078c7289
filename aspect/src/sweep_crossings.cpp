// Where cast surfaces cross scene edges (sweep.hpp): the forced events of the fixed
// point, the edge parameters where an edge meets a surface's plane or quadric.
#include <tbb/parallel_for.h>

#include <cmath>

#include "sweep_enumerator.hpp"

namespace penumbra {

using sweep::det3;
using sweep::quadratic_roots;

std::vector<std::vector<double>> SweepEnumerator::Impl::crossings(const std::vector<Curve>& curves) const {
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
    // Grown by eps_: a curve ending on an edge (a box's base edge on the floor) has its
    // end point rounded off the edge's box by an ulp or two.
    sf.box.lo = sf.box.lo - Vec3{eps_, eps_, eps_};
    sf.box.hi = sf.box.hi + Vec3{eps_, eps_, eps_};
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
        const Line3 A = feature_line(c.generators[0]), B = feature_line(c.generators[1]),
                    C = feature_line(c.generators[2]);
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
          if (length(d) > 0 && plausible(x, d, A) && plausible(x, d, B) && plausible(x, d, C) && lands_on_sigma(x, d) &&
              !blocked(x, d))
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

bool SweepEnumerator::Impl::blocked(Vec3 x, Vec3 d) const {
  const double nd = dot(L_.normal, d);
  if (nd == 0) return false;
  const Vec3 y = x - (L_.height(x) / nd) * d;  // where the line lands on σ's plane
  return blocked_fan(x, y, y);
}

bool SweepEnumerator::Impl::blocked_fan(Vec3 x, Vec3 y0, Vec3 y1) const {
  Box3 box;
  box.extend(x);
  box.extend(y0);
  box.extend(y1);
  const double margin = 1e-7;  // barycentric and along the segment: touching is not blocking
  // Does triangle (a, b, c) cross the segment x → y inside, away from its edges and ends?
  auto blocks = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 y) {
    const Vec3 s = y - x;
    const Vec3 e1 = b - a, e2 = c - a, p = cross(s, e2);
    const double det = dot(e1, p);
    if (!(std::fabs(det) > 1e-9 * length(s) * length(e1) * length(e2))) return false;  // grazing
    const Vec3 q = x - a;
    const double u = dot(q, p) / det;
    if (!(u > margin && u < 1 - margin)) return false;
    const Vec3 r = cross(q, e1);
    const double v = dot(s, r) / det;
    if (!(v > margin && u + v < 1 - margin)) return false;
    const double k = dot(e2, r) / det;
    return k > margin && k < 1 - margin;
  };
  for (const Face& f : mesh_.faces) {
    if (!f.bounds.overlaps(box)) continue;
    for (const auto& tri : f.triangles) {
      const Vec3 a = mesh_.vertices[tri[0]], b = mesh_.vertices[tri[1]], c = mesh_.vertices[tri[2]];
      // A triangle meets the plane of the fan in a segment, so the lines it blocks are
      // an interval of the fan: blocking both ends, it blocks them all.
      if (blocks(a, b, c, y0) && (y1 == y0 || blocks(a, b, c, y1))) return true;
    }
  }
  return false;
}

void SweepEnumerator::Impl::extend_by(Box3& box, const Feature& f) const {
  switch (f.type) {
    case Feature::Type::light_vertex: box.extend(light_vertices_[f.id]); break;
    case Feature::Type::light_edge: box.extend(light_edges_[f.id].first); box.extend(light_edges_[f.id].second); break;
    case Feature::Type::scene_vertex: box.extend(mesh_.vertices[f.id]); break;
    case Feature::Type::scene_edge: box.extend(edge_bounds_[f.id]); break;
    case Feature::Type::scene_face: box.extend(mesh_.faces[f.id].bounds); break;
  }
}

bool SweepEnumerator::Impl::fan_line_plausible(const Curve& c, Vec3 x) const {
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
  return lands_on_sigma(x, d) && !blocked(x, d);
}

bool SweepEnumerator::Impl::fan_plane(const Curve& c, Vec3& m, Vec3& w) const {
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

}  // namespace penumbra
