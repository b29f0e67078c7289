// The discontinuity-conforming mesh: per face a CGAL constrained Delaunay triangulation
// (Constrained_triangulation_plus_2 over Epeck with exact intersections, so crossing and
// overlapping constraints are split at exact points) of the face's loops and its curves,
// refined by longest-edge bisection — first to a base size, then where linear interpolation
// misses the light — in global rounds, largest error first, within the element budget.
#include "penumbra/radiosity/discontinuity_mesh.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>

namespace penumbra {
namespace {

using K = CGAL::Epeck;
using Point2 = K::Point_2;

struct VInfo {
  double value = 0;
  bool has_value = false;
  bool on_d0 = false;   // an end of a constrained edge that lies on a D0 curve
  bool on_boundary = false;  // on the face's boundary, where the light may be evaluated as 0
};
struct FInfo {
  int nesting = -1;     // boundary crossings from the infinite face; odd: inside the face
  const void* key[3] = {nullptr, nullptr, nullptr};  // the vertices the estimate below is for
  double err = 0;       // absolute interpolation error estimate
  int node[3] = {-1, -1, -1};
  bool in_domain() const { return nesting > 0 && nesting % 2 == 1; }
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VInfo, K>;
using Fb0 = CGAL::Triangulation_face_base_with_info_2<FInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fb0>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_intersections_tag>;
using CDTP = CGAL::Constrained_triangulation_plus_2<CDT>;
using FaceH = CDTP::Face_handle;
using VertexH = CDTP::Vertex_handle;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

struct P2 {
  double x = 0, y = 0;
};
P2 approx(const Point2& p) { return {CGAL::to_double(p.x()), CGAL::to_double(p.y())}; }
double cross2(P2 a, P2 b, P2 c) { return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y); }
double dist2(P2 a, P2 b) { return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y); }

// Distance from p to segment ab.
double seg_dist(P2 p, P2 a, P2 b) {
  const double l2 = dist2(a, b);
  double t = l2 > 0 ? ((p.x - a.x) * (b.x - a.x) + (p.y - a.y) * (b.y - a.y)) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::sqrt(dist2(p, {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}));
}

// How far towards the centroid a node's light sample moves: past the σ-aspect graph's
// snap-rounding pixel (1e-9 × diagonal; closer to a curve its regions are unreliable), yet a
// small part of the element.
double inward_fraction(double to_centroid, double diagonal) {
  return to_centroid > 0 ? std::clamp(1e-7 * diagonal / to_centroid, 1e-6, 0.05) : 0.0;
}

enum ConstraintKind : char { kBoundary = 0, kD0 = 1, kSmooth = 2 };

// The mesher works in each face's frame in units of the scene's diagonal, every input
// coordinate rounded to a multiple of 2^-40 (9e-13 of the diagonal, far below the 1e-9 snap;
// interior nodes are off their exact place by at most half of that).
// A scene scaled, rotated or moved then gives the mesher the same numbers (its vertices differ
// from the original's by roundings, ~1e-16 of their magnitude, which this grid absorbs unless
// a coordinate straddles a grid boundary), so every exact predicate — the Delaunay
// triangulation of the many co-circular points a bisected rectangle has — and every tie
// among equal priorities goes the same way: the mesh is the same mesh. In scene units the
// Delaunay flips and the budget's cut through equal-length elements followed the roundings
// (Cornell box scaled by 1e-3: 4,628 elements against 4,621, pixels off by up to 16%).
// The grid does not reach the output: nodes at the face's corners take the corners' own
// positions and nodes on its boundary are put back onto its edges, so the elements still
// tile the face to roundings (a thin face's area would otherwise be off by its perimeter
// times the grid).
double on_grid(double x) { return std::ldexp(std::nearbyint(std::ldexp(x, 40)), -40); }

// Priorities to 20 significant bits, for the same reason: the light at a point of the scaled
// scene differs from the original's by roundings, and ranking by those roundings would break
// ties (uniform light, symmetric elements) differently.
double coarse(double x) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  int e;
  const double m = std::frexp(x, &e);
  return std::ldexp(std::nearbyint(std::ldexp(m, 20)), e - 20);
}

// One face: its triangulation and what the refinement needs to know about it.
struct FaceMesher {
  int face = -1;
  FaceFrame frame;
  CDTP cdt;
  std::unordered_map<const void*, char> kind;   // constraint (vertex list) → ConstraintKind
  double area = 0, area_tol = 0, diagonal = 1;  // in the mesher's units (diagonal = 1)
  double unit = 1;                                // the scene's diagonal: one mesher unit
  Vec3 normal;
  std::map<std::pair<double, double>, Vec3> corners3;   // grid position → the exact corner
  std::vector<std::pair<Vec3, Vec3>> edges3;             // the face's edges, exact
  size_t constraint_segments = 0, curves_dropped = 0, elements = 0;
  size_t evaluations = 0, steps = 0;
  double max_value = 0;
  std::vector<FaceH> domain;   // in-domain finite faces, after mark()

