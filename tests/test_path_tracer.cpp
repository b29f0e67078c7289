// The path tracer against closed forms (the furnace: 1 + ρ + ρ² + … = 1/(1−ρ)), the exact
// direct irradiance of the brute-force oracle, conservation of energy in a closed room, and
// finiteness on every committed scene. Every comparison is within a few standard errors
// computed from the samples themselves.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cstdio>
#include <filesystem>
#include <numbers>

#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/path_tracer.hpp"
#include "surface_points.hpp"
#include "committed_scenes.hpp"

using namespace penumbra;
using penumbra::testing::SurfacePoint;
using penumbra::testing::random_points;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;

double channel(Rgb c, int i) { return i == 0 ? c.r : i == 1 ? c.g : c.b; }
bool finite_nonnegative(Rgb c) {
  return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && c.r >= 0 && c.g >= 0 && c.b >= 0;
}

/// Mean and standard error of a stream of RGB samples.
struct Accumulator {
  Rgb sum, sum2;
  long long n = 0;
  void add(Rgb x) { sum += x; sum2 += x * x; ++n; }
  Rgb mean() const { return (1.0 / n) * sum; }
  Rgb sigma() const {
    auto s = [this](double a, double a2) { return std::sqrt(std::max(a2 / n - (a / n) * (a / n), 0.0) / n); };
    return {s(sum.r, sum2.r), s(sum.g, sum2.g), s(sum.b, sum2.b)};
  }
};

/// Expects |value − expected| ≤ k·σ per channel (plus a relative 1e-12 for σ = 0 cases).
void expect_within(Rgb value, Rgb sigma, Rgb expected, double k, const std::string& what) {
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(channel(value, i), channel(expected, i), k * channel(sigma, i) + 1e-12 * std::fabs(channel(expected, i)))
        << what << " channel " << i << " sigma " << channel(sigma, i);
}

/// Appends the six faces of the box [lo, hi] as quads of material groups[k] (k = 2·axis +
/// side, side 1 at hi), wound so their normals point inward (a room) or outward (a solid).
void add_box(TriangleSoup& soup, std::vector<std::string>& names, Vec3 lo, Vec3 hi, const std::array<int, 6>& groups,
             bool inward) {
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      const int u = (a + 1) % 3, v = (a + 2) % 3;
      auto corner = [&](int cu, int cv) {
        Vec3 p;
        p[a] = side ? hi[a] : lo[a];
        p[u] = cu ? hi[u] : lo[u];
        p[v] = cv ? hi[v] : lo[v];
        return p;
      };
      // (0,0), (1,0), (1,1), (0,1) in (u, v) winds about e_u × e_v = e_a.
      std::array<Vec3, 4> q{corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)};
      const bool along_axis = (side == 1) != inward;  // outward at hi, or inward at lo
      if (!along_axis) std::swap(q[1], q[3]);
      const int g = groups[2 * a + side];
      soup.triangles.push_back({q[0], q[1], q[2]});
      soup.triangles.push_back({q[0], q[2], q[3]});
      soup.group.push_back(g);
      soup.group.push_back(g);
      names.push_back("box face " + std::to_string(2 * a + side));
      names.push_back("box face " + std::to_string(2 * a + side));
    }
}

/// The unit cube as a closed room, every face emitting Le with reflectance ρ (one material
/// per face: one emissive patch must be planar).
Scene furnace(Rgb Le, double rho) {
  Scene s;
  s.path = "furnace";
  std::array<int, 6> groups{};
  for (int k = 0; k < 6; ++k) {
    Material wall;
    wall.name = "wall" + std::to_string(k);
    wall.reflectance = {rho, rho, rho};
    wall.emission = Le;
    s.materials.push_back(wall);
    groups[k] = k;
  }
  TriangleSoup soup;
  std::vector<std::string> names;
  add_box(soup, names, {0, 0, 0}, {1, 1, 1}, groups, true);
  finish_scene(s, soup, names);
  return s;
}

