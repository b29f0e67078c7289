// Random test points on a scene's surfaces, shared by the tests that compare estimators
// point by point.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra::testing {

struct SurfacePoint {
  Vec3 p, n;
  int face;
};

/// Uniform random points on the surface (area-weighted) with barycentric coordinates ≥
/// margin; a double-sided face counts once per side (n = ± its normal).
inline std::vector<SurfacePoint> random_points(const Scene& scene, int count, uint64_t seed, bool skip_lights,
                                        double margin = 1e-3) {
  Pcg32 rng(seed);
  struct Tri { int face; std::array<int, 3> t; double sign; };
  std::vector<Tri> tris;
  std::vector<double> cdf;
  double total = 0;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f) {
    if (skip_lights && scene.face_light[f] >= 0) continue;
    for (double sign : {1.0, -1.0}) {
      if (sign < 0 && !scene.material(f).double_sided) continue;
      for (const auto& t : scene.mesh.faces[f].triangles) {
        const Vec3 a = scene.mesh.vertices[t[0]], b = scene.mesh.vertices[t[1]], c = scene.mesh.vertices[t[2]];
        total += 0.5 * length(cross(b - a, c - a));
        tris.push_back({f, t, sign});
        cdf.push_back(total);
      }
    }
  }
  std::vector<SurfacePoint> out;
  for (int i = 0; i < count; ++i) {
    const double u = rng.uniform() * total;
    const size_t k = std::min(size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin()), tris.size() - 1);
    double b1 = rng.uniform(), b2 = rng.uniform();
    if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
    b1 = std::clamp(b1, margin, 1 - 2 * margin); b2 = std::clamp(b2, margin, 1 - margin - b1);
    const auto& t = tris[k].t;
    const Vec3 a = scene.mesh.vertices[t[0]], b = scene.mesh.vertices[t[1]], c = scene.mesh.vertices[t[2]];
    out.push_back({(1 - b1 - b2) * a + b1 * b + b2 * c, tris[k].sign * scene.mesh.faces[tris[k].face].normal,
                   tris[k].face});
  }
  return out;
}

}  // namespace penumbra::testing
