#include "penumbra/renderer/path_tracer.hpp"

#include "penumbra/renderer/texture.hpp"
#include "penumbra/renderer/texture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace penumbra {

namespace {

constexpr double kInvPi = 1.0 / std::numbers::pi;
/// A hard stop far beyond where Russian roulette (survival ≤ 0.95 per bounce) ends every
/// path: reaching it has probability below 0.95^4096 ≈ 1e-91, so it adds no visible bias.
constexpr int kMaxBounces = 4096;

double max_component(Rgb c) { return std::max({c.r, c.g, c.b}); }

/// A cosine-distributed direction about the unit normal n (pdf cos θ / π), in the frame
/// (t, n × t, n) of the unit tangent t (t ⊥ n). The frame is the face's own (face_tangent),
/// so it turns with the scene: a rotated and moved scene, given the same random numbers,
/// traces the same paths (a frame built from n alone cannot do that for every rotation).
Vec3 cosine_direction(Vec3 n, Vec3 t, double u1, double u2) {
  const Vec3 bt = cross(n, t);
  const double r = std::sqrt(u1), phi = 2 * std::numbers::pi * u2;
  // u1 < 1, so the normal component is at least 2^-12: the direction leaves the surface.
  return (r * std::cos(phi)) * t + (r * std::sin(phi)) * bt + std::sqrt(1 - u1) * n;
}
Vec3 cosine_direction(Vec3 n, Vec3 t, Pcg32& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform();
  return cosine_direction(n, t, u1, u2);
}

/// A unit vector in face f's plane: along the first edge of its first loop that is not
/// parallel to the normal (all of them, for a planar face), made orthogonal to the normal.
Vec3 face_tangent(const Polyhedra& mesh, int f) {
  const Face& face = mesh.faces[f];
  for (const auto& loop : face.loops)
    for (size_t i = 0; i < loop.size(); ++i) {
      const Vec3 e = mesh.vertices[loop[(i + 1) % loop.size()]] - mesh.vertices[loop[i]];
      const Vec3 t = e - dot(e, face.normal) * face.normal;
      if (length(t) > 0) return normalize(t);
    }
  // No edge (cannot happen for a face with area): any unit vector orthogonal to n.
  const Vec3 n = face.normal;
  return normalize(std::fabs(n.x) < 0.5 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
}

/// Russian roulette before bounce number bounces + 1: T already holds the new reflectance.
/// Survival q = min(0.95, max(T)) and T /= q keep the estimator unbiased; the 0.95 cap ends
/// paths even where ρ = 1.
bool survive(Rgb& T, int bounces, const PathParams& params, Pcg32& rng) {
  const double m = max_component(T);
  if (!(m > 0) || bounces >= kMaxBounces) return false;
  if (bounces < params.rr_start) return true;
  const double q = std::min(0.95, m);
  if (rng.uniform() >= q) return false;
  T = (1.0 / q) * T;
  return true;
}

}  // namespace

std::string to_string(const PathParams& p) {
  return "max_bounces " + std::to_string(p.max_bounces) + ", light_samples " + std::to_string(p.light_samples) +
         ", rr_start " + std::to_string(p.rr_start) + ", mis " + (p.mis ? "on" : "off");
}

PathTracer::PathTracer(const Scene& scene, const RayTracer& tracer)
    : scene_(scene), tracer_(tracer), offset_(1e-6 * scene.mesh.diagonal()) {
  for (const AreaLight& light : scene.lights) lights_.emplace_back(light);  // area 0: degenerate, emits nothing
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f) tangents_.push_back(face_tangent(scene.mesh, f));
}

double PathTracer::cosine_weight(size_t k, Vec3 from, Vec3 x, double pdf, int light_samples) const {
  const LightSampler& s = lights_[k];
  if (light_samples <= 0 || !(s.area > 0)) return 1;
  const Vec3 d = x - from;
  const double d2 = dot(d, d);
  const double cos_s = -dot(s.normal, d) / std::sqrt(d2);
  if (!(cos_s > 0) || !(d2 > 0)) return 1;  // NEE cannot sample this point
  const double pdf_light = d2 / (s.area * cos_s);   // area sampling, per solid angle
  return pdf / (pdf + light_samples * pdf_light);
}

