// The radiosity solution's indirect irradiance point by point against an independent
// estimate: the path tracer's indirect_irradiance (stratified cosine directions, pure
// next-event estimation beyond the first hit; path_tracer.hpp) at 500 random points of the
// Cornell box, each with its own standard error σ from 64 independent batches of 16×16
// stratified paths (σ ≈ 0.9% of the indirect light per point; the 0.1% would take
// ~80× the paths, about an hour on 2 cores). Points under the blocks (nothing reaches them)
// and in the light's footprint are left out.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/path_tracer.hpp"
#include "surface_points.hpp"

using namespace penumbra;
using penumbra::testing::random_points;

namespace {

const std::string kScenes = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/";

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

struct Comparison {
  int compared = 0, within = 0;  ///< points, and of them within 3σ
  double bias = 0;               ///< Σ (solve − reference) / Σ reference
  double mean_sigma = 0;         ///< mean σ / reference
  double mean_error = 0;         ///< mean |solve − reference| / reference
};

// The global illumination with `p` against the reference at 500 points, `bounces` indirect
// bounces on both sides (−1: converged).
Comparison compare(GlobalIlluminationParams p, int bounces) {
  const Scene scene = load_gltf(kScenes + "cornell.gltf");
  const RayTracer tracer(scene.mesh);
  const AspectIrradiance direct(scene.mesh, scene.lights);
  p.progress = false;
  p.solve.bounces = bounces;
  Comparison c;
  const GlobalIllumination gi(scene, tracer, direct, p);

  const auto points = random_points(scene, 500, 23, true, 1e-3);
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
  for (size_t i = 0; i < r.size(); ++i) {
    if (!r[i].used || !(r[i].reference > 0)) continue;  // under a block: nothing arrives
    const double d = r[i].solve - r[i].reference;
    ++c.compared;
    c.within += std::fabs(d) <= 3 * r[i].sigma;
    sum_solve += r[i].solve;
    sum_reference += r[i].reference;
    c.mean_sigma += r[i].sigma / r[i].reference;
    c.mean_error += std::fabs(d) / r[i].reference;
    if (std::fabs(d) > 3 * r[i].sigma)
      std::printf("  outside 3 sigma: point %zu face %d (%.4f %.4f %.4f): solve %.5g, reference %.5g +- %.2g (%+.2f%%)\n",
                  i, points[i].face, points[i].p.x, points[i].p.y, points[i].p.z, r[i].solve, r[i].reference,
                  r[i].sigma, 100 * d / r[i].reference);
  }
  c.bias = (sum_solve - sum_reference) / sum_reference;
  c.mean_sigma /= std::max(c.compared, 1);
  c.mean_error /= std::max(c.compared, 1);
  std::printf("%s, %zu elements, bounces %d: %d points, within 3 sigma %d (%.1f%%), mean sigma %.2f%%, "
              "mean |error| %.2f%%, bias %+.3f%% (its sigma ~%.3f%%)\n",
              to_string(p.solve.solver), gi.mesh().elements.size(), bounces, c.compared, c.within,
              100.0 * c.within / c.compared, 100 * c.mean_sigma, 100 * c.mean_error, 100 * c.bias,
              100 * c.mean_sigma / std::sqrt(std::max(c.compared, 1)));
  return c;
}

GlobalIlluminationParams cornell_params(RadiositySolver solver) {
  GlobalIlluminationParams p;
  p.mesh.max_elements = 4000;
  p.solve_elements = 4000;
  p.solve.solver = solver;
  return p;
}

}  // namespace

// The all-pairs solve at 4,000 elements, converged. Measured: bias −0.05%, 482 of 495 points
// within 3σ (97.4%), mean |error| ~1%. With the element means and the interpolant taken from
// the nodes alone (no centroid values) the bias was −0.69%.
TEST(IndirectReference, CornellAllPairsPointByPoint) {
  const Comparison c = compare(cornell_params(RadiositySolver::all_pairs), -1);
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(std::fabs(c.bias), 0.002);
  EXPECT_GE(c.within, int(0.95 * c.compared));
}

// One bounce on both sides: the hierarchical solve's bounce count is the path tracer's.
// Measured: bias −0.53% (it was +50% when --bounces 1 gave two bounces).
TEST(IndirectReference, CornellHierarchicalOneBounce) {
  const Comparison c = compare(cornell_params(RadiositySolver::hierarchical), 1);
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(std::fabs(c.bias), 0.015);
}

// The hierarchical solve converged, as a ratchet. Measured: bias −0.6%, 77% of the points
// within 3σ (the links' gather at a point is low near contacts and corners: group sources
// by their centroid's point kernel). Not yet the 99%.
TEST(IndirectReference, CornellHierarchicalPointByPoint) {
  const Comparison c = compare(cornell_params(RadiositySolver::hierarchical), -1);
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(std::fabs(c.bias), 0.01);
  EXPECT_GE(c.within, int(0.70 * c.compared));
}
