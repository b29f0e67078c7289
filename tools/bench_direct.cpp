// bench_direct: speed against error for direct irradiance, per committed scene.
// Prints a table: the brute-force oracle's cost per point (and how many points needed
// Boolean operations), Monte Carlo's shadow-ray throughput on one core, and Monte Carlo's
// RMS error against the exact oracle at several sample counts with its cost per point.
// Never asserted in tests: speed is measured, not guessed.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/aspect/seconds_since.hpp"
#include "penumbra/renderer/surface_points.hpp"

using namespace penumbra;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<SurfacePoint> random_points(const Scene& scene, int count, uint64_t seed) {
  return random_surface_points(scene, count, seed, {.skip_lights = true, .back_sides = false});
}

}  // namespace

int main(int argc, char** argv) {
  int points = 2000;
  std::string repo = ".";
  CLI::App app("Direct irradiance per committed scene (scenes/ and scenes/hard/) on one core: the\n"
                "oracle's cost per point, Monte Carlo's ray throughput and its error against the oracle at\n"
                "several sample counts.",
                "bench_direct");
  app.add_option("POINTS", points, "random points per scene (default 2000)")->check(CLI::PositiveNumber);
  app.add_option("REPO_ROOT", repo, "the repository root (default: the current directory)");
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  std::vector<std::string> scenes;
  const fs::path root = fs::path(repo) / "scenes";
  for (const char* dir : {"", "hard"})
    for (const auto& e : fs::directory_iterator(root / dir))
      if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") scenes.push_back(e.path().string());
  std::sort(scenes.begin(), scenes.end());

  std::printf("Direct irradiance, %d random points per scene, one core.\n", points);
  std::printf("bf = exact brute-force oracle; mc N = Monte Carlo with N stratified samples per light;\n");
  std::printf("err = RMS of (E_mc - E_exact) / mean E_exact over the points.\n\n");
  std::printf("%-34s %5s %6s %9s %6s %9s |", "scene", "faces", "lights", "bf us/pt", "bool%", "Mrays/s");
  const int counts[] = {16, 64, 256, 1024};
  for (int n : counts) std::printf(" mc%-5d us/pt   err  |", n);
  std::printf("\n");
  for (const auto& path : scenes) {
    const Scene scene = load_gltf(path);
    const RayTracer tracer(scene.mesh);
    const MonteCarloDirect mc(scene, tracer);
    const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
    const auto pts = random_points(scene, points, 11);
    std::vector<Rgb> exact(pts.size());
    BackprojectionStats st;
    auto t0 = Clock::now();
    for (size_t i = 0; i < pts.size(); ++i) exact[i] = oracle.irradiance(pts[i].p, pts[i].n, pts[i].face, &st);
    const double bf_us = 1e6 * seconds_since(t0) / pts.size();
    double mean = 0;
    for (const Rgb& e : exact) mean += e.r + e.g + e.b;
    mean /= pts.size();
    std::string name = fs::relative(path, root).string();
    std::printf("%-34s %5zu %6zu %9.2f %5.1f%%", name.c_str(), scene.mesh.faces.size(), scene.lights.size(), bf_us,
                100.0 * st.boolean_queries / std::max(1LL, st.queries));
    std::string cells;
    double mrays = 0;
    for (int n : counts) {
      Pcg32 rng(5);
      double err2 = 0;
      long long rays = 0;
      t0 = Clock::now();
      for (size_t i = 0; i < pts.size(); ++i) {
        const RgbEstimate e = mc.irradiance(pts[i].p, pts[i].n, pts[i].face, n, rng);
        rays += e.rays;
        const double d = (e.value.r + e.value.g + e.value.b) - (exact[i].r + exact[i].g + exact[i].b);
        err2 += d * d;
      }
      const double secs = seconds_since(t0);
      mrays = 1e-6 * rays / secs;  // the largest N amortises the per-point set-up best
      char cell[64];
      std::snprintf(cell, sizeof cell, " %9.2f %7.4f |", 1e6 * secs / pts.size(),
                    mean > 0 ? std::sqrt(err2 / pts.size()) / mean : 0.0);
      cells += cell;
    }
    std::printf(" %9.1f |%s\n", mrays, cells.c_str());
  }
  return 0;
}