  // Odd count of boundary constraints through the edge (overlapping loops cancel), and
  // whether a D0 curve runs along it.
  void classify(FaceH f, int i, bool& toggles, bool& d0) {
    toggles = d0 = false;
    if (!cdt.is_constrained(CDTP::Edge(f, i))) return;
    VertexH va = f->vertex(CDTP::cw(i)), vb = f->vertex(CDTP::ccw(i));
    int boundary = 0;
    for (auto it = cdt.contexts_begin(va, vb); it != cdt.contexts_end(va, vb); ++it) {
      auto found = kind.find(it->id().vl_ptr());
      if (found == kind.end()) continue;
      if (found->second == kBoundary) ++boundary;
      if (found->second == kD0) d0 = true;
    }
    toggles = boundary % 2 == 1;
  }
  bool is_d0(FaceH f, int i) {
    bool t, d;
    classify(f, i, t, d);
    return d;
  }

  // Flood fill from the infinite face, counting boundary crossings; D0 flags on vertices.
  void mark() {
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting = -1;
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
      v->info().on_d0 = v->info().on_boundary = false;
    std::deque<FaceH> queue;
    cdt.infinite_face()->info().nesting = 0;
    queue.push_back(cdt.infinite_face());
    while (!queue.empty()) {
      FaceH f = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        FaceH n = f->neighbor(i);
        bool toggles, d0;
        classify(f, i, toggles, d0);
        if (d0) {
          f->vertex(CDTP::cw(i))->info().on_d0 = true;
          f->vertex(CDTP::ccw(i))->info().on_d0 = true;
        }
        if (toggles) {
          f->vertex(CDTP::cw(i))->info().on_boundary = true;
          f->vertex(CDTP::ccw(i))->info().on_boundary = true;
        }
        if (n->info().nesting != -1) continue;
        n->info().nesting = f->info().nesting + (toggles ? 1 : 0);
        // Breadth first within a level: same-level neighbours go first.
        if (toggles) queue.push_back(n); else queue.push_front(n);
      }
    }
    domain.clear();
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
      if (f->info().in_domain()) domain.push_back(f);
    elements = domain.size();
  }

  // A Steiner point a rounding beside a constrained edge goes exactly onto it (else it
  // would make a second vertex at the same rounded place and slivers); one a rounding from a
  // vertex is skipped.
  // A refinement point within `snap` of a vertex is not inserted; within `snap` of a
  // constrained edge it is moved exactly onto that edge's line. The edge may belong to a
  // neighbour of the triangle holding the point (a point a rounding beside a D0 line falls
  // into the thin triangle between the line and an earlier such point): left there, the
  // points would grow a row of zero-area slivers along the line, and the nodes on it would
  // lose their copy on the sliver side.
  void insert_steiner(Point2 p, double snap) {
    CDTP::Locate_type lt;
    int li;
    FaceH fh = cdt.locate(p, lt, li);
    if (lt == CDTP::VERTEX) return;
    if (lt == CDTP::FACE && !cdt.is_infinite(fh)) {
      const P2 q = approx(p);
      std::vector<FaceH> near{fh};
      for (int i = 0; i < 3; ++i) {
        auto fc = cdt.incident_faces(fh->vertex(i)), done = fc;
        do if (!cdt.is_infinite(fc)) near.push_back(fc); while (++fc != done);
      }
      double best = snap;
      const Point2* a = nullptr;
      const Point2* b = nullptr;
      for (FaceH g : near)
        for (int i = 0; i < 3; ++i) {
          if (dist2(q, pt(g, i)) <= snap * snap) return;
          if (!cdt.is_constrained(CDTP::Edge(g, i))) continue;
          const double d = seg_dist(q, pt(g, CDTP::cw(i)), pt(g, CDTP::ccw(i)));
          if (d <= best) {
            best = d;
            a = &g->vertex(CDTP::cw(i))->point();
            b = &g->vertex(CDTP::ccw(i))->point();
          }
        }
      if (a) p = K::Line_2(*a, *b).projection(p);
    }
    cdt.insert(p);
  }

  P2 pt(FaceH f, int i) const { return approx(f->vertex(i)->point()); }
  double area_of(FaceH f) const { return 0.5 * cross2(pt(f, 0), pt(f, 1), pt(f, 2)); }
  double scene_area(FaceH f) const { return area_of(f) * unit * unit; }
  P2 local(Vec3 x) const {
    const auto q = frame.to2(x);
    return {on_grid(q[0] / unit), on_grid(q[1] / unit)};
  }
  Vec3 to3(P2 q) const { return frame.to3(q.x * unit, q.y * unit); }
  // Where a vertex of the triangulation goes in the scene (see on_grid).
  Vec3 place(VertexH v) const {
    const P2 q = approx(v->point());
    if (auto c = corners3.find({q.x, q.y}); c != corners3.end()) return c->second;
    const Vec3 p = to3(q);
    if (!v->info().on_boundary) return p;
    double best = INFINITY;
    Vec3 out = p;
    for (const auto& [a, b] : edges3) {
      const Vec3 ab = b - a;
      const double l2 = dot(ab, ab);
      const double t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
      const Vec3 x = a + t * ab;
      if (const double d = length(p - x); d < best) { best = d; out = x; }
    }
    return out;
  }
};

