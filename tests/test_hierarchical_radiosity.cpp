// The hierarchical solver (radiosity/hierarchical_solver.hpp) against the invariants the
// all-pairs solve meets: the furnace (B = πLe/(1−ρ) in a closed emitting box), closed rows
// (what a leaf gathers from a uniform unit exitance is 1 in an empty closed box),
// reciprocity of the transport the links imply between elements (AᵢTᵢⱼ = AⱼTⱼᵢ), energy
// balance in a closed room, agreement with the all-pairs solve, and links growing about
// linearly with the elements.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "closed_scenes.hpp"
#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/radiosity/hierarchical_solver.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/ray_visibility.hpp"

using namespace penumbra;
using namespace penumbra::testing;

namespace {

struct Solved {
  RadiositySolution solution;
  HierarchicalState state;
};

Solved solve(const Scene& scene, const DiscontinuityMesh& dmesh, RadiosityParams params) {
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  const RayTracer tracer(scene.mesh);
  const RayVisibility visibility(tracer);
  Solved out;
  auto direct = [&](int face, Vec3 p, Vec3 n) { return oracle.irradiance(p, n, face); };
  if (params.solver == RadiositySolver::hierarchical)
    out.solution = solve_hierarchical(scene.mesh, surface_materials(scene), dmesh, direct, visibility, params, &out.state);
  else
    out.solution = solve_radiosity(scene.mesh, surface_materials(scene), dmesh, direct, visibility, params);
  return out;
}

RadiosityParams hierarchical(double tolerance = 1e-9) {
  RadiosityParams p;
  p.solver = RadiositySolver::hierarchical;
  p.tolerance = tolerance;
  return p;
}

}  // namespace

// In the closed emitting box B = πLe/(1−ρ) holds as exactly as the links' row sums are 1:
// every leaf gathers through its chain of links from a partition of the other faces, each
// link's form factor exact (Lambert) for leaves and a point kernel with bounded error above.
TEST(HierarchicalRadiosity, FurnaceGivesEOverOneMinusRho) {
  // ρ = 0.5 at a tight tolerance (links mostly between leaves: the form factors are then
  // Lambert's, exact), ρ = 0.8 at the default (more links between groups: the point
  // kernel's error, bounded per link by the tolerance, shows).
  for (const auto& [rho, tolerance] : {std::pair{0.5, 1e-6}, std::pair{0.8, 1e-5}}) {
    const Scene scene = furnace(rho);
    const DiscontinuityMesh dmesh = subdivided_mesh(scene.mesh, 3);
    RadiosityParams params = hierarchical();
    params.link_tolerance = tolerance;
    const Solved s = solve(scene, dmesh, params);
    const double expected = std::numbers::pi / (1 - rho);
    double worst = 0, mean = 0;
    for (const Rgb& b : s.solution.radiosity) {
      worst = std::max(worst, std::fabs(b.g - expected) / expected);
      mean += (b.g - expected) / expected;
    }
    mean /= double(s.solution.radiosity.size());
    std::printf("hierarchical furnace rho=%.1f, link tolerance %.0e: %zu elements, %lld links (%.1f per element), "
                "%d sweeps, mean (B - pi/(1-rho))/B = %.2e, max %.2e\n",
                rho, tolerance, dmesh.elements.size(), s.solution.stats.pairs_kept,
                double(s.solution.stats.pairs_kept) / dmesh.elements.size(), s.solution.stats.iterations, mean, worst);
    // Measured 4e-9 / 2e-7 at 1e-6 (ρ 0.5) and 2.6e-3 / 7.6e-3 at 1e-5 (ρ 0.8, where a row's
    // error is amplified 1/(1−ρ) = 5 times).
    if (tolerance < 1e-5) {
      EXPECT_LT(worst, 1e-5);
    } else {
      EXPECT_LT(worst, 1.5e-2);
      EXPECT_LT(std::fabs(mean), 5e-3);
    }
  }
}

