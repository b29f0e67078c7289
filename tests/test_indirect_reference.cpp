// The radiosity solution's indirect irradiance point by point against an independent
// estimate: the path tracer's indirect_irradiance (stratified cosine directions, pure
// next-event estimation beyond the first hit; path_tracer.hpp) at 500 random points of the
// Cornell box, each with its own standard error σ from 64 independent batches of 16×16
// stratified paths (σ ≈ 0.9% of the indirect light per point). Points under the blocks
// (nothing reaches them) and in the light's footprint are left out.
// The σ of 0.1% takes ~80× the paths (1.3 M a point): a 300 s test could afford
// ~60–90 points, but the solve's own per-point error (noise-corrected relative RMS 0.77% at
// 4,000 elements, printed below) puts, were its errors Gaussian, only ~30% of the points
// within 3 × 0.1%, so such a test could only be a ratchet on a failing criterion; the
// criterion is checked at σ ≈ 0.9%.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/path_tracer.hpp"
#include "surface_points.hpp"

using namespace penumbra;
using penumbra::testing::random_points;

namespace {

const std::string kScenes = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/";

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// Which part of the box a point is in, for the per-region breakdown: the ceiling, the walls'
// top band (the top eighth of the box, which with the ceiling is the image's top rows), the
// floor, and the rest (walls below the band, the blocks).
enum BoxRegion { kCeiling, kWallTops, kFloor, kRest, kRegions };
const char* region_name(int r) { return r == kCeiling ? "ceiling" : r == kWallTops ? "wall tops" : r == kFloor ? "floor" : "rest"; }
BoxRegion region_of(const SurfacePoint& q) {
  if (q.n.y < -0.999) return kCeiling;
  if (q.n.y > 0.999 && q.p.y < 1e-6) return kFloor;
  if (std::fabs(q.n.y) < 1e-3 && q.p.y > 0.875 * 0.5488) return kWallTops;
  return kRest;
}

struct Comparison {
  int compared = 0, within = 0;  ///< points, and of them within 3σ
  double bias = 0;               ///< Σ (solve − reference) / Σ reference
  double mean_sigma = 0;         ///< mean σ / reference
  double mean_error = 0;         ///< mean |solve − reference| / reference
  double corrected_mse = 0;      ///< mean ((solve − reference)² − σ²) / reference²: the solve's own
                                 ///< squared relative error, the reference's noise removed
  double region_bias[kRegions] = {}, region_bias_sigma[kRegions] = {};  ///< per region: bias and its σ
};

// The global illumination with `p` against the reference at 500 points, `bounces` indirect
// bounces on both sides (−1: converged); `only`, when not kRegions, keeps the first 500
// random points in that region.
Comparison compare(GlobalIlluminationParams p, int bounces, BoxRegion only = kRegions) {
  const Scene scene = load_gltf(kScenes + "cornell.gltf");
  const RayTracer tracer(scene.mesh);
  const AspectIrradiance direct(scene.mesh, scene.lights);
  p.progress = false;
  p.solve.bounces = bounces;
  Comparison c;
  const GlobalIllumination gi(scene, tracer, direct, p);

  std::vector<SurfacePoint> points = random_points(scene, only == kRegions ? 500 : 20000, 23, true, 1e-3);
  if (only != kRegions) {
    std::erase_if(points, [&](const SurfacePoint& q) { return region_of(q) != only; });
    if (points.size() > 500) points.resize(500);
  }
  const PathTracer pt(scene, tracer);
  PathParams path;
  path.max_bounces = bounces;
  const LightPolygon& light = scene.lights[0].polygon;
  struct Result {
    double solve = 0, reference = 0, sigma = 0;
    bool used = false;
  };
  std::vector<Result> r(points.size());
  tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
    const auto& q = points[i];
    const Face& face = scene.mesh.faces[q.face];
    if (dot(q.n, face.normal) < 0) return;  // back sides: the mesh covers front sides only
    if (face.normal.y < -0.999 && light.contains(light.to_2d(q.p))) return;
    Pcg32 rng(1000 + i);
    const RgbEstimate est = pt.indirect_irradiance(q.p, q.n, q.face, path, 16, 64, rng);
    r[i] = {luminance(gi.indirect(q.face, q.p)), luminance(est.value), luminance(est.sigma), true};
  });
  double sum_solve = 0, sum_reference = 0;
  double region_solve[kRegions] = {}, region_reference[kRegions] = {}, region_sigma2[kRegions] = {};
  int region_count[kRegions] = {};
  for (size_t i = 0; i < r.size(); ++i) {
    if (!r[i].used || !(r[i].reference > 0)) continue;  // under a block: nothing arrives
    const double d = r[i].solve - r[i].reference;
    const int g = region_of(points[i]);
    region_solve[g] += r[i].solve;
    region_reference[g] += r[i].reference;
    region_sigma2[g] += r[i].sigma * r[i].sigma;
    ++region_count[g];
    ++c.compared;
    c.within += std::fabs(d) <= 3 * r[i].sigma;
    sum_solve += r[i].solve;
    sum_reference += r[i].reference;
    c.mean_sigma += r[i].sigma / r[i].reference;
    c.mean_error += std::fabs(d) / r[i].reference;
    c.corrected_mse += (d * d - r[i].sigma * r[i].sigma) / (r[i].reference * r[i].reference);
    if (std::fabs(d) > 3 * r[i].sigma)
      std::printf("  outside 3 sigma: point %zu face %d (%.4f %.4f %.4f): solve %.5g, reference %.5g +- %.2g (%+.2f%%)\n",
                  i, points[i].face, points[i].p.x, points[i].p.y, points[i].p.z, r[i].solve, r[i].reference,
                  r[i].sigma, 100 * d / r[i].reference);
  }
  c.bias = (sum_solve - sum_reference) / sum_reference;
  for (int g = 0; g < kRegions; ++g)
    if (region_count[g] > 0) {
      const double b = (region_solve[g] - region_reference[g]) / region_reference[g];
      c.region_bias[g] = b;
      c.region_bias_sigma[g] = std::sqrt(region_sigma2[g]) / region_reference[g];
      std::printf("  %-9s %3d points: bias %+.3f%% +- %.3f%%\n", region_name(g), region_count[g], 100 * b,
                  100 * c.region_bias_sigma[g]);
    }
  c.mean_sigma /= std::max(c.compared, 1);
  c.mean_error /= std::max(c.compared, 1);
  c.corrected_mse /= std::max(c.compared, 1);
  std::printf("%s, %zu elements, bounces %d: %d points, within 3 sigma %d (%.1f%%), mean sigma %.2f%%, "
              "mean |error| %.2f%%, noise-corrected relative RMS error %.2f%%, bias %+.3f%% (its sigma ~%.3f%%)\n",
              to_string(p.solve.solver), gi.mesh().elements.size(), bounces, c.compared, c.within,
              100.0 * c.within / c.compared, 100 * c.mean_sigma, 100 * c.mean_error,
              100 * std::sqrt(std::max(c.corrected_mse, 0.0)), 100 * c.bias,
              100 * c.mean_sigma / std::sqrt(std::max(c.compared, 1)));
  return c;
}

