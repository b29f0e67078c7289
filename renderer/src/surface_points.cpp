#include "penumbra/renderer/surface_points.hpp"

#include <algorithm>
#include <array>

#include "penumbra/renderer/monte_carlo.hpp"

namespace penumbra {

std::vector<SurfacePoint> random_surface_points(const Scene& scene, int count, uint64_t seed,
                                                const SurfaceSampling& sampling) {
  Pcg32 rng(seed);
  struct Tri { int face; std::array<int, 3> t; double sign; };
  std::vector<Tri> tris;
  std::vector<double> cdf;
  double total = 0;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f) {
    if (sampling.skip_lights && scene.face_light[f] >= 0) continue;
    for (double sign : {1.0, -1.0}) {
      if (sign < 0 && !(sampling.back_sides && scene.material(f).double_sided)) continue;
      for (const auto& t : scene.mesh.faces[f].triangles) {
        const Vec3 a = scene.mesh.vertices[t[0]], b = scene.mesh.vertices[t[1]], c = scene.mesh.vertices[t[2]];
        total += 0.5 * length(cross(b - a, c - a));
        tris.push_back({f, t, sign});
        cdf.push_back(total);
      }
    }
  }
  std::vector<SurfacePoint> out;
  if (tris.empty() || !(total > 0)) return out;
  const double m = sampling.margin;
  for (int i = 0; i < count; ++i) {
    const double u = rng.uniform() * total;
    const size_t k = std::min(size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin()), tris.size() - 1);
    double b1 = rng.uniform(), b2 = rng.uniform();
    if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
    // (uniform() gives multiples of 2^-24, so with m = 0 these clamps change nothing.)
    b1 = std::clamp(b1, m, 1 - 2 * m); b2 = std::clamp(b2, m, 1 - m - b1);
    const auto& t = tris[k].t;
    const Vec3 a = scene.mesh.vertices[t[0]], b = scene.mesh.vertices[t[1]], c = scene.mesh.vertices[t[2]];
    out.push_back({(1 - b1 - b2) * a + b1 * b + b2 * c, tris[k].sign * scene.mesh.faces[tris[k].face].normal,
                   tris[k].face});
  }
  return out;
}

}  // namespace penumbra
