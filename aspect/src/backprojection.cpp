#include "penumbra/aspect/backprojection.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>

#include <cmath>
#include <list>
#include <tuple>
#include <unordered_map>

namespace penumbra {
namespace {

using K = CGAL::Epeck;
using Point2 = K::Point_2;
using Polygon2 = CGAL::Polygon_2<K>;
using PolygonWithHoles2 = CGAL::Polygon_with_holes_2<K>;
using PolygonSet2 = CGAL::Polygon_set_2<K>;

const Generator kInternal{};  // an edge that cannot bound the visible part (a clip or a diagonal)

struct LabelledSegment {
  Point2 a, b;
  Generator generator;
};

// The order in which labels are preferred: σ's edges, then the horizon (as the oracle lists
// them), then scene edges and faces by (kind, id).
std::tuple<int, Generator> label_rank(Generator g) {
  return {g.kind == Generator::Kind::light_edge ? 0 : g.kind == Generator::Kind::horizon ? 1 : 2, g};
}

// The canonical label of the visible part's edge a → b (docs/maths.md, "Canonical labels of
// collinear edges"). Every edge of the visible part lies on the line of an input segment;
// exact collinearity finds the segments on it. Several can be: the edges of several solids
// standing in a row lie on one line, and so do their images from every point. The label is
//   1. the lowest (label_rank) segment that holds the edge: both ends on the closed
//      segment — so it is a property of the edge and the scene, not of the list's order,
//      and the traversal's validator checks the same (candidate_validator.hpp);
//   2. if no single segment holds it, the edge spans collinear segments meeting end to end
//      (two solids' edges touching, whose junction a blocker's hull dropped): the lowest
//      of those that overlap it over more than a point;
//   3. failing both (an edge along a line only to rounding), the lowest on its line.
Generator canonical_label(const std::vector<LabelledSegment>& segments, const Point2& a, const Point2& b) {
  const bool a_first = CGAL::compare_xy(a, b) != CGAL::LARGER;
  const Point2& lo = a_first ? a : b;  // along the line, xy order is the order of points
  const Point2& hi = a_first ? b : a;
  const LabelledSegment* best[3] = {nullptr, nullptr, nullptr};
  auto better = [](const LabelledSegment* x, const LabelledSegment& s) {
    return !x || label_rank(s.generator) < label_rank(x->generator);
  };
  for (const LabelledSegment& s : segments) {
    if (!CGAL::collinear(s.a, s.b, a) || !CGAL::collinear(s.a, s.b, b)) continue;
    const bool s_first = CGAL::compare_xy(s.a, s.b) != CGAL::LARGER;
    const Point2& slo = s_first ? s.a : s.b;
    const Point2& shi = s_first ? s.b : s.a;
    int k = 2;
    if (CGAL::compare_xy(slo, lo) != CGAL::LARGER && CGAL::compare_xy(hi, shi) != CGAL::LARGER) k = 0;
    else if (CGAL::compare_xy(std::max(slo, lo), std::min(shi, hi)) == CGAL::SMALLER) k = 1;
    if (better(best[k], s)) best[k] = &s;
  }
  for (const LabelledSegment* s : best)
    if (s) return s->generator;
  return Generator{};
}

// A convex polygon resting on the plane height(x) = 0 with an edge (a run of vertices
// within `touch` of it; the others above): the run is replaced by one edge `depth` below
// the plane, its ends moved along the lines of the edges next to the run, which keep
// their generators; the new edge gets `below`. Anything else is left alone.
template <class Height>
void extend_below(std::vector<Vec3>& poly, std::vector<Generator>& gens, Height height, double touch, double depth,
                  Generator below) {
  const size_t m = poly.size();
  if (m < 3) return;
  std::vector<double> h(m);
  for (size_t i = 0; i < m; ++i) h[i] = height(poly[i]);
  size_t start = m;  // the first vertex of the run: on the plane, its predecessor above
  for (size_t i = 0; i < m; ++i)
    if (std::fabs(h[i]) <= touch && h[(i + m - 1) % m] > touch) { start = i; break; }
  if (start == m) return;
  size_t len = 1;
  while (len < m && std::fabs(h[(start + len) % m]) <= touch) ++len;
  if (len < 2) return;  // a vertex touching the plane: a point contact, left to structure_of
  for (size_t k = len; k < m; ++k)
    if (h[(start + k) % m] <= touch) return;  // not resting: some other vertex on or below
  const size_t first = start, last = (start + len - 1) % m;
  const size_t before = (first + m - 1) % m, after = (last + 1) % m;
  auto down = [&](size_t v, size_t w) {  // along the line w → v, to height −depth
    const double t = (-depth - h[v]) / (h[w] - h[v]);
    return poly[v] + t * (poly[w] - poly[v]);
  };
  std::vector<Vec3> out;
  std::vector<Generator> out_gens;
  for (size_t k = 0; k < m; ++k) {
    const size_t i = (after + k) % m;  // from the vertex after the run, around to the run
    if (i == first) {
      out.push_back(down(first, before));
      out_gens.push_back(below);
      out.push_back(down(last, after));
      out_gens.push_back(gens[last]);
      break;
    }
    out.push_back(poly[i]);
    out_gens.push_back(gens[i]);
  }
  poly = std::move(out);
  gens = std::move(out_gens);
}

}  // namespace

struct OccluderSet::Work {
  PolygonSet2 visible;
  std::vector<LabelledSegment> segments;  // every boundary the visible set can have
};

OccluderSet::OccluderSet(const Polyhedra& mesh, const LightPolygon& light)
    : light_(light), plane_eps_(1e-9 * std::max(mesh.diagonal(), 1e-300)) {
  pieces_ = front_pieces(mesh, light, plane_eps_);
}

bool OccluderSet::compute(Vec3 p, Vec3 n, int receiver, bool always_exact, BackprojectionStats& stats,
                          Work& work) const {
  ++stats.queries;
  const LightPolygon& L = light_;
  const double hp = L.height(p);
  if (hp <= 0) return true;  // on or behind σ's plane: nothing

  // Is σ (its hull) above p's horizon at all, and does the horizon cut it?
  bool any_above = false, any_below = false;
  for (const Vec3& s : L.hull) {
    const double h = dot(n, s - p);
    any_above |= h > 0;
    any_below |= h < 0;
  }
  if (!any_above) return true;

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

  struct Projection {
    std::vector<Vec2> points;
    std::vector<Generator> generators;
  };
  std::vector<Projection> projections;
  std::vector<Vec3> clipped;
  std::vector<Generator> gens;
  for (const FacePiece& piece : pieces_) {
    if (piece.face == receiver || !piece.bounds.overlaps(shaft)) continue;
    // A face whose plane has p and all of σ on one side cannot cross a segment p→σ;
    // a face whose plane contains p subtends no solid angle at p.
    const double dp = dot(piece.normal, p) - piece.offset;
    if (std::fabs(dp) <= plane_eps_) continue;
    bool separates = false;
    for (const Vec3& s : L.hull)
      if ((dot(piece.normal, s) - piece.offset) * dp <= 0) { separates = true; break; }
    if (!separates) continue;
    ++stats.faces_tested;
    // What lies below p's horizon can only hide what the horizon already hides. A face on
    // or below the receiver's plane (one meeting it at a convex edge) vanishes instead of
    // casting a boundary along the horizon line (which would make the structure depend on
    // which of several collinear lines an edge was matched to).
    clipped = piece.points;
    gens = piece.generators;
    double above = 0;
    for (const Vec3& x : clipped) above = std::max(above, dot(n, x - p));
    if (above <= plane_eps_) continue;
    // A face that reaches the receiver's plane (crosses it, or rests on it with an edge
    // in it) would put an edge of its image on the horizon line, computed along another
    // path than the horizon's own clip: a rounding apart, the two leave a channel, or a
    // ring touching the horizon, that makes the structure depend on rounding. So the face
    // is made to reach *past* the plane, along its own edges' lines (every visible edge
    // keeps its line): an edge lying in the plane moves down along its neighbours, and the
    // face is clipped below the plane, where σ is hidden anyway, with an internal edge.
    extend_below(clipped, gens, [&](Vec3 x) { return dot(n, x - p); }, plane_eps_, 2 * plane_eps_, kInternal);
    clip_convex(clipped, gens, [&](Vec3 x) { return dot(n, x - p) + plane_eps_; }, kInternal);
    if (clipped.size() < 3) continue;
    const std::vector<Vec3> front = clipped;
    const std::vector<Generator> front_gens = gens;
    for (const Vec3& m : cone_normals) {
      clip_convex(clipped, gens, [&](Vec3 x) { return dot(m, x - p); }, kInternal);
      if (clipped.size() < 3) break;
    }
    if (clipped.size() < 3) continue;
    clipped = front;
    gens = front_gens;
    for (const Vec3& m : wide_normals) {
      clip_convex(clipped, gens, [&](Vec3 x) { return dot(m, x - p); }, kInternal);
      if (clipped.size() < 3) break;
    }
    if (clipped.size() < 3) continue;
    Projection proj;
    bool ok = true;
    for (const Vec3& x : clipped) {
      const double depth = hp - L.height(x);  // > 0 inside the shaft, except at p itself
      if (!(depth > 0)) { ok = false; break; }
      proj.points.push_back(L.to_2d(p + (hp / depth) * (x - p)));
    }
    if (!ok) continue;
    proj.generators = gens;
    ++stats.faces_projected;
    projections.push_back(std::move(proj));
  }
  if (projections.empty() && !(always_exact && any_below)) return false;

  // Exact Booleans in σ's plane.
  ++stats.boolean_queries;
  size_t light_edge = 0;
  for (const auto& loop : L.loops_2d) {
    Polygon2 poly;
    for (size_t i = 0; i < loop.size(); ++i) {
      poly.push_back(Point2(loop[i].x, loop[i].y));
      const Vec2 b = loop[(i + 1) % loop.size()];
      work.segments.push_back({poly.vertex(i), Point2(b.x, b.y), {Generator::Kind::light_edge, int(light_edge++)}});
    }
    if (poly.orientation() == CGAL::COUNTERCLOCKWISE) {
      work.visible.join(poly);
    } else {
      poly.reverse_orientation();
      work.visible.difference(poly);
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
    std::vector<Generator> rect_gens(4, kInternal);
    clip_convex(rect, rect_gens, [&](Vec3 q) { return a * q.x + b * q.y + c; }, Generator{Generator::Kind::horizon, 0});
    std::vector<Point2> pts;
    for (const Vec3& q : rect) pts.emplace_back(q.x, q.y);
    std::vector<Point2> hull;
    CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
    if (hull.size() < 3) {
      work.visible.clear();
      return true;
    }
    for (size_t i = 0; i < rect.size(); ++i)
      if (rect_gens[i].kind == Generator::Kind::horizon)
        work.segments.push_back({pts[i], pts[(i + 1) % pts.size()], rect_gens[i]});
    work.visible.intersection(Polygon2(hull.begin(), hull.end()));
  }
  // A convex polygon's central projection is convex; its exact hull repairs the rounding
  // of nearly degenerate (sliver) projections into a simple polygon.
  std::vector<Polygon2> blockers;
  for (const Projection& proj : projections) {
    std::vector<Point2> pts;
    for (const Vec2& q : proj.points) pts.emplace_back(q.x, q.y);
    for (size_t i = 0; i < pts.size(); ++i)  // (a zero-length segment would match any line)
      if (proj.generators[i] != kInternal && pts[i] != pts[(i + 1) % pts.size()])
        work.segments.push_back({pts[i], pts[(i + 1) % pts.size()], proj.generators[i]});
    std::vector<Point2> hull;
    CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
    if (hull.size() >= 3) blockers.emplace_back(hull.begin(), hull.end());
  }
  // σ minus each blocker in turn, until nothing is left: the same exact set as σ minus their
  // union, but each step's sweep holds only the visible part so far (a few edges behind a
  // crowd of occluders) and one convex polygon, where the union's sweep holds every blocker
  // and every crossing between them, most of them deep inside the shadow.
  for (const Polygon2& blocker : blockers) {
    if (work.visible.is_empty()) break;
    work.visible.difference(blocker);
  }
  return true;
}

std::vector<Ring> OccluderSet::visible_part(Vec3 p, Vec3 n, int receiver, BackprojectionStats* stats) const {
  BackprojectionStats local;
  Work work;
  std::vector<Ring> result;
  if (!compute(p, n, receiver, false, local, work)) {
    result = light_.loops;  // nothing blocks: σ itself (Lambert's formula clips the horizon)
  } else {
    std::list<PolygonWithHoles2> parts;
    work.visible.polygons_with_holes(std::back_inserter(parts));
    auto lift = [&](const Polygon2& poly) {
      Ring ring;
      for (auto it = poly.vertices_begin(); it != poly.vertices_end(); ++it)
        ring.push_back(light_.to_3d({CGAL::to_double(it->x()), CGAL::to_double(it->y())}));
      return ring;
    };
    for (const auto& pwh : parts) {
      result.push_back(lift(pwh.outer_boundary()));                 // CCW
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h)   // CW
        result.push_back(lift(*h));
    }
  }
  if (stats) stats->add(local);
  return result;
}

Backprojection OccluderSet::backprojection(Vec3 p, Vec3 n, int receiver, BackprojectionStats* stats) const {
  BackprojectionStats local;
  Work work;
  Backprojection result;
  if (!compute(p, n, receiver, true, local, work)) {
    // Nothing blocks and σ is entirely above the horizon: σ's own edges.
    int k = 0;
    for (const auto& loop : light_.loops) {
      result.rings.push_back(loop);
      result.generators.emplace_back();
      for (size_t i = 0; i < loop.size(); ++i) result.generators.back().push_back({Generator::Kind::light_edge, k++});
    }
  } else {
    std::list<PolygonWithHoles2> parts;
    work.visible.polygons_with_holes(std::back_inserter(parts));
    auto generator_of = [&](const Point2& a, const Point2& b) { return canonical_label(work.segments, a, b); };
    auto add = [&](const Polygon2& poly) {
      Ring ring;
      std::vector<Generator> gens;
      const size_t m = poly.size();
      for (size_t i = 0; i < m; ++i) {
        const Point2& a = poly.vertex(i);
        ring.push_back(light_.to_3d({CGAL::to_double(a.x()), CGAL::to_double(a.y())}));
        gens.push_back(generator_of(a, poly.vertex((i + 1) % m)));
      }
      result.rings.push_back(std::move(ring));
      result.generators.push_back(std::move(gens));
    };
    // Rings thinner than the rounding of the projections (area below 1e-12 of σ's) are
    // dropped: they are slits between projections that meet in theory but were computed
    // along different paths (a face clipped to the horizon beside σ's own horizon clip),
    // and would make the structure depend on rounding.
    const double min_area = 1e-12 * light_.area;
    auto area_of = [](const Polygon2& poly) { return std::fabs(CGAL::to_double(poly.area())); };
    for (const auto& pwh : parts) {
      if (area_of(pwh.outer_boundary()) < min_area) continue;
      add(pwh.outer_boundary());
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h)
        if (area_of(*h) >= min_area) add(*h);
    }
  }
  if (stats) stats->add(local);
  return result;
}

}  // namespace penumbra