// The solve's indirect light at chosen points against the path tracer's (16 × 32 stratified
// paths a point, converged), for the tests that place their own points.
struct PointComparison {
  int compared = 0, off = 0;     ///< points compared (something arrives), and of them off by more than 10%
  double bias = 0, bias_sigma = 0;  ///< Σ (solve − reference) / Σ reference, and its σ
  double lowest = 0, worst = 0;  ///< the lowest relative error, and the largest in magnitude
};
PointComparison compare_points(const Scene& scene, const RayTracer& tracer, const GlobalIllumination& gi,
                               const std::vector<SurfacePoint>& points, uint64_t seed) {
  const PathTracer pt(scene, tracer);
  PathParams path;
  path.max_bounces = -1;
  std::vector<double> solve(points.size()), reference(points.size()), sigma(points.size());
  tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
    Pcg32 rng(seed + i);
    const RgbEstimate est = pt.indirect_irradiance(points[i].p, points[i].n, points[i].face, path, 16, 32, rng);
    solve[i] = luminance(gi.indirect(points[i].face, points[i].p));
    reference[i] = luminance(est.value);
    sigma[i] = luminance(est.sigma);
  });
  PointComparison c;
  double sum_solve = 0, sum_reference = 0, sum_sigma2 = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!(reference[i] > 0)) continue;  // under a block: nothing arrives
    ++c.compared;
    const double e = (solve[i] - reference[i]) / reference[i];
    sum_solve += solve[i];
    sum_reference += reference[i];
    sum_sigma2 += sigma[i] * sigma[i];
    c.lowest = std::min(c.lowest, e);
    if (std::fabs(e) > std::fabs(c.worst)) c.worst = e;
    if (std::fabs(e) <= 0.1) continue;
    ++c.off;
    std::printf("  face %d (%.4f %.4f %.4f): solve %.4g, reference %.4g +- %.2g (%+.1f%%)\n", points[i].face,
                points[i].p.x, points[i].p.y, points[i].p.z, solve[i], reference[i], sigma[i], 100 * e);
  }
  c.bias = (sum_solve - sum_reference) / sum_reference;
  c.bias_sigma = std::sqrt(sum_sigma2) / sum_reference;
  return c;
}