Rgb PathTracer::direct(Vec3 p, Vec3 origin, Vec3 n, int face, int samples, bool mis, Pcg32& rng,
                       PathStats& stats) const {
  Rgb E;
  if (samples <= 0) return E;
  for (const LightSampler& s : lights_) {
    if (s.face == face || !(s.area > 0)) continue;  // a point on σ sees none of σ
    // N × 1 strata along the area CDF; the remainder of u1 picks the point in the triangle.
    double sum = 0;
    for (int j = 0; j < samples; ++j) {
      const double u1 = (j + rng.uniform()) / samples, u2 = rng.uniform();
      const Vec3 x = s.point(u1, u2);
      const Vec3 d = x - p;
      const double d2 = dot(d, d);
      const double cos_p = dot(n, d), cos_s = -dot(s.normal, d);
      if (!(cos_p > 0 && cos_s > 0 && d2 > 0)) continue;  // below the horizon or behind σ
      ++stats.shadow_rays;
      // The shadow ray ends offset_ in front of σ, not a fixed fraction short of x: near
      // σ's plane the ray grazes σ, and a gap along the ray (1e-5 of its length) is then far
      // less than Embree's float error across σ's plane (a receiver 1e-3 from σ's plane lost
      // its whole view of σ that way). Both ends sit offset_ off their planes, ~30 times the
      // float spacing of a re-centred scene, whatever the angle.
      const Vec3 target = x + offset_ * s.normal;
      if (tracer_.occluded(origin, target - origin, 1.0)) continue;
      // cos·cos'/r² · A with unnormalised d; with MIS × n·p_light / (n·p_light + p_cos),
      // p_light = r² / (A cos') and p_cos = cos / π per solid angle.
      double w = cos_p * cos_s / (d2 * d2) * s.area;
      if (mis) {
        const double r = std::sqrt(d2);
        const double pdf_light = d2 * r / (s.area * cos_s), pdf_cos = cos_p / (r * std::numbers::pi);
        w *= samples * pdf_light / (samples * pdf_light + pdf_cos);
      }
      sum += w;
    }
    E += (sum / samples) * s.radiance;
  }
  return E;
}

RayHit PathTracer::nearest(const Ray& ray, PathStats& stats) const {
  RayHit hit = tracer_.intersect(ray.origin, ray.dir);
  ++stats.rays;
  if (ray.from_face < 0) return hit;
  // A ray leaving a plane cannot meet that plane again: a hit on it (the face left, or a
  // coplanar neighbour) is float noise in Embree, so look past it.
  const Face& from = scene_.mesh.faces[ray.from_face];
  const double dir_len = length(ray.dir);
  for (int retry = 0; retry < 4 && hit.hit; ++retry) {
    const Face& f = scene_.mesh.faces[hit.face];
    const bool coplanar = hit.face == ray.from_face ||
                          (std::fabs(dot(f.normal, from.normal)) > 1 - 1e-9 &&
                           std::fabs(dot(from.normal, hit.point) - from.offset) < 2 * offset_);
    if (!coplanar) break;
    hit = tracer_.intersect(ray.origin, ray.dir, hit.t + offset_ / dir_len);
    ++stats.rays;
  }
  return hit;
}

Rgb PathTracer::trace(Ray ray, int bounces, Rgb T, bool emission_only, const PathParams& params, Pcg32& rng,
                      PathStats& stats) const {
  Rgb L;
  const double dir_len = length(ray.dir);
  if (!(dir_len > 0) || !std::isfinite(dir_len)) return L;
  for (;;) {
    const RayHit hit = nearest(ray, stats);
    if (!hit.hit) break;  // escapes the scene
    const Face& face = scene_.mesh.faces[hit.face];
    const Material& mat = scene_.materials[face.group];
    // The point on the face's plane (Embree's hit is float-precise only).
    const Vec3 p = hit.point - (dot(face.normal, hit.point) - face.offset) * face.normal;
    Vec3 n = face.normal;
    if (dot(ray.dir, n) < 0) {
      if (mat.emissive()) {
        if (ray.from_face < 0) {
          L += T * scene_.emitted_radiance(hit.face);
        } else if (params.mis && scene_.face_light[hit.face] >= 0) {
          const double w = cosine_weight(size_t(scene_.face_light[hit.face]), ray.from, p, ray.pdf, params.light_samples);
          L += w * (T * scene_.emitted_radiance(hit.face));
        }
      }
    } else {
      if (!mat.double_sided) break;  // the back of a one-sided face is black and absorbs
      n = -n;
    }
    if (emission_only) break;
    const Vec3 o = p + offset_ * n;
    ++stats.vertices;
    const Rgb rho = reflectance_varies(scene_, hit.face) ? reflectance_at(scene_, hit.face, hit.triangle, p)
                                                          : mat.reflectance;
    const Rgb f = kInvPi * (T * rho);
    if (max_component(f) > 0) L += f * direct(p, o, n, hit.face, params.light_samples, params.mis, rng, stats);
    const bool last = params.max_bounces >= 0 && bounces >= params.max_bounces;
    if (last && !params.mis) break;
    // Cosine sampling makes ρ/π · cos / pdf = ρ: the throughput picks up the reflectance.
    T = T * rho;
    if (last ? !(max_component(T) > 0) : !survive(T, bounces, params, rng)) break;
    ray.dir = cosine_direction(n, tangents_[hit.face], rng);
    ray.pdf = dot(n, ray.dir) * kInvPi;
    ray.origin = o;
    ray.from = p;
    ray.from_face = hit.face;
    if (last) {
      emission_only = true;
    } else {
      ++bounces;
      stats.longest = std::max(stats.longest, bounces);
    }
  }
  return L;
}

