// The interreflection solver (radiosity/radiosity_solver.hpp) against invariants: the
// furnace (a closed box, uniform emission and reflectance: B = πLe/(1−ρ) exactly), closed
// enclosures (a point's form factors to every element sum to 1), reciprocity
// (AᵢFᵢⱼ = AⱼFⱼᵢ) and energy balance (emitted = absorbed at convergence).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/radiosity/radiosity_solver.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/ray_visibility.hpp"
#include "penumbra/renderer/scene.hpp"
#include "closed_scenes.hpp"

using namespace penumbra;
using namespace penumbra::testing;

namespace {

RadiositySolution solve(const Scene& scene, const DiscontinuityMesh& dmesh, const RadiosityParams& params) {
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  const RayTracer tracer(scene.mesh);
  const RayVisibility visibility(tracer);
  return solve_radiosity(
      scene.mesh, surface_materials(scene), dmesh,
      [&](int face, Vec3 p, Vec3 n) { return oracle.irradiance(p, n, face); }, visibility, params);
}

}  // namespace

// Every wall emits π·Le and reflects ρ of what it receives, and a closed box returns all of
// it: B = πLe + ρB, so B = πLe/(1−ρ) everywhere. Direct light (the oracle) is exact, the
// point-to-triangle form factors are exact and sum to 1 in the closed box, so the only
// error is the iteration's stopping residual (1e-9 here) and the matrix's float storage
// (measured 2e-8).
TEST(Radiosity, FurnaceGivesEOverOneMinusRho) {
  for (double rho : {0.5, 0.8}) {
    const Scene scene = furnace(rho);
    ASSERT_EQ(scene.lights.size(), 6u);
    const DiscontinuityMesh dmesh = subdivided_mesh(scene.mesh, 2);
    RadiosityParams params;
    params.tolerance = 1e-9;
    const RadiositySolution sol = solve(scene, dmesh, params);
    const double expected = std::numbers::pi / (1 - rho);
    double worst = 0;
    for (const Rgb& b : sol.radiosity) worst = std::max(worst, std::fabs(b.g - expected) / expected);
    std::printf("furnace rho=%.1f: %zu nodes, %zu elements, %d sweeps, max |B - pi/(1-rho)|/B = %.2e\n", rho,
                sol.stats.nodes, sol.stats.elements, sol.stats.iterations, worst);
    EXPECT_LT(worst, 1e-7);
    // Bounded bounces: after N sweeps B = π(1 + ρ + … + ρ^(N+1)), the direct term being
    // the first reflection.
    for (int bounces : {0, 1, 3}) {
      params.bounces = bounces;
      const RadiositySolution partial = solve(scene, dmesh, params);
      double sum = 0;
      for (int k = 0; k <= bounces + 1; ++k) sum += std::pow(rho, k);
      const double want = std::numbers::pi * sum;
      double err = 0;
      for (const Rgb& b : partial.radiosity) err = std::max(err, std::fabs(b.r - want) / want);
      EXPECT_LT(err, 1e-7) << "bounces " << bounces;  // the matrix is stored in float
    }
  }
}