struct Candidate {
  double priority;
  int face;
  Point2 split;
};

// The split point of a triangle: the midpoint of its longest edge, exact on constrained
// edges (so it splits the constraint instead of landing a rounding beside it).
Point2 split_point(FaceMesher& fm, FaceH f, double& longest) {
  int best = 0;
  longest = -1;
  for (int i = 0; i < 3; ++i) {
    const double l = dist2(fm.pt(f, CDTP::cw(i)), fm.pt(f, CDTP::ccw(i)));
    if (l > longest) { longest = l; best = i; }
  }
  longest = std::sqrt(longest);
  const Point2& a = f->vertex(CDTP::cw(best))->point();
  const Point2& b = f->vertex(CDTP::ccw(best))->point();
  if (fm.cdt.is_constrained(CDTP::Edge(f, best))) return CGAL::midpoint(a, b);
  const P2 pa = approx(a), pb = approx(b);
  return Point2(0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y));
}

using LightFn = std::function<double(int, Vec3)>;

// Absolute error of linear interpolation over f: at the edge midpoints and the centroid.
// Values at vertices on a D0 curve or on the face boundary (and the samples) are taken a
// hair inside f: across D0 curves the light jumps and f interpolates its own side's limit;
// exactly on a face's edge the light can come out as that of the grazing neighbour face (0
// on the top of a block: the block's side face lies in the horizon plane).
double element_error(FaceMesher& fm, FaceH f, const LightFn& light) {
  P2 p[3];
  for (int i = 0; i < 3; ++i) p[i] = fm.pt(f, i);
  const P2 c{(p[0].x + p[1].x + p[2].x) / 3, (p[0].y + p[1].y + p[2].y) / 3};
  auto eval = [&](P2 q) {
    ++fm.evaluations;
    const double l = light(fm.face, fm.to3(q));
    fm.max_value = std::max(fm.max_value, l);
    return l;
  };
  auto inside = [&](P2 q) {
    const double t = inward_fraction(std::sqrt(dist2(q, c)), fm.diagonal);
    return P2{q.x + t * (c.x - q.x), q.y + t * (c.y - q.y)};
  };
  double val[3];
  for (int i = 0; i < 3; ++i) {
    VInfo& vi = f->vertex(i)->info();
    if (vi.on_d0 || vi.on_boundary) {
      val[i] = eval(inside(p[i]));
    } else {
      if (!vi.has_value) { vi.value = eval(p[i]); vi.has_value = true; }
      val[i] = vi.value;
    }
  }
  double err = std::fabs(eval(c) - (val[0] + val[1] + val[2]) / 3);
  for (int i = 0; i < 3; ++i) {
    const int a = CDTP::cw(i), b = CDTP::ccw(i);
    const P2 m{0.5 * (p[a].x + p[b].x), 0.5 * (p[a].y + p[b].y)};
    err = std::max(err, std::fabs(eval(inside(m)) - 0.5 * (val[a] + val[b])));
  }
  return err;
}

struct Refiner {
  const Polyhedra& mesh;
  std::vector<FaceMesher> faces;
  double diagonal = 1;  // in the mesher's units
  double snap = 0;
  double unit = 1;      // the scene's diagonal

