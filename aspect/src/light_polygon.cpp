#include "penumbra/aspect/light_polygon.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>
#include <cmath>

#include "penumbra/aspect/winding.hpp"

namespace penumbra {

LightPolygon make_light_polygon(const Polyhedra& mesh, int face) {
  const Face& f = mesh.faces[face];
  LightPolygon L;
  L.face = face;
  L.normal = f.normal;
  L.origin = mesh.vertices[f.loops.at(0).at(0)];
  // A frame in σ's plane; u along the longest axis-independent direction for stability.
  const Vec3 helper = std::fabs(L.normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  L.u = normalize(cross(helper, L.normal));
  L.v = cross(L.normal, L.u);
  L.n = L.normal;
  std::vector<CGAL::Epick::Point_2> pts;
  for (const auto& loop : f.loops) {
    std::vector<Vec3> l3;
    std::vector<Vec2> l2;
    for (int v : loop) {
      // Project onto the plane so every σ point has height exactly representable as ~0.
      Vec3 p = mesh.vertices[v];
      p = p - L.height(p) * L.normal;
      l3.push_back(p);
      l2.push_back(L.to_2d(p));
      pts.emplace_back(l2.back().x, l2.back().y);
      L.bounds.extend(p);
    }
    L.loops.push_back(std::move(l3));
    L.loops_2d.push_back(std::move(l2));
  }
  std::vector<CGAL::Epick::Point_2> hull;
  CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));  // CCW in (u,v)
  for (const auto& q : hull) {
    L.hull_2d.push_back({q.x(), q.y()});
    L.hull.push_back(L.to_3d(L.hull_2d.back()));
  }
  for (const auto& t : f.triangles) {
    std::array<Vec3, 3> tri;
    for (int k = 0; k < 3; ++k) {
      Vec3 p = mesh.vertices[t[k]];
      tri[k] = p - L.height(p) * L.normal;
    }
    L.triangles.push_back(tri);
  }
  L.area = f.area;
  return L;
}

bool LightPolygon::contains(Vec2 q) const { return winding_number_of_loops(loops_2d, q) != 0; }

}  // namespace penumbra
