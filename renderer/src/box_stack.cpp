#include "penumbra/renderer/box_stack.hpp"

#include "box_scenes.hpp"

namespace penumbra {
using namespace box_scenes;

Scene box_stack(int k, int layers) {
  TriangleSoup s;
  add_quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  add_quad(s, {-0.5, 3, -0.5}, {0.5, 3, -0.5}, {0.5, 3, 0.5}, {-0.5, 3, 0.5}, 1);
  const double extent = 5.0, cell = extent / k, half = 0.25 * cell, h = 0.3;
  for (int layer = 0; layer < layers; ++layer) {
    const double y0 = 0.4 + 0.6 * layer, shift = layer % 2 ? 0.25 * cell : 0.0;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        const double cx = -0.5 * extent + (i + 0.5) * cell + shift, cz = -0.5 * extent + (j + 0.5) * cell + shift;
        auto P = [&](double x, double y, double z) { return Vec3{cx + x, y0 + y, cz + z}; };
        box(s, P, -half, half, 0, h, -half, half);
      }
  }
  return make_scene(s, "box_stack_" + std::to_string(k) + "x" + std::to_string(k) + "x" + std::to_string(layers));
}

}  // namespace penumbra