  // Rounds of global selection: every face lists its candidates (in parallel), the best
  // `batch` over all faces are inserted (in parallel per face), until no candidate is left
  // or the element budget is spent.
  template <class Priority>
  size_t rounds(size_t budget, const Priority& priority) {
    return rounds(budget, priority, [](FaceMesher& fm, FaceH f) { double l; return split_point(fm, f, l); });
  }
  template <class Priority, class Split>
  size_t rounds(size_t budget, const Priority& priority, const Split& split) {
    size_t steps = 0, last_elements = 0;
    for (int round = 0; round < 10000; ++round) {
      std::vector<std::vector<Candidate>> per_face(faces.size());
      tbb::parallel_for(size_t(0), faces.size(), [&](size_t k) {
        FaceMesher& fm = faces[k];
        for (FaceH f : fm.domain) {
          const double pr = coarse(priority(fm, f));
          if (pr <= 1) continue;
          per_face[k].push_back({pr, int(k), split(fm, f)});
        }
      });
      std::vector<Candidate> all;
      for (auto& v : per_face) for (auto& c : v) all.push_back(std::move(c));
      size_t elements = 0;
      for (const FaceMesher& fm : faces) elements += fm.elements;
      // Stop when nothing is left to split, the budget is spent, or the last round changed
      // nothing (every split point already a vertex).
      if (all.empty() || elements + 2 > budget || elements == last_elements) break;
      last_elements = elements;
      const size_t batch = std::min({all.size(), std::max<size_t>(1, (budget - elements) / 2),
                                     std::max<size_t>(32, elements / 5)});
      std::nth_element(all.begin(), all.begin() + (batch - 1), all.end(),
                       [](const Candidate& a, const Candidate& b) { return a.priority > b.priority; });
      all.resize(batch);
      std::vector<std::vector<Point2>> inserts(faces.size());
      for (auto& c : all) inserts[c.face].push_back(std::move(c.split));
      steps += batch;
      tbb::parallel_for(size_t(0), faces.size(), [&](size_t k) {
        if (inserts[k].empty()) return;
        for (const Point2& p : inserts[k]) faces[k].insert_steiner(p, snap);
        faces[k].steps += inserts[k].size();
        faces[k].mark();
      });
    }
    return steps;
  }
};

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
    // within `snap` (a hash grid of snap-sized cells).
    std::map<std::pair<long long, long long>, std::vector<P2>> grid;
    auto cell = [&](P2 q) { return std::pair<long long, long long>(std::floor(q.x / snap), std::floor(q.y / snap)); };
    auto snapped = [&](P2 q) {
      for (const P2& c : corners)
        if (dist2(c, q) <= snap * snap) return c;
      const auto [cx, cy] = cell(q);
      for (long long dx = -1; dx <= 1; ++dx)
        for (long long dy = -1; dy <= 1; ++dy) {
          auto it = grid.find({cx + dx, cy + dy});
          if (it == grid.end()) continue;
          for (const P2& e : it->second)
            if (dist2(e, q) <= snap * snap) return e;
        }
      grid[cell(q)].push_back(q);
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

DiscontinuityMesh assemble(Refiner& r, std::chrono::steady_clock::time_point t0) {
  DiscontinuityMesh out;
  const size_t nf = r.faces.size();
  std::vector<std::vector<MeshNode>> nodes(nf);
  std::vector<std::vector<MeshElement>> elements(nf);
  std::vector<size_t> duplicated(nf, 0), dropped(nf, 0);
  std::vector<double> dropped_area(nf, 0);
  tbb::parallel_for(size_t(0), nf, [&](size_t k) {
    FaceMesher& fm = r.faces[k];
    for (FaceH f : fm.domain)
      for (int i = 0; i < 3; ++i) f->info().node[i] = -1;
    auto keep = [&](FaceH f) { return f->info().in_domain() && fm.area_of(f) >= std::max(fm.area_tol, 0.0) && fm.area_of(f) > 0; };
    std::map<std::pair<double, double>, int> smooth_nodes;
    // Around each vertex, the incident in-domain faces in fans separated by D0 edges and by
    // the outside; one node per fan that holds a kept element.
    for (auto v = fm.cdt.finite_vertices_begin(); v != fm.cdt.finite_vertices_end(); ++v) {
      std::vector<FaceH> around;
      auto fc = fm.cdt.incident_faces(v), done = fc;
      do around.push_back(fc); while (++fc != done);
      const size_t m = around.size();
      std::vector<char> cut(m, 0);   // cut[j]: a separator between around[j] and around[j+1]
      bool any_cut = false, any_in = false;
      for (size_t j = 0; j < m; ++j) {
        FaceH a = around[j], b = around[(j + 1) % m];
        any_in |= a->info().in_domain();
        if (!a->info().in_domain() || !b->info().in_domain()) { cut[j] = 1; any_cut = true; continue; }
        const int iv = a->index(v);
        const int e = a->neighbor(CDTP::ccw(iv)) == b ? CDTP::ccw(iv) : CDTP::cw(iv);
        if (fm.is_d0(a, e)) { cut[j] = 1; any_cut = true; }
      }
      if (!any_in) continue;
      size_t start = 0;
      if (any_cut) while (!cut[(start + m - 1) % m]) ++start;  // begin right after a cut
      int node = -1, fans_with_nodes = 0;
      const P2 q = approx(v->point());
      for (size_t s = 0; s < m; ++s) {
        const size_t j = (start + s) % m;
        FaceH a = around[j];
        if (a->info().in_domain() && keep(a)) {
          if (node < 0) {
            // Two vertices a rounding apart (crossings of three curves computed from different
            // pairs) round to one position: off D0 curves the light is continuous there, so
            // they are one node.
            auto same = v->info().on_d0 ? smooth_nodes.end() : smooth_nodes.find({q.x, q.y});
            if (same != smooth_nodes.end()) {
              node = same->second;
            } else {
              node = int(nodes[k].size());
              nodes[k].push_back({fm.place(v), int(k)});
              if (!v->info().on_d0) smooth_nodes.emplace(std::pair<double, double>(q.x, q.y), node);
            }
            ++fans_with_nodes;
          }
          a->info().node[a->index(v)] = node;
        }
        if (cut[j]) node = -1;
      }
      if (v->info().on_d0 && fans_with_nodes > 1) duplicated[k] += fans_with_nodes - 1;
    }
    for (FaceH f : fm.domain) {
      if (!keep(f)) { ++dropped[k]; dropped_area[k] += std::max(fm.scene_area(f), 0.0); continue; }
      // The area of the placed nodes' triangle (they tile the face, see place()).
      const std::array<int, 3> n{f->info().node[0], f->info().node[1], f->info().node[2]};
      const Vec3 a = nodes[k][n[0]].position, b = nodes[k][n[1]].position, c = nodes[k][n[2]].position;
      elements[k].push_back({n, int(k), 0.5 * dot(cross(b - a, c - a), fm.normal)});
    }
  });
  out.face_elements.resize(nf);
  for (size_t k = 0; k < nf; ++k) {
    const int base = int(out.nodes.size());
    out.nodes.insert(out.nodes.end(), nodes[k].begin(), nodes[k].end());
    for (MeshElement e : elements[k]) {
      for (int& n : e.nodes) n += base;
      out.face_elements[k].push_back(int(out.elements.size()));
      out.elements.push_back(e);
    }
    out.stats.constraint_segments += r.faces[k].constraint_segments;
    out.stats.d0_duplicated_nodes += duplicated[k];
    out.stats.refinement_steps += r.faces[k].steps;
    out.stats.light_evaluations += r.faces[k].evaluations;
    out.stats.curves_dropped += r.faces[k].curves_dropped;
    out.stats.dropped_elements += dropped[k];
    out.stats.dropped_area += dropped_area[k];
  }
  out.stats.nodes = out.nodes.size();
  out.stats.elements = out.elements.size();
  out.stats.seconds = seconds_since(t0);
  return out;
}

}  // namespace

