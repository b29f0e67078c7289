#include "penumbra/renderer/random_boxes.hpp"

#include <cmath>

#include "box_scenes.hpp"
#include "penumbra/renderer/monte_carlo.hpp"

namespace penumbra {
using namespace box_scenes;

Scene random_boxes(int n, uint64_t seed) {
  Pcg32 rng(seed);
  TriangleSoup s;
  add_quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  add_quad(s, {-0.5, 3, -0.5}, {0.5, 3, -0.5}, {0.5, 3, 0.5}, {-0.5, 3, 0.5}, 1);
  for (int i = 0; i < n; ++i) {
    const double w = 0.1 + 0.3 * rng.uniform(), d = 0.1 + 0.3 * rng.uniform(), h = 0.1 + 0.4 * rng.uniform();
    const double cx = -2.5 + 5 * rng.uniform(), cz = -2.5 + 5 * rng.uniform();
    const double y0 = i % 3 == 0 ? 0.0 : 0.2 + 1.8 * rng.uniform();
    const double a = M_PI * rng.uniform(), ca = std::cos(a), sa = std::sin(a);
    auto P = [&](double x, double y, double z) { return Vec3{cx + ca * x - sa * z, y0 + y, cz + sa * x + ca * z}; };
    const double X = w / 2, Z = d / 2;
    box(s, P, -X, X, 0, h, -Z, Z);
  }
  return make_scene(s, "random_boxes_" + std::to_string(n));
}

}  // namespace penumbra
