// The brute-force backprojection oracle against Monte Carlo with Embree shadow rays, at
// random points on every committed scene (hard cases included), plus named points in full
// light, umbra and penumbra where the answer is known in closed form.
#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>

#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/surface_points.hpp"
#include "committed_scenes.hpp"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

using penumbra::testing::committed_scene_name;
using penumbra::testing::committed_scenes;

using Sample = SurfacePoint;

// Uniform random points on the non-emissive faces (area-weighted), strictly inside a
// triangle (barycentric coordinates kept ≥ 1e-3 so that no point sits on an edge).
std::vector<Sample> random_points(const Scene& scene, int count, uint64_t seed) {
  return random_surface_points(scene, count, seed, {.skip_lights = true, .back_sides = false, .margin = 1e-3});
}

class OracleVsMonteCarlo : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(OracleVsMonteCarlo, AgreeWithinMonteCarloErrorAtRandomPoints) {
  // Per point and light: |F_exact − F_mc| ≤ 5σ + 5/N · F_unoccluded + 1e-12 (the last for
  // points in σ's plane, where F = 0 exactly and Monte Carlo rounds to ~1e-33). σ is the sample standard
  // error (conservative for stratified sampling); the second term is the resolution of N
  // samples, for visible slivers smaller than one stratum that N samples can miss.
  // Over all points the summed difference must also be within 5 combined σ (no bias).
  const Scene scene = load_gltf(GetParam());
  const RayTracer tracer(scene.mesh);
  const MonteCarloDirect mc(scene, tracer);
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  const int N = 4096;
  Pcg32 rng(7);
  int umbra = 0, penumbra = 0, full = 0;
  double sum_diff = 0, sum_var = 0;
  for (const Sample& s : random_points(scene, 150, 42)) {
    const Vec3 n = scene.mesh.faces[s.face].normal;
    for (size_t k = 0; k < scene.lights.size(); ++k) {
      const double exact = oracle.form_factor(k, s.p, n, s.face);
      const double unoccluded = oracle.unoccluded_form_factor(k, s.p, n);
      const Estimate est = mc.form_factor(k, s.p, n, s.face, N, rng);
      ASSERT_TRUE(std::isfinite(exact));
      EXPECT_GE(exact, -1e-15);
      EXPECT_LE(exact, unoccluded * (1 + 1e-12) + 1e-15);
      EXPECT_NEAR(exact, est.value, 5 * est.sigma + 5.0 / N * unoccluded + 1e-12)
          << "point (" << s.p.x << ", " << s.p.y << ", " << s.p.z << ") face " << s.face << " light " << k;
      sum_diff += exact - est.value;
      sum_var += est.sigma * est.sigma;
      if (unoccluded > 0) {
        if (exact == 0) ++umbra;
        else if (exact < unoccluded * (1 - 1e-12)) ++penumbra;
        else ++full;
      }
    }
  }
  EXPECT_LE(std::fabs(sum_diff), 5 * std::sqrt(sum_var) + 1e-12);
  RecordProperty("umbra", umbra);
  RecordProperty("penumbra", penumbra);
  RecordProperty("full", full);
  std::printf("  %s: %d umbra, %d penumbra, %d full-light point-lights; bias %.3g (sigma %.3g)\n",
              fs::path(GetParam()).filename().c_str(), umbra, penumbra, full, sum_diff, std::sqrt(sum_var));
}

INSTANTIATE_TEST_SUITE_P(CommittedScenes, OracleVsMonteCarlo, ::testing::ValuesIn(committed_scenes()),
                         committed_scene_name);

TEST(Oracle, FullLightUmbraAndPenumbraUnderSingleOccluder) {
  // single_occluder: 0.5 m light at y = 2 (|x|,|z| ≤ 0.25), 0.6 m plate around y = 0.8.
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/single_occluder.gltf");
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  const RayTracer tracer(scene.mesh);
  const MonteCarloDirect mc(scene, tracer);
  const Vec3 up{0, 1, 0};
  auto at = [&](Vec3 p) {
    const int f = locate_face(scene, p);
    EXPECT_GE(f, 0);
    return std::pair{oracle.form_factor(0, p, up, f), form_factor(p, up, scene.lights[0].polygon.loops)};
  };
  // Umbra: from the origin the light spans |x| ≤ 0.1 at the plate's height, inside |x| ≤ 0.3.
  EXPECT_EQ(at({0, 0, 0}).first, 0.0);
  // Full light: from (1.5, 0, 1.5) the rays to the light pass the plate's height at x, z ≥ 0.8.
  auto [full, unoccluded] = at({1.5, 0, 1.5});
  EXPECT_GT(full, 0);
  EXPECT_DOUBLE_EQ(full, unoccluded);
  // Directly below the light's centre but far out of the shadow the analytic square works too.
  // Penumbra: at x = 0.45 the plate edge (x = 0.3) cuts the light in two.
  auto [part, whole] = at({0.45, 0, 0});
  EXPECT_GT(part, 0.05 * whole);
  EXPECT_LT(part, 0.95 * whole);
  Pcg32 rng(3);
  const Estimate est = mc.form_factor(0, {0.45, 0, 0}, up, locate_face(scene, {0.45, 0, 0}), 1 << 16, rng);
  EXPECT_NEAR(part, est.value, 5 * est.sigma);
}

TEST(Oracle, UnoccludedPointMatchesAnalyticSquare) {
  // Single light of half-width 0.25 at height 2 over the floor: a floor point right under
  // a corner of the light (x = z = 0.25) sees the whole light if nothing is in the way...
  // in single_occluder the plate hides that corner, so use two_lights' left light, whose
  // square (0.4 m, centre x = -1, y = 2) has a clear view down to the floor beneath it.
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/two_lights.gltf");
  const AreaLight& L = scene.lights[0];
  ASSERT_NEAR(L.polygon.area, 0.16, 1e-6);  // float32 vertex data
  Box3 b = L.polygon.bounds;
  const Vec3 corner{b.lo.x, 0, b.lo.z};
  const int f = locate_face(scene, corner);
  ASSERT_GE(f, 0);
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  const double exact = corner_rectangle_form_factor(b.hi.x - b.lo.x, b.hi.z - b.lo.z, b.lo.y);
  EXPECT_NEAR(oracle.form_factor(0, corner, {0, 1, 0}, f), exact, 1e-12 * exact);
}

TEST(Oracle, VisiblePartLiesInLightAndNoLargerThanIt) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/skew_bars.gltf");
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  const LightPolygon& L = scene.lights[0].polygon;
  for (const Sample& s : random_points(scene, 200, 5)) {
    const auto rings = oracle.visible_part(0, s.p, scene.mesh.faces[s.face].normal, s.face);
    double area = 0;
    for (const auto& r : rings) {
      area += signed_area(r, L.normal);
      for (const Vec3& v : r) EXPECT_NEAR(L.height(v), 0, 1e-12);
    }
    EXPECT_GE(area, -1e-15);
    EXPECT_LE(area, L.area * (1 + 1e-12));
  }
}

TEST(Oracle, NothingIsLitFromBehindTheLightPlane) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/cornell.gltf");
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  // The ceiling (y = 0.5488) lies 0.1 mm behind the light's plane (y = 0.5487).
  const Vec3 p{0.278, 0.5488, 0.28};
  const int f = locate_face(scene, p);
  ASSERT_GE(f, 0);
  EXPECT_EQ(oracle.form_factor(0, p, scene.mesh.faces[f].normal, f), 0.0);
}
