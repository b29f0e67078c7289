// penumbra: the command-line front end. Subcommands: render, irradiance, info, mesh, bake, view.
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/snap_rounding.hpp"
#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/renderer/irradiance_check.hpp"
#include "penumbra/radiosity/backprojection_traversal.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/aspect_export.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/lit_ply.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/progress.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/render.hpp"
#include "penumbra/viewer/view_command.hpp"

using namespace penumbra;

namespace {

const char* kUsage = R"(penumbra — exact soft shadows from polygonal area lights

usage: penumbra <command> [options]

commands:
  render SCENE -o OUT.exr     render the scene (direct + interreflected light) to a float EXR
  irradiance SCENE --points IN.csv
                              direct irradiance at points on the scene's faces
  info SCENE                  faces, edges, vertices, lights, bounds after welding/merging
  mesh SCENE [-o OUT.json]    the σ-aspect graph: curves and regions per face (JSON, OBJ)
  bake SCENE -o LIT.ply       the radiosity solution on the discontinuity mesh, as a PLY
                              with vertex colours (any viewer; 'penumbra view --lit')
  view SCENE                  interactive OpenGL view of the lit mesh (--screenshot: headless)

Run 'penumbra <command> --help' for a command's options.
)";

const char* kRenderUsage = R"(usage: penumbra render SCENE -o OUT.exr [options]

Renders SCENE (.gltf or .glb) through its camera (or a default one framing the scene):
pixel = emitted radiance where a light is seen, plus reflectance × E / π, E the irradiance
(direct from every area light, and indirect from interreflection). Linear float RGB EXR.

options:
  -o, --output OUT.exr    output image (required)
  --width W               image width in pixels (default 256)
  --height H              image height (default: from the camera's aspect ratio, else W)
  --spp S                 stratified camera samples per pixel, box filter (default 4)
  --method M              exact (default): direct light exact per sample from the σ-aspect
                            graph, indirect from the radiosity solution on the
                            discontinuity mesh
                          radiosity: the radiosity solution alone, interpolated over
                            the discontinuity mesh (as 'penumbra view --lit' shows a bake)
                          mc: Monte Carlo path tracing with next-event estimation on every
                            light (the reference; --spp paths per pixel)
                          aspect: direct light only, through the σ-aspect graph
                          bruteforce: direct light only, exact visible light per point
  --bounces N             indirect bounces: 0 = direct light only, -1 = to convergence
                          (default -1; exact, radiosity, mc)
  --elements N            element budget of the shading mesh (default: 4000 for exact,
                          where it carries only the smooth indirect light; 20000 for
                          radiosity)
  --solve-elements N      element budget of the mesh the interreflection is solved on
                          (default 4000); a finer shading mesh gets one final gather
  --mesh-tolerance T      refine the mesh until linear interpolation of the direct light
                          is within T of its maximum (default 0.005)
  --uniform-mesh          a uniform mesh of the same budget instead of the discontinuity
                          mesh (for comparison)
  --visibility-samples N  shadow rays per node-element pair in the form factors: 1, 4, 16
                          (default 4)
  --light-samples N       mc: light samples per light at every path vertex (default 1)
  --seed N                random seed (default 1)
  --png PREVIEW.png       also write an sRGB 8-bit preview (clamped, no tone mapping)
  --quiet                 no progress bar or statistics
)";

const char* kIrradianceUsage = R"(usage: penumbra irradiance SCENE --points IN.csv [options]

IN.csv has one point per line, 'x,y,z' (an optional header line); every point must lie on a
face of the scene. Writes a header and 'x,y,z,face,E_r,E_g,E_b' per point (direct
irradiance in W/m² per unit radiance, full double precision); with --method mc three more
columns give each channel's standard error (sigma_r,sigma_g,sigma_b).

options:
  --points IN.csv         query points (required)
  -o, --output OUT.csv    output (default: standard output)
  --method M              bruteforce (default, exact), aspect (σ-aspect graph) or mc
  --light-samples N       samples per light per point for mc (default 4096)
  --seed N                random seed (default 1)
  --quiet                 no progress or statistics on stderr
  --check                 compare the σ-aspect graph with the brute force at the points
                          instead: per point and light F_graph and F_bruteforce to OUT.csv,
                          the worst error |F_graph - F_bruteforce| / F_unoccluded on stderr;
                          exits 1 if it exceeds --tolerance (points within the graph's chord
                          band of an EEE curve are counted, not judged)
  --random N              with --check: N random points on the scene's faces instead of --points
  --tolerance T           with --check: allowed relative error (default 1e-9)
)";