GlobalIlluminationParams cornell_params(RadiositySolver solver) {
  GlobalIlluminationParams p;
  p.mesh.max_elements = 4000;
  p.solve_elements = 4000;
  p.solve.solver = solver;
  return p;
}

// The Cornell box solved all pairs at 4,000 elements (cornell_params), the solve mesh graded
// toward the concave edges, for the tests that place their own points.
struct CornellSolve {
  static GlobalIlluminationParams params() {
    GlobalIlluminationParams p = cornell_params(RadiositySolver::all_pairs);
    p.progress = false;
    p.solve_grade_radius = GlobalIlluminationParams::kGradeRadius;  // graded toward the concave edges
    return p;
  }
  const Scene scene = load_gltf(kScenes + "cornell.gltf");
  const RayTracer tracer{scene.mesh};
  const AspectIrradiance direct{scene.mesh, scene.lights};
  const GlobalIllumination gi{scene, tracer, direct, params()};
};

}  // namespace

// The all-pairs solve at 4,000 elements, converged. Measured: bias −0.034%, 458 of 472 points
// within 3σ (97.0%), mean |error| 0.9% (noise-corrected 0.77% RMS). With the element means and the interpolant taken from
// the nodes alone (no centroid values) the bias was −0.69%.
TEST(IndirectReference, CornellAllPairsPointByPoint) {
  const Comparison c = compare(cornell_params(RadiositySolver::all_pairs), -1);
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(std::fabs(c.bias), 0.002);
  EXPECT_GE(c.within, int(0.95 * c.compared));
}

// The top of the box alone: 500 points on the ceiling (lit only indirectly) and 500 on the
// walls' top eighth. Measured: ceiling +0.033% (384 of 402 points within 3σ), wall tops
// +0.12% (478 of 500). With the nodes on the light's outline gathering 1e-6 m from it,
// inside the band the light's back hides (indirect_evaluation_points), the ceiling was
// −0.88% (−20% to −50% within 2 cm of the light) and 366 of 402 points were within 3σ.
TEST(IndirectReference, CornellAllPairsTopBand) {
  for (BoxRegion g : {kCeiling, kWallTops}) {
    const Comparison c = compare(cornell_params(RadiositySolver::all_pairs), -1, g);
    EXPECT_GT(c.compared, 400);
    EXPECT_LT(std::fabs(c.bias), 0.002) << region_name(g);
    EXPECT_GE(c.within, int(0.93 * c.compared)) << region_name(g);
  }
}

