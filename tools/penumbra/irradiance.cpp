// `penumbra irradiance SCENE --points IN.csv`: direct irradiance at points on the scene's
// faces, by the brute-force oracle, the σ-aspect graph or Monte Carlo.
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/irradiance_check.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/point_csv.hpp"
#include "penumbra/renderer/progress.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/render.hpp"

namespace penumbra::cli {
namespace {

struct IrradianceOptions {
  std::string scene, points, output, method = "bruteforce";
  std::string construction = "reference";
  int light_samples = 4096;
  unsigned long long seed = 1;
  bool quiet = false;
  bool check = false;   // --check: graph against brute force (renderer/irradiance_check.hpp)
  int random = 0;       // --random N: with --check, N random points instead of --points
  double tolerance = 1e-9;
};

int run_check(const IrradianceOptions& o, const Scene& scene) {
  std::vector<CheckPoint> points;
  if (o.points.empty()) {
    points = random_check_points(scene, o.random, o.seed);
  } else {
    for (const SurfacePoint& q : read_points_csv(o.points, scene)) points.push_back({q.p, q.face});
  }
  std::ofstream file;
  if (!o.output.empty()) {
    file.open(o.output);
    if (!file) throw InputError(o.output + ": cannot write");
  }
  return run_irradiance_check(scene, points, o.tolerance, file.is_open() ? &file : nullptr, std::cerr);
}

int run(const IrradianceOptions& o) {
  DirectMethod method = DirectMethod::bruteforce;
  parse_direct_method(o.method, method);  // IsMember checked the name
  const Scene scene = load_scene(o.scene, o.quiet);
  if (scene.lights.empty()) throw InputError(o.scene + ": the scene has no emissive material, so nothing is lit");
  if (o.check) return run_check(o, scene);
  const std::vector<SurfacePoint> queries = read_points_csv(o.points, scene);

  std::vector<Rgb> e(queries.size()), sigma(queries.size());
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<RayTracer> tracer;
  std::unique_ptr<MonteCarloDirect> mc;
  std::unique_ptr<DirectIrradianceOracle> oracle;
  std::unique_ptr<AspectIrradiance> aspect;
  if (method == DirectMethod::aspect) {
    AspectIrradianceOptions ao;
    ao.construction = o.construction == "sweep" ? Construction::sweep : Construction::reference;
    aspect = std::make_unique<AspectIrradiance>(scene.mesh, scene.lights, ao);
  } else if (method == DirectMethod::mc) {
    tracer = std::make_unique<RayTracer>(scene.mesh);
    mc = std::make_unique<MonteCarloDirect>(scene, *tracer);
  } else {
    oracle = std::make_unique<DirectIrradianceOracle>(scene.mesh, scene.lights);
  }
  Progress progress("irradiance", (long long)queries.size(), !o.quiet && queries.size() > 10000);
  tbb::parallel_for(size_t(0), queries.size(), [&](size_t i) {
    const SurfacePoint& q = queries[i];
    const Face& f = scene.mesh.faces[q.face];
    const Vec3 p = q.p - (dot(f.normal, q.p) - f.offset) * f.normal;  // onto the plane
    if (aspect) {
      e[i] = aspect->irradiance(p, f.normal, q.face);
    } else if (oracle) {
      e[i] = oracle->irradiance(p, f.normal, q.face);
    } else {
      Pcg32 rng(o.seed * 0x9e3779b97f4a7c15ULL + i);
      const RgbEstimate est = mc->irradiance(p, f.normal, q.face, o.light_samples, rng);
      e[i] = est.value;
      sigma[i] = est.sigma;
    }
    progress.advance();
  });
  progress.finish();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::ofstream file;
  std::ostream* out = &std::cout;
  if (!o.output.empty()) {
    file.open(o.output);
    if (!file) throw InputError(o.output + ": cannot write");
    out = &file;
  }
  const bool with_sigma = method == DirectMethod::mc;
  *out << "x,y,z,face,E_r,E_g,E_b" << (with_sigma ? ",sigma_r,sigma_g,sigma_b" : "") << "\n";
  char buf[512];
  for (size_t i = 0; i < queries.size(); ++i) {
    const SurfacePoint& q = queries[i];
    int n = std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g", q.p.x, q.p.y, q.p.z, q.face,
                          e[i].r, e[i].g, e[i].b);
    if (with_sigma) std::snprintf(buf + n, sizeof buf - n, ",%.17g,%.17g,%.17g", sigma[i].r, sigma[i].g, sigma[i].b);
    *out << buf << "\n";
  }
  if (!o.quiet)
    std::fprintf(stderr, "penumbra: %zu points, method %s, %.3f s (%.2f us/point, %d cores)\n", queries.size(),
                 to_string(method), secs, queries.empty() ? 0.0 : 1e6 * secs / queries.size(), cores());
  return 0;
}

}  // namespace

Command add_irradiance(CLI::App& app) {
  auto o = std::make_shared<IrradianceOptions>();
  CLI::App* cmd = add_scene_command(app, "irradiance", "direct irradiance at points on the scene's faces", o->scene,
      R"(IN.csv has one point per line, 'x,y,z' (an optional header line); every point must lie on a
face of the scene. Writes a header and 'x,y,z,face,E_r,E_g,E_b' per point (direct
irradiance in W/m² per unit radiance, full double precision); with --method mc three more
columns give each channel's standard error (sigma_r,sigma_g,sigma_b).)");
  auto* points = cmd->add_option("--points", o->points, "query points (required unless --check --random)")->type_name("IN.csv");
  auto* check = cmd->add_flag("--check", o->check,
                              "compare the σ-aspect graph with the brute force at the points instead: per point and "
                              "light F_graph, F_bruteforce to OUT.csv, the worst |F_graph - F_bruteforce| / F_unoccluded "
                              "on stderr; exit 1 beyond --tolerance (points in the chord band of an EEE curve are "
                              "counted, not judged)");
  auto* random = cmd->add_option("--random", o->random, "with --check: N random points on the scene's faces")
                     ->type_name("N")->check(CLI::Range(1, 1 << 24))->needs(check)->excludes(points);
  cmd->add_option("--tolerance", o->tolerance, "with --check: allowed relative error (default 1e-9)")
      ->type_name("T")->check(CLI::NonNegativeNumber)->needs(check);
  cmd->callback([points, random] {
    if (points->count() == 0 && random->count() == 0) throw CLI::RequiredError("--points");
  });
  cmd->add_option("-o,--output", o->output, "output (default: standard output)")->type_name("OUT.csv");
  cmd->add_option("--construction", o->construction, "how the σ-aspect graph finds its curves: reference (default; every candidate surface cast) or sweep (only the surfaces that backprojections at vertices and along edges name, aspect/sweep.hpp)")
      ->check(CLI::IsMember({"reference", "sweep"}));
  cmd->add_option("--method", o->method, "bruteforce (default, exact), aspect (σ-aspect graph) or mc")
      ->type_name("M")
      ->check(CLI::IsMember({"bruteforce", "aspect", "mc"}));
  cmd->add_option("--light-samples", o->light_samples, "samples per light per point for mc (default 4096)")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 26));
  cmd->add_option("--seed", o->seed, "random seed (default 1)")->type_name("N")->check(CLI::Range(0ULL, 1ULL << 62));
  cmd->add_flag("--quiet", o->quiet, "no progress or statistics on stderr");
  return {cmd, [o] { return run(*o); }};
}

}  // namespace penumbra::cli