const char* kInfoUsage = R"(usage: penumbra info SCENE

Prints the scene after welding split vertices and merging coplanar adjacent triangles of
one material into polygonal faces: counts of input triangles, vertices, faces, edges, and
each light's area, radiance and polygon, the bounding box and the camera.
)";

struct Args {
  std::string command;
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  std::vector<std::string> flags;
};

[[noreturn]] void usage_error(const std::string& msg, const char* usage) {
  std::fprintf(stderr, "penumbra: %s\n\n%s", msg.c_str(), usage);
  std::exit(2);
}

// Parses "--name value" options from the table of known names; a flag takes no value.
Args parse(int argc, char** argv, const std::map<std::string, bool>& known, const char* usage) {
  Args a;
  a.command = argv[1];
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "-h" || s == "--help") { std::fputs(usage, stdout); std::exit(0); }
    if (s == "-o") s = "--output";
    if (s.rfind("--", 0) == 0) {
      std::string value;
      const auto eq = s.find('=');
      if (eq != std::string::npos) { value = s.substr(eq + 1); s = s.substr(0, eq); }
      auto it = known.find(s);
      if (it == known.end()) usage_error("unknown option '" + s + "'", usage);
      if (it->second) {  // takes a value
        if (eq == std::string::npos) {
          if (i + 1 >= argc) usage_error("option '" + s + "' needs a value", usage);
          value = argv[++i];
        }
        a.options[s] = value;
      } else {
        a.flags.push_back(s);
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

bool has_flag(const Args& a, const std::string& f) {
  return std::find(a.flags.begin(), a.flags.end(), f) != a.flags.end();
}

long long int_option(const Args& a, const std::string& name, long long def, long long lo, long long hi,
                     const char* usage) {
  auto it = a.options.find(name);
  if (it == a.options.end()) return def;
  char* end = nullptr;
  const long long v = std::strtoll(it->second.c_str(), &end, 10);
  if (it->second.empty() || *end != 0 || v < lo || v > hi)
    usage_error(name + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                    "], not '" + it->second + "'",
                usage);
  return v;
}

double double_option(const Args& a, const std::string& name, double def, double lo, double hi, const char* usage) {
  auto it = a.options.find(name);
  if (it == a.options.end()) return def;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != 0 || !(v >= lo && v <= hi))
    usage_error(name + " must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not '" +
                    it->second + "'",
                usage);
  return v;
}

std::string scene_arg(const Args& a, const char* usage) {
  if (a.positional.size() != 1) usage_error(a.positional.empty() ? "missing SCENE" : "expected one SCENE", usage);
  return a.positional[0];
}

Scene load_scene(const std::string& path, bool quiet) {
  Scene scene = load_gltf(path);
  if (!quiet)
    for (const auto& w : scene.warnings) std::fprintf(stderr, "penumbra: warning: %s\n", w.c_str());
  return scene;
}

// The interreflection options `render` and `bake` share.
struct GiOptions {
  int bounces = -1;
  size_t elements = 0, solve_elements = 4000;
  double mesh_tolerance = 0.005;
  bool uniform_mesh = false;
  int visibility_samples = 4;
};

std::map<std::string, bool> with_gi_options(std::map<std::string, bool> known) {
  known.insert({{"--bounces", true}, {"--elements", true}, {"--solve-elements", true}, {"--mesh-tolerance", true},
                {"--uniform-mesh", false}, {"--visibility-samples", true}});
  return known;
}

GiOptions gi_options(const Args& a, long long default_elements, const char* usage) {
  GiOptions g;
  g.bounces = int(int_option(a, "--bounces", -1, -1, 1000, usage));
  g.elements = size_t(int_option(a, "--elements", default_elements, 10, 10000000, usage));
  g.solve_elements = size_t(int_option(a, "--solve-elements", 4000, 10, 10000000, usage));
  g.visibility_samples = int(int_option(a, "--visibility-samples", 4, 1, 16, usage));
  if (g.visibility_samples != 1 && g.visibility_samples != 4 && g.visibility_samples != 16)
    usage_error("--visibility-samples must be 1, 4 or 16", usage);
  g.mesh_tolerance = double_option(a, "--mesh-tolerance", 0.005, 1e-6, 1.0, usage);
  g.uniform_mesh = has_flag(a, "--uniform-mesh");
  return g;
}

int cmd_render(int argc, char** argv) {
  const Args a = parse(argc, argv,
                       with_gi_options({{"--output", true}, {"--width", true}, {"--height", true}, {"--spp", true},
                                        {"--method", true}, {"--light-samples", true}, {"--seed", true},
                                        {"--png", true}, {"--quiet", false}}),
                       kRenderUsage);
  const std::string path = scene_arg(a, kRenderUsage);
  if (!a.options.count("--output")) usage_error("missing -o OUT.exr", kRenderUsage);
  RenderParams p;
  p.width = int(int_option(a, "--width", 256, 1, 16384, kRenderUsage));
  p.height = int(int_option(a, "--height", 0, 1, 16384, kRenderUsage));
  p.spp = int(int_option(a, "--spp", 4, 1, 65536, kRenderUsage));
  p.light_samples = int(int_option(a, "--light-samples", 1, 1, 1 << 24, kRenderUsage));
  p.seed = uint64_t(int_option(a, "--seed", 1, 0, (1LL << 62), kRenderUsage));
  const GiOptions g = gi_options(a, 0, kRenderUsage);  // 0: the method's default budget
  p.bounces = g.bounces;
  p.elements = g.elements;
  p.solve_elements = g.solve_elements;
  p.visibility_samples = g.visibility_samples;
  p.mesh_tolerance = g.mesh_tolerance;
  p.uniform_mesh = g.uniform_mesh;
  if (a.options.count("--method") && !parse_render_method(a.options.at("--method"), p.method))
    usage_error("unknown --method '" + a.options.at("--method") + "' (exact, radiosity, mc, aspect or bruteforce)",
                kRenderUsage);
  const bool quiet = has_flag(a, "--quiet");
  p.progress = !quiet;
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = load_scene(path, quiet);
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RenderStats st;
  const Image img = render(scene, p, &st);
  write_image(img, a.options.at("--output"));
  if (a.options.count("--png")) write_image(img, a.options.at("--png"));
  if (!quiet) {
    const double pixels = double(img.width) * img.height;
    std::fprintf(stderr,
                 "penumbra: %s: %dx%d, %d spp, method %s, camera %s\n"
                 "  load %.3f s, render %.3f s (%.2f us/pixel, %.2f us/shading point, 2 cores)\n"
                 "  shading points %lld",
                 a.options.at("--output").c_str(), img.width, img.height, p.spp, to_string(p.method),
                 scene.camera.source.c_str(), load_s, st.seconds, 1e6 * st.seconds / pixels,
                 st.shading_points ? 1e6 * st.seconds / st.shading_points : 0.0, st.shading_points);
    if (p.method == RenderMethod::mc) {
      std::fprintf(stderr, ", paths %lld, rays %lld + shadow rays %lld (%d per light per vertex), %s bounces\n",
                   st.paths, st.path_rays, st.shadow_rays, p.light_samples,
                   p.bounces < 0 ? "unbounded (Russian roulette)" : std::to_string(p.bounces).c_str());
    } else if (p.method == RenderMethod::bruteforce) {
      std::fprintf(stderr, ", occluder faces per point-light: %.2f tested, %.2f projected; %.1f%% needed Booleans\n",
                   double(st.backprojection.faces_tested) / std::max(1LL, st.backprojection.queries),
                   double(st.backprojection.faces_projected) / std::max(1LL, st.backprojection.queries),
                   100.0 * st.backprojection.boolean_queries / std::max(1LL, st.backprojection.queries));
    } else {
      std::fprintf(stderr, "; σ-aspect graph %.3f s (%zu curves, %zu regions)\n", st.seconds_graph, st.curves,
                   st.regions);
      if (st.elements)
        std::fprintf(stderr,
                     "  %s mesh %.3f s (%zu elements, %zu nodes%s); radiosity %.3f s (%d sweeps, residual %.1e); "
                     "power emitted %.4g, absorbed %.4g (green)\n",
                     p.uniform_mesh ? "uniform" : "discontinuity", st.seconds_mesh, st.elements, st.nodes,
                     st.solve_elements ? (", solved on " + std::to_string(st.solve_elements) + " + final gather").c_str()
                                       : "",
                     st.seconds_solve, st.iterations, st.residual, st.emitted_power.g, st.absorbed_power.g);
      std::fprintf(stderr, "  (graph, mesh and radiosity are included in the render time)\n");
    }
  }
  return 0;
}

int cmd_irradiance(int argc, char** argv) {
  const Args a = parse(argc, argv,
                       {{"--points", true}, {"--output", true}, {"--method", true},
                        {"--light-samples", true}, {"--seed", true}, {"--quiet", false}, {"--check", false},
                        {"--random", true}, {"--tolerance", true}},
                       kIrradianceUsage);
  const std::string path = scene_arg(a, kIrradianceUsage);
  const bool check = has_flag(a, "--check");
  if (!a.options.count("--points") && !(check && a.options.count("--random")))
    usage_error("missing --points IN.csv", kIrradianceUsage);
  DirectMethod method = DirectMethod::bruteforce;
  if (a.options.count("--method") && !parse_direct_method(a.options.at("--method"), method))
    usage_error("unknown --method '" + a.options.at("--method") + "' (bruteforce, aspect or mc)", kIrradianceUsage);
  const int samples = int(int_option(a, "--light-samples", 4096, 1, 1 << 26, kIrradianceUsage));
  const uint64_t seed = uint64_t(int_option(a, "--seed", 1, 0, (1LL << 62), kIrradianceUsage));
  const bool quiet = has_flag(a, "--quiet");
  const Scene scene = load_scene(path, quiet);
  if (scene.lights.empty()) throw InputError(path + ": the scene has no emissive material, so nothing is lit");
  std::vector<CheckPoint> check_points;
  if (check && !a.options.count("--points"))
    check_points = random_check_points(scene, int(int_option(a, "--random", 1000, 1, 1 << 24, kIrradianceUsage)), seed);

  // Read the points.
  const std::string in_path = a.options.count("--points") ? a.options.at("--points") : "";
  struct Query { Vec3 p; int face; };
  std::vector<Query> queries;
  if (!in_path.empty()) {
    std::ifstream in(in_path);
    if (!in) throw InputError(in_path + ": cannot open");
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      double v[3];
      char* s = line.data();
      bool ok = true;
      for (int k = 0; k < 3 && ok; ++k) {
        char* end = nullptr;
        v[k] = std::strtod(s, &end);
        ok = end != s;
        s = end;
        while (*s == ' ' || *s == '\t') ++s;
        if (k < 2) { ok = ok && *s == ','; ++s; }
      }
      ok = ok && (*s == 0 || *s == ',');
      if (!ok) {
        if (queries.empty() && line_no == 1) continue;  // a header line
        throw InputError(in_path + ":" + std::to_string(line_no) + ": expected 'x,y,z', got '" + line + "'");
      }
      const Vec3 p{v[0], v[1], v[2]};
      if (!is_finite(p)) throw InputError(in_path + ":" + std::to_string(line_no) + ": coordinate is not finite");
      const int face = locate_face(scene, p);
      if (face < 0)
        throw InputError(in_path + ":" + std::to_string(line_no) + ": point (" + std::to_string(v[0]) + ", " +
                         std::to_string(v[1]) + ", " + std::to_string(v[2]) + ") lies on no face of " + path);
      queries.push_back({p, face});
    }
  }
  if (check) {
    for (const Query& q : queries) check_points.push_back({q.p, q.face});
    double tolerance = 1e-9;
    if (a.options.count("--tolerance")) {
      char* end = nullptr;
      tolerance = std::strtod(a.options.at("--tolerance").c_str(), &end);
      if (*end || !(tolerance >= 0)) usage_error("--tolerance must be a number >= 0", kIrradianceUsage);
    }
    std::ofstream file;
    if (a.options.count("--output")) {
      file.open(a.options.at("--output"));
      if (!file) throw InputError(a.options.at("--output") + ": cannot write");
    }
    return run_irradiance_check(scene, check_points, tolerance, file.is_open() ? &file : nullptr, std::cerr);
  }

  std::vector<Rgb> e(queries.size()), sigma(queries.size());
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<RayTracer> tracer;
  std::unique_ptr<MonteCarloDirect> mc;
  std::unique_ptr<DirectIrradianceOracle> oracle;
  std::unique_ptr<AspectIrradiance> aspect;
  if (method == DirectMethod::aspect) {
    aspect = std::make_unique<AspectIrradiance>(scene.mesh, scene.lights);
  } else if (method == DirectMethod::mc) {
    tracer = std::make_unique<RayTracer>(scene.mesh);
    mc = std::make_unique<MonteCarloDirect>(scene, *tracer);
  } else {
    oracle = std::make_unique<DirectIrradianceOracle>(scene.mesh, scene.lights);
  }
  Progress progress("irradiance", (long long)queries.size(), !quiet && queries.size() > 10000);
  tbb::parallel_for(size_t(0), queries.size(), [&](size_t i) {
    const Query& q = queries[i];
    const Face& f = scene.mesh.faces[q.face];
    const Vec3 p = q.p - (dot(f.normal, q.p) - f.offset) * f.normal;  // onto the plane
    if (aspect) {
      e[i] = aspect->irradiance(p, f.normal, q.face);
    } else if (oracle) {
      e[i] = oracle->irradiance(p, f.normal, q.face);
    } else {
      Pcg32 rng(seed * 0x9e3779b97f4a7c15ULL + i);
      const RgbEstimate est = mc->irradiance(p, f.normal, q.face, samples, rng);
      e[i] = est.value;
      sigma[i] = est.sigma;
    }
    progress.advance();
  });
  progress.finish();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::ofstream file;
  std::ostream* out = &std::cout;
  if (a.options.count("--output")) {
    file.open(a.options.at("--output"));
    if (!file) throw InputError(a.options.at("--output") + ": cannot write");
    out = &file;
  }
  *out << "x,y,z,face,E_r,E_g,E_b" << (mc ? ",sigma_r,sigma_g,sigma_b" : "") << "\n";
  char buf[512];
  for (size_t i = 0; i < queries.size(); ++i) {
    const Query& q = queries[i];
    int n = std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g", q.p.x, q.p.y, q.p.z,
                          q.face, e[i].r, e[i].g, e[i].b);
    if (mc) std::snprintf(buf + n, sizeof buf - n, ",%.17g,%.17g,%.17g", sigma[i].r, sigma[i].g, sigma[i].b);
    *out << buf << "\n";
  }
  if (!quiet)
    std::fprintf(stderr, "penumbra: %zu points, method %s, %.3f s (%.2f us/point, 2 cores)\n", queries.size(),
                 to_string(method), secs, queries.empty() ? 0.0 : 1e6 * secs / queries.size());
  return 0;
}

