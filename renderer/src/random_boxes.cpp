#include "penumbra/renderer/random_boxes.hpp"

#include <cmath>

#include "penumbra/renderer/monte_carlo.hpp"

namespace penumbra {
namespace {

void quad(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, int g) {
  s.triangles.push_back({a, b, c}); s.group.push_back(g);
  s.triangles.push_back({a, c, d}); s.group.push_back(g);
}

}  // namespace

Scene random_boxes(int n, uint64_t seed) {
  Pcg32 rng(seed);
  TriangleSoup s;
  quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  quad(s, {-0.5, 3, -0.5}, {0.5, 3, -0.5}, {0.5, 3, 0.5}, {-0.5, 3, 0.5}, 1);
  for (int i = 0; i < n; ++i) {
    const double w = 0.1 + 0.3 * rng.uniform(), d = 0.1 + 0.3 * rng.uniform(), h = 0.1 + 0.4 * rng.uniform();
    const double cx = -2.5 + 5 * rng.uniform(), cz = -2.5 + 5 * rng.uniform();
    const double y0 = i % 3 == 0 ? 0.0 : 0.2 + 1.8 * rng.uniform();
    const double a = M_PI * rng.uniform(), ca = std::cos(a), sa = std::sin(a);
    auto P = [&](double x, double y, double z) { return Vec3{cx + ca * x - sa * z, y0 + y, cz + sa * x + ca * z}; };
    const double X = w / 2, Z = d / 2;
    // Outward-facing quads (counter-clockwise seen from outside).
    quad(s, P(-X, h, -Z), P(-X, h, Z), P(X, h, Z), P(X, h, -Z), 0);   // top
    quad(s, P(-X, 0, -Z), P(X, 0, -Z), P(X, 0, Z), P(-X, 0, Z), 0);   // bottom
    quad(s, P(-X, 0, Z), P(X, 0, Z), P(X, h, Z), P(-X, h, Z), 0);     // +z
    quad(s, P(X, 0, -Z), P(-X, 0, -Z), P(-X, h, -Z), P(X, h, -Z), 0); // -z
    quad(s, P(X, 0, Z), P(X, 0, -Z), P(X, h, -Z), P(X, h, Z), 0);     // +x
    quad(s, P(-X, 0, -Z), P(-X, 0, Z), P(-X, h, Z), P(-X, h, -Z), 0); // -x
  }
  Scene scene;
  scene.path = "random_boxes_" + std::to_string(n);
  scene.materials = {Material{"white", {0.7, 0.7, 0.7}, {}, false}, Material{"light", {0, 0, 0}, {10, 10, 10}, false}};
  std::vector<std::string> names(s.triangles.size(), "box");
  finish_scene(scene, s, names);
  return scene;
}

}  // namespace penumbra
