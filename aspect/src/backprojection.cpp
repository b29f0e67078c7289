#include "penumbra/aspect/backprojection.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>

#include <cmath>
#include <list>

namespace penumbra {
namespace {

using K = CGAL::Epeck;
using Point2 = K::Point_2;
using Polygon2 = CGAL::Polygon_2<K>;
using PolygonWithHoles2 = CGAL::Polygon_with_holes_2<K>;
using PolygonSet2 = CGAL::Polygon_set_2<K>;

// Sutherland–Hodgman against the half-space side(x) >= 0, for a convex polygon.
template <class Side>
std::vector<Vec3> clip_convex(const std::vector<Vec3>& poly, Side side) {
  std::vector<Vec3> out;
  const size_t m = poly.size();
  if (m == 0) return out;
  out.reserve(m + 2);
  for (size_t i = 0; i < m; ++i) {
    const Vec3 a = poly[i], b = poly[(i + 1) % m];
    const double sa = side(a), sb = side(b);
    if (sa >= 0) out.push_back(a);
    if ((sa >= 0) != (sb >= 0)) {
      const double t = sa / (sa - sb);
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

Polygon2 exact_polygon(const std::vector<Vec2>& pts) {
  Polygon2 poly;
  for (const Vec2& q : pts) poly.push_back(Point2(q.x, q.y));
  return poly;
}

}  // namespace

OccluderSet::OccluderSet(const Polyhedra& mesh, const LightPolygon& light)
    : light_(light), plane_eps_(1e-9 * std::max(mesh.diagonal(), 1e-300)) {
  for (int fi = 0; fi < int(mesh.faces.size()); ++fi) {
    if (fi == light.face) continue;
    const Face& f = mesh.faces[fi];
    std::vector<std::vector<Vec3>> convex_parts;
    if (f.convex) {
      std::vector<Vec3> pts;
      for (int v : f.loops[0]) pts.push_back(mesh.vertices[v]);
      convex_parts.push_back(std::move(pts));
    } else {
      for (const auto& t : f.triangles)
        convex_parts.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
    }
    for (auto& part : convex_parts) {
      // Only the part strictly in front of σ can block a segment from a lit point to σ.
      auto front = clip_convex(part, [&](Vec3 x) { return light.height(x); });
      if (front.size() < 3) continue;
      double hmax = 0;
      for (const Vec3& x : front) hmax = std::max(hmax, light.height(x));
      if (hmax <= plane_eps_) continue;  // lies in σ's plane: subtends no solid angle
      Piece piece{std::move(front), f.normal, f.offset, fi, {}};
      for (const Vec3& x : piece.points) piece.bounds.extend(x);
      pieces_.push_back(std::move(piece));
    }
  }
}

std::vector<Ring> OccluderSet::visible_part(Vec3 p, Vec3 n, int receiver,
                                            BackprojectionStats* stats) const {
  BackprojectionStats local;
  local.queries = 1;
  std::vector<Ring> result;
  const LightPolygon& L = light_;
  const double hp = L.height(p);
  auto finish = [&]() {
    if (stats) stats->add(local);
    return result;
  };
  if (hp <= 0) return finish();

  // Is σ (its hull) above p's horizon at all, and does the horizon cut it?
  bool any_above = false, any_below = false;
  for (const Vec3& s : L.hull) {
    const double h = dot(n, s - p);
    any_above |= h > 0;
    any_below |= h < 0;
  }
  if (!any_above) return finish();

  // The shaft: the cone from p over σ's hull; its planes contain p, inside is positive.
  // Pieces are tested against it exactly, but projected after clipping to a cone over the
  // hull enlarged 1.5× about its centroid: a piece that covers σ then projects to a polygon
  // strictly larger than σ, so the Boolean difference leaves no rounding slivers along σ's
  // edges (as it would if the projection's boundary coincided with them).
  Vec3 centroid;
  for (const Vec3& s : L.hull) centroid += s;
  centroid = centroid / double(L.hull.size());
  std::vector<Vec3> cone_normals, wide_normals;
  for (size_t i = 0; i < L.hull.size(); ++i) {
    const Vec3 a = L.hull[i], b = L.hull[(i + 1) % L.hull.size()];
    Vec3 m = cross(a - p, b - p);
    if (dot(m, centroid - p) < 0) m = -m;
    cone_normals.push_back(m);
    const Vec3 wa = centroid + 1.5 * (a - centroid), wb = centroid + 1.5 * (b - centroid);
    Vec3 w = cross(wa - p, wb - p);
    if (dot(w, centroid - p) < 0) w = -w;
    wide_normals.push_back(w);
  }
  Box3 shaft = L.bounds;
  shaft.extend(p);

  std::vector<std::vector<Vec2>> projections;
  for (const Piece& piece : pieces_) {
    if (piece.face == receiver || !piece.bounds.overlaps(shaft)) continue;
    // A face whose plane has p and all of σ on one side cannot cross a segment p→σ;
    // a face whose plane contains p subtends no solid angle at p.
    const double dp = dot(piece.normal, p) - piece.offset;
    if (std::fabs(dp) <= plane_eps_) continue;
    bool separates = false;
    for (const Vec3& s : L.hull)
      if ((dot(piece.normal, s) - piece.offset) * dp <= 0) { separates = true; break; }
    if (!separates) continue;
    ++local.faces_tested;
    std::vector<Vec3> clipped = piece.points;
    for (const Vec3& m : cone_normals) {
      clipped = clip_convex(clipped, [&](Vec3 x) { return dot(m, x - p); });
      if (clipped.size() < 3) break;
    }
    if (clipped.size() < 3) continue;
    clipped = piece.points;
    for (const Vec3& m : wide_normals) {
      clipped = clip_convex(clipped, [&](Vec3 x) { return dot(m, x - p); });
      if (clipped.size() < 3) break;
    }
    if (clipped.size() < 3) continue;
    std::vector<Vec2> proj;
    bool ok = true;
    for (const Vec3& x : clipped) {
      const double depth = hp - L.height(x);  // > 0 inside the shaft, except at p itself
      if (!(depth > 0)) { ok = false; break; }
      proj.push_back(L.to_2d(p + (hp / depth) * (x - p)));
    }
    if (!ok) continue;
    ++local.faces_projected;
    projections.push_back(std::move(proj));
  }

  if (projections.empty()) {
    // Nothing blocks: σ itself (Lambert's formula clips it to the horizon).
    result = L.loops;
    return finish();
  }

  // Exact Booleans in σ's plane.
  ++local.boolean_queries;
  PolygonSet2 visible;
  for (const auto& loop : L.loops_2d) {
    Polygon2 poly = exact_polygon(loop);
    if (poly.orientation() == CGAL::COUNTERCLOCKWISE) visible.join(poly);
  }
  for (const auto& loop : L.loops_2d) {
    Polygon2 poly = exact_polygon(loop);
    if (poly.orientation() == CGAL::CLOCKWISE) {
      poly.reverse_orientation();
      visible.difference(poly);
    }
  }
  if (any_below) {
    // Intersect with p's horizon: the half-plane a·x + b·y + c >= 0 of σ's plane,
    // bounded by σ's (slightly enlarged) bounding rectangle.
    const double a = dot(n, L.u), b = dot(n, L.v), c = dot(n, L.origin - p);
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (const Vec2& q : L.hull_2d) {
      x0 = std::min(x0, q.x); y0 = std::min(y0, q.y);
      x1 = std::max(x1, q.x); y1 = std::max(y1, q.y);
    }
    const double pad = 0.01 * std::max(x1 - x0, y1 - y0);
    std::vector<Vec3> rect = {{x0 - pad, y0 - pad, 0}, {x1 + pad, y0 - pad, 0},
                              {x1 + pad, y1 + pad, 0}, {x0 - pad, y1 + pad, 0}};
    auto half = clip_convex(rect, [&](Vec3 q) { return a * q.x + b * q.y + c; });
    std::vector<Vec2> half2;
    for (const Vec3& q : half) half2.push_back({q.x, q.y});
    if (half2.size() < 3) return finish();
    std::vector<Point2> pts;
    for (const Vec2& q : half2) pts.emplace_back(q.x, q.y);
    std::vector<Point2> hull;
    CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
    if (hull.size() < 3) return finish();
    visible.intersection(Polygon2(hull.begin(), hull.end()));
  }
  {
    // A convex polygon's central projection is convex; its exact hull repairs the
    // rounding of nearly degenerate (sliver) projections into a simple polygon.
    std::vector<Polygon2> blockers;
    for (const auto& proj : projections) {
      std::vector<Point2> pts;
      for (const Vec2& q : proj) pts.emplace_back(q.x, q.y);
      std::vector<Point2> hull;
      CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
      if (hull.size() >= 3) blockers.emplace_back(hull.begin(), hull.end());
    }
    if (!blockers.empty()) {
      PolygonSet2 occluded;
      occluded.join(blockers.begin(), blockers.end());
      visible.difference(occluded);
    }
  }

  std::list<PolygonWithHoles2> parts;
  visible.polygons_with_holes(std::back_inserter(parts));
  auto lift = [&](const Polygon2& poly) {
    Ring ring;
    for (auto it = poly.vertices_begin(); it != poly.vertices_end(); ++it)
      ring.push_back(L.to_3d({CGAL::to_double(it->x()), CGAL::to_double(it->y())}));
    return ring;
  };
  for (const auto& pwh : parts) {
    result.push_back(lift(pwh.outer_boundary()));                 // CCW
    for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h)   // CW
      result.push_back(lift(*h));
  }
  return finish();
}

}  // namespace penumbra