// One bounce on both sides: the hierarchical solve's bounce count is the path tracer's.
// Measured: bias −0.38% (it was +50% when --bounces 1 gave two bounces; −0.49% with the
// nodes' linear interpolant alone, without the centroid gathers' bubble).
TEST(IndirectReference, CornellHierarchicalOneBounce) {
  const Comparison c = compare(cornell_params(RadiositySolver::hierarchical), 1);
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(std::fabs(c.bias), 0.006);
}

// The hierarchical solve converged at the default link tolerance (1e-5), as a ratchet.
// Measured: bias −0.67%, 411 of 472 points (87%) within 3σ (−0.69% and 86% without the
// centroid gathers). The links' error bound is in absolute power, so
// a small receiver may link to a coarse source; a tighter tolerance is the next test.
TEST(IndirectReference, CornellHierarchicalPointByPoint) {
  const Comparison c = compare(cornell_params(RadiositySolver::hierarchical), -1);
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(std::fabs(c.bias), 0.008);
  EXPECT_GE(c.within, int(0.82 * c.compared));
}

// The hierarchical solve at link tolerance 1e-6 comes near the all-pairs solve's accuracy.
// Measured: bias −0.15%, 434 of 472 points (91.9%) within 3σ, with ~490 links per element
// and 2.6× the all-pairs CPU time at 4,000 elements (radiosity/README).
TEST(IndirectReference, CornellHierarchicalTightTolerance) {
  GlobalIlluminationParams p = cornell_params(RadiositySolver::hierarchical);
  p.solve.link_tolerance = 1e-6;
  const Comparison c = compare(p, -1);
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(std::fabs(c.bias), 0.002);
  EXPECT_GE(c.within, int(0.90 * c.compared));
}

// The floor around the blocks' corners (the ends of the touching contact outlines), where the
// indirect light's limit at the corner depends on the direction of approach (the block hides
// a share of the sky set by the angle to its faces alone): points 10% and 30% of the way from
// each corner node to the centroids of its elements that open at least 20° there; points
// under a block (nothing arrives) are left out. Every element has its own node at such a
// corner (node_splitting.cpp). Measured (4,000 elements, the solve mesh graded toward the
// concave edges): 84 points, bias +0.52% ± 0.15%, lowest −5.1%, none off by more than 10%
// (even mesh: 78 points, +0.28% ± 0.16%, lowest −4.8%, none off). With one node per fan, its value taken along the
// mean direction to its elements' centroids: +2.69%, lowest −26.2%, 28 points off by more
// than 10% (with the value just inside the node's first element, a sliver along the short
// block's dark face: +3.30%, lowest −56.9%).
TEST(IndirectReference, CornellContactCorners) {
  const CornellSolve cornell;
  const Scene& scene = cornell.scene;
  const RayTracer& tracer = cornell.tracer;
  const GlobalIllumination& gi = cornell.gi;
  const DiscontinuityMesh& dm = gi.mesh();
  const double touching = 1e-9 * scene.mesh.diagonal();
  std::vector<std::pair<Vec3, int>> ends;  // (corner, receiving face) of the touching outlines
  for (const Curve& c : contact_curves(scene.mesh)) {
    const Face& recv = scene.mesh.faces[c.face];
    double gap = 0;
    for (const auto& loop : scene.mesh.faces[c.generators[0].id].loops)
      for (int v : loop) gap = std::max(gap, std::fabs(dot(recv.normal, scene.mesh.vertices[v]) - recv.offset));
    if (gap > touching) continue;
    ends.push_back({c.a, c.face});
    ends.push_back({c.b, c.face});
  }
  std::vector<SurfacePoint> points;
  for (const MeshElement& e : dm.elements)
    for (int k = 0; k < 3; ++k) {
      const MeshNode& node = dm.nodes[e.nodes[k]];
      bool corner = false;
      for (const auto& [a, f] : ends) corner = corner || (f == node.face && length(node.position - a) <= touching);
      if (!corner || !(luminance(gi.solution().indirect[e.nodes[k]]) > 0)) continue;  // under the block
      const Vec3 x = node.position, u = dm.nodes[e.nodes[(k + 1) % 3]].position - x,
                 w = dm.nodes[e.nodes[(k + 2) % 3]].position - x;
      if (std::acos(std::clamp(dot(normalize(u), normalize(w)), -1.0, 1.0)) < 20 * M_PI / 180) continue;
      const Vec3 centroid = (1.0 / 3) * (3 * x + u + w);
      for (double t : {0.1, 0.3})
        points.push_back({x + t * (centroid - x), scene.mesh.faces[e.face].normal, e.face});
    }
  ASSERT_GE(points.size(), 20u);
  const PointComparison c = compare_points(scene, tracer, gi, points, 5000);
  std::printf("%d points near %zu contact corners: bias %+.2f%% +- %.2f%%, lowest point %+.1f%%, %d off by more "
              "than 10%%\n", c.compared, ends.size(), 100 * c.bias, 100 * c.bias_sigma, 100 * c.lowest, c.off);
  ASSERT_GE(c.compared, 20);
  EXPECT_LT(std::fabs(c.bias), 0.01);
  EXPECT_GT(c.lowest, -0.10);
  EXPECT_EQ(c.off, 0);
}