Vec3 uniform_sphere(Pcg32& rng) {
  const double z = 1 - 2 * rng.uniform(), phi = 2 * kPi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

using penumbra::testing::committed_scenes;

const std::string kCornell = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/cornell.gltf";

/// Le·Σ_{k=0}^{m} ρ^k (m < 0: the whole series).
double geometric(double rho, int m) {
  if (m < 0) return 1 / (1 - rho);
  double s = 0, p = 1;
  for (int k = 0; k <= m; ++k, p *= rho) s += p;
  return s;
}

/// The estimators the parameters select; all must converge to the same answer.
struct Mode {
  const char* name;
  bool mis;
  int light_samples, rr_start;
  /// The path tracer's parameters for this mode, at most max_bounces reflections.
  PathParams params(int max_bounces) const {
    PathParams p;
    p.max_bounces = max_bounces;
    p.mis = mis;
    p.light_samples = light_samples;
    p.rr_start = rr_start;
    return p;
  }
};
constexpr Mode kModes[] = {{"mis", true, 1, 3}, {"nee", false, 1, 3}, {"cosine", true, 0, 3}, {"mis rr0", true, 2, 0}};

class Furnace : public ::testing::TestWithParam<double> {};

}  // namespace

TEST(PathParamsText, NamesEveryField) {
  PathParams p;
  p.max_bounces = 2;
  p.mis = false;
  EXPECT_EQ(to_string(p), "max_bounces 2, light_samples 1, rr_start 3, mis off");
}

TEST(FurnaceScene, IsAClosedInwardCube) {
  const Scene s = furnace({1, 1, 1}, 0.5);
  ASSERT_EQ(s.mesh.faces.size(), 6u);
  ASSERT_EQ(s.lights.size(), 6u);
  for (const Face& f : s.mesh.faces) {
    const Vec3 c = 0.5 * (f.bounds.lo + f.bounds.hi);
    EXPECT_GT(dot(f.normal, Vec3{0.5, 0.5, 0.5} - c), 0.49);  // faces the centre
  }
}

// Seen from outside, the furnace shows only the backs of one-sided faces: black, and no
// light is reflected there (the lights face inward, so NEE finds nothing either).
TEST(FurnaceScene, BacksOfOneSidedFacesAreBlack) {
  const Scene scene = furnace({1, 1, 1}, 0.8);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  Pcg32 rng(2);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 o{0.5, 0.5, 3.0};
    const Vec3 d = Vec3{rng.uniform(), rng.uniform(), 0} - o;
    hits += tracer.intersect(o, d).hit;
    const Rgb L = pt.radiance(o, d, {}, rng);
    ASSERT_EQ(L.r + L.g + L.b, 0.0) << i;
  }
  EXPECT_EQ(hits, 2000);
}

// Every face emits Le and reflects ρ, so the radiance everywhere is Le + ρ Le + ρ² Le + … =
// Le/(1−ρ). With max_bounces = N the camera ray's emission, NEE at the N + 1 vertices of the
// path (each one more reflection) give Le·Σ_{k=0}^{N+1} ρ^k.
TEST_P(Furnace, RadianceSeenFromInsideIsLeOverOneMinusRho) {
  const double rho = GetParam();
  const Rgb Le{1.0, 0.5, 2.0};
  const Scene scene = furnace(Le, rho);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  Pcg32 rng(11);
  for (const Mode& mode : kModes)
  for (int N : {-1, 0, 1, 2, 3}) {
    const PathParams params = mode.params(N);
    Accumulator acc;
    PathStats stats;
    for (int i = 0; i < 20000; ++i) {
      const Vec3 o{0.1 + 0.8 * rng.uniform(), 0.1 + 0.8 * rng.uniform(), 0.1 + 0.8 * rng.uniform()};
      acc.add(pt.radiance(o, uniform_sphere(rng), params, rng, &stats));
    }
    const double g = geometric(rho, N < 0 ? -1 : N + 1);
    const std::string what = std::string(mode.name) + " rho " + std::to_string(rho) + " N " + std::to_string(N);
    if (mode.mis || mode.light_samples == 0) {
      expect_within(acc.mean(), acc.sigma(), g * Le, 5, what);
    } else {
      // Light sampling without MIS has infinite variance here: at a wall point d from an
      // edge the area-sampled weight cosθ·cosθ'/r² of the adjacent wall has a second
      // moment ~ 1/d², and ∫ dd/d² diverges. The sample σ then understates the error and
      // the mean is usually low (on three random streams: −1.8% to +0.5% at 20,000 paths),
      // so this mode is held to 5σ plus 3% of the exact value; the MIS modes keep 5σ.
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(channel(acc.mean(), c), g * channel(Le, c),
                    5 * channel(acc.sigma(), c) + 0.03 * g * channel(Le, c))
            << what << " channel " << c;
    }
    std::printf("  furnace %-7s rho %.1f max_bounces %2d: L/Le = %.5f ± %.5f (exact %.5f), %.2f vertices/path, longest %d\n",
                mode.name, rho, N, acc.mean().r / Le.r, acc.sigma().r / Le.r, g, double(stats.vertices) / stats.paths,
                stats.longest);
    if (N >= 0) {
      EXPECT_LE(stats.longest, N);
    }
    // Without NEE every cosine ray meets an emitter's front with weight 1, so each vertex
    // adds exactly T·Le: the truncated sums are exact, whatever the random numbers.
    if (mode.light_samples == 0 && N >= 0)
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(channel(acc.mean(), c), g * channel(Le, c), 1e-12 * g) << "N " << N;
      }
  }
}