Vec3 node_sample_point(const DiscontinuityMesh& dmesh, int element, int corner, double diagonal) {
  const MeshElement& e = dmesh.elements[element];
  const Vec3 x = dmesh.nodes[e.nodes[corner]].position;
  const Vec3 c = (dmesh.nodes[e.nodes[0]].position + dmesh.nodes[e.nodes[1]].position + dmesh.nodes[e.nodes[2]].position) / 3.0;
  return x + inward_fraction(length(c - x), diagonal) * (c - x);
}

FaceFrame FaceFrame::of(const Polyhedra& mesh, int face) {
  const Face& f = mesh.faces[face];
  FaceFrame fr;
  fr.origin = mesh.vertices[f.loops[0][0]];
  fr.u = normalize(mesh.vertices[f.loops[0][1]] - fr.origin);
  fr.v = cross(f.normal, fr.u);
  return fr;
}

DiscontinuityMesh build_discontinuity_mesh(const Polyhedra& mesh, const std::vector<Curve>& curves,
                                           const std::function<double(int face, Vec3 p)>& light,
                                           const MeshParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  Refiner r{mesh, {}, 1.0};
  r.unit = std::max(mesh.diagonal(), 1e-300);
  r.snap = params.snap * r.diagonal;
  triangulate(r, curves, params);
  const double min_edge = params.min_edge * r.diagonal;
  // Base mesh: longest-edge bisection of elements longer than base_edge × diagonal.
  const double h = params.base_edge * r.diagonal;
  const size_t base_budget = size_t(params.base_budget * double(params.max_elements));
  r.rounds(base_budget, [&](FaceMesher& fm, FaceH f) {
    double l = 0;
    for (int i = 0; i < 3; ++i) l = std::max(l, dist2(fm.pt(f, CDTP::cw(i)), fm.pt(f, CDTP::ccw(i))));
    l = std::sqrt(l);
    return l > min_edge ? l / h : 0.0;
  });
  // Refinement where the light varies: error / (tolerance × the largest light seen).
  double scale = 0, max_error = 0;
  if (light) {
    auto estimate = [&](FaceMesher& fm, FaceH f) {
      FInfo& fi = f->info();
      const void* key[3] = {&*f->vertex(0), &*f->vertex(1), &*f->vertex(2)};
      if (!std::equal(key, key + 3, fi.key)) {
        fi.err = element_error(fm, f, light);
        std::copy(key, key + 3, fi.key);
      }
      return fi.err;
    };
    // Evaluate every element once to know the scale.
    tbb::parallel_for(size_t(0), r.faces.size(), [&](size_t k) {
      for (FaceH f : r.faces[k].domain) estimate(r.faces[k], f);
    });
    for (const FaceMesher& fm : r.faces) scale = std::max(scale, fm.max_value);
    if (scale > 0 && params.tolerance > 0)
      r.rounds(params.max_elements, [&](FaceMesher& fm, FaceH f) {
        const double err = estimate(fm, f);
        if (fm.area_of(f) <= fm.area_tol) return 0.0;
        double l = 0;
        for (int i = 0; i < 3; ++i) l = std::max(l, dist2(fm.pt(f, CDTP::cw(i)), fm.pt(f, CDTP::ccw(i))));
        if (std::sqrt(l) <= min_edge) return 0.0;
        return err / (params.tolerance * scale);
      });
    // Shape: elements with an angle below `min_angle` split at their circumcentre (largest
    // first), within another `quality_budget` × the elements so far: near curves that
    // meet at a small angle no split helps, so this must not eat the whole budget.
    {
      size_t now = 0;
      for (const FaceMesher& fm : r.faces) now += fm.elements;
      const size_t cap = std::min(params.max_elements, now + size_t(params.quality_budget * double(now)));
      const double sin_min = std::sin(params.min_angle * M_PI / 180);
      r.rounds(cap, [&](FaceMesher& fm, FaceH f) {
        P2 p[3];
        for (int i = 0; i < 3; ++i) p[i] = fm.pt(f, i);
        double l[3], longest = 0;
        for (int i = 0; i < 3; ++i) longest = std::max(longest, l[i] = std::sqrt(dist2(p[(i + 1) % 3], p[(i + 2) % 3])));
        if (longest <= 4 * min_edge) return 0.0;
        // sin of the smallest angle = 2·area / (the two longest edges' product).
        std::sort(l, l + 3);
        const double s = std::fabs(cross2(p[0], p[1], p[2])) / (l[1] * l[2]);
        // Among the bad ones the largest first: small angles between curves can't be
        // helped, and the small elements there must not use up the quality budget.
        return s < sin_min ? 1 + longest / r.diagonal : 0.0;
      }, [&](FaceMesher& fm, FaceH f) {
        // Chew/Ruppert: the circumcentre, unless it falls outside the face or inside the
        // diametral circle of a constrained edge nearby — then that edge's midpoint (or the
        // longest edge's).
        double longest;
        const Point2 fallback = split_point(fm, f, longest);
        P2 p[3];
        for (int i = 0; i < 3; ++i) p[i] = fm.pt(f, i);
        const double d = 2 * cross2(p[0], p[1], p[2]);
        if (!(std::fabs(d) > 0)) return fallback;
        const double b2 = (p[1].x - p[0].x) * (p[1].x - p[0].x) + (p[1].y - p[0].y) * (p[1].y - p[0].y);
        const double c2 = (p[2].x - p[0].x) * (p[2].x - p[0].x) + (p[2].y - p[0].y) * (p[2].y - p[0].y);
        const P2 cc{p[0].x + ((p[2].y - p[0].y) * b2 - (p[1].y - p[0].y) * c2) / d,
                    p[0].y + ((p[1].x - p[0].x) * c2 - (p[2].x - p[0].x) * b2) / d};
        if (!std::isfinite(cc.x) || !std::isfinite(cc.y)) return fallback;
        CDTP::Locate_type lt;
        int li;
        const Point2 c(cc.x, cc.y);
        FaceH g = fm.cdt.locate(c, lt, li, f);
        if (lt == CDTP::OUTSIDE_CONVEX_HULL || lt == CDTP::OUTSIDE_AFFINE_HULL || fm.cdt.is_infinite(g) ||
            !g->info().in_domain())
          return fallback;
        for (FaceH h : {g, f})
          for (int i = 0; i < 3; ++i) {
            if (!fm.cdt.is_constrained(CDTP::Edge(h, i))) continue;
            const P2 a = fm.pt(h, CDTP::cw(i)), b = fm.pt(h, CDTP::ccw(i));
            if ((cc.x - a.x) * (cc.x - b.x) + (cc.y - a.y) * (cc.y - b.y) < 0)
              return CGAL::midpoint(h->vertex(CDTP::cw(i))->point(), h->vertex(CDTP::ccw(i))->point());
          }
        return c;
      });
    }
    // The error left: every element's estimate (the last round's new elements too).
    std::vector<double> worst(r.faces.size(), 0);
    tbb::parallel_for(size_t(0), r.faces.size(), [&](size_t k) {
      for (FaceH f : r.faces[k].domain)
        if (r.faces[k].area_of(f) > r.faces[k].area_tol) worst[k] = std::max(worst[k], estimate(r.faces[k], f));
    });
    for (const FaceMesher& fm : r.faces) scale = std::max(scale, fm.max_value);
    if (scale > 0) max_error = *std::max_element(worst.begin(), worst.end()) / scale;
  }
  DiscontinuityMesh out = assemble(r, t0);
  out.stats.max_error_estimate = max_error;
  out.stats.light_scale = scale;
  out.stats.seconds = seconds_since(t0);
  return out;
}