const char* kMeshUsage = R"(usage: penumbra mesh SCENE [-o OUT.json] [--obj CURVES.obj] [--light K] [--stats]

Computes the σ-aspect graph of every light (or only light K): the discontinuity curves on
every face σ can light, and the regions of each face's arrangement with their
backprojection structure. Reference construction: EV surfaces (with their degenerate
families) and EEE surfaces (polylines within 1e-6 x diagonal of the exact conics); see
aspect/README.md for what is not cast yet.

options:
  -o, --output OUT.json   the graph as JSON (default: standard output unless --obj or
                          --stats alone is asked for)
  --obj CURVES.obj        the curves as OBJ line elements (groups per light, usemtl D0/D1/D2)
  --light K               only light K (see 'penumbra info')
  --stats                 counts and time per stage on stderr
  --quiet                 no warnings
)";

int cmd_mesh(int argc, char** argv) {
  const Args a = parse(argc, argv,
                       {{"--output", true}, {"--obj", true}, {"--light", true}, {"--stats", false}, {"--quiet", false}},
                       kMeshUsage);
  const std::string path = scene_arg(a, kMeshUsage);
  const bool quiet = has_flag(a, "--quiet");
  const Scene scene = load_scene(path, quiet);
  if (scene.lights.empty()) throw InputError(path + ": the scene has no emissive material, so there is no light to mesh for");
  std::vector<int> lights;
  if (a.options.count("--light")) {
    const long long k = int_option(a, "--light", 0, 0, 1 << 30, kMeshUsage);
    if (k >= (long long)scene.lights.size())
      throw InputError(path + ": --light " + std::to_string(k) + " out of range (" + std::to_string(scene.lights.size()) + " lights)");
    lights.push_back(int(k));
  } else {
    for (size_t k = 0; k < scene.lights.size(); ++k) lights.push_back(int(k));
  }
  std::vector<std::unique_ptr<AspectGraph>> owned;
  std::vector<const AspectGraph*> graphs;
  std::vector<TraversalStats> traversal_stats;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k : lights) {
    // One bar per stage that has many steps (arrangements per face, structures per region).
    std::unique_ptr<Progress> bar;
    std::string stage;
    std::mutex mutex;
    auto progress = [&](const char* s, long long done, long long total) {
      if (quiet || total < 2) return;
      std::lock_guard lock(mutex);
      if (stage != s) {
        if (bar) bar->finish();
        stage = s;
        bar = std::make_unique<Progress>("light " + std::to_string(k) + ": " + s, total);
      }
      bar->advance();
    };
    // Region structures by the Gigus–Canny–Seidel traversal (the oracle at one region per
    // connected part of a face and at fallbacks), as `render --method aspect` has them.
    AspectGraphOptions go;
    go.brute_force_structures = false;
    owned.push_back(std::make_unique<AspectGraph>(scene.mesh, scene.lights[k].polygon, go, progress));
    if (bar) bar->finish();
    AspectGraph& graph = *owned.back();
    BackprojectionTraversal traversal(graph);
    const TraversalStats& ts = traversal.stats();
    graph.set_traversal_stats(ts.seconds, ts.fallbacks, ts.bytes_traversal, ts.bytes_materialized);
    traversal_stats.push_back(ts);
    auto structures = traversal.take_materialized();
    for (size_t i = 0; i < structures.size(); ++i) graph.set_structure(int(i), std::move(structures[i]));
    graphs.push_back(&graph);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool want_json = a.options.count("--output") || (!a.options.count("--obj") && !has_flag(a, "--stats"));
  if (want_json) {
    if (a.options.count("--output")) {
      std::ofstream out(a.options.at("--output"));
      if (!out) throw InputError(a.options.at("--output") + ": cannot write");
      write_aspect_json(out, scene, graphs, lights);
    } else {
      write_aspect_json(std::cout, scene, graphs, lights);
    }
  }
  if (a.options.count("--obj")) {
    std::ofstream out(a.options.at("--obj"));
    if (!out) throw InputError(a.options.at("--obj") + ": cannot write");
    write_curves_obj(out, graphs, lights);
  }
  if (has_flag(a, "--stats")) {
    std::fprintf(stderr, "penumbra: σ-aspect graph of %s, %zu light(s), %.3f s on 2 cores\n", path.c_str(), lights.size(), secs);
    std::fprintf(stderr, "  EV curves: exact segments; EEE curves: polylines, chord tolerance %.3g (1e-6 x diagonal);"
                 " snap-rounding pixel %.3g (power of two <= 1e-9 x diagonal)\n",
                 EeeParams{}.chord_tolerance * scene.mesh.diagonal(), snap_pixel(scene.mesh.diagonal()));
    for (size_t i = 0; i < graphs.size(); ++i) {
      const AspectStats& st = graphs[i]->stats();
      std::fprintf(stderr, "  light %d: %zu lit faces, %zu curves, %zu regions, %zu arrangement vertices, %zu edges, "
                   "%zu dangling curve ends\n", lights[i], st.lit_faces, st.curves, st.regions, st.arrangement_vertices,
                   st.arrangement_edges, st.dangling_ends);
      for (int kind = 0; kind < kSurfaceKinds; ++kind)
        std::fprintf(stderr, "    %-16s candidates %8lld  surfaces that exist %6lld  curve pieces %6lld\n",
                     to_string(SurfaceKind(kind)), st.cast.candidates[kind], st.cast.surfaces[kind], st.cast.curves[kind]);
      std::fprintf(stderr, "    EEE critical parameters (where a surface's landing may change, each stretch sampled): %lld\n",
                   st.cast.critical_parameters);

      std::fprintf(stderr, "    time: cast %.3f s, arrangements %.3f s, region structures %.3f s\n", st.seconds_cast,
                   st.seconds_arrange, st.seconds_structures);
      const TraversalStats& ts = traversal_stats[i];
      std::fprintf(stderr,
                   "    structures by traversal: %zu roots (oracle), %zu derived across curves, %zu fallbacks "
                   "(%.2f%%); storage %zu bytes in the interval tree vs %zu materialized (%.2fx)\n",
                   ts.roots, ts.derived, ts.fallbacks, 100 * ts.fallback_fraction(), ts.bytes_traversal,
                   ts.bytes_materialized, ts.bytes_materialized ? double(ts.bytes_traversal) / ts.bytes_materialized : 0.0);
    }
  }
  return 0;
}

