// A face's loops and discontinuity curves as constraints of its triangulation: end points
// snapped together, near-collinear curves put onto one exact line, crossings made exact.
#include "face_mesher.hpp"
#include "penumbra/aspect/uniform_grid.hpp"

#include <CGAL/intersections.h>
#include <tbb/parallel_for.h>

namespace penumbra::mesher {

// Triangulates every face: loops, and (when given) its curves, snapped and as constraints.
void triangulate(Refiner& r, const std::vector<Curve>& curves, const MeshParams& params) {
  const Polyhedra& mesh = r.mesh;
  std::vector<std::vector<const Curve*>> face_curves(mesh.faces.size());
  for (const Curve& c : curves)
    if (c.face >= 0 && c.face < int(mesh.faces.size())) face_curves[c.face].push_back(&c);
  const double snap = params.snap * r.diagonal;
  r.faces.resize(mesh.faces.size());
  tbb::parallel_for(size_t(0), mesh.faces.size(), [&](size_t f) {
    FaceMesher& fm = r.faces[f];
    const Face& face = mesh.faces[f];
    fm.face = int(f);
    fm.frame = FaceFrame::of(mesh, int(f));
    fm.area = face.area;
    fm.unit = r.unit;
    fm.normal = face.normal;
    fm.area_tol = params.area_tolerance * face.area / (r.unit * r.unit);
    fm.diagonal = r.diagonal;
    std::vector<P2> corners;
    std::vector<std::pair<P2, P2>> boundary;
    for (const auto& loop : face.loops) {
      std::vector<Point2> pts;
      for (size_t i = 0; i < loop.size(); ++i) {
        const P2 q = fm.local(mesh.vertices[loop[i]]);
        pts.emplace_back(q.x, q.y);
        corners.push_back(q);
        fm.corners3.emplace(std::pair<double, double>(q.x, q.y), mesh.vertices[loop[i]]);
        fm.edges3.push_back({mesh.vertices[loop[i]], mesh.vertices[loop[(i + 1) % loop.size()]]});
      }
      for (size_t i = 0; i < pts.size(); ++i) {
        const Point2& a = pts[i];
        const Point2& b = pts[(i + 1) % pts.size()];
        if (a == b) continue;
        auto id = fm.cdt.insert_constraint(a, b);
        fm.kind[id.vl_ptr()] = kBoundary;
        boundary.push_back({approx(a), approx(b)});
        ++fm.constraint_segments;
      }
    }
    // Curve end points: onto a face corner within `snap`, else onto an earlier end point
    // within `snap` (the nearest). The earlier ones are bucketed in a grid over the corners' box, about one
    // per cell, each listed in every cell its snap square overlaps: the cell of a point
    // lists every earlier end point within `snap` of it.
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (const P2& c : corners) {
      x0 = std::min(x0, c.x); y0 = std::min(y0, c.y);
      x1 = std::max(x1, c.x); y1 = std::max(y1, c.y);
    }
    const int side = std::max(1, int(std::sqrt(2.0 * double(face_curves[f].size()))));
    UniformGrid grid(x0, y0, std::max((x1 - x0) / side, snap), std::max((y1 - y0) / side, snap), side, side);
    std::vector<P2> ends;
    auto snapped = [&](P2 q) {
      for (const P2& c : corners)
        if (dist2(c, q) <= snap * snap) return c;
      int nearest = -1;
      for (int e : grid.at(q.x, q.y))
        if (dist2(ends[e], q) <= snap * snap && (nearest < 0 || dist2(ends[e], q) < dist2(ends[nearest], q))) nearest = e;
      if (nearest >= 0) return ends[nearest];
      grid.insert(int(ends.size()), q.x - snap, q.y - snap, q.x + snap, q.y + snap);
      ends.push_back(q);
      return q;
    };
    // Curves after end-point snapping; those along a boundary edge (within `snap`) are
    // dropped: the boundary is already a constraint.
    struct Seg { P2 a, b; Point2 ea, eb; char kind; };
    std::vector<Seg> segs;
    if (params.conform_to_curves)
      for (const Curve* c : face_curves[f]) {
        const P2 a = snapped(fm.local(c->a)), b = snapped(fm.local(c->b));
        bool drop = dist2(a, b) <= snap * snap;
        for (size_t i = 0; i < boundary.size() && !drop; ++i)
          drop = seg_dist(a, boundary[i].first, boundary[i].second) <= snap &&
                 seg_dist(b, boundary[i].first, boundary[i].second) <= snap;
        if (drop) { ++fm.curves_dropped; continue; }
        segs.push_back({a, b, Point2(a.x, a.y), Point2(b.x, b.y), c->order == Order::d0 ? kD0 : kSmooth});
      }
    // Curves that should lie on one line (several surfaces through one contact edge, pieces
    // of one shadow line) miss each other by roundings and would cross at tiny angles into
    // zero-area slivers. So: clusters of near-collinear segments (both end points within
    // `snap` of the line of the cluster's longest segment), one exact line per cluster, and
    // every end point moved exactly onto its cluster's line — at its exact crossing with a
    // boundary edge or another cluster's line that passes within `snap` (a T-junction or a
    // corner a rounding apart).
    std::sort(segs.begin(), segs.end(), [](const Seg& x, const Seg& y) { return dist2(x.a, x.b) > dist2(y.a, y.b); });
    struct Cluster { P2 a, b; K::Line_2 line; };
    std::vector<Cluster> clusters;
    std::vector<int> cluster_of(segs.size());
    auto line_dist = [](P2 p, P2 a, P2 b) { return std::fabs(cross2(a, b, p)) / std::sqrt(dist2(a, b)); };
    for (size_t i = 0; i < segs.size(); ++i) {
      int found = -1;
      for (size_t k = 0; k < clusters.size() && found < 0; ++k)
        if (line_dist(segs[i].a, clusters[k].a, clusters[k].b) <= snap && line_dist(segs[i].b, clusters[k].a, clusters[k].b) <= snap)
          found = int(k);
      if (found < 0) {
        found = int(clusters.size());
        clusters.push_back({segs[i].a, segs[i].b, K::Line_2(Point2(segs[i].a.x, segs[i].a.y), Point2(segs[i].b.x, segs[i].b.y))});
      }
      cluster_of[i] = found;
    }
    // One exact point per (snapped) end point, shared by every segment ending there: the
    // crossing of the first two lines through it (a boundary edge first, then clusters in
    // order), or the projection onto the only one.
    std::map<std::pair<double, double>, Point2> canonical;
    auto canonical_point = [&](P2 e) {
      auto found = canonical.find({e.x, e.y});
      if (found != canonical.end()) return found->second;
      std::vector<K::Line_2> lines;
      for (size_t k = 0; k < boundary.size() && lines.empty(); ++k)
        if (seg_dist(e, boundary[k].first, boundary[k].second) <= snap)
          lines.emplace_back(Point2(boundary[k].first.x, boundary[k].first.y), Point2(boundary[k].second.x, boundary[k].second.y));
      std::vector<char> seen(clusters.size(), 0);
      for (size_t k = 0; k < segs.size(); ++k)
        if (!seen[cluster_of[k]] && seg_dist(e, segs[k].a, segs[k].b) <= snap) {
          seen[cluster_of[k]] = 1;
          lines.push_back(clusters[cluster_of[k]].line);
        }
      Point2 q(e.x, e.y);
      bool crossed = false;
      for (size_t i = 0; i < lines.size() && !crossed; ++i)
        for (size_t j = i + 1; j < lines.size() && !crossed; ++j) {
          if (CGAL::parallel(lines[i], lines[j])) continue;
          if (auto x = CGAL::intersection(lines[i], lines[j]))
            if (const Point2* p = boost::get<Point2>(&*x); p && dist2(approx(*p), e) <= 4 * snap * snap) {
              q = *p;
              crossed = true;
            }
        }
      if (!crossed && !lines.empty()) q = lines[0].projection(q);
      canonical.emplace(std::pair<double, double>(e.x, e.y), q);
      return q;
    };
    for (Seg& sg : segs) {
      sg.ea = canonical_point(sg.a);
      sg.eb = canonical_point(sg.b);
    }
    for (const Seg& sg : segs) {
      if (sg.ea == sg.eb) { ++fm.curves_dropped; continue; }
      auto id = fm.cdt.insert_constraint(sg.ea, sg.eb);
      if (id.vl_ptr()) {
        // A segment on both a D0 and a smooth curve is D0 (the jump wins).
        auto [it, fresh] = fm.kind.emplace(id.vl_ptr(), sg.kind);
        if (!fresh && sg.kind == kD0) it->second = kD0;
      }
      ++fm.constraint_segments;
    }
    fm.mark();
  });
}

}  // namespace penumbra::mesher