// What every leaf gathers from R̄ = 1 everywhere: 1 in the empty closed box (its links'
// sources tile the other five walls), and the implied element-to-element transport is
// reciprocal, AᵢTᵢⱼ = AⱼTⱼᵢ, in the room with a block.
TEST(HierarchicalRadiosity, RowsSumToOneAndTransportIsReciprocal) {
  {
    const Scene scene = furnace(0.5);
    const DiscontinuityMesh dmesh = subdivided_mesh(scene.mesh, 3);
    const Solved s = solve(scene, dmesh, hierarchical());
    const std::vector<double> rows = apply_transport(s.state, dmesh, std::vector<double>(dmesh.elements.size(), 1.0));
    double worst = 0, mean = 0;
    for (double r : rows) {
      worst = std::max(worst, std::fabs(r - 1));
      mean += (r - 1) / rows.size();
    }
    std::printf("empty box, default link tolerance: mean (sum_j T_ij - 1) = %.2e, max |sum_j T_ij - 1| = %.2e over "
                "%zu leaves\n", mean, worst, rows.size());
    // Measured max 1.3e-2 (leaves whose links end at groups: the point kernel).
    EXPECT_LT(worst, 2e-2);
    EXPECT_LT(std::fabs(mean), 5e-3);
  }
  const Scene room = closed_room_with_block();
  const DiscontinuityMesh dmesh = subdivided_mesh(room.mesh, 2);
  const Solved s = solve(room, dmesh, hierarchical());
  const size_t M = dmesh.elements.size();
  std::vector<std::vector<double>> T(M);  // T[j][i]: transport from j to i
  for (size_t j = 0; j < M; ++j) {
    std::vector<double> unit(M, 0.0);
    unit[j] = 1;
    T[j] = apply_transport(s.state, dmesh, unit);
  }
  double sum_diff = 0, sum_both = 0, worst = 0;
  for (size_t i = 0; i < M; ++i)
    for (size_t j = i + 1; j < M; ++j) {
      bool touch = false;  // the kernel is singular where elements touch: centroid collocation is coarse there
      for (int u : dmesh.elements[i].nodes)
        for (int w : dmesh.elements[j].nodes)
          touch |= length(dmesh.nodes[u].position - dmesh.nodes[w].position) < 1e-12;
      if (touch) continue;
      const double aij = dmesh.elements[i].area * T[j][i], aji = dmesh.elements[j].area * T[i][j];
      sum_diff += std::fabs(aij - aji);
      sum_both += aij + aji;
      worst = std::max(worst, std::fabs(aij - aji) / (dmesh.elements[i].area + dmesh.elements[j].area));
    }
  std::printf("reciprocity over %zu elements: sum |AiTij - AjTji| / sum (AiTij + AjTji) = %.2e, "
              "max |AiTij - AjTji| / (Ai + Aj) = %.2e\n",
              M, sum_diff / sum_both, worst);
  // Measured 5.8e-2 and 0.14 (coarse elements, 0.25–0.5 across, collocated at their
  // centroids; the all-pairs solve's nodes measure 1.1e-2 with 256-point quadrature).
  EXPECT_LT(sum_diff / sum_both, 0.08);
  EXPECT_LT(worst, 0.2);
}

// The hierarchical solution against the all-pairs one on the same mesh: the indirect
// irradiance at the nodes, relative to its mean. The largest differences are at the light's
// footprint on the ceiling (a node a hair inside it sees the room through the 1 mm gap; the
// leaf's links, made from its centroid, do not), so the 99th percentile is bounded.
TEST(HierarchicalRadiosity, AgreesWithAllPairs) {
  const Scene room = closed_room_with_block();
  const DiscontinuityMesh dmesh = subdivided_mesh(room.mesh, 3);
  RadiosityParams ap;
  ap.tolerance = 1e-9;
  const Solved a = solve(room, dmesh, ap);
  const Solved h = solve(room, dmesh, hierarchical());
  double sum = 0, diff = 0;
  std::vector<double> rel;
  for (size_t v = 0; v < dmesh.nodes.size(); ++v) sum += a.solution.indirect[v].g;
  const double mean = sum / dmesh.nodes.size();
  for (size_t v = 0; v < dmesh.nodes.size(); ++v) {
    const double d = std::fabs(h.solution.indirect[v].g - a.solution.indirect[v].g);
    diff += d;
    rel.push_back(d / mean);
  }
  std::sort(rel.begin(), rel.end());
  const double p99 = rel[size_t(0.99 * (rel.size() - 1))];
  std::printf("hierarchical vs all-pairs, %zu nodes: mean |dE_i| / mean E_i = %.2e, p99 %.2e, max %.2e; links %lld "
              "vs pairs %lld\n",
              dmesh.nodes.size(), diff / sum, p99, rel.back(), h.solution.stats.pairs_kept, a.solution.stats.pairs_kept);
  // Measured 2.6e-2 mean.
  EXPECT_LT(diff / sum, 0.04);
  EXPECT_LT(p99, 0.3);
}

// Energy balance of the hierarchical solve in the closed room with a floating block, on
// the mesh the renderer solves on (conforming to the contacts): emitted = absorbed within
// 0.1%.
TEST(HierarchicalRadiosity, ClosedRoomAbsorbsWhatItEmits) {
  const Scene room = closed_room_with_block();
  const DiscontinuityMesh dmesh = contact_mesh(room, 6656);
  const Solved s = solve(room, dmesh, hierarchical(1e-7));
  const double emitted = s.solution.stats.emitted_power.g, absorbed = s.solution.stats.absorbed_power.g;
  std::printf("hierarchical closed room: %zu elements, %lld links, emitted %.6f, absorbed %.6f (%+.3f%%)\n",
              dmesh.elements.size(), s.solution.stats.pairs_kept, emitted, absorbed,
              100 * (absorbed - emitted) / emitted);
  EXPECT_LT(std::fabs(absorbed - emitted) / emitted, 1e-3);
}

// Links per element stay bounded as the mesh is refined (all pairs grow as the square).
TEST(HierarchicalRadiosity, LinksGrowLinearly) {
  const Scene room = closed_room_with_block();
  std::vector<double> per_element;
  for (int level : {2, 3, 4, 5}) {  // 416 to 26,624 elements
    const DiscontinuityMesh dmesh = subdivided_mesh(room.mesh, level);
    const Solved s = solve(room, dmesh, hierarchical(1e-6));
    per_element.push_back(double(s.solution.stats.pairs_kept) / dmesh.elements.size());
    std::printf("level %d: %zu elements, %lld links (%.1f per element), %lld shadow rays\n", level,
                dmesh.elements.size(), s.solution.stats.pairs_kept, per_element.back(), s.solution.stats.shadow_rays);
  }
  // 64× the elements from level 2 to 5: links per element may grow by a log factor at most.
  EXPECT_LT(per_element.back(), 3 * per_element.front() + 20);
}