// The feet of the faces rising from the floor (the blocks' sides and the walls), 1 and 4 mm
// above it, at 2%, 10%, 50%, 90% and 98% of the way along each bottom edge. There a face
// sees the floor at its foot as half its hemisphere, each piece of it by angle (the form
// factor from a point at height h to a wedge of the floor at the face's foot does not depend
// on h), so the floor's light in the wedges meeting at the foot's ends — lit beside a block,
// shadowed in front of its dark side — decides the face's light there. A ratchet on a known
// gap (radiosity/README, "The feet of faces"). Measured (4,000 elements, the solve mesh graded
// toward the concave edges): 110 points, bias +2.50% ± 0.11%, the worst +81%, 14 off by more
// than 10%; with an even solve mesh +3.71% ± 0.11%, the worst +221% (the short block's dark
// side 1 mm up, 1.6 cm from its lit corner: 0.069 against 0.021), 14 off, every one of them at
// 1 mm or at a dark side's corner. With the even mesh also following the shadow curves that
// start on the contacts: +2.82%, worst +70%, 19 off; with, in addition, the near elements'
// linear shape in the gather: +0.07%, worst +59%, 15 off (both made the 256×256 image worse).
TEST(IndirectReference, CornellFeetOfFaces) {
  const CornellSolve cornell;
  const Scene& scene = cornell.scene;
  const RayTracer& tracer = cornell.tracer;
  const GlobalIllumination& gi = cornell.gi;
  const double eps = 1e-9 * scene.mesh.diagonal();
  std::vector<SurfacePoint> points;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f) {
    const Face& face = scene.mesh.faces[f];
    if (std::fabs(face.normal.y) > 1e-6 || scene.material(f).emission.r > 0) continue;
    const auto& loop = face.loops[0];
    for (size_t i = 0; i < loop.size(); ++i) {
      const Vec3 a = scene.mesh.vertices[loop[i]], b = scene.mesh.vertices[loop[(i + 1) % loop.size()]];
      if (std::fabs(a.y) > eps || std::fabs(b.y) > eps) continue;  // not a bottom edge on the floor
      for (double t : {0.02, 0.1, 0.5, 0.9, 0.98})
        for (double h : {1e-3, 4e-3}) points.push_back({a + t * (b - a) + Vec3{0, h, 0}, face.normal, f});
    }
  }
  ASSERT_GE(points.size(), 80u);
  const PointComparison c = compare_points(scene, tracer, gi, points, 7000);
  std::printf("%d points at the feet of faces: bias %+.2f%% +- %.2f%%, worst point %+.1f%%, %d off by more than "
              "10%%\n", c.compared, 100 * c.bias, 100 * c.bias_sigma, 100 * c.worst, c.off);
  ASSERT_GE(c.compared, 80);
  EXPECT_LT(std::fabs(c.bias), 0.032);
  EXPECT_LT(std::fabs(c.worst), 1.2);
  EXPECT_LE(c.off, 17);
}
