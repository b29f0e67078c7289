// A Monte Carlo path tracer for the scene's diffuse materials: the global-illumination
// reference against which the radiosity solution is checked.
//
// Estimator: next-event estimation (NEE) on every light σ at every vertex (area sampling,
// geometry term cos·cos'/r², one shadow ray per sample), cosine-weighted hemisphere
// sampling for the bounces, Russian roulette on the throughput after rr_start bounces.
// Pure NEE (mis = false) counts emission only where a camera ray sees it: a bounce ray that
// hits an emitter adds nothing, NEE at the previous vertex already gathered that light.
// With mis = true (the default) the bounce ray's emission is counted too and both
// techniques are weighted by the balance heuristic (Veach 1997): near σ's plane and in
// corners, where the area estimator's 1/r² makes its variance unbounded, the cosine
// sample takes over. At the last vertex of a truncated path the cosine ray is still traced,
// only to look for emission (it is not a bounce: the light it finds is direct light there).
//
// Surfaces follow render.cpp: a face is seen and lit from its normal's side; a double-sided
// face also from its back (the normal is flipped to the side the ray arrives from); the back
// of a one-sided face is black and absorbs. Emitters emit from their front only and reflect
// like any other face (their reflectance applies).
//
// Bounce convention (max_bounces = N; one bounce = one diffuse reflection that spawns a new
// ray; NEE at a vertex reflects light without being a bounce):
//   radiance(N)   = Le(x1) + ρ(x1)/π · irradiance(x1, N)             (camera ray hits x1)
//   irradiance(0) = E_direct                                         (NEE only)
//   irradiance(N) = E_direct + π · E_cos[ρ(x')/π · irradiance(x', N−1)]   (x' hit by a cosine-sampled ray)
// So in a closed furnace (every face Le, ρ): radiance(N) = Le·Σ_{k=0}^{N+1} ρ^k and
// irradiance(N) = π·Le·Σ_{k=0}^{N} ρ^k; N = −1 gives Le/(1−ρ) and π·Le/(1−ρ).
#pragma once
#include <algorithm>
#include <array>
#include <string>
#include <vector>
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

struct PathParams {
  int max_bounces = -1;   ///< < 0: until Russian roulette ends the path; 0: emission + direct light at the first hit
  int light_samples = 1;  ///< NEE samples per light per vertex (stratified along the light's area CDF); 0: none
  int rr_start = 3;       ///< Russian roulette decides each bounce after this many bounces
  bool mis = true;        ///< weight NEE against cosine-sampled rays that hit emitters (else pure NEE)
};

/// "max_bounces -1, light_samples 1, rr_start 3, mis on": for a run's stats.
std::string to_string(const PathParams& params);

/// Counters of one caller (not shared between threads: give each thread its own and add).
struct PathStats {
  long long paths = 0;         ///< radiance() calls and irradiance() paths
  long long rays = 0;          ///< camera and bounce rays traced
  long long shadow_rays = 0;
  long long vertices = 0;      ///< surface points shaded (NEE done)
  int longest = 0;             ///< most bounces of any one path
  void add(const PathStats& o) {
    paths += o.paths; rays += o.rays; shadow_rays += o.shadow_rays; vertices += o.vertices;
    longest = std::max(longest, o.longest);
  }
};

/// A thread-safe (const) path tracer over a scene and its Embree tracer, both of which
/// must outlive it. Randomness comes only from the caller's Pcg32.
class PathTracer {
 public:
  PathTracer(const Scene& scene, const RayTracer& tracer);

  /// Radiance arriving at `origin` along −dir from the first surface hit by origin + t·dir
  /// (dir need not be unit). One sample: average many for a pixel. Never NaN, never negative.
  Rgb radiance(Vec3 origin, Vec3 dir, const PathParams& params, Pcg32& rng, PathStats* stats = nullptr) const;

  /// Irradiance at p on face `face` (n: unit normal of the side to gather on, ±the face's
  /// normal), from `paths` samples each of NEE (light_samples per light) + one cosine-sampled
  /// path; sigma is the standard error from the per-path sample variance. The incoming light
  /// only: p's own emission is not in it (and a light's own face receives nothing from it).
  /// p may lie on an edge or corner of its face (radiosity mesh nodes).
  RgbEstimate irradiance(Vec3 p, Vec3 n, int face, const PathParams& params, int paths, Pcg32& rng,
                         PathStats* stats = nullptr) const;

  /// Indirect irradiance alone at p (what light reaches p after at least one reflection):
  /// π × the mean reflected radiance L_r(x') along cosine-distributed directions, x' the first
  /// hit, L_r by pure next-event estimation from x' on (x''s own emission is not counted: it
  /// is p's direct light). The directions are stratified, `strata` × `strata` cells of the
  /// square that maps to the cosine lobe, one jittered direction per cell in each of `batches`
  /// independent batches; sigma is the standard error of the mean over the batches (so it
  /// holds the stratification's gain). `params` as for irradiance() (max_bounces counts the
  /// reflection at x' as the first; mis is not used). For testing the radiosity solution.
  RgbEstimate indirect_irradiance(Vec3 p, Vec3 n, int face, const PathParams& params, int strata, int batches,
                                  Pcg32& rng,
                                  PathStats* stats = nullptr) const;

 private:
  /// A ray leaving the surface point `from` (on face from_face, −1: a camera) in direction
  /// dir (unit, except for camera rays), sampled with solid-angle pdf `pdf` (cosine rays).
  struct Ray {
    Vec3 origin, dir, from;
    int from_face = -1;
    double pdf = 0;
  };
  /// Direct irradiance at p (normal n, shadow rays from `origin` = p moved off the surface),
  /// each sample weighted against cosine sampling by the balance heuristic when `mis`.
  Rgb direct(Vec3 p, Vec3 origin, Vec3 n, int face, int samples, bool mis, Pcg32& rng, PathStats& stats) const;
  /// Radiance arriving along `ray` after `bounces` bounces with `throughput`; emission counts
  /// fully for a camera ray, MIS-weighted (or not at all, without mis) for a cosine ray.
  /// `emission_only`: the cosine ray of a path's last vertex, which is not shaded.
  Rgb trace(Ray ray, int bounces, Rgb throughput, bool emission_only, const PathParams& params, Pcg32& rng,
            PathStats& stats) const;
  /// The nearest hit of the ray, past spurious hits on the plane it leaves.
  RayHit nearest(const Ray& ray, PathStats& stats) const;
  /// The balance-heuristic weight of a cosine ray from `from` (pdf `pdf`) hitting light k at x.
  double cosine_weight(size_t k, Vec3 from, Vec3 x, double pdf, int light_samples) const;

  const Scene& scene_;
  const RayTracer& tracer_;
  std::vector<LightSampler> lights_;   ///< parallel to scene.lights; area 0: degenerate, skipped
  std::vector<Vec3> tangents_;         ///< per face: the tangent of its sampling frame (face_tangent)
  double offset_;   ///< ray origins move this far off the surface (Embree works in float)
};

}  // namespace penumbra