// E = π Le/(1−ρ) at every point; with max_bounces = N, π Le Σ_{k=0}^{N} ρ^k (NEE at p, then N
// reflections).
TEST_P(Furnace, IrradianceIsPiLeOverOneMinusRho) {
  const double rho = GetParam();
  const Rgb Le{1.0, 0.5, 2.0};
  const Scene scene = furnace(Le, rho);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  Pcg32 rng(12);
  for (const Mode& mode : kModes)
  for (int N : {-1, 0, 1, 3}) {
    const PathParams params = mode.params(N);
    const double g = kPi * geometric(rho, N);
    for (const SurfacePoint& s : random_points(scene, 2, 99 + N, false, 0.05)) {
      const RgbEstimate e = pt.irradiance(s.p, s.n, s.face, params, 20000, rng);
      expect_within(e.value, e.sigma, g * Le, 5,
                    std::string(mode.name) + " rho " + std::to_string(rho) + " N " + std::to_string(N));
      std::printf("  furnace %-7s rho %.1f max_bounces %2d: E/(pi Le) = %.5f ± %.5f (exact %.5f)\n", mode.name, rho, N,
                  e.value.r / (kPi * Le.r), e.sigma.r / (kPi * Le.r), g / kPi);
      if (mode.light_samples == 0 && N >= 0)
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(channel(e.value, c), g * channel(Le, c), 1e-12 * g) << "N " << N;
        }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Rho, Furnace, ::testing::Values(0.5, 0.8));

// With no bounce the estimate is the direct irradiance: the exact oracle's, within the
// samples' error (plus the resolution 5/N of the unoccluded value, for slivers of σ that N
// samples miss).
TEST(PathTracerDirect, MatchesOracleOnCornellBox) {
  const Scene scene = load_gltf(kCornell);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  Pcg32 rng(5);
  const int N = 4096;
  for (bool mis : {true, false}) {
  PathParams params;
  params.max_bounces = 0;
  params.mis = mis;
  double sum_diff = 0, sum_var = 0;
  for (const SurfacePoint& s : random_points(scene, 120, 42, true)) {
    const Rgb exact = oracle.irradiance(s.p, s.n, s.face);
    double unoccluded = 0;
    for (size_t k = 0; k < scene.lights.size(); ++k) unoccluded += oracle.unoccluded_form_factor(k, s.p, s.n);
    const RgbEstimate e = pt.irradiance(s.p, s.n, s.face, params, N, rng);
    for (int i = 0; i < 3; ++i) {
      const double L = channel(scene.lights[0].radiance, i);
      EXPECT_NEAR(channel(e.value, i), channel(exact, i), 5 * channel(e.sigma, i) + 5.0 / N * kPi * L * unoccluded + 1e-12)
          << "point (" << s.p.x << ", " << s.p.y << ", " << s.p.z << ") face " << s.face;
    }
    sum_diff += e.value.r - exact.r;
    sum_var += e.sigma.r * e.sigma.r;
  }
  EXPECT_LE(std::fabs(sum_diff), 5 * std::sqrt(sum_var)) << (mis ? "mis" : "nee");
  std::printf("  cornell direct (%s): summed bias %.4g (sigma %.4g) over 120 points\n", mis ? "mis" : "nee", sum_diff,
              std::sqrt(sum_var));
  }
}

// A camera ray with max_bounces = 0 sees Le (front of an emitter) + ρ/π · E_direct at its hit.
TEST(PathTracerDirect, CameraRadianceMatchesOracleOnCornellBox) {
  const Scene scene = load_gltf(kCornell);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  const PinholeCamera camera(scene.camera, 64, 64);
  PathParams params;
  params.max_bounces = 0;
  Pcg32 rng(6);
  int lit = 0;
  for (int i = 0; i < 40; ++i) {
    const Vec3 dir = camera.direction(64 * rng.uniform(), 64 * rng.uniform());
    const RayHit hit = tracer.intersect(camera.position(), dir);
    if (!hit.hit) continue;  // out through the open front
    const Face& f = scene.mesh.faces[hit.face];
    const Material& m = scene.material(hit.face);
    Rgb expected;
    if (dot(dir, f.normal) < 0) {
      const Vec3 p = hit.point - (dot(f.normal, hit.point) - f.offset) * f.normal;
      expected = m.emission + (1 / kPi) * (m.reflectance * oracle.irradiance(p, f.normal, hit.face));
    } else if (m.double_sided) {
      continue;  // no double-sided face in the Cornell box
    }
    Accumulator acc;
    for (int k = 0; k < 1024; ++k) acc.add(pt.radiance(camera.position(), dir, params, rng));
    // The hit point is float-precise: allow 1e-4 relative for the oracle's point.
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(channel(acc.mean(), c), channel(expected, c),
                  5 * channel(acc.sigma(), c) + 1e-4 * channel(expected, c) + 1e-12)
          << "ray " << i << " face " << hit.face;
    lit += expected.r > 0;
  }
  EXPECT_GT(lit, 20);
}

// A closed room (one-sided walls facing in, ceiling emitting), a floating solid box and a
// double-sided plate: nothing escapes, so the absorbed power Σ ∫ (1−ρ) E dA equals the
// emitted π Le A. Sampling points uniformly over every lit side (both sides of the plate)
// and estimating E there with full paths gives an unbiased estimate of the absorbed power.
namespace {

/// A closed room (one-sided walls facing in, the ceiling emitting (4, 3, 2)), a floating
/// solid box and a tilted double-sided plate.
Scene closed_room() {
  Scene s;
  s.path = "closed room";
  const Rgb Le{4.0, 3.0, 2.0};
  auto material = [](const char* name, Rgb reflectance, Rgb emission = {}, bool double_sided = false) {
    Material m;
    m.name = name;
    m.reflectance = reflectance;
    m.emission = emission;
    m.double_sided = double_sided;
    return m;
  };
  s.materials = {material("floor", {0.7, 0.6, 0.5}), material("wall", {0.5, 0.5, 0.5}),
                 material("red", {0.8, 0.2, 0.2}),   material("light", {0.3, 0.3, 0.3}, Le),
                 material("box", {0.6, 0.7, 0.8}),   material("plate", {0.9, 0.9, 0.9}, {}, true)};
  TriangleSoup soup;
  std::vector<std::string> names;
  // Room 2 × 1 × 1.5; faces: -x, +x, -y (floor), +y (ceiling: the light), -z, +z.
  add_box(soup, names, {0, 0, 0}, {2, 1, 1.5}, {2, 1, 0, 3, 1, 1}, true);
  add_box(soup, names, {0.3, 0.2, 0.3}, {0.8, 0.6, 0.9}, {4, 4, 4, 4, 4, 4}, false);
  // A tilted double-sided plate.
  const Vec3 a{1.2, 0.2, 0.3}, b{1.8, 0.5, 0.3}, c{1.8, 0.5, 1.1}, d{1.2, 0.2, 1.1};
  soup.triangles.push_back({a, b, c});
  soup.triangles.push_back({a, c, d});
  soup.group.insert(soup.group.end(), {5, 5});
  names.insert(names.end(), {"plate", "plate"});
  finish_scene(s, soup, names);
  return s;
}

}  // namespace

TEST(PathTracerEnergy, AbsorbedPowerEqualsEmittedInClosedRoom) {
  const Scene s = closed_room();
  const Rgb Le = s.lights.at(0).radiance;
  ASSERT_EQ(s.lights.size(), 1u);
  const RayTracer tracer(s.mesh);
  const PathTracer pt(s, tracer);

  double total_area = 0;
  for (int f = 0; f < int(s.mesh.faces.size()); ++f)
    total_area += s.mesh.faces[f].area * (s.material(f).double_sided ? 2 : 1);
  const double emitted = kPi * Le.r * s.lights[0].polygon.area;
  Pcg32 rng(3);
  for (bool mis : {true, false}) {
  PathParams params;
  params.mis = mis;
  Accumulator absorbed;
  for (const SurfacePoint& p : random_points(s, 6000, 8, false)) {
    const RgbEstimate e = pt.irradiance(p.p, p.n, p.face, params, 8, rng);
    const Rgb rho = s.material(p.face).reflectance;
    absorbed.add(total_area * (Rgb{1 - rho.r, 1 - rho.g, 1 - rho.b} * e.value));
  }
  expect_within(absorbed.mean(), absorbed.sigma(), (kPi * s.lights[0].polygon.area) * Le, 5, "absorbed power");
  std::printf("  closed room (%s): absorbed %.4f ± %.4f W (red channel), emitted %.4f W\n", mis ? "mis" : "nee",
              absorbed.mean().r, absorbed.sigma().r, emitted);
  }
}

// Both sides of the double-sided plate, direct light only: the oracle's irradiance with the
// normal flipped to the side gathered on (the plate faces down: its back faces the light).
TEST(PathTracerDirect, DoubleSidedPlateMatchesOracleOnBothSides) {
  const Scene s = closed_room();
  const RayTracer tracer(s.mesh);
  const PathTracer pt(s, tracer);
  const DirectIrradianceOracle oracle(s.mesh, s.lights);
  PathParams params;
  params.max_bounces = 0;
  Pcg32 rng(9);
  int plate_points = 0, back_lit = 0;
  for (const SurfacePoint& p : random_points(s, 600, 10, true)) {
    if (!s.material(p.face).double_sided) continue;
    ++plate_points;
    const Rgb exact = oracle.irradiance(p.p, p.n, p.face);
    const RgbEstimate e = pt.irradiance(p.p, p.n, p.face, params, 2048, rng);
    expect_within(e.value, e.sigma, exact, 5, "plate side " + std::to_string(dot(p.n, s.mesh.faces[p.face].normal)));
    back_lit += dot(p.n, s.mesh.faces[p.face].normal) < 0 && exact.r > 0;
  }
  EXPECT_GT(plate_points, 10);
  EXPECT_GT(back_lit, 0);  // the plate's back sees the light too: a real two-sided test
}

// Thousands of camera rays on every committed scene: radiance is finite and non-negative,
// and so is the irradiance at random surface points.
TEST(PathTracerRobustness, NoNanOrNegativeOnCommittedScenes) {
  for (const std::string& path : committed_scenes()) {
    const Scene scene = load_gltf(path);
    const RayTracer tracer(scene.mesh);
    const PathTracer pt(scene, tracer);
    const PinholeCamera camera(scene.camera, 64, 64);
    Pcg32 rng(17);
    PathStats stats;
    Rgb sum;
    for (int i = 0; i < 3000; ++i) {
      const Vec3 dir = camera.direction(64 * rng.uniform(), 64 * rng.uniform());
      const Rgb L = pt.radiance(camera.position(), dir, {}, rng, &stats);
      ASSERT_TRUE(finite_nonnegative(L)) << path << " ray " << i << ": " << L.r << " " << L.g << " " << L.b;
      sum += L;
    }
    // Rays from just off random surface points in every direction reach corners, grazing
    // angles and the backs of faces that the camera does not see.
    const double lift = 1e-3 * scene.mesh.diagonal();
    PathStats surface_stats;
    for (const SurfacePoint& s : random_points(scene, 3000, 4, false)) {
      const Rgb L = pt.radiance(s.p + lift * s.n, uniform_sphere(rng), {}, rng, &surface_stats);
      ASSERT_TRUE(finite_nonnegative(L)) << path << " from (" << s.p.x << ", " << s.p.y << ", " << s.p.z << ")";
    }
    for (const SurfacePoint& s : random_points(scene, 50, 5, false)) {
      const RgbEstimate e = pt.irradiance(s.p, s.n, s.face, {}, 16, rng);
      ASSERT_TRUE(finite_nonnegative(e.value) && finite_nonnegative(e.sigma)) << path;
    }
    stats.add(surface_stats);
    // Radiosity mesh nodes sit on face edges and corners, where the point lies in the plane
    // of a neighbouring face (possibly a light): still finite.
    for (int f = 0; f < int(scene.mesh.faces.size()); f += 1 + int(scene.mesh.faces.size()) / 40) {
      const Face& face = scene.mesh.faces[f];
      const auto& t = face.triangles.front();
      const Vec3 a = scene.mesh.vertices[t[0]], b = scene.mesh.vertices[t[1]];
      for (const Vec3& p : {a, 0.5 * (a + b)}) {
        const RgbEstimate e = pt.irradiance(p, face.normal, f, {}, 64, rng);
        ASSERT_TRUE(finite_nonnegative(e.value) && finite_nonnegative(e.sigma)) << path << " face " << f;
      }
    }
    EXPECT_GT(sum.r + sum.g + sum.b, 0) << path;
    std::printf("  %-40s mean L %.4g, %.2f vertices/path, longest %d\n",
                fs::relative(path, PENUMBRA_SOURCE_DIR).c_str(), (sum.r + sum.g + sum.b) / (3 * 3000.0),
                double(stats.vertices) / stats.paths, stats.longest);
  }
}

// render.cpp calls radiance() from TBB threads with one generator per pixel: the result
// must depend on the generator only.
TEST(PathTracerThreads, ParallelCallsMatchSerial) {
  const Scene scene = load_gltf(kCornell);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  const PinholeCamera camera(scene.camera, 32, 32);
  std::vector<Rgb> serial(1024), parallel(1024);
  auto pixel = [&](int i) {
    Pcg32 rng(1000 + i);
    Rgb s;
    for (int k = 0; k < 4; ++k) s += pt.radiance(camera.position(), camera.direction(i % 32 + 0.5, i / 32 + 0.5), {}, rng);
    return s;
  };
  for (int i = 0; i < 1024; ++i) serial[i] = pixel(i);
  tbb::parallel_for(0, 1024, [&](int i) { parallel[i] = pixel(i); });
  for (int i = 0; i < 1024; ++i) {
    ASSERT_EQ(serial[i].r, parallel[i].r) << i;
    ASSERT_EQ(serial[i].b, parallel[i].b) << i;
  }
}

// The indirect light at floor and wall points (irradiance with full paths against direct
// only): GI must add light everywhere. (The path tracer's speed: `bench_gi`, method mc.)
TEST(PathTracerCornell, GlobalIlluminationContribution) {
  const Scene scene = load_gltf(kCornell);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  Pcg32 rng(21);
  // Probe points: rays from above the short block towards floor, walls and ceiling points.
  struct Probe { const char* name; Vec3 target; };
  const Vec3 from{0.15, 0.45, 0.15};
  for (const Probe& probe : {Probe{"floor front right", {0.45, 0, 0.1}}, Probe{"floor back left", {0.1, 0, 0.5}},
                             Probe{"back wall", {0.1, 0.3, 0.56}}, Probe{"red wall", {0.56, 0.3, 0.2}},
                             Probe{"green wall", {0, 0.3, 0.3}}, Probe{"ceiling", {0.1, 0.55, 0.1}}}) {
    const RayHit hit = tracer.intersect(from, probe.target - from);
    ASSERT_TRUE(hit.hit) << probe.name;
    const Face& f = scene.mesh.faces[hit.face];
    const Vec3 p = hit.point - (dot(f.normal, hit.point) - f.offset) * f.normal;
    PathParams direct, full;
    direct.max_bounces = 0;
    const RgbEstimate e0 = pt.irradiance(p, f.normal, hit.face, direct, 20000, rng);
    const RgbEstimate e = pt.irradiance(p, f.normal, hit.face, full, 20000, rng);
    std::printf("  %-20s %s n (%.0f %.0f %.0f) (%.3f %.3f %.3f): E direct (%.3f %.3f %.3f)  E total (%.3f %.3f %.3f) ± %.3f  GI/total (green) %.1f%%\n",
                probe.name, scene.material(hit.face).name.c_str(), f.normal.x, f.normal.y, f.normal.z, p.x, p.y, p.z, e0.value.r, e0.value.g, e0.value.b, e.value.r, e.value.g, e.value.b,
                e.sigma.r, 100 * (e.value.g - e0.value.g) / e.value.g);
    for (int c = 0; c < 3; ++c)
      EXPECT_GT(channel(e.value, c) - channel(e0.value, c),
                5 * std::hypot(channel(e.sigma, c), channel(e0.sigma, c)))
          << probe.name;
  }
}
// Direct irradiance on the furnace floor at h from its edge with the wall x = 0 (a light
// whose plane passes h from the point): π Le at every h. Shadow rays that stopped a fixed
// 1e-5 of their length short of σ hit σ itself in Embree's float arithmetic at h ≤ 1e-3
// and lost the wall's half of the light; MIS keeps the 1/r² of area sampling bounded here.
TEST(FurnaceScene, DirectIrradianceNearAnEdgeOfTheLight) {
  const Scene scene = furnace({1, 1, 1}, 0.5);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  Pcg32 rng(77);
  int floor = -1;
  for (int f = 0; f < 6; ++f)
    if (scene.mesh.faces[f].normal.y > 0.5) floor = f;
  ASSERT_GE(floor, 0);
  PathParams params;
  params.max_bounces = 0;
  for (double h : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-7}) {
    const RgbEstimate e = pt.irradiance({h, 0, 0.5}, {0, 1, 0}, floor, params, 100000, rng);
    EXPECT_NEAR(e.value.r, kPi, 5 * e.sigma.r) << "h " << h;
    std::printf("  furnace floor %g from the wall: E/(pi Le) = %.5f ± %.5f\n", h, e.value.r / kPi, e.sigma.r / kPi);
  }
}

