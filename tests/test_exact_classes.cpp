// The configuration classes of issue 11 (scenes/hard/ and scenes/open/: a tilted light whose plane cuts the
// floor, an occluder sharing an edge with the light, solids sharing an edge, a face or a
// corner; crowds are the randomized regression's): the σ-aspect graph's direct light
// (structures by the traversal, as the renders use them) against the brute force at 1000
// area-uniform points on every face but the lights — lit by the graph or not — within 1e-9
// of the unoccluded form factor outside the chord band (renderer/irradiance_check.hpp).
#include <gtest/gtest.h>

#include <cstdio>

#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/irradiance_check.hpp"
#include "surface_points.hpp"

using namespace penumbra;

namespace {

std::vector<CheckPoint> points_on(const Scene& scene, int count, uint64_t seed) {
  std::vector<CheckPoint> out;
  for (const auto& sp : penumbra::testing::random_points(scene, count, seed, true, 0.0)) out.push_back({sp.p, sp.face});
  return out;
}

}  // namespace

class ExactClass : public ::testing::TestWithParam<const char*> {};

TEST_P(ExactClass, GraphEqualsBruteForceAtEveryPoint) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + GetParam());
  const std::vector<AreaLight>& lights = scene.lights;
  const AspectIrradiance graph(scene.mesh, lights);
  const IrradianceCheck c = check_irradiance(scene.mesh, lights, graph, points_on(scene, 1000, 11), 1e-9);
  std::printf("%s: %zu point-lights, %zu in the chord band, worst %.3g (graph %.17g, brute force %.17g)\n",
              GetParam(), c.points, c.in_band, c.worst, c.worst_graph, c.worst_bruteforce);
  EXPECT_EQ(c.over, 0u) << "worst error " << c.worst << " at point " << c.worst_point << " light " << c.worst_light
                        << ": graph " << c.worst_graph << ", brute force " << c.worst_bruteforce
                        << ", unoccluded " << c.worst_full;
  EXPECT_EQ(c.in_band, 0u);
}

INSTANTIATE_TEST_SUITE_P(Issue11, ExactClass,
                         ::testing::Values("hard/tilted_light.gltf", "open/flap_on_light.gltf", "open/shared_edge_boxes.gltf"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n = n.substr(0, n.find('.'));
                           for (char& c : n) if (c == '/') c = '_';
                           return n;
                         });
