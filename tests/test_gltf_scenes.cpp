// Real glTF scenes (issue 15): emissive meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "gltf_fixture.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/scene.hpp"

#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

using namespace penumbra;
namespace fs = std::filesystem;
namespace fx = gltf_fixture;

namespace {

fs::path test_dir() { return fx::temp_dir("gltf_scenes"); }

// Emitted power of every light: Σ π L A (one-sided Lambertian emitters).
Rgb emitted_power(const Scene& s) {
  Rgb p;
  for (const AreaLight& l : s.lights) p += (M_PI * l.polygon.area) * l.radiance;
  return p;
}

// A floor under a curved emissive lamp: `segments` strips around half a cylinder of radius
// r and length len, facing outward-down, one primitive, one material.
fx::Builder curved_lamp(int segments, double r, double len, double radiance) {
  fx::Builder b;
  const int white = b.material({.name = "floor", .base = {0.5, 0.5, 0.5}});
  const int lamp = b.material({.name = "lamp", .emissive = {1, 1, 1}, .strength = radiance});
  b.node({.mesh = b.mesh({{.positions = b.positions({{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {-2, 0, -2}, {2, 0, 2}, {2, 0, -2}}),
                           .material = white}}, "floor")});
  std::vector<std::array<float, 3>> p;
  for (int k = 0; k < segments; ++k) {
    // Angles from 0 to π below the axis (y = 1): points (r cos a, 1 - r sin a, z).
    const double a0 = M_PI * k / segments, a1 = M_PI * (k + 1) / segments;
    const std::array<float, 3> p00{float(r * std::cos(a0)), float(1 - r * std::sin(a0)), float(-len / 2)};
    const std::array<float, 3> p01{float(r * std::cos(a0)), float(1 - r * std::sin(a0)), float(len / 2)};
    const std::array<float, 3> p10{float(r * std::cos(a1)), float(1 - r * std::sin(a1)), float(-len / 2)};
    const std::array<float, 3> p11{float(r * std::cos(a1)), float(1 - r * std::sin(a1)), float(len / 2)};
    // Outward normal (cos a, -sin a, 0): winding p00, p11, p10 is counter-clockwise about it.
    for (auto q : {p00, p11, p10, p00, p01, p11}) p.push_back(q);
  }
  b.node({.mesh = b.mesh({{.positions = b.positions(p), .material = lamp}}, "lamp")});
  return b;
}

}  // namespace

TEST(EmissiveMesh, ACurvedLampIsOneLightPerPlanarPatchWithItsPowerPreserved) {
  const int segments = 12;
  const double r = 0.2, len = 1.0, L = 7;
  const Scene s = load_gltf(curved_lamp(segments, r, len, L).write_gltf(test_dir() / "curved_lamp.gltf"));
  ASSERT_EQ(s.lights.size(), size_t(segments));
  // Σ π L A over the lights = π L × the strips' area (chord × length each).
  const double chord = 2 * r * std::sin(M_PI / segments / 2);
  const double expected = M_PI * L * segments * chord * len;
  const Rgb p = emitted_power(s);
  EXPECT_NEAR(p.r, expected, 1e-6 * expected);
  EXPECT_NEAR(p.g, expected, 1e-6 * expected);
  for (const AreaLight& l : s.lights) {
    EXPECT_DOUBLE_EQ(l.radiance.r, L);
    EXPECT_NEAR(l.polygon.area, chord * len, 1e-6);
    // Each σ faces outward and down from the axis.
    Vec3 c;
    for (const Vec3& q : l.polygon.loops[0]) c += (1.0 / l.polygon.loops[0].size()) * q;
    EXPECT_GT(dot(l.polygon.normal, Vec3{c.x, c.y - 1, 0}), 0);
  }
}
