// The randomized regression of issue 11: random crowds of boxes (renderer/random_crowd.hpp:
// random rotations about arbitrary axes, touching and interpenetrating each other and the
// floor, pairs sharing an edge, a face or a corner exactly). At 1000 area-uniform points per
// scene on every face but the light, the σ-aspect graph's direct light (traversal structures,
// as the renders use) equals the brute force within 1e-9 of the unoccluded form factor
// outside the chord band; the points inside the band are counted and printed.
//
// ctest runs 16 boxes, seeds 1-20 (tests/CMakeLists.txt); larger crowds are not all exact
// yet (aspect/README.md, "Configuration classes"). The mix of sizes and seeds is set by
//   PENUMBRA_CROWD_SIZES  (comma-separated box counts, default 40,80,160)
//   PENUMBRA_CROWD_SEEDS  (per size: N for seeds 1..N, default 20; or a list of seeds and
//                          ranges, e.g. 4,13-20)
// e.g. the full set: PENUMBRA_CROWD_SIZES=40,80,160 PENUMBRA_CROWD_SEEDS=20 build/bin/test_crowd_regression
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "penumbra/renderer/irradiance_check.hpp"
#include "penumbra/renderer/random_crowd.hpp"
#include "surface_points.hpp"

using namespace penumbra;

namespace {

std::vector<int> sizes_from_env() {
  const char* s = std::getenv("PENUMBRA_CROWD_SIZES");
  std::stringstream in(s ? s : "40,80,160");
  std::vector<int> out;
  for (std::string item; std::getline(in, item, ',');) out.push_back(std::stoi(item));
  return out;
}

std::vector<int> seeds_from_env() {
  const char* s = std::getenv("PENUMBRA_CROWD_SEEDS");
  const std::string text = s ? s : "20";
  std::vector<int> out;
  if (text.find_first_of(",-") == std::string::npos) {
    for (int seed = 1; seed <= std::stoi(text); ++seed) out.push_back(seed);
    return out;
  }
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const size_t dash = item.find('-');
    const int lo = std::stoi(item.substr(0, dash)), hi = dash == std::string::npos ? lo : std::stoi(item.substr(dash + 1));
    for (int seed = lo; seed <= hi; ++seed) out.push_back(seed);
  }
  return out;
}

}  // namespace

TEST(RandomCrowd, GraphEqualsBruteForceOutsideTheChordBand) {
  size_t judged = 0, in_band = 0, scenes = 0, wrong = 0, wrong_scenes = 0;
  double worst = 0;
  for (int n : sizes_from_env())
    for (int seed : seeds_from_env()) {
      const Scene scene = random_crowd(n, uint64_t(seed));
      const AspectIrradiance graph(scene.mesh, scene.lights);
      std::vector<CheckPoint> points;
      for (const auto& sp : penumbra::testing::random_points(scene, 1000, uint64_t(seed) * 7919 + n, true, 0.0))
        points.push_back({sp.p, sp.face});
      const IrradianceCheck c = check_irradiance(scene.mesh, scene.lights, graph, points, 1e-9);
      std::printf("crowd %3d seed %2d: %zu faces, %zu regions, %zu points, %zu in band, %zu wrong, worst %.3g\n",
                  n, seed, scene.mesh.faces.size(), graph.graph(0).regions().size(), c.points, c.in_band, c.over,
                  c.worst);
      std::fflush(stdout);
      EXPECT_EQ(c.over, 0u) << "crowd " << n << " seed " << seed << ": worst " << c.worst << " at point "
                            << c.worst_point << " (" << points[c.worst_point].p.x << ", " << points[c.worst_point].p.y
                            << ", " << points[c.worst_point].p.z << ") face " << points[c.worst_point].face
                            << ": graph " << c.worst_graph << ", brute force " << c.worst_bruteforce;
      wrong += c.over;
      wrong_scenes += c.over > 0;
      judged += c.points - c.in_band;
      in_band += c.in_band;
      worst = std::max(worst, c.worst);
      ++scenes;
    }
  std::printf("%zu scenes: %zu points judged, %zu in the chord band, %zu wrong in %zu scenes, worst error %.3g\n", scenes,
              judged, in_band, wrong, wrong_scenes, worst);
}
