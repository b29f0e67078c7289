#include "penumbra/aspect/face_crossings.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace penumbra {
namespace {

using K = CGAL::Epeck;

K::Point_3 exact(Vec3 p) { return {p.x, p.y, p.z}; }
Vec3 approx(const K::Point_3& p) { return {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())}; }

bool share_vertex(const Face& f, const Face& g) {
  for (const auto& lf : f.loops)
    for (int v : lf)
      for (const auto& lg : g.loops)
        if (std::find(lg.begin(), lg.end(), v) != lg.end()) return true;
  return false;
}

// Whether the segment lies along one of the face's edges: a face resting on another (a box's
// side meeting the floor along its bottom edge) touches it there — contact, given by the EV
// surfaces of that edge — and two faces meeting at a corner cross along a border; neither
// is a face passing through the other.
bool on_border(const Polyhedra& mesh, const Face& face, const K::Segment_3& s) {
  for (const auto& loop : face.loops)
    for (size_t k = 0; k < loop.size(); ++k) {
      const K::Point_3 p = exact(mesh.vertices[loop[k]]), q = exact(mesh.vertices[loop[(k + 1) % loop.size()]]);
      if (CGAL::collinear(p, q, s.source()) && CGAL::collinear(p, q, s.target())) return true;
    }
  return false;
}

// Whether face g reaches beyond `eps` on both sides of face f's plane. A face within eps of
// the plane on one side rests on it: a box whose bottom lies a rounding below the floor (its
// corners ~1e-12 of the diagonal under it after a node matrix moved the scene 1e4 away)
// touches the floor as the exact box does (contact_curves takes the same band), and its
// sides' sub-pixel crossings of the floor would only duplicate the contact curves.
bool straddles(const Polyhedra& mesh, const Face& f, const Face& g, double eps) {
  bool above = false, below = false;
  for (const auto& loop : g.loops)
    for (int v : loop) {
      const double h = dot(f.normal, mesh.vertices[v]) - f.offset;
      above |= h > eps;
      below |= h < -eps;
    }
  return above && below;
}

}  // namespace

std::vector<Curve> cast_face_crossings(const Polyhedra& mesh, const LightPolygon& light, CastStats* stats) {
  const int n = int(mesh.faces.size());
  const double eps = 1e-9 * std::max(mesh.diagonal(), 1e-300);
  tbb::combinable<std::vector<Curve>> found;
  tbb::combinable<CastStats> local;
  // Every face's triangles, exact, once (each is tested against every face near it).
  std::vector<std::vector<K::Triangle_3>> triangles(n);
  tbb::parallel_for(0, n, [&](int f) {
    for (const auto& t : mesh.faces[f].triangles)
      triangles[f].emplace_back(exact(mesh.vertices[t[0]]), exact(mesh.vertices[t[1]]), exact(mesh.vertices[t[2]]));
  });
  tbb::parallel_for(0, n, [&](int f) {
    if (f == light.face) return;
    const Face& F = mesh.faces[f];
    for (int g = 0; g < n; ++g) {
      if (g == f || g == light.face) continue;
      const Face& G = mesh.faces[g];
      if (!F.bounds.overlaps(G.bounds) || share_vertex(F, G)) continue;
      if (!straddles(mesh, F, G, eps) || !straddles(mesh, G, F, eps)) continue;
      CastStats& st = local.local();
      ++st.candidates[int(SurfaceKind::face_crossing)];
      bool any = false;
      for (const K::Triangle_3& tg : triangles[g]) {
        for (const K::Triangle_3& a : triangles[f]) {
          if (!CGAL::do_intersect(a, tg)) continue;
          const auto hit = CGAL::intersection(a, tg);
          if (!hit) continue;
          const K::Segment_3* s = boost::get<K::Segment_3>(&*hit);
          if (!s) continue;  // a point (touching) or a coplanar overlap (contact)
          if (on_border(mesh, F, *s) || on_border(mesh, G, *s)) continue;
          Curve c;
          c.face = f;
          c.a = approx(s->source());
          c.b = approx(s->target());
          c.kind = SurfaceKind::face_crossing;
          c.order = Order::d0;
          c.generators = {Feature{Feature::Type::scene_face, g}, Feature{}, Feature{}};
          c.generator_count = 1;
          found.local().push_back(c);
          ++st.curves[int(SurfaceKind::face_crossing)];
          any = true;
        }
      }
      if (any) ++st.surfaces[int(SurfaceKind::face_crossing)];
    }
  });
  std::vector<Curve> out;
  found.combine_each([&](const std::vector<Curve>& c) { out.insert(out.end(), c.begin(), c.end()); });
  // By both ends: two triangles of g can cut f along pieces that share an end, and the
  // threads' order must not decide theirs.
  std::sort(out.begin(), out.end(), [](const Curve& x, const Curve& y) {
    return std::tie(x.face, x.generators, x.a.x, x.a.y, x.a.z, x.b.x, x.b.y, x.b.z) <
           std::tie(y.face, y.generators, y.a.x, y.a.y, y.a.z, y.b.x, y.b.y, y.b.z);
  });
  if (stats) local.combine_each([&](const CastStats& s) { stats->add(s); });
  return out;
}

std::vector<Curve> cast_light_plane_cuts(const Polyhedra& mesh, const LightPolygon& light, CastStats* stats) {
  std::vector<Curve> out;
  const double eps = 1e-9 * std::max(mesh.diagonal(), 1e-300);
  CastStats st;
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    if (f == light.face) continue;
    const Face& face = mesh.faces[f];
    bool front = false, behind = false;
    for (const auto& loop : face.loops)
      for (int v : loop) {
        const double h = light.height(mesh.vertices[v]);
        front |= h > eps;
        behind |= h < -eps;
      }
    if (!front || !behind) continue;
    ++st.candidates[int(SurfaceKind::face_crossing)];
    bool any = false;
    for (const auto& t : face.triangles) {
      // The points of the triangle's edges at height 0 (a vertex on the plane counts once:
      // the half-open test below takes it from the edge that starts there).
      std::vector<Vec3> at;
      for (int k = 0; k < 3; ++k) {
        const Vec3 a = mesh.vertices[t[k]], b = mesh.vertices[t[(k + 1) % 3]];
        const double ha = light.height(a), hb = light.height(b);
        if (ha == 0) at.push_back(a);
        else if ((ha < 0) != (hb < 0) && hb != 0) at.push_back(a + (ha / (ha - hb)) * (b - a));
      }
      if (at.size() != 2 || length(at[1] - at[0]) <= eps) continue;
      Curve c;
      c.face = f;
      c.a = at[0];
      c.b = at[1];
      c.kind = SurfaceKind::face_crossing;
      c.order = Order::d1;
      c.generators = {Feature{Feature::Type::scene_face, light.face}, Feature{}, Feature{}};
      c.generator_count = 1;
      out.push_back(c);
      ++st.curves[int(SurfaceKind::face_crossing)];
      any = true;
    }
    if (any) ++st.surfaces[int(SurfaceKind::face_crossing)];
  }
  if (stats) stats->add(st);
  return out;
}

}  // namespace penumbra