DiscontinuityMesh build_uniform_mesh(const Polyhedra& mesh, size_t target_elements) {
  const auto t0 = std::chrono::steady_clock::now();
  double total = 0;
  for (const Face& f : mesh.faces) total += f.area;
  target_elements = std::max<size_t>(target_elements, 1);
  // Equilateral triangles of side h: area √3/4 h². Longest-edge bisection to h leaves
  // triangles smaller than that, so measure the count and rescale h (count ∝ 1/h²).
  double h = std::sqrt(4 * total / (std::sqrt(3.0) * double(target_elements)));
  DiscontinuityMesh best;
  double best_miss = INFINITY;
  for (int iter = 0; iter < 4; ++iter) {
    Refiner r{mesh, {}, 1.0};
    r.unit = std::max(mesh.diagonal(), 1e-300);
    MeshParams p;
    p.conform_to_curves = false;
    r.snap = p.snap * r.diagonal;
    triangulate(r, {}, p);
    r.rounds(std::numeric_limits<size_t>::max() / 4, [&](FaceMesher& fm, FaceH f) {
      double l = 0;
      for (int i = 0; i < 3; ++i) l = std::max(l, dist2(fm.pt(f, CDTP::cw(i)), fm.pt(f, CDTP::ccw(i))));
      return std::sqrt(l) * r.unit / h;
    });
    DiscontinuityMesh m = assemble(r, t0);
    const double n = double(m.elements.size());
    const double miss = std::fabs(n - double(target_elements)) / double(target_elements);
    if (miss < best_miss) { best_miss = miss; best = std::move(m); }
    if (miss < 0.05) break;
    h *= std::sqrt(n / double(target_elements));
  }
  best.stats.seconds = seconds_since(t0);
  return best;
}

