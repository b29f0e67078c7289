#include "penumbra/aspect/aspect_graph.hpp"

#include <CGAL/Arr_consolidated_curve_data_traits_2.h>
#include <CGAL/Arr_extended_dcel.h>
#include <CGAL/Arr_landmarks_point_location.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <tuple>

#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/face_crossings.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/process_cpu.hpp"
#include "penumbra/aspect/snap_rounding.hpp"
#include "penumbra/aspect/uniform_grid.hpp"
#include "penumbra/aspect/winding.hpp"
#include "penumbra/aspect/seconds_since.hpp"

namespace penumbra {
namespace {

using K = CGAL::Epeck;
using SegmentTraits = CGAL::Arr_segment_traits_2<K>;
// Every arrangement edge carries the indices of the curves it lies on (-1: the face's own
// boundary), merged where curves overlap.
using Traits = CGAL::Arr_consolidated_curve_data_traits_2<SegmentTraits, int>;
using Dcel = CGAL::Arr_face_extended_dcel<Traits, int>;  // face data: region id, or -1 outside
using Arrangement = CGAL::Arrangement_2<Traits, Dcel>;
using PointLocation = CGAL::Arr_landmarks_point_location<Arrangement>;
using Point2 = K::Point_2;
using Segment2 = K::Segment_2;

// Whether q lies inside a face's loops (outer CCW, holes CW) in 2D.
bool inside_loops(const std::vector<std::vector<Vec2>>& loops, Vec2 q) { return winding_number_of_loops(loops, q) != 0; }

}  // namespace

// Point location in floating point with an exact fallback. CGAL's landmark location on the
// lazy exact kernel costs most of a query (reference counting of lazy handles); but a point
// farther than `tol` from every edge of the region that holds it can be placed by a winding
// number in doubles. Regions' boundaries (outer and inner CCBs) are kept as polygons of
// rounded vertices, bucketed in a grid by their boxes; a query tests the candidates of its
// cell and answers only when one contains it with every edge farther than tol (rounding of
// the vertices and of the query is ~1e-16 of the coordinates; tol is 1e-10 of the scene's
// diagonal), else the exact location decides.
struct FastLocator {
  struct Poly {
    int region;
    double x0, y0, x1, y1;
    std::vector<Vec2> pts;       // every CCB, each closed by repeating its first point
  };
  std::vector<Poly> polys;
  double tol = 0;
  UniformGrid grid;   // the polygons by their boxes, widened by tol

  void build(const Arrangement& arr, double tolerance) {
    tol = tolerance;
    double X0 = INFINITY, Y0 = INFINITY, X1 = -INFINITY, Y1 = -INFINITY;
    for (auto fit = arr.faces_begin(); fit != arr.faces_end(); ++fit) {
      if (fit->is_unbounded() || fit->data() < 0) continue;
      Poly p{fit->data(), INFINITY, INFINITY, -INFINITY, -INFINITY, {}};
      auto add_ccb = [&](Arrangement::Ccb_halfedge_const_circulator start) {
        auto c = start;
        const size_t first = p.pts.size();
        do {
          const Vec2 q{CGAL::to_double(c->source()->point().x()), CGAL::to_double(c->source()->point().y())};
          p.pts.push_back(q);
          p.x0 = std::min(p.x0, q.x); p.y0 = std::min(p.y0, q.y); p.x1 = std::max(p.x1, q.x); p.y1 = std::max(p.y1, q.y);
        } while (++c != start);
        p.pts.push_back(p.pts[first]);
        p.pts.push_back({NAN, NAN});  // separator
      };
      add_ccb(fit->outer_ccb());
      for (auto h = fit->inner_ccbs_begin(); h != fit->inner_ccbs_end(); ++h) add_ccb(*h);
      X0 = std::min(X0, p.x0); Y0 = std::min(Y0, p.y0); X1 = std::max(X1, p.x1); Y1 = std::max(Y1, p.y1);
      polys.push_back(std::move(p));
    }
    if (polys.empty()) return;
    const double side = std::max(X1 - X0, Y1 - Y0);
    const int n = std::clamp(int(std::sqrt(double(polys.size()))) * 2, 1, 512);
    const double cell = std::max(side / n, 1e-300);
    grid = UniformGrid(X0, Y0, cell, cell, n, n);
    for (int k = 0; k < int(polys.size()); ++k) {
      const Poly& p = polys[k];
      grid.insert(k, p.x0 - tol, p.y0 - tol, p.x1 + tol, p.y1 + tol);
    }
  }

