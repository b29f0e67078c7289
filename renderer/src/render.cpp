#include "penumbra/renderer/render.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/light_split.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/path_tracer.hpp"
#include "penumbra/renderer/progress.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/scene_report.hpp"
#include "penumbra/renderer/texture.hpp"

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

const char* to_string(RenderMethod m) {
  switch (m) {
    case RenderMethod::exact: return "exact";
    case RenderMethod::radiosity: return "radiosity";
    case RenderMethod::mc: return "mc";
    case RenderMethod::aspect: return "aspect";
    case RenderMethod::bruteforce: return "bruteforce";
  }
  return "?";
}

bool parse_render_method(const std::string& s, RenderMethod& out) {
  for (RenderMethod m : {RenderMethod::exact, RenderMethod::radiosity, RenderMethod::mc, RenderMethod::aspect,
                         RenderMethod::bruteforce})
    if (s == to_string(m)) { out = m; return true; }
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
  std::unique_ptr<AspectIrradiance> aspect;
  std::unique_ptr<GlobalIllumination> gi;
  std::unique_ptr<PathTracer> tracer_mc;
  double seconds_graph = 0;
  const RenderMethod method = params.method;
  const bool needs_graph =
      method == RenderMethod::aspect || method == RenderMethod::exact || method == RenderMethod::radiosity;
  if (method == RenderMethod::bruteforce || needs_graph) {
    // The graphs cover the front sides of faces; a double-sided face's back is lit by the
    // brute force.
    oracle = std::make_unique<DirectIrradianceOracle>(scene.mesh, scene.lights);
  }
  // The most powerful lights exact through their graphs, the rest sampled (light_split.hpp).
  const LightSplit split = split_lights(scene, needs_graph ? params.exact_lights : int(scene.lights.size()));
  std::unique_ptr<SampledLights> sampled;
  if (needs_graph) {
    const auto t0 = std::chrono::steady_clock::now();
    AspectIrradianceOptions ao;
    ao.construction = params.construction;
    aspect = std::make_unique<AspectIrradiance>(scene.mesh, split.exact_lights, ao);
    seconds_graph = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!split.sampled.empty())
      sampled = std::make_unique<SampledLights>(scene, tracer, split.sampled, params.sampled_light_samples);
  }
  if ((method == RenderMethod::exact && params.bounces != 0) || method == RenderMethod::radiosity) {
    GlobalIlluminationParams gp;
    gp.mesh.max_elements = params.elements ? params.elements : method == RenderMethod::exact ? 4000 : 20000;
    gp.solve_elements = params.solve_elements;
    gp.mesh.tolerance = params.mesh_tolerance;
    gp.uniform_mesh = params.uniform_mesh;
    gp.solve.bounces = params.bounces;
    gp.solve.visibility_samples = params.visibility_samples;
    gp.solve.solver = params.solver;
    gp.solve.link_tolerance = params.link_tolerance;
    gp.point_gather_threshold = params.point_gather_threshold;
    gp.progress = params.progress;
    if (sampled)
      gp.sampled_direct = [&](int face, Vec3 p, Vec3 n) {
        // Seeded by the node's position: the same node gets the same samples in every run.
        uint64_t bits[3];
        std::memcpy(bits, &p, sizeof bits);
        Pcg32 rng(mix(bits[0] ^ mix(bits[1] ^ mix(bits[2] ^ params.seed))));
        return sampled->irradiance(p, n, face, rng).value;
      };
    gi = std::make_unique<GlobalIllumination>(scene, tracer, *aspect, gp);
  }
  PathParams path_params;
  path_params.max_bounces = params.bounces;
  path_params.light_samples = std::max(1, params.light_samples);
  if (method == RenderMethod::mc) tracer_mc = std::make_unique<PathTracer>(scene, tracer);

  const int spp = std::max(1, params.spp);
  // The angle one camera sample stands for (at the image centre): a texture's filter width.
  const double sample_spread = 2 * std::tan(0.5 * scene.camera.yfov) / height / std::sqrt(double(spp));
  const int side = int(std::lround(std::sqrt(double(spp))));
  const bool square = side * side == spp;
  std::atomic<long long> shading_points{0};
  tbb::combinable<BackprojectionStats> bp_stats;
  tbb::combinable<double> sampled_variance;  // Σ over pixels of the sampled lights' variance (luminance)
  tbb::combinable<PathStats> path_stats;
  Progress progress("render " + std::to_string(width) + "x" + std::to_string(height) + " " +
                        to_string(method),
                    height, params.progress);

  tbb::parallel_for(tbb::blocked_range<int>(0, height, 1), [&](const tbb::blocked_range<int>& rows) {
    BackprojectionStats& local = bp_stats.local();
    PathStats& local_paths = path_stats.local();
    long long points = 0;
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
          if (tracer_mc) {
            sum += tracer_mc->radiance(camera.position(), dir, path_params, light_rng, &local_paths);
            continue;
          }
          const RayHit hit = tracer.intersect(camera.position(), dir);
          if (!hit.hit) continue;
          const Face& face = scene.mesh.faces[hit.face];
          const Material& mat = scene.materials[face.group];
          Vec3 n = face.normal;
          const bool front = dot(dir, n) <= 0;
          if (!front) {
            if (!mat.double_sided) continue;  // the inside of a one-sided face is black
            n = -n;
          }
          // The shading point on the face's plane (Embree's hit is float-precise only).
          const Vec3 p = hit.point - (dot(face.normal, hit.point) - face.offset) * face.normal;
          ++points;
          if (method == RenderMethod::radiosity && front) {
            // Exitance B = π·Le + ρ·E, interpolated over the mesh: radiance B/π.
            sum += (1.0 / std::numbers::pi) * gi->radiosity(hit.face, p);
            continue;
          }
          if (front && mat.emissive()) sum += scene.emitted_radiance(hit.face);
          Rgb e;
          const Rgb rho = reflectance_varies(scene, hit.face)
                              ? reflectance_at(scene, hit.face, hit.triangle, p, dir, hit.t, sample_spread)
                              : mat.reflectance;
          if (aspect && front) {
            e = aspect->irradiance(p, n, hit.face);
            if (sampled) {
              const RgbEstimate est = sampled->irradiance(p, n, hit.face, light_rng);
              e += est.value;
              const double sigma = luminance((1.0 / std::numbers::pi) * (rho * est.sigma)) / spp;
              sampled_variance.local() += sigma * sigma;
            }
            if (gi) e += gi->indirect(hit.face, p);
          } else {
            // Brute force; also the back of a double-sided face, which the graph and the mesh
            // do not cover (direct light only there).
            e = oracle->irradiance(p, n, hit.face, &local);
          }
          sum += (1.0 / std::numbers::pi) * (rho * e);
        }
        image.set(x, y, (1.0 / spp) * sum);
      }
      progress.advance();
    }
    shading_points += points;
  });
  progress.finish();
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->camera_rays = (long long)width * height * spp;
    stats->shading_points = shading_points;
    bp_stats.combine_each([&](const BackprojectionStats& s) { stats->backprojection.add(s); });
    stats->seconds_graph = seconds_graph;
    path_stats.combine_each([&](const PathStats& ps) {
      stats->paths += ps.paths;
      stats->path_rays += ps.rays;
      stats->shadow_rays += ps.shadow_rays;
    });
    if (gi) {
      const GlobalIlluminationStats& g = gi->stats();
      stats->seconds_mesh = g.seconds_mesh;
      stats->seconds_solve =
          g.solve.seconds_direct + g.solve.seconds_form_factors + g.solve.seconds_solve + g.seconds_final_gather;
      stats->solve_elements = g.two_pass ? g.solve_mesh.elements : 0;
      stats->elements = g.mesh.elements;
      stats->nodes = g.mesh.nodes;
      stats->iterations = g.solve.iterations;
      stats->residual = g.solve.residual;
      stats->emitted_power = g.solve.emitted_power;
      stats->absorbed_power = g.solve.absorbed_power;
      stats->point_gather_elements = g.point_gather_elements;
      stats->links = g.solve.pairs_kept;
    }
    stats->lights_exact = int(split.exact.size());
    stats->lights_sampled = sampled ? int(split.sampled.size()) : 0;
    stats->exact_power_fraction = sampled ? split.exact_power_fraction : 1.0;
    stats->sampled_light_samples = sampled ? sampled->samples() : 0;
    if (sampled) {
      double variance = 0, energy = 0;
      sampled_variance.combine_each([&](double v) { variance += v; });
      for (size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
        const double y = luminance({image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]});
        energy += y * y;
      }
      stats->sampled_error = energy > 0 ? std::sqrt(variance / energy) : 0;
    }
    if (aspect)
      for (size_t k = 0; k < aspect->light_count(); ++k) {
        stats->regions += aspect->graph(k).regions().size();
        stats->curves += aspect->graph(k).curves().size();
      }
  }
  return image;
}

}  // namespace penumbra
