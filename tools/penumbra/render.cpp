// `penumbra render SCENE -o OUT.exr`: an image by one of the render methods (render.hpp).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "penumbra/renderer/render.hpp"

namespace penumbra::cli {
namespace {

struct RenderOptions {
  std::string scene, output, png, method = "exact";
  std::string construction = "reference";
  int width = 256, height = 0, spp = 0, light_samples = 1;  // spp 0: the method's default
  int min_spp = 4;
  int exact_lights = -1, sampled_light_samples = 16;
  unsigned long long seed = 1;
  bool quiet = false, no_split = false;
  RenderParams params;  ///< its interreflection options bound to the command line
};

void print_stats(const RenderOptions& o, const RenderParams& p, const Scene& scene, const Image& img,
                 const RenderStats& st, double load_s) {
  const double pixels = double(img.width) * img.height;
  std::fprintf(stderr,
               "penumbra: %s: %dx%d, %d spp, method %s, camera %s\n"
               "  load %.3f s, render %.3f s (%.2f us/pixel, %.2f us/shading point, %d cores)\n"
               "  shading points %lld",
               o.output.c_str(), img.width, img.height, p.spp, to_string(p.method), scene.camera.source.c_str(),
               load_s, st.seconds, 1e6 * st.seconds / pixels,
               st.shading_points ? 1e6 * st.seconds / st.shading_points : 0.0, cores(), st.shading_points);
  if (p.method == RenderMethod::mc) {
    std::fprintf(stderr, ", paths %lld, rays %lld + shadow rays %lld (%d per light per vertex), %s bounces\n",
                 st.paths, st.path_rays, st.shadow_rays, p.light_samples,
                 p.gi.solve.bounces < 0 ? "unbounded (Russian roulette)" : std::to_string(p.gi.solve.bounces).c_str());
  } else if (p.method == RenderMethod::bruteforce) {
    std::fprintf(stderr, ", occluder faces per point-light: %.2f tested, %.2f projected; %.1f%% needed Booleans\n",
                 double(st.backprojection.faces_tested) / std::max(1LL, st.backprojection.queries),
                 double(st.backprojection.faces_projected) / std::max(1LL, st.backprojection.queries),
                 100.0 * st.backprojection.boolean_queries / std::max(1LL, st.backprojection.queries));
  } else {
    std::fprintf(stderr, "; σ-aspect graph %.3f s (%zu curves, %zu regions)\n", st.seconds_graph, st.curves,
                 st.regions);
    if (st.lights_sampled)
      std::fprintf(stderr,
                   "  lights: %d exact (%.4g%% of the emitted power), %d sampled (%d samples each per shading "
                   "point); sampled part's standard error %.3g%% of the image (RMS, luminance)\n",
                   st.lights_exact, 100 * st.exact_power_fraction, st.lights_sampled, st.sampled_light_samples,
                   100 * st.sampled_error);
    else
      std::fprintf(stderr, "  lights: all %d exact\n", st.lights_exact);
    if (st.elements)
      std::fprintf(stderr,
                   "  %s mesh %.3f s (%zu elements, %zu nodes%s); radiosity %.3f s (%d sweeps, residual %.1e); "
                   "power emitted %.4g, absorbed %.4g (green)\n",
                   p.gi.uniform_mesh ? "uniform" : "discontinuity", st.seconds_mesh, st.elements, st.nodes,
                   st.solve_elements ? (", solved on " + std::to_string(st.solve_elements) + " + final gather").c_str()
                                     : "",
                   st.seconds_solve, st.iterations, st.residual, st.emitted_power.g, st.absorbed_power.g);
    if (st.elements && p.gi.solve.solver == RadiositySolver::hierarchical)
      std::fprintf(stderr, "  hierarchical: %lld links (%.1f per element), %zu elements gathered per shading point\n",
                   st.links, double(st.links) / double(st.solve_elements ? st.solve_elements : st.elements),
                   st.point_gather_elements);
    std::fprintf(stderr, "  (graph, mesh and radiosity are included in the render time)\n");
  }
  // Pixel classes, samples spent and the image's estimated error (adaptive_sampling.hpp).
  const SamplingStats& s = st.sampling;
  if (s.adaptive)
    std::fprintf(stderr,
                 "  adaptive sampling (max %d, smooth %d): pixels smooth %.1f%%, split %.1f%%, edge %.1f%%, curve "
                 "%.1f%%; classified in %.3f s (%lld rays)\n",
                 p.spp, p.min_spp, 100 * s.pixels_smooth / pixels, 100 * s.pixels_split / pixels,
                 100 * s.pixels_edge / pixels, 100 * s.pixels_curve / pixels, s.seconds_classify, s.classify_rays);
  std::fprintf(stderr, "  camera samples %lld (%.2f per pixel); estimated relMSE of the pixel integrals %.2e\n",
               s.samples, s.samples / pixels, s.estimated_relmse());
}

int run(const RenderOptions& o) {
  RenderParams p = o.params;
  p.width = o.width;
  p.height = o.height;
  p.light_samples = o.light_samples;
  p.seed = o.seed;
  p.exact_lights = o.exact_lights;
  p.sampled_light_samples = o.sampled_light_samples;
  parse_render_method(o.method, p.method);  // IsMember checked the name
  const bool adaptive_method =
      p.method == RenderMethod::exact || p.method == RenderMethod::aspect || p.method == RenderMethod::bruteforce;
  p.spp = o.spp ? o.spp : adaptive_method ? 64 : 4;
  p.min_spp = o.min_spp;
  p.split_pixels = !o.no_split;
  p.construction = o.construction == "sweep" ? Construction::sweep : Construction::reference;
  p.progress = !o.quiet;
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = load_scene(o.scene, o.quiet);
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RenderStats st;
  const Image img = render(scene, p, &st);
  write_image(img, o.output);
  if (!o.png.empty()) write_image(img, o.png);
  if (!o.quiet) print_stats(o, p, scene, img, st, load_s);
  return 0;
}

}  // namespace

Command add_render(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = add_scene_command(app, "render", "render the scene (direct + interreflected light) to a float EXR", o->scene,
      R"(Renders SCENE (.gltf or .glb) through its camera (or a default one framing the scene):
pixel = emitted radiance where a light is seen, plus reflectance × E / π, E the irradiance
(direct from every area light, and indirect from interreflection). Linear float RGB EXR.)");
  cmd->add_option("-o,--output", o->output, "output image (required)")->required()->type_name("OUT.exr");
  cmd->add_option("--width", o->width, "image width in pixels (default 256)")->type_name("W")->check(CLI::Range(1, 16384));
  cmd->add_option("--height", o->height, "image height (default: from the camera's aspect ratio, else W)")
      ->type_name("H")
      ->check(CLI::Range(1, 16384));
  cmd->add_option("--spp", o->spp,
                  "camera samples per pixel, box filter: exact, aspect and\n"
                  "bruteforce sample adaptively and S is the maximum (default 64);\n"
                  "mc and radiosity take S stratified samples everywhere (default 4)")
      ->type_name("S")
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--min-spp", o->min_spp,
                  "adaptive: samples of a pixel whose footprint holds no visible\n"
                  "edge or discontinuity curve, a square k*k (the k x k\n"
                  "Gauss-Legendre rule; default 4); K >= S samples uniformly")
      ->type_name("K")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            try {
              if (is_square(std::stoi(v))) return "";
            } catch (const std::exception&) {
            }
            return "must be a square k*k (1, 4, 9, 16, ...), got " + v;
          },
          "SQUARE"));
  cmd->add_flag("--no-split", o->no_split,
                "adaptive: sample pixels crossed by a few straight edges or\n"
                "curves stratified instead of integrating each cell between them");
  cmd->add_option("--construction", o->construction, "how the σ-aspect graph finds its curves: reference (default; every candidate surface cast) or sweep (only the surfaces that backprojections at vertices and along edges name, aspect/sweep.hpp)")
      ->check(CLI::IsMember({"reference", "sweep"}));
  cmd->add_option("--method", o->method,
                  "exact (default): direct light exact per sample from the σ-aspect\n"
                  "  graph, indirect from the radiosity solution on the\n"
                  "  discontinuity mesh\n"
                  "radiosity: the radiosity solution alone, interpolated over\n"
                  "  the discontinuity mesh (as 'penumbra view --lit' shows a bake)\n"
                  "mc: Monte Carlo path tracing with next-event estimation on every\n"
                  "  light (the reference; --spp paths per pixel)\n"
                  "aspect: direct light only, through the σ-aspect graph\n"
                  "bruteforce: direct light only, exact visible light per point")
      ->type_name("M")
      ->check(CLI::IsMember({"exact", "radiosity", "mc", "aspect", "bruteforce"}));
  add_gi_options(*cmd, o->params.gi,
                 "4000 for exact,\nwhere it carries only the smooth indirect light; 20000 for radiosity)");
  cmd->add_option("--light-samples", o->light_samples, "mc: light samples per light at every path vertex (default 1)")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 24));
  cmd->add_option("--exact-lights", o->exact_lights,
                  "exact, radiosity, aspect: the N most powerful lights exact through\n"
                  "their σ-aspect graphs, the others sampled with Embree shadow rays\n"
                  "(next-event estimation; the statistics give the fraction of the\n"
                  "emitted power handled exactly and the sampled part's standard\n"
                  "error); default: all lights exact up to 64, else the 64 most\n"
                  "powerful (see 'penumbra info' for the ranking)")
      ->type_name("N")
      ->check(CLI::Range(0, 1 << 24));
  cmd->add_option("--sampled-light-samples", o->sampled_light_samples,
                  "stratified samples per sampled light per shading point (default 16)")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 16));
  cmd->add_option("--seed", o->seed, "random seed (default 1)")->type_name("N")->check(CLI::Range(0ULL, 1ULL << 62));
  cmd->add_option("--png", o->png, "also write an sRGB 8-bit preview (clamped, no tone mapping)")
      ->type_name("PREVIEW.png");
  cmd->add_flag("--quiet", o->quiet, "no progress bar or statistics");
  return {cmd, [o] { return run(*o); }};
}

}  // namespace penumbra::cli