  // Region ids are given per face while the faces are arranged in parallel, and made
  // global afterwards.
  void offset_regions(int first) {
    for (Poly& p : polys) p.region += first;
  }

  // The region holding q, or -2 when the floating-point test cannot decide.
  int locate(Vec2 q) const {
    if (grid.empty()) return -2;
    for (int k : grid.at(q.x, q.y)) {
      const Poly& p = polys[k];
      if (q.x < p.x0 - tol || q.x > p.x1 + tol || q.y < p.y0 - tol || q.y > p.y1 + tol) continue;
      int winding = 0;
      for (size_t i = 0; i + 1 < p.pts.size(); ++i) {
        const Vec2 a = p.pts[i], b = p.pts[i + 1];
        if (std::isnan(a.x) || std::isnan(b.x)) continue;
        const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
        const double t = l2 > 0 ? std::clamp(((q.x - a.x) * dx + (q.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
        const double ex = a.x + t * dx - q.x, ey = a.y + t * dy - q.y;
        if (ex * ex + ey * ey <= tol * tol) return -2;  // too near an edge: exact location
        winding += winding_crossing(a, b, q);
      }
      if (winding != 0) return p.region;
    }
    return -2;
  }
};

// A lit face's arrangement, in plane coordinates in units of the scene's diagonal: the
// snap-rounding grid (a power of two) is then the same for the scene at any scale, and so
// is the arrangement (in scene units the grid's pixel is a power of two of scene units, and
// the Cornell box scaled by 1e3 got 141 regions on its floor against 144).
struct AspectGraph::FaceArrangement {
  Vec3 origin, u, v;
  double unit = 1;  // the scene's diagonal
  std::vector<std::vector<Vec2>> loops;
  Arrangement arr;
  std::unique_ptr<PointLocation> locator;
  FastLocator fast;
  Vec2 to2(Vec3 x) const { const Vec3 d = x - origin; return {dot(d, u) / unit, dot(d, v) / unit}; }
  Vec3 to3(Vec2 q) const { return origin + (q.x * unit) * u + (q.y * unit) * v; }
};

AspectGraph::AspectGraph(AspectGraph&&) noexcept = default;
AspectGraph::~AspectGraph() = default;

bool AspectGraph::lit(int face) const { return face >= 0 && face < int(faces_.size()) && faces_[face]; }

AspectGraph::AspectGraph(const Polyhedra& mesh, const LightPolygon& light, const ProgressCallback& progress)
    : AspectGraph(mesh, light, AspectGraphOptions{}, progress) {}

AspectGraph::AspectGraph(const Polyhedra& mesh, const LightPolygon& light, const AspectGraphOptions& options,
                         const ProgressCallback& progress)
    : mesh_(mesh), light_(light), chord_band_(options.eee.chord_tolerance * mesh.diagonal()) {
  auto report = [&](const char* stage, long long done, long long total) {
    if (progress) progress(stage, done, total);
  };
  report("cast", 0, 1);
  auto t0 = std::chrono::steady_clock::now();
  double cpu0 = process_cpu_seconds();
  stats_.construction = options.construction;
  if (options.construction == Construction::sweep) {
    curves_ = cast_swept_surfaces(mesh, light, options.eee, &stats_.cast, &stats_.sweep);
  } else {
    curves_ = cast_ev_surfaces(mesh, light, &stats_.cast);
    const auto eee = cast_eee_surfaces(mesh, light, options.eee, &stats_.cast);
    curves_.insert(curves_.end(), eee.begin(), eee.end());
    const auto crossings = cast_face_crossings(mesh, light, &stats_.cast);
    curves_.insert(curves_.end(), crossings.begin(), crossings.end());
  }
  // Where σ's plane cuts a receiver (both constructions: a property of the faces, not a
  // visual event surface).
  const auto cuts = cast_light_plane_cuts(mesh, light, &stats_.cast);
  curves_.insert(curves_.end(), cuts.begin(), cuts.end());
  stats_.curves = curves_.size();
  stats_.seconds_cast = seconds_since(t0);
  stats_.cpu_seconds_cast = process_cpu_seconds() - cpu0;
  report("cast", 1, 1);

  // Faces σ can light: not σ, some part in front of σ's plane, facing some point of σ.
  t0 = std::chrono::steady_clock::now();
  cpu0 = process_cpu_seconds();
  const double eps = 1e-9 * std::max(mesh.diagonal(), 1e-300);
  faces_.resize(mesh.faces.size());
  std::vector<std::vector<SnapSegment>> segments(mesh.faces.size());
  std::vector<std::vector<int>> segment_curve(mesh.faces.size());  // -1: the face's boundary
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    const Face& face = mesh.faces[f];
    if (f == light.face) continue;
    bool in_front = false, faces_sigma = false;
    for (const auto& loop : face.loops)
      for (int v : loop) in_front |= light.height(mesh.vertices[v]) > eps;
    for (const Vec3& s : light.hull) faces_sigma |= dot(face.normal, s) - face.offset > eps;
    if (!in_front || !faces_sigma) continue;
    auto fa = std::make_unique<FaceArrangement>();
    fa->origin = mesh.vertices[face.loops[0][0]];
    fa->u = normalize(mesh.vertices[face.loops[0][1]] - fa->origin);
    fa->v = cross(face.normal, fa->u);
    fa->unit = std::max(mesh.diagonal(), 1e-300);
    for (const auto& loop : face.loops) {
      std::vector<Vec2> l2;
      for (int v : loop) l2.push_back(fa->to2(mesh.vertices[v]));
      for (size_t i = 0; i < l2.size(); ++i) {
        const Vec2 a = l2[i], b = l2[(i + 1) % l2.size()];
        segments[f].push_back({a, b});
        segment_curve[f].push_back(-1);
      }
      fa->loops.push_back(std::move(l2));
    }
    faces_[f] = std::move(fa);
    ++stats_.lit_faces;
  }
  for (int ci = 0; ci < int(curves_.size()); ++ci) {
    const Curve& c = curves_[ci];
    if (!lit(c.face)) continue;
    const Vec2 a = faces_[c.face]->to2(c.a), b = faces_[c.face]->to2(c.b);
    if (a.x != b.x || a.y != b.y) {
      segments[c.face].push_back({a, b});
      segment_curve[c.face].push_back(ci);
    }
  }
  // Arrangements (aggregated insertion), then one region per arrangement face inside the
  // scene face, with a sample point found next to one of its edges.
  std::vector<std::vector<Region>> face_regions(mesh.faces.size());
  std::atomic<long long> faces_done{0};
  // CPU nanoseconds per part of the arrangements, summed over the faces (each on one thread).
  std::atomic<long long> ns_snap{0}, ns_insert{0}, ns_samples{0}, ns_locators{0};
  auto ns_since = [](double t) { return (long long)(1e9 * (thread_cpu_seconds() - t)); };
  const double pixel = snap_pixel(1.0);  // plane coordinates are in units of the diagonal
  snap_band_ = 2 * pixel * mesh.diagonal();
  // Faces in decreasing order of their segments, one task each: a floor under many
  // occluders holds most of the curves, and started last it would leave the other core
  // idle (a range partitioner hands out faces in index order).
  std::vector<int> order(mesh.faces.size());
  for (int f = 0; f < int(order.size()); ++f) order[f] = f;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return segments[a].size() > segments[b].size(); });
  std::atomic<long long> n_vertices{0}, n_edges{0}, n_dangling{0};
  tbb::parallel_for(size_t(0), order.size(), [&](size_t k) {
    const int f = order[k];
    struct Done {  // counts every face, whichever way the body returns
      std::atomic<long long>& n; const decltype(report)& r; long long total;
      ~Done() { r("arrangements", ++n, total); }
    } done{faces_done, report, (long long)mesh.faces.size()};
    if (!faces_[f]) return;
    FaceArrangement& fa = *faces_[f];
    // Curves that meet in theory miss each other by rounding; snap rounding makes them meet
    // (snap_rounding.hpp): every segment becomes a polyline through the centres of the hot
    // pixels it meets, so nothing moves by more than a pixel or two and no two curves are
    // left a rounding apart. One output polyline per input segment: each piece keeps its curve.
    double t_part = thread_cpu_seconds();
    const auto polylines = snap_round(segments[f], pixel);
    ns_snap += ns_since(t_part);
    t_part = thread_cpu_seconds();
    // Links that several curves share (collinear pieces of one line from different
    // surfaces, rows of coincident curves on a box stack's floor) go in once, with every
    // curve on them: CGAL would otherwise find each pair's overlap in its sweep and merge
    // their curve lists one by one. Links are kept in the order of their first occurrence.
    struct Link { Vec2 a, b; int curve, first; };
    std::vector<Link> links;
    for (size_t s = 0; s < polylines.size(); ++s)
      for (size_t k = 0; k + 1 < polylines[s].size(); ++k) {
        Vec2 a = polylines[s][k], b = polylines[s][k + 1];
        if (a.x == b.x && a.y == b.y) continue;
        if (std::pair(b.x, b.y) < std::pair(a.x, a.y)) std::swap(a, b);
        links.push_back({a, b, segment_curve[f][s], int(links.size())});
      }
    auto key = [](const Link& l) { return std::tuple(l.a.x, l.a.y, l.b.x, l.b.y); };
    std::sort(links.begin(), links.end(), [&](const Link& x, const Link& y) {
      return key(x) != key(y) ? key(x) < key(y) : x.first < y.first;
    });
    std::vector<std::pair<int, Traits::X_monotone_curve_2>> unique;
    for (size_t i = 0; i < links.size();) {
      Traits::Data_container curves;
      size_t j = i;
      for (; j < links.size() && key(links[j]) == key(links[i]); ++j) curves.insert(links[j].curve);
      unique.push_back({links[i].first, Traits::X_monotone_curve_2(
                                            Segment2(Point2(links[i].a.x, links[i].a.y), Point2(links[i].b.x, links[i].b.y)), curves)});
      i = j;
    }
    std::sort(unique.begin(), unique.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<Traits::X_monotone_curve_2> snapped;
    snapped.reserve(unique.size());
    for (auto& [first, c] : unique) snapped.push_back(std::move(c));
    CGAL::insert(fa.arr, snapped.begin(), snapped.end());
    ns_insert += ns_since(t_part);
    t_part = thread_cpu_seconds();
    fa.locator = std::make_unique<PointLocation>(fa.arr);
    ns_locators += ns_since(t_part);
    t_part = thread_cpu_seconds();
    for (auto fit = fa.arr.faces_begin(); fit != fa.arr.faces_end(); ++fit) {
      fit->set_data(-1);
      if (fit->is_unbounded()) continue;
      // The sample: the candidate farthest from the region's boundary among points left
      // of each boundary edge's midpoint (the region lies to the left of its CCBs, outer
      // and inner) at 1/2 … 1/1000 of the edge's length. Deep inside, not next to an
      // edge: an EEE curve is a polyline within the chord tolerance of the conic, and a
      // sample between the two would see the structure of the region across it.
      std::vector<std::pair<Vec2, Vec2>> boundary;
      auto collect = [&](Arrangement::Ccb_halfedge_const_circulator c) {
        auto h = c;
        do {
          boundary.push_back({{CGAL::to_double(h->source()->point().x()), CGAL::to_double(h->source()->point().y())},
                              {CGAL::to_double(h->target()->point().x()), CGAL::to_double(h->target()->point().y())}});
        } while (++h != c);
      };
      collect(fit->outer_ccb());
      for (auto in = fit->inner_ccbs_begin(); in != fit->inner_ccbs_end(); ++in) collect(*in);
      // The CCBs keep the face on their left (outer counter-clockwise, holes clockwise; an
      // antenna is walked both ways and cancels), so the winding number is the face's.
      auto clearance = [&](Vec2 q) {  // distance to the boundary, or -1 outside
        double best = INFINITY;
        int winding = 0;
        for (const auto& [a, b] : boundary) {
          winding += winding_crossing(a, b, q);
          const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
          const double t = l2 > 0 ? std::clamp(((q.x - a.x) * dx + (q.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
          const double ex = q.x - a.x - t * dx, ey = q.y - a.y - t * dy;
          best = std::min(best, ex * ex + ey * ey);
        }
        return winding != 0 ? std::sqrt(best) : -1.0;
      };
      bool found = false;
      Vec2 sample{};
      double best = 0;
      // Candidates from the 24 longest edges (a region bounded by long polylines has
      // hundreds of short ones, whose candidates lie near the boundary anyway).
      std::vector<std::pair<double, size_t>> by_length;
      for (size_t k = 0; k < boundary.size(); ++k)
        by_length.push_back({std::hypot(boundary[k].second.x - boundary[k].first.x, boundary[k].second.y - boundary[k].first.y), k});
      if (by_length.size() > 24) {
        std::nth_element(by_length.begin(), by_length.begin() + 24, by_length.end(), std::greater<>());
        by_length.resize(24);
      }
      for (const auto& [len, k] : by_length) {
        const auto& [s, t] = boundary[k];
        if (!(len > 0)) continue;
        const Vec2 mid{0.5 * (s.x + t.x), 0.5 * (s.y + t.y)};
        const Vec2 left{-(t.y - s.y) / len, (t.x - s.x) / len};
        for (double frac : {0.5, 0.2, 0.05, 0.01, 1e-3}) {
          const Vec2 q{mid.x + frac * len * left.x, mid.y + frac * len * left.y};
          const double c = clearance(q);
          if (c > best) { best = c; sample = q; }
        }
      }
      if (best > 0) {
        auto obj = fa.locator->locate(Point2(sample.x, sample.y));
        auto* fh = boost::get<Arrangement::Face_const_handle>(&obj);
        found = fh && *fh == Arrangement::Face_const_handle(fit);
      }
      // Otherwise (a region thinner than the rounding of the test): points just left of
      // each outer-boundary edge, longest first, until one locates back into this face.
      if (!found) {
        std::vector<std::pair<double, Arrangement::Halfedge_const_handle>> edges;
        auto circ = fit->outer_ccb(), start = circ;
        do {
          const auto& s = circ->source()->point();
          const auto& t = circ->target()->point();
          const double len = std::hypot(CGAL::to_double(t.x() - s.x()), CGAL::to_double(t.y() - s.y()));
          edges.push_back({len, circ});
        } while (++circ != start);
        std::sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
        for (const auto& [len, he] : edges) {
          if (found) break;
          const Vec2 s{CGAL::to_double(he->source()->point().x()), CGAL::to_double(he->source()->point().y())};
          const Vec2 t{CGAL::to_double(he->target()->point().x()), CGAL::to_double(he->target()->point().y())};
          const Vec2 mid{0.5 * (s.x + t.x), 0.5 * (s.y + t.y)};
          const Vec2 left{-(t.y - s.y) / len, (t.x - s.x) / len};
          for (double delta = 1e-3 * len; delta > 1e-9 * len && !found; delta *= 0.1) {
            const Vec2 q{mid.x + delta * left.x, mid.y + delta * left.y};
            auto obj = fa.locator->locate(Point2(q.x, q.y));
            if (auto* fh = boost::get<Arrangement::Face_const_handle>(&obj); fh && *fh == Arrangement::Face_const_handle(fit)) {
              sample = q;
              found = true;
            }
          }
        }
      }
      if (!found || !inside_loops(fa.loops, sample)) continue;
      Region r;
      r.face = f;
      r.sample = fa.to3(sample);
      fit->set_data(int(face_regions[f].size()));  // local id for now
      face_regions[f].push_back(std::move(r));
    }
    ns_samples += ns_since(t_part);
    t_part = thread_cpu_seconds();
    fa.fast.build(fa.arr, 1e-10);  // in units of the diagonal; local region ids for now
    ns_locators += ns_since(t_part);
    n_vertices += (long long)fa.arr.number_of_vertices();
    n_edges += (long long)fa.arr.number_of_edges();
    long long ends = 0;
    for (auto v = fa.arr.vertices_begin(); v != fa.arr.vertices_end(); ++v) ends += v->degree() == 1;
    n_dangling += ends;
  }, tbb::simple_partitioner());
  // Global ids in face order.
  std::vector<int> first(mesh.faces.size(), 0);
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    first[f] = int(regions_.size());
    for (Region& r : face_regions[f]) {
      r.id = int(regions_.size());
      regions_.push_back(std::move(r));
    }
    if (!faces_[f]) continue;
    for (auto fit = faces_[f]->arr.faces_begin(); fit != faces_[f]->arr.faces_end(); ++fit)
      if (fit->data() >= 0) fit->set_data(fit->data() + first[f]);
    faces_[f]->fast.offset_regions(first[f]);
  }
  stats_.arrangement_vertices += size_t(n_vertices.load());
  stats_.arrangement_edges += size_t(n_edges.load());
  stats_.dangling_ends += size_t(n_dangling.load());
  stats_.regions = regions_.size();
  stats_.seconds_arrange = seconds_since(t0);
  stats_.cpu_seconds_arrange = process_cpu_seconds() - cpu0;
  stats_.seconds_snap = 1e-9 * double(ns_snap);
  stats_.seconds_insert = 1e-9 * double(ns_insert);
  stats_.seconds_samples = 1e-9 * double(ns_samples);
  stats_.seconds_locators = 1e-9 * double(ns_locators);

  // Each region's structure, computed once at its sample point by the brute-force oracle,
  // unless the caller retrieves them otherwise (radiosity/backprojection_traversal.hpp).
  if (!options.brute_force_structures) return;
  t0 = std::chrono::steady_clock::now();
  const OccluderSet occluders(mesh, light);
  std::atomic<long long> structures_done{0};
  tbb::parallel_for(size_t(0), regions_.size(), [&](size_t i) {
    Region& r = regions_[i];
    r.structure = structure_of(occluders.backprojection(r.sample, mesh.faces[r.face].normal, r.face));
    report("structures", ++structures_done, (long long)regions_.size());
  });
  stats_.seconds_structures = seconds_since(t0);
}

int AspectGraph::locate(int face, Vec3 p) const {
  if (!lit(face)) return -1;
  const FaceArrangement& fa = *faces_[face];
  const Vec2 q = fa.to2(p);
  if (const int r = fa.fast.locate(q); r != -2) return r;
  auto obj = fa.locator->locate(Point2(q.x, q.y));
  if (auto* fh = boost::get<Arrangement::Face_const_handle>(&obj)) return (*fh)->data();
  // On a curve or at a vertex: any incident region (the irradiance is continuous there,
  // except across D0 curves where either side's limit is as good).
  if (auto* he = boost::get<Arrangement::Halfedge_const_handle>(&obj)) {
    const int a = (*he)->face()->data();
    return a >= 0 ? a : (*he)->twin()->face()->data();
  }
  if (auto* vh = boost::get<Arrangement::Vertex_const_handle>(&obj)) {
    if ((*vh)->is_isolated()) return (*vh)->face()->data();
    auto circ = (*vh)->incident_halfedges(), start = circ;
    do {
      if (circ->face()->data() >= 0) return circ->face()->data();
    } while (++circ != start);
  }
  return -1;
}

std::vector<std::pair<int, int>> AspectGraph::neighbours() const {
  std::vector<std::pair<int, int>> out;
  for (const auto& fa : faces_) {
    if (!fa) continue;
    for (auto e = fa->arr.edges_begin(); e != fa->arr.edges_end(); ++e) {
      int a = e->face()->data(), b = e->twin()->face()->data();
      if (a < 0 || b < 0 || a == b) continue;
      if (a > b) std::swap(a, b);
      out.push_back({a, b});
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<RegionCrossing> AspectGraph::crossings() const {
  std::vector<RegionCrossing> out;
  for (const auto& fa : faces_) {
    if (!fa) continue;
    std::vector<RegionCrossing> here;
    for (auto e = fa->arr.edges_begin(); e != fa->arr.edges_end(); ++e) {
      int a = e->face()->data(), b = e->twin()->face()->data();
      if (a < 0 || b < 0 || a == b) continue;
      if (a > b) std::swap(a, b);
      RegionCrossing c{a, b, {}};
      for (auto it = e->curve().data().begin(); it != e->curve().data().end(); ++it) c.curves.push_back(*it);
      here.push_back(std::move(c));
    }
    std::sort(here.begin(), here.end(), [](const RegionCrossing& x, const RegionCrossing& y) {
      return std::pair(x.a, x.b) < std::pair(y.a, y.b);
    });
    for (size_t i = 0; i < here.size();) {
      RegionCrossing c = std::move(here[i]);
      size_t j = i + 1;
      for (; j < here.size() && here[j].a == c.a && here[j].b == c.b; ++j)
        c.curves.insert(c.curves.end(), here[j].curves.begin(), here[j].curves.end());
      std::sort(c.curves.begin(), c.curves.end());
      c.curves.erase(std::unique(c.curves.begin(), c.curves.end()), c.curves.end());
      out.push_back(std::move(c));
      i = j;
    }
  }
  std::sort(out.begin(), out.end(), [](const RegionCrossing& x, const RegionCrossing& y) {
    return std::pair(x.a, x.b) < std::pair(y.a, y.b);
  });
  return out;
}

std::vector<Ring> AspectGraph::visible_part(int face, Vec3 p, Vec3 n) const {
  const int r = locate(face, p);
  if (r < 0) return {};
  return instantiate(regions_[r].structure, light_, mesh_, p, n);
}

double AspectGraph::distance_to_curves(int face, Vec3 p) const {
  double best = INFINITY;
  for (const Curve& c : curves_) {
    if (c.face != face) continue;
    const Vec3 ab = c.b - c.a;
    const double l2 = dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(dot(p - c.a, ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, length(p - (c.a + t * ab)));
  }
  return best;
}

double AspectGraph::distance_to_eee_curves(int face, Vec3 p) const {
  double best = INFINITY;
  for (const Curve& c : curves_) {
    if (c.face != face || (c.kind != SurfaceKind::eee_light_edge && c.kind != SurfaceKind::eee_scene)) continue;
    const Vec3 ab = c.b - c.a;
    const double l2 = dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(dot(p - c.a, ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, length(p - (c.a + t * ab)));
  }
  return best;
}

}  // namespace penumbra