// ---------------------------------------------------------------------------------------
// MeshLocator: per face a uniform grid over the face's 2D bounding box; each cell lists the
// elements whose bounding boxes overlap it.

struct MeshLocator::Impl {
  struct FaceGrid {
    FaceFrame frame;
    double x0 = 0, y0 = 0, cw = 1, ch = 1;
    int nx = 0, ny = 0;
    std::vector<std::vector<int>> cells;        // local element indices
    std::vector<int> elements;                  // global ids
    std::vector<std::array<P2, 3>> tri;
  };
  std::vector<FaceGrid> faces;
};

MeshLocator::~MeshLocator() = default;
MeshLocator::MeshLocator(MeshLocator&&) noexcept = default;

MeshLocator::MeshLocator(const Polyhedra& mesh, const DiscontinuityMesh& dmesh) : impl_(std::make_unique<Impl>()) {
  impl_->faces.resize(mesh.faces.size());
  tbb::parallel_for(size_t(0), mesh.faces.size(), [&](size_t f) {
    Impl::FaceGrid& g = impl_->faces[f];
    g.frame = FaceFrame::of(mesh, int(f));
    if (f >= dmesh.face_elements.size() || dmesh.face_elements[f].empty()) return;
    g.elements = dmesh.face_elements[f];
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int e : g.elements) {
      std::array<P2, 3> t;
      for (int i = 0; i < 3; ++i) {
        const auto q = g.frame.to2(dmesh.nodes[dmesh.elements[e].nodes[i]].position);
        t[i] = {q[0], q[1]};
        lo[0] = std::min(lo[0], q[0]); lo[1] = std::min(lo[1], q[1]);
        hi[0] = std::max(hi[0], q[0]); hi[1] = std::max(hi[1], q[1]);
      }
      g.tri.push_back(t);
    }
    const double w = std::max(hi[0] - lo[0], 1e-300), hgt = std::max(hi[1] - lo[1], 1e-300);
    const double cells = std::max(1.0, double(g.elements.size()) / 2);
    const double s = std::sqrt(w * hgt / cells);
    g.nx = std::clamp(int(std::ceil(w / s)), 1, 1024);
    g.ny = std::clamp(int(std::ceil(hgt / s)), 1, 1024);
    g.x0 = lo[0]; g.y0 = lo[1];
    g.cw = w / g.nx; g.ch = hgt / g.ny;
    g.cells.resize(size_t(g.nx) * g.ny);
    for (size_t k = 0; k < g.tri.size(); ++k) {
      const auto& t = g.tri[k];
      const double ax = std::min({t[0].x, t[1].x, t[2].x}), bx = std::max({t[0].x, t[1].x, t[2].x});
      const double ay = std::min({t[0].y, t[1].y, t[2].y}), by = std::max({t[0].y, t[1].y, t[2].y});
      const int i0 = std::clamp(int((ax - g.x0) / g.cw), 0, g.nx - 1), i1 = std::clamp(int((bx - g.x0) / g.cw), 0, g.nx - 1);
      const int j0 = std::clamp(int((ay - g.y0) / g.ch), 0, g.ny - 1), j1 = std::clamp(int((by - g.y0) / g.ch), 0, g.ny - 1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) g.cells[size_t(j) * g.nx + i].push_back(int(k));
    }
  });
}

