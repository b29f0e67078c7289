#include "penumbra/renderer/render.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/progress.hpp"
#include "penumbra/renderer/ray_tracer.hpp"

namespace penumbra {

const char* to_string(DirectMethod m) {
  switch (m) {
    case DirectMethod::bruteforce: return "bruteforce";
    case DirectMethod::mc: return "mc";
    case DirectMethod::aspect: return "aspect";
  }
  return "?";
}

bool parse_direct_method(const std::string& s, DirectMethod& out) {
  if (s == "bruteforce") { out = DirectMethod::bruteforce; return true; }
  if (s == "mc") { out = DirectMethod::mc; return true; }
  if (s == "aspect") { out = DirectMethod::aspect; return true; }
  return false;
}

namespace {

uint64_t mix(uint64_t x) {  // splitmix64 finaliser: decorrelates per-pixel seeds
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

Image render(const Scene& scene, const RenderParams& params, RenderStats* stats) {
  if (scene.lights.empty()) throw InputError(scene.path + ": the scene has no emissive material, so nothing is lit");
  const auto start = std::chrono::steady_clock::now();
  const int width = params.width;
  const int height = params.height > 0 ? params.height
                     : scene.camera.aspect_ratio ? std::max(1, int(std::lround(width / *scene.camera.aspect_ratio)))
                                                 : width;
  Image image(width, height);
  const RayTracer tracer(scene.mesh);
  const PinholeCamera camera(scene.camera, width, height);
  std::unique_ptr<DirectIrradianceOracle> oracle;
  std::unique_ptr<MonteCarloDirect> mc;
  std::unique_ptr<AspectIrradiance> aspect;
  double seconds_graph = 0;
  if (params.method == DirectMethod::bruteforce) {
    oracle = std::make_unique<DirectIrradianceOracle>(scene.mesh, scene.lights);
  } else if (params.method == DirectMethod::aspect) {
    const auto t0 = std::chrono::steady_clock::now();
    aspect = std::make_unique<AspectIrradiance>(scene.mesh, scene.lights);
    // The graph covers the front sides of faces; a double-sided face's back is lit through
    // the brute force.
    oracle = std::make_unique<DirectIrradianceOracle>(scene.mesh, scene.lights);
    seconds_graph = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    mc = std::make_unique<MonteCarloDirect>(scene, tracer);
  }

  const int spp = std::max(1, params.spp);
  const int side = int(std::lround(std::sqrt(double(spp))));
  const bool square = side * side == spp;
  std::atomic<long long> shading_points{0}, shadow_rays{0};
  tbb::combinable<BackprojectionStats> bp_stats;
  Progress progress("render " + std::to_string(width) + "x" + std::to_string(height) + " " +
                        to_string(params.method),
                    height, params.progress);

  tbb::parallel_for(tbb::blocked_range<int>(0, height, 1), [&](const tbb::blocked_range<int>& rows) {
    BackprojectionStats& local = bp_stats.local();
    long long points = 0, rays = 0;
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < width; ++x) {
        // Camera jitter and light sampling draw from separate streams, so every method
        // sees the same camera samples and their images differ only in the light.
        const uint64_t pixel_seed = mix(params.seed * 0x100000001b3ULL + uint64_t(y) * width + x);
        Pcg32 rng(pixel_seed);
        Pcg32 light_rng(pixel_seed, 0x5851f42d4c957f2dULL);
        // Latin-hypercube strata when spp is not a square: shuffle the y strata.
        std::vector<int> perm(spp);
        std::iota(perm.begin(), perm.end(), 0);
        if (!square)
          for (int i = spp - 1; i > 0; --i) std::swap(perm[i], perm[rng.next() % uint32_t(i + 1)]);
        Rgb sum;
        for (int s = 0; s < spp; ++s) {
          double jx, jy;
          if (square) {
            jx = ((s % side) + rng.uniform()) / side;
            jy = ((s / side) + rng.uniform()) / side;
          } else {
            jx = (s + rng.uniform()) / spp;
            jy = (perm[s] + rng.uniform()) / spp;
          }
          const Vec3 dir = camera.direction(x + jx, y + jy);
          const RayHit hit = tracer.intersect(camera.position(), dir);
          if (!hit.hit) continue;
          const Face& face = scene.mesh.faces[hit.face];
          const Material& mat = scene.materials[face.group];
          Vec3 n = face.normal;
          if (dot(dir, n) > 0) {
            if (!mat.double_sided) continue;  // the inside of a one-sided face is black
            n = -n;
          } else if (mat.emissive()) {
            sum += mat.emission;
          }
          // The shading point on the face's plane (Embree's hit is float-precise only).
          const Vec3 p = hit.point - (dot(face.normal, hit.point) - face.offset) * face.normal;
          ++points;
          Rgb e;
          if (aspect && dot(n, face.normal) > 0) {
            e = aspect->irradiance(p, n, hit.face);
          } else if (oracle) {
            e = oracle->irradiance(p, n, hit.face, &local);
          } else {
            const RgbEstimate est = mc->irradiance(p, n, hit.face, params.light_samples, light_rng);
            e = est.value;
            rays += est.rays;
          }
          sum += (1.0 / std::numbers::pi) * (mat.reflectance * e);
        }
        image.set(x, y, (1.0 / spp) * sum);
      }
      progress.advance();
    }
    shading_points += points;
    shadow_rays += rays;
  });
  progress.finish();
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->camera_rays = (long long)width * height * spp;
    stats->shading_points = shading_points;
    stats->shadow_rays = shadow_rays;
    bp_stats.combine_each([&](const BackprojectionStats& s) { stats->backprojection.add(s); });
    stats->seconds_graph = seconds_graph;
    if (aspect)
      for (size_t k = 0; k < aspect->light_count(); ++k) {
        stats->regions += aspect->graph(k).regions().size();
        stats->curves += aspect->graph(k).curves().size();
      }
  }
  return image;
}

}  // namespace penumbra