int cmd_info(int argc, char** argv) {
  const Args a = parse(argc, argv, {}, kInfoUsage);
  const std::string path = scene_arg(a, kInfoUsage);
  const Scene scene = load_scene(path, false);
  const Polyhedra& m = scene.mesh;
  size_t flat = 0, boundary = 0, loops = 0, holes = 0, nonconvex = 0;
  for (const Edge& e : m.edges) { flat += e.flat; boundary += e.faces.size() == 1; }
  for (const Face& f : m.faces) {
    loops += f.loops.size();
    for (const auto& l : f.loops) {
      std::vector<Vec3> pts;
      for (int v : l) pts.push_back(m.vertices[v]);
      holes += signed_area(pts, f.normal) < 0;
    }
    nonconvex += !f.convex;
  }
  std::printf("scene        %s\n", path.c_str());
  std::printf("triangles    %zu input, %zu degenerate dropped\n", scene.input_triangles, m.dropped_triangles.size());
  std::printf("vertices     %zu (welded from %d corners)\n", m.vertices.size(), m.welded_corners);
  std::printf("faces        %zu (%zu loops, %zu holes, %zu non-convex)\n", m.faces.size(), loops, holes, nonconvex);
  std::printf("edges        %zu (%zu between coplanar faces, cast nothing; %zu on one face only)\n", m.edges.size(),
              flat, boundary);
  std::printf("materials    %zu\n", scene.materials.size() - 1);
  std::printf("lights       %zu\n", scene.lights.size());
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    const AreaLight& L = scene.lights[k];
    std::printf("  light %zu: face %d, %zu vertices, area %.6g m², radiance (%g, %g, %g), normal (%.4g, %.4g, %.4g)\n",
                k, L.polygon.face, L.polygon.loops[0].size(), L.polygon.area, L.radiance.r, L.radiance.g,
                L.radiance.b, L.polygon.normal.x, L.polygon.normal.y, L.polygon.normal.z);
  }
  std::printf("bounds       (%.6g, %.6g, %.6g) – (%.6g, %.6g, %.6g)\n", m.bounds.lo.x, m.bounds.lo.y, m.bounds.lo.z,
              m.bounds.hi.x, m.bounds.hi.y, m.bounds.hi.z);
  const Camera& c = scene.camera;
  std::printf("camera       %s: position (%.4g, %.4g, %.4g), forward (%.4g, %.4g, %.4g), yfov %.4g°\n",
              c.source.c_str(), c.position.x, c.position.y, c.position.z, c.forward.x, c.forward.y, c.forward.z,
              c.yfov * 180 / M_PI);
  return 0;
}

}  // namespace