namespace {
// Barycentrics of q in t (2D).
std::array<double, 3> bary(const std::array<P2, 3>& t, P2 q) {
  const double d = cross2(t[0], t[1], t[2]);
  const double b0 = cross2(q, t[1], t[2]) / d, b1 = cross2(t[0], q, t[2]) / d;
  return {b0, b1, 1 - b0 - b1};
}
// The point of t closest to q, as barycentrics.
std::array<double, 3> closest(const std::array<P2, 3>& t, P2 q, double& d2) {
  auto b = bary(t, q);
  if (b[0] >= 0 && b[1] >= 0 && b[2] >= 0) { d2 = 0; return b; }
  d2 = INFINITY;
  std::array<double, 3> best{1, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const P2 a = t[i], c = t[(i + 1) % 3];
    const double l2 = dist2(a, c);
    const double s = l2 > 0 ? std::clamp(((q.x - a.x) * (c.x - a.x) + (q.y - a.y) * (c.y - a.y)) / l2, 0.0, 1.0) : 0.0;
    const double dd = dist2(q, {a.x + s * (c.x - a.x), a.y + s * (c.y - a.y)});
    if (dd < d2) {
      d2 = dd;
      best = {0, 0, 0};
      best[i] = 1 - s;
      best[(i + 1) % 3] = s;
    }
  }
  return best;
}
}  // namespace

int MeshLocator::locate(int face, Vec3 p, std::array<double, 3>& barycentric) const {
  if (face < 0 || face >= int(impl_->faces.size())) return -1;
  const Impl::FaceGrid& g = impl_->faces[face];
  if (g.elements.empty()) return -1;
  const auto q2 = g.frame.to2(p);
  const P2 q{q2[0], q2[1]};
  const int i = std::clamp(int(std::floor((q.x - g.x0) / g.cw)), 0, g.nx - 1);
  const int j = std::clamp(int(std::floor((q.y - g.y0) / g.ch)), 0, g.ny - 1);
  int best = -1;
  double best_min = -INFINITY;
  std::array<double, 3> best_b{};
  for (int k : g.cells[size_t(j) * g.nx + i]) {
    const auto b = bary(g.tri[k], q);
    const double mn = std::min({b[0], b[1], b[2]});
    if (mn > best_min) { best_min = mn; best = k; best_b = b; }
    if (mn >= 0) break;
  }
  if (best < 0 || best_min < -1e-9) {
    // A rounding outside (or in a dropped sliver): the nearest element, clamped.
    double best_d = INFINITY;
    for (size_t k = 0; k < g.tri.size(); ++k) {
      double d2;
      const auto b = closest(g.tri[k], q, d2);
      if (d2 < best_d) { best_d = d2; best = int(k); best_b = b; }
    }
  } else if (best_min < 0) {
    for (double& b : best_b) b = std::max(b, 0.0);
    const double s = best_b[0] + best_b[1] + best_b[2];
    for (double& b : best_b) b /= s;
  }
  barycentric = best_b;
  return g.elements[best];
}

}  // namespace penumbra
