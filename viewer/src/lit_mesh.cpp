// STAND-IN for the radiosity solution: until the radiosity module delivers its
// discontinuity-conforming mesh and interreflection solve, the viewer lights a uniform
// refinement with exact *direct* light at its vertices. Linear interpolation between
// vertices then blurs shadow boundaries and leaks light at contacts — exactly what the
// discontinuity mesh is for — but wherever the light is smooth it matches the offline
// renderer to within the interpolation error.
#include "penumbra/viewer/lit_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>

#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/progress.hpp"

namespace penumbra {

double resolved_max_edge(const Scene& scene, const LitMeshParams& params) {
  return params.max_edge > 0 ? params.max_edge : scene.mesh.diagonal() / 64.0;
}

namespace {

bool finite(Rgb c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); }

}  // namespace

LitMesh compute_lit_mesh(const Scene& scene, const LitMeshParams& params, LitMeshProgress* watcher) {
  const auto start = std::chrono::steady_clock::now();
  LitMesh lit;
  lit.max_edge = resolved_max_edge(scene, params);
  lit.mesh = refine_uniformly(scene.mesh, lit.max_edge, params.max_level);
  const size_t nv = lit.vertex_count();
  lit.front.assign(nv, Rgb{});
  lit.back.assign(nv, Rgb{});
  if (watcher) watcher->total = (long long)nv;
  if (watcher && watcher->cancel) return lit;

  // Built once: every light's occluders, preprocessed (aspect/backprojection.hpp).
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  Progress bar("lit mesh: " + std::to_string(nv) + " vertices", (long long)nv, params.progress);
  std::atomic<int> nonfinite{0};
  const double inv_pi = 1.0 / std::numbers::pi;
  // simple_partitioner: chunks of at most 256 vertices (each costs tens of microseconds),
  // so that progress moves smoothly and a cancel takes effect within milliseconds; the
  // default partitioner hands out far larger ranges.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 256), [&](const tbb::blocked_range<size_t>& r) {
    if (watcher && watcher->cancel) return;
    for (size_t v = r.begin(); v < r.end(); ++v) {
      const int f = int(lit.mesh.vertex_face[v]);
      const Face& face = scene.mesh.faces[f];
      const Material& mat = scene.material(f);
      // On the face's plane exactly, as the offline renderer shades (welding moves
      // vertices by up to its tolerance).
      const Vec3 q = lit.mesh.positions[v];
      const Vec3 p = q - (dot(face.normal, q) - face.offset) * face.normal;
      Rgb e = scene.lights.empty() ? Rgb{} : oracle.irradiance(p, face.normal, f);
      if (!finite(e)) { e = {}; ++nonfinite; }
      lit.front[v] = inv_pi * (mat.reflectance * e);
      if (mat.emissive()) lit.front[v] += mat.emission;   // emission leaves the front only
      if (mat.double_sided && !scene.lights.empty()) {
        Rgb eb = oracle.irradiance(p, -face.normal, f);
        if (!finite(eb)) { eb = {}; ++nonfinite; }
        lit.back[v] = inv_pi * (mat.reflectance * eb);
      }
    }
    bar.advance((long long)r.size());
    if (watcher) watcher->done += (long long)r.size();
  }, tbb::simple_partitioner());
  bar.finish();
  lit.nonfinite = nonfinite;
  lit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return lit;
}

}  // namespace penumbra