// The error bars themselves: 400 independent 256-path estimates of the furnace irradiance
// (full paths) have z = (E − π Le/(1−ρ))/σ distributed about N(0, 1): about 95% within 2σ
// and a mean z near 0. A σ that understated the error (or a bias) would fail this.
TEST(FurnaceScene, StandardErrorsAreCalibrated) {
  const double rho = 0.5;
  const Scene scene = furnace({1, 1, 1}, rho);
  const RayTracer tracer(scene.mesh);
  const PathTracer pt(scene, tracer);
  Pcg32 rng(31);
  const int M = 400;
  int within2 = 0;
  double sum_z = 0;
  for (const SurfacePoint& s : random_points(scene, M, 123, false, 0.05)) {
    const RgbEstimate e = pt.irradiance(s.p, s.n, s.face, {}, 256, rng);
    const double z = (e.value.r - kPi / (1 - rho)) / e.sigma.r;
    within2 += std::fabs(z) < 2;
    sum_z += z;
  }
  const double fraction = double(within2) / M, mean_z = sum_z / M;
  std::printf("  furnace z-scores: %.1f%% within 2 sigma (normal: 95.4%%), mean z %.3f\n", 100 * fraction, mean_z);
  EXPECT_GT(fraction, 0.91);
  EXPECT_LT(fraction, 0.99);
  EXPECT_LT(std::fabs(mean_z), 5 / std::sqrt(double(M)));
}
