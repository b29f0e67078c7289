#include "penumbra/renderer/box_stack.hpp"

namespace penumbra {
namespace {

void quad(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, int g) {
  s.triangles.push_back({a, b, c}); s.group.push_back(g);
  s.triangles.push_back({a, c, d}); s.group.push_back(g);
}

}  // namespace

Scene box_stack(int k, int layers) {
  TriangleSoup s;
  quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  quad(s, {-0.5, 3, -0.5}, {0.5, 3, -0.5}, {0.5, 3, 0.5}, {-0.5, 3, 0.5}, 1);
  const double extent = 5.0, cell = extent / k, half = 0.25 * cell, h = 0.3;
  for (int layer = 0; layer < layers; ++layer) {
    const double y0 = 0.4 + 0.6 * layer, shift = layer % 2 ? 0.25 * cell : 0.0;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        const double cx = -0.5 * extent + (i + 0.5) * cell + shift, cz = -0.5 * extent + (j + 0.5) * cell + shift;
        auto P = [&](double x, double y, double z) { return Vec3{cx + x, y0 + y, cz + z}; };
        const double X = half, Z = half;
        quad(s, P(-X, h, -Z), P(-X, h, Z), P(X, h, Z), P(X, h, -Z), 0);   // top
        quad(s, P(-X, 0, -Z), P(X, 0, -Z), P(X, 0, Z), P(-X, 0, Z), 0);   // bottom
        quad(s, P(-X, 0, Z), P(X, 0, Z), P(X, h, Z), P(-X, h, Z), 0);     // +z
        quad(s, P(X, 0, -Z), P(-X, 0, -Z), P(-X, h, -Z), P(X, h, -Z), 0); // -z
        quad(s, P(X, 0, Z), P(X, 0, -Z), P(X, h, -Z), P(X, h, Z), 0);     // +x
        quad(s, P(-X, 0, -Z), P(-X, 0, Z), P(-X, h, Z), P(-X, h, -Z), 0); // -x
      }
  }
  Scene scene;
  scene.path = "box_stack_" + std::to_string(k) + "x" + std::to_string(k) + "x" + std::to_string(layers);
  scene.materials = {Material{"white", {0.7, 0.7, 0.7}, {}, false}, Material{"light", {0, 0, 0}, {10, 10, 10}, false}};
  std::vector<std::string> names(s.triangles.size(), "box");
  finish_scene(scene, s, names);
  return scene;
}

}  // namespace penumbra