Rgb PathTracer::radiance(Vec3 origin, Vec3 dir, const PathParams& params, Pcg32& rng, PathStats* stats) const {
  PathStats local;
  ++local.paths;
  Ray ray;
  ray.origin = ray.from = origin;
  ray.dir = dir;
  const Rgb L = trace(ray, 0, {1, 1, 1}, false, params, rng, local);
  if (stats) stats->add(local);
  return L;
}

RgbEstimate PathTracer::irradiance(Vec3 p, Vec3 n, int face, const PathParams& params, int paths, Pcg32& rng,
                                   PathStats* stats) const {
  RgbEstimate est;
  if (paths <= 0 || !(length(n) > 0.5) || face < 0 || face >= int(scene_.mesh.faces.size())) return est;
  PathStats local;
  const Vec3 origin = p + offset_ * n;
  const bool last = params.max_bounces == 0;
  Rgb sum, sum2;
  for (int i = 0; i < paths; ++i) {
    ++local.paths;
    ++local.vertices;
    Rgb e = direct(p, origin, n, face, params.light_samples, params.mis, rng, local);
    Rgb T{1, 1, 1};
    if (!(last && !params.mis) && (last || survive(T, 0, params, rng))) {
      Ray ray;
      ray.origin = origin;
      ray.from = p;
      ray.from_face = face;
      ray.dir = cosine_direction(n, tangents_[face], rng);
      ray.pdf = dot(n, ray.dir) * kInvPi;
      if (!last) local.longest = std::max(local.longest, 1);
      // π · cos/pdf = π for a cosine-sampled direction; the ray is the first bounce.
      e += std::numbers::pi * trace(ray, 1, T, last, params, rng, local);
    }
    sum += e;
    sum2 += e * e;
  }
  const double N = paths;
  est.value = (1.0 / N) * sum;
  auto sigma = [N](double s, double s2) { return std::sqrt(std::max(s2 / N - (s / N) * (s / N), 0.0) / N); };
  est.sigma = {sigma(sum.r, sum2.r), sigma(sum.g, sum2.g), sigma(sum.b, sum2.b)};
  est.rays = local.rays + local.shadow_rays;
  if (stats) stats->add(local);
  return est;
}

RgbEstimate PathTracer::indirect_irradiance(Vec3 p, Vec3 n, int face, const PathParams& path_params, int strata,
                                            int batches, Pcg32& rng, PathStats* stats) const {
  RgbEstimate est;
  if (strata <= 0 || batches < 2 || path_params.max_bounces == 0 || !(length(n) > 0.5) || face < 0 ||
      face >= int(scene_.mesh.faces.size()))
    return est;
  PathStats local;
  PathParams params = path_params;
  params.mis = false;  // pure NEE: a bounce ray that meets an emitter adds nothing
  const Vec3 origin = p + offset_ * n;
  Rgb sum, sum2;
  for (int b = 0; b < batches; ++b) {
    Rgb batch;
    for (int i = 0; i < strata; ++i)
      for (int j = 0; j < strata; ++j) {
        ++local.paths;
        // The stratum's jitter stays below 1 so that u1 < 1 (the direction leaves the plane).
        const double u1 = std::min((i + rng.uniform()) / strata, 1 - 0x1.0p-24), u2 = (j + rng.uniform()) / strata;
        Ray ray;
        ray.origin = origin;
        ray.from = p;
        ray.from_face = face;
        ray.dir = cosine_direction(n, tangents_[face], u1, u2);
        ray.pdf = dot(n, ray.dir) * kInvPi;
        batch += trace(ray, 1, {1, 1, 1}, false, params, rng, local);
      }
    batch = (std::numbers::pi / (double(strata) * strata)) * batch;
    sum += batch;
    sum2 += batch * batch;
  }
  const double N = batches;
  est.value = (1.0 / N) * sum;
  auto sigma = [N](double s, double s2) { return std::sqrt(std::max(s2 / N - (s / N) * (s / N), 0.0) / (N - 1)); };
  est.sigma = {sigma(sum.r, sum2.r), sigma(sum.g, sum2.g), sigma(sum.b, sum2.b)};
  est.rays = local.rays + local.shadow_rays;
  if (stats) stats->add(local);
  return est;
}

}  // namespace penumbra