const char* kBakeUsage = R"(usage: penumbra bake SCENE -o LIT.ply [options]

Computes the σ-aspect graph of every light, the discontinuity mesh of every face, the exact
direct light at its nodes and the diffuse interreflection (radiosity/README.md), and writes
the lit mesh as ASCII PLY: per vertex its position, normal, sRGB colour (clamped, no tone
mapping), linear radiance and face; per element three vertex indices. Vertices are
duplicated across contact (D0) curves so shadows stay sharp with per-vertex colours.
'penumbra view SCENE --lit LIT.ply' shows the file without recomputing.

options:
  -o, --output LIT.ply    output file (required)
  --bounces N             indirect bounces: 0 = direct only, -1 = to convergence (default)
  --elements N            element budget of the baked mesh (default 20000)
  --solve-elements N      element budget of the mesh the interreflection is solved on
                          (default 4000; the baked mesh gets one final gather from it)
  --mesh-tolerance T      refinement tolerance, relative to the brightest direct light
                          (default 0.005)
  --uniform-mesh          a uniform mesh of the same budget instead
  --visibility-samples N  shadow rays per node-element pair: 1, 4 or 16 (default 4)
  --quiet                 no progress bar or statistics
)";

int cmd_bake(int argc, char** argv) {
  const Args a = parse(argc, argv,
                       with_gi_options({{"--output", true}, {"--quiet", false}}), kBakeUsage);
  const std::string path = scene_arg(a, kBakeUsage);
  if (!a.options.count("--output")) usage_error("missing -o LIT.ply", kBakeUsage);
  GlobalIlluminationParams gp;
  const GiOptions g = gi_options(a, 20000, kBakeUsage);
  gp.solve.bounces = g.bounces;
  gp.mesh.max_elements = g.elements;
  gp.solve_elements = g.solve_elements;
  gp.mesh.tolerance = g.mesh_tolerance;
  gp.uniform_mesh = g.uniform_mesh;
  gp.solve.visibility_samples = g.visibility_samples;
  const bool quiet = has_flag(a, "--quiet");
  gp.progress = !quiet;
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = load_scene(path, quiet);
  if (scene.lights.empty()) throw InputError(path + ": the scene has no emissive material, so nothing is lit");
  const RayTracer tracer(scene.mesh);
  const auto tg = std::chrono::steady_clock::now();
  const AspectIrradiance direct(scene.mesh, scene.lights);
  const double graph_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count();
  const GlobalIllumination gi(scene, tracer, direct, gp);
  const DiscontinuityMesh& dm = gi.mesh();
  LitPly lit;
  lit.comments.push_back("penumbra bake " + path);
  lit.comments.push_back(std::to_string(dm.elements.size()) + " elements, " + std::to_string(dm.nodes.size()) +
                         " nodes, " + (gp.uniform_mesh ? "uniform" : "discontinuity") + " mesh, bounces " +
                         (gp.solve.bounces < 0 ? std::string("to convergence") : std::to_string(gp.solve.bounces)));
  for (size_t v = 0; v < dm.nodes.size(); ++v) {
    const int f = dm.nodes[v].face;
    lit.positions.push_back(dm.nodes[v].position);
    lit.normals.push_back(scene.mesh.faces[f].normal);
    lit.radiance.push_back((1.0 / M_PI) * gi.solution().radiosity[v]);
    lit.face.push_back(f);
  }
  for (const MeshElement& e : dm.elements) lit.triangles.push_back(e.nodes);
  write_lit_ply(a.options.at("--output"), lit);
  if (!quiet) {
    const GlobalIlluminationStats& st = gi.stats();
    std::fprintf(stderr,
                 "penumbra: %s: %zu elements, %zu nodes (%zu duplicated across D0 curves)\n"
                 "  graph %.3f s, meshes %.3f s; solved on %zu elements: direct at nodes %.3f s, form factors %.3f s "
                 "(%lld pairs kept, %lld shadow rays, %.1f MB), %d sweeps %.3f s (residual %.1e); final gather "
                 "%.3f s\n"
                 "  power emitted %.4g, absorbed %.4g (green channel), total %.3f s\n",
                 a.options.at("--output").c_str(), dm.elements.size(), dm.nodes.size(), st.mesh.d0_duplicated_nodes,
                 graph_s, st.seconds_mesh, st.two_pass ? st.solve_mesh.elements : st.mesh.elements,
                 st.solve.seconds_direct, st.solve.seconds_form_factors, st.solve.pairs_kept, st.solve.shadow_rays,
                 st.solve.matrix_bytes / 1e6, st.solve.iterations, st.solve.seconds_solve, st.solve.residual,
                 st.seconds_final_gather, st.solve.emitted_power.g, st.solve.absorbed_power.g,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "render") return cmd_render(argc, argv);
    if (cmd == "irradiance") return cmd_irradiance(argc, argv);
    if (cmd == "info") return cmd_info(argc, argv);
    if (cmd == "mesh") return cmd_mesh(argc, argv);
    if (cmd == "bake") return cmd_bake(argc, argv);
    if (cmd == "view") return run_view_command(argc, argv);
    usage_error("unknown command '" + cmd + "'", kUsage);
  } catch (const InputError& e) {
    std::fprintf(stderr, "penumbra: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra: error: %s\n", e.what());
    return 1;
  }
}