// From any point of a closed room, the elements' form factors sum to 1: exactly (to
// rounding) in the empty room; with a block inside, within the visibility sampling's error.
TEST(Radiosity, ClosedEnclosureRowsSumToOne) {
  const Scene empty = furnace(0.5);
  const DiscontinuityMesh dmesh = subdivided_mesh(empty.mesh, 2);
  const RayTracer tracer(empty.mesh);
  const RayVisibility vis(tracer);
  const std::vector<Vec3> points = node_evaluation_points(dmesh);
  double worst = 0;
  for (size_t v = 0; v < dmesh.nodes.size(); ++v) {
    const Vec3 n = empty.mesh.faces[dmesh.nodes[v].face].normal;
    double sum = 0;
    for (int e = 0; e < int(dmesh.elements.size()); ++e)
      if (dmesh.elements[e].face != dmesh.nodes[v].face)
        sum += element_form_factor(points[v], n, dmesh, empty.mesh, e, vis, 4);
    worst = std::max(worst, std::fabs(sum - 1));
  }
  std::printf("empty room: max |sum F - 1| over %zu nodes = %.2e\n", dmesh.nodes.size(), worst);
  EXPECT_LT(worst, 1e-9);

  const Scene room = closed_room_with_block();
  const DiscontinuityMesh rmesh = subdivided_mesh(room.mesh, 3);
  const RayTracer rtracer(room.mesh);
  const RayVisibility rvis(rtracer);
  const std::vector<Vec3> rpoints = node_evaluation_points(rmesh);
  double mean = 0, max_err = 0;
  int count = 0;
  for (size_t v = 0; v < rmesh.nodes.size(); v += 7) {
    const Vec3 n = room.mesh.faces[rmesh.nodes[v].face].normal;
    // The ceiling right above the light sees only the light's back, which emits and
    // reflects nothing (one-sided): not part of the enclosure.
    const Vec3 x = rmesh.nodes[v].position;
    if (x.y > 0.9995 && x.x > 0.34 && x.x < 0.66 && x.z > 0.34 && x.z < 0.66) continue;
    double sum = 0;
    for (int e = 0; e < int(rmesh.elements.size()); ++e)
      if (rmesh.elements[e].face != rmesh.nodes[v].face)
        sum += element_form_factor(rpoints[v], n, rmesh, room.mesh, e, rvis, 16);
    mean += sum - 1;
    max_err = std::max(max_err, std::fabs(sum - 1));
    ++count;
  }
  mean /= count;
  std::printf("room with block: %d nodes, mean (sum F - 1) = %.2e, max |sum F - 1| = %.2e\n", count, mean, max_err);
  // Measured: mean −1.0e-3, max 5.7e-3 (16 kernel-weighted visibility points per element).
  EXPECT_LT(std::fabs(mean), 3e-3);
  EXPECT_LT(max_err, 2e-2);
}

// AᵢFᵢⱼ = AⱼFⱼᵢ with Fᵢⱼ = (1/Aᵢ)∫ᵢ F(x → j) dx by 16-point stratified quadrature, for
// element pairs that share no vertex (the kernel is singular where they touch), with
// 256-point quadrature over i (the elements are coarse, 0.25–0.5 across, and some pairs
// are 0.2 apart: 16 points leave 30% quadrature error there).
TEST(Radiosity, FormFactorsAreReciprocal) {
  const Scene room = closed_room_with_block();
  const DiscontinuityMesh dmesh = subdivided_mesh(room.mesh, 1);
  const RayTracer tracer(room.mesh);
  const RayVisibility vis(tracer);
  auto element_to_element = [&](int i, int j) {
    const MeshElement& e = dmesh.elements[i];
    const Vec3 a = dmesh.nodes[e.nodes[0]].position, b = dmesh.nodes[e.nodes[1]].position,
               c = dmesh.nodes[e.nodes[2]].position;
    const Vec3 n = room.mesh.faces[e.face].normal;
    double sum = 0;
    int count = 0;
    std::function<void(Vec3, Vec3, Vec3, int)> q = [&](Vec3 x, Vec3 y, Vec3 z, int level) {
      if (level == 0) {
        sum += element_form_factor((1.0 / 3) * (x + y + z), n, dmesh, room.mesh, j, vis, 16);
        ++count;
        return;
      }
      const Vec3 xy = 0.5 * (x + y), yz = 0.5 * (y + z), zx = 0.5 * (z + x);
      q(x, xy, zx, level - 1); q(xy, y, yz, level - 1); q(zx, yz, z, level - 1); q(xy, yz, zx, level - 1);
    };
    q(a, b, c, 4);
    return sum / count;
  };
  double worst = 0, worst_rel = 0, sum_diff = 0, sum_both = 0;
  int pairs = 0;
  for (int i = 0; i < int(dmesh.elements.size()); i += 3)
    for (int j = i + 1; j < int(dmesh.elements.size()); j += 5) {
      const MeshElement &ei = dmesh.elements[i], &ej = dmesh.elements[j];
      if (ei.face == ej.face) continue;
      bool touch = false;
      for (int u : ei.nodes)
        for (int w : ej.nodes) touch |= length(dmesh.nodes[u].position - dmesh.nodes[w].position) < 1e-12;
      if (touch) continue;
      const double aij = ei.area * element_to_element(i, j), aji = ej.area * element_to_element(j, i);
      if (aij == 0 && aji == 0) continue;
      const double diff = std::fabs(aij - aji);
      sum_diff += diff;
      sum_both += aij + aji;
      worst = std::max(worst, diff / (ei.area + ej.area));
      if (std::max(aij, aji) > 1e-4 * (ei.area + ej.area))
        worst_rel = std::max(worst_rel, diff / std::max(aij, aji));
      ++pairs;
    }
  std::printf("reciprocity over %d element pairs: max |AiFij - AjFji| / (Ai + Aj) = %.2e, max relative %.2e, "
              "sum |AiFij - AjFji| / sum (AiFij + AjFji) = %.2e\n",
              pairs, worst, worst_rel, sum_diff / sum_both);
  // Measured: 1.2e-3, 0.248 (a pair 0.3 apart, half hidden by the block: 16 visibility
  // points on a 0.5-wide element) and 1.5e-2 overall. The bound on the worst pair is that
  // value plus 0.05 (a fifth of it) for other visibility sampling.
  EXPECT_GT(pairs, 100);
  EXPECT_LT(worst, 3e-3);
  EXPECT_LT(worst_rel, 0.3);
  EXPECT_LT(sum_diff / sum_both, 0.03);
}

