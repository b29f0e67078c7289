#include "penumbra/renderer/random_crowd.hpp"

#include <cmath>

#include "box_scenes.hpp"
#include "penumbra/renderer/monte_carlo.hpp"

namespace penumbra {
namespace {

// A rotation R and an origin c: the frame a box and its partner share. A corner's world
// position is c + R·(x, y, z), computed by one expression, so equal local coordinates give
// equal doubles and shared corners are shared exactly.
struct Frame {
  Vec3 c, ex, ey, ez;  // R's columns
  Vec3 at(double x, double y, double z) const { return c + x * ex + y * ey + z * ez; }
};

// The box [x0, x1] × [y0, y1] × [z0, z1] of the frame, faces outward (counter-clockwise seen
// from outside, R being a proper rotation).
void box(TriangleSoup& s, const Frame& f, double x0, double x1, double y0, double y1, double z0, double z1) {
  box_scenes::box(s, [&](double x, double y, double z) { return f.at(x, y, z); }, x0, x1, y0, y1, z0, z1);
}

Frame random_frame(Pcg32& rng, Vec3 centre) {
  // Axis uniform on the sphere, angle uniform in [0, π): Rodrigues' rotation.
  const double z = 2 * rng.uniform() - 1, phi = 2 * M_PI * rng.uniform(), r = std::sqrt(std::max(0.0, 1 - z * z));
  const Vec3 k{r * std::cos(phi), z, r * std::sin(phi)};
  const double a = M_PI * rng.uniform(), c = std::cos(a), s = std::sin(a), t = 1 - c;
  Frame f;
  f.c = centre;
  f.ex = {t * k.x * k.x + c, t * k.x * k.y + s * k.z, t * k.x * k.z - s * k.y};
  f.ey = {t * k.x * k.y - s * k.z, t * k.y * k.y + c, t * k.y * k.z + s * k.x};
  f.ez = {t * k.x * k.z + s * k.y, t * k.y * k.z - s * k.x, t * k.z * k.z + c};
  return f;
}

}  // namespace

Scene random_crowd(int n, uint64_t seed) {
  Pcg32 rng(seed, 0x2545f4914f6cdd1dULL);
  TriangleSoup s;
  add_quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  add_quad(s, {-0.8, 2.6, -0.8}, {0.8, 2.6, -0.8}, {0.8, 2.6, 0.8}, {-0.8, 2.6, 0.8}, 1);
  auto side = [&] { return 0.1 + 0.4 * rng.uniform(); };
  for (int i = 0; i < n; ++i) {
    // Corners reach 0.87 m (a 0.5 m cube's diagonal) from the frame's origin: below 1.6 m
    // they stay under the light's plane.
    const Vec3 centre{-2 + 4 * rng.uniform(), 1.6 * rng.uniform(), -2 + 4 * rng.uniform()};
    const Frame f = random_frame(rng, centre);
    const double w = side(), h = side(), d = side();
    box(s, f, 0, w, 0, h, 0, d);
    if (i % 4 != 3) continue;
    // The partner, in the same frame (one box of the n).
    ++i;
    if (i >= n) break;
    const double w2 = side(), h2 = side(), d2 = side();
    switch (int(rng.uniform() * 4)) {
      case 0: box(s, f, -w2, 0, 0, h, -d2, 0); break;                     // the edge x = z = 0
      case 1: box(s, f, -w2, 0, 0, h, 0, d); break;                       // the whole face x = 0
      case 2: box(s, f, -w2, 0, 0, std::min(h2, h), 0, std::min(d2, d)); break;  // part of it
      default: box(s, f, -w2, 0, -h2, 0, -d2, 0); break;                  // the corner 0
    }
  }
  return box_scenes::make_scene(s, "random_crowd_" + std::to_string(n) + "_seed" + std::to_string(seed));
}

}  // namespace penumbra
