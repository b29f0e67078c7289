// The discontinuity-conforming mesh: per face a CGAL constrained Delaunay triangulation
// (Constrained_triangulation_plus_2 over Epeck with exact intersections, so crossing and
// overlapping constraints are split at exact points) of the face's loops and its curves,
// refined by longest-edge bisection — first to a base size, then where linear interpolation
// misses the light — in global rounds, largest error first, within the element budget.
#include "face_mesher.hpp"

#include <tbb/parallel_for.h>

namespace penumbra {

using namespace mesher;

namespace {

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
  // Samples on the boundary move just inside (discontinuity_mesh.hpp): the centroid's
  // distance to the nearest edge is a third of the smallest altitude.
  const double longest = std::sqrt(std::max({dist2(p[0], p[1]), dist2(p[1], p[2]), dist2(p[2], p[0])}));
  const double t = just_inside_fraction(longest > 0 ? std::fabs(cross2(p[0], p[1], p[2])) / (3 * longest) : 0.0, fm.diagonal);
  auto inside = [&](P2 q) {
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

}  // namespace

double just_inside_fraction(double centroid_to_edges, double diagonal) {
  return centroid_to_edges > 0 ? std::clamp(1e-7 * diagonal / centroid_to_edges, 1e-4, 0.05) : 1e-4;
}

Vec3 node_sample_point(const DiscontinuityMesh& dmesh, int element, int corner) {
  const MeshElement& e = dmesh.elements[element];
  const Vec3 a = dmesh.nodes[e.nodes[0]].position, b = dmesh.nodes[e.nodes[1]].position,
             c = dmesh.nodes[e.nodes[2]].position;
  const Vec3 centroid = (a + b + c) / 3.0, x = dmesh.nodes[e.nodes[corner]].position;
  // The centroid's distance to the nearest edge: a third of the smallest altitude.
  const double longest = std::max({length(b - a), length(c - b), length(a - c)});
  const double to_edges = longest > 0 ? length(cross(b - a, c - a)) / (3 * longest) : 0.0;
  return x + just_inside_fraction(to_edges, dmesh.diagonal) * (centroid - x);
}

FaceFrame FaceFrame::of(const Polyhedra& mesh, int face) {
  const Face& f = mesh.faces[face];
  FaceFrame fr;
  fr.origin = mesh.vertices[f.loops[0][0]];
  fr.u = normalize(mesh.vertices[f.loops[0][1]] - fr.origin);
  fr.v = cross(f.normal, fr.u);
  fr.n = f.normal;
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
  if (params.grade_radius > 0) {
    const auto concave = concave_edges(mesh);
    for (size_t k = 0; k < r.faces.size(); ++k)
      for (const auto& [a, b] : concave[k]) r.faces[k].concave.push_back({r.faces[k].local(a), r.faces[k].local(b)});
  }
  // The grading's radius in units of √(total face area), not of the diagonal: the bounding
  // box of a turned scene is another box (the Cornell box turned about an oblique axis: diagonal
  // 1.45 against 0.96), and so would the mesh be.
  double total_area = 0;
  for (const Face& face : mesh.faces) total_area += face.area;
  const double grade = params.grade_radius * std::sqrt(total_area) / r.unit;
  r.rounds(base_budget, [&](FaceMesher& fm, FaceH f) {
    double l = 0;
    for (int i = 0; i < 3; ++i) l = std::max(l, dist2(fm.pt(f, CDTP::cw(i)), fm.pt(f, CDTP::ccw(i))));
    l = std::sqrt(l);
    // Graded: the size aimed at shrinks in proportion to the distance to a concave edge.
    const double w = grade > 0 && !fm.concave.empty()
                         ? std::clamp(fm.concave_distance(f) / grade, params.grade_floor, 1.0)
                         : 1.0;
    return l > min_edge ? l / (h * w) : 0.0;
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

}  // namespace penumbra