// At convergence a closed room absorbs what its light emits. Where the all-pairs solve
// loses energy, each term measured (closed room with a floating block, green channel):
// - the direct light's element mean: taken as the mean of its three nodes (the linear
//   interpolant) it misses the light's curvature, −1.4% of the emitted power at 1,664
//   elements, −5.9% at 416; by 16-point quadrature of the exact direct light (the default,
//   RadiosityParams::direct_quadrature) 0.01%;
// - collocation of the gather at the nodes: what the elements receive, as the mean of their
//   nodes' gathers, falls short of what they send by 0.47% on a mesh conforming to the
//   contacts (1.6% on a plain subdivision, whose elements straddle the light's footprint on
//   the ceiling: the nodes under the light see only its black back);
// - sweeps (stopped at a residual of 1e-9 here: nothing), visibility sampling (4 or 16
//   rays: 0.005%) and the light's one-sided back (the 1 mm gap under the ceiling: ~1e-4).
TEST(Radiosity, ClosedRoomAbsorbsWhatItEmits) {
  const Scene room = closed_room_with_block();
  const DiscontinuityMesh dmesh = contact_mesh(room, 1664);
  double imbalance[2] = {0, 0};
  for (int quadrature : {0, 16}) {
    RadiosityParams params;
    params.tolerance = 1e-9;
    params.direct_quadrature = quadrature;
    const RadiositySolution sol = solve(room, dmesh, params);
    const double emitted = sol.stats.emitted_power.g, absorbed = sol.stats.absorbed_power.g;
    imbalance[quadrature > 0] = (absorbed - emitted) / emitted;
    std::printf("closed room: %zu elements, direct quadrature %d points: emitted %.6f, absorbed %.6f (%+.3f%%), "
                "%d sweeps\n",
                sol.stats.elements, quadrature, emitted, absorbed, 100 * imbalance[quadrature > 0],
                sol.stats.iterations);
    EXPECT_NEAR(emitted, std::numbers::pi * 0.09, 1e-9);
    for (const Rgb& b : sol.radiosity) ASSERT_TRUE(std::isfinite(b.r) && b.r >= 0);
  }
  // Measured −1.33% with node means, −0.45% with quadrature (the node collocation left).
  EXPECT_LT(std::fabs(imbalance[1]), 0.006);
  EXPECT_LT(std::fabs(imbalance[1]), 0.5 * std::fabs(imbalance[0]));
}
