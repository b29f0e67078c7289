// bench_adaptive: relMSE against time for uniform and adaptive pixel sampling.
//
// Per scene and image size: a converged reference — the same method with `--ref-spp`
// stratified samples in every pixel the classifier does not call smooth (no split cells:
// the reference does not rely on the rule being measured; curve pixels a quarter of that)
// and the 8 × 8 Gauss–Legendre rule in smooth pixels (whose classification is tested
// against a dense oracle in tests/test_adaptive_sampling.cpp) — checked against a uniform
// `--check-spp` render (their relMSE is printed as the row "check": it is the uniform
// render's own error, so it bounds what a uniform reference could resolve). Then uniform
// renders at several spp and adaptive renders (min-spp 4) at several maximum spp, each
// timed end to end (graph, mesh, solve and render included, both cores); CPU seconds are
// printed too (on a loaded machine wall time overstates). For direct light the path tracer (`mc`,
// --bounces 0) is measured too, against the same reference, so the speed-up at equal error
// can be read off. relMSE = Σ_pixels (L − L_ref)² / Σ_pixels L_ref² over the luminance L,
// every pixel (edges included: the pixel integral is what is measured).
//
// Writes a CSV (tools/plot_adaptive.sh draws it) and prints a table.
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/render.hpp"

using namespace penumbra;

namespace {

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_list = "floor_box_bar.gltf:direct,skew_bars.gltf:direct,cornell.gltf:gi", dir = "scenes";
  std::string csv = "adaptive.csv", size_arg = "256x192";
  int width = 256, height = 192, ref_spp = 16384, check_spp = 1024, min_spp = 4;
  std::vector<int> uniform = {4, 16, 64, 256}, adaptive = {16, 64, 256, 1024}, mc = {16, 64}, no_split = {64, 256};
  CLI::App app("relMSE against time of uniform and adaptive pixel sampling (and, for direct light, the\n"
               "path tracer) on committed scenes, against a converged reference of the same method.",
               "bench_adaptive");
  app.add_option("--scenes", scene_list,
                 "comma-separated NAME:LIGHT, LIGHT direct or gi, under --dir (default\n"
                 "floor_box_bar.gltf:direct,skew_bars.gltf:direct,cornell.gltf:gi)")
      ->type_name("LIST");
  app.add_option("--dir", dir, "scene directory (default scenes)")->type_name("DIR");
  app.add_option("--size", size_arg, "image size (default 256x192)")->type_name("WxH");
  app.add_option("--ref-spp", ref_spp, "stratified samples per non-smooth pixel of the reference (default 16384)")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 20));
  app.add_option("--check-spp", check_spp,
                 "uniform samples per pixel of the reference's check (default 1024; 0: none)")
      ->type_name("N")
      ->check(CLI::Range(0, 1 << 20));
  app.add_option("--uniform", uniform, "uniform spp (default 4,16,64,256)")->type_name("LIST")->delimiter(',');
  app.add_option("--adaptive", adaptive, "adaptive maximum spp (default 16,64,256,1024)")
      ->type_name("LIST")
      ->delimiter(',');
  app.add_option("--nosplit", no_split, "adaptive maximum spp without split cells (edges stratified; default 64,256)")
      ->type_name("LIST")
      ->delimiter(',');
  app.add_option("--mc", mc, "path-tracer spp for direct-light scenes (default 16,64)")->type_name("LIST")->delimiter(',');
  app.add_option("--min-spp", min_spp, "smooth-pixel samples of the adaptive renders, a square (default 4)")
      ->type_name("K")
      ->check(CLI::Range(1, 1024));
  app.add_option("--csv", csv, "write the rows here (default adaptive.csv)")->type_name("FILE");
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  if (std::sscanf(size_arg.c_str(), "%dx%d", &width, &height) != 2 || width < 1 || height < 1) {
    std::fprintf(stderr, "bench_adaptive: --size wants WxH, got %s\n", size_arg.c_str());
    return 2;
  }
  if (!is_square(min_spp)) {
    std::fprintf(stderr, "bench_adaptive: --min-spp must be a square, got %d\n", min_spp);
    return 2;
  }
  std::ofstream out(csv);
  if (!out) { std::fprintf(stderr, "bench_adaptive: cannot write %s\n", csv.c_str()); return 1; }
  out << "scene,light,size,mode,spp,min_spp,seconds,cpu_seconds,samples,relmse,estimated_relmse,smooth,edge,curve,split,reference_noise\n";
  std::printf("%-20s %-6s %-9s %-9s %5s %5s %8s %8s %8s %10s %10s %6s %6s %6s %6s\n", "scene", "light", "size", "mode",
              "spp", "min", "seconds", "cpu s", "Msamples", "relMSE", "estimate", "smooth", "edge", "curve", "split");

  std::stringstream ss(scene_list);
  std::string entry;
  while (std::getline(ss, entry, ',')) {
    const size_t colon = entry.find(':');
    const std::string name = entry.substr(0, colon), light = colon == std::string::npos ? "direct" : entry.substr(colon + 1);
    if (light != "direct" && light != "gi") {
      std::fprintf(stderr, "bench_adaptive: light must be direct or gi: %s\n", entry.c_str());
      return 2;
    }
    Scene scene;
    try {
      scene = load_gltf(dir + "/" + name);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_adaptive: %s\n", e.what());
      return 1;
    }
    RenderParams base;
    base.width = width;
    base.height = height;
    base.progress = false;
    base.method = light == "direct" ? RenderMethod::aspect : RenderMethod::exact;
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    double cpu = 0;  // CPU seconds of the last run
    auto run = [&](RenderParams p, RenderStats& st) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_seconds();
      Image img = render(scene, p, &st);
      cpu = cpu_seconds() - c0;
      return std::pair<Image, double>(std::move(img),
                                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    };
    RenderParams rp = base;
    rp.spp = ref_spp;
    rp.min_spp = 64;
    rp.split_pixels = false;
    RenderStats ref_st;
    const auto [ref, t_ref] = run(rp, ref_st);
    const double noise = ref_st.sampling.estimated_relmse();
    auto row = [&](const char* mode, int spp, int min, double secs, const RenderStats& st, double err) {
      const SamplingStats& s = st.sampling;
      const double pixels = double(width) * height;
      const double sm = s.adaptive ? s.pixels_smooth / pixels : 0, ed = s.adaptive ? s.pixels_edge / pixels : 0,
                   cu = s.adaptive ? s.pixels_curve / pixels : 0, sp = s.adaptive ? s.pixels_split / pixels : 0;
      std::printf("%-20s %-6s %-9s %-9s %5d %5d %8.3f %8.3f %8.2f %10.2e %10.2e %6.3f %6.3f %6.3f %6.3f\n",
                  name.c_str(), light.c_str(), size.c_str(), mode, spp, min, secs, cpu, 1e-6 * double(st.camera_rays), err,
                  s.estimated_relmse(), sm, ed, cu, sp);
      std::fflush(stdout);
      out << name << "," << light << "," << size << "," << mode << "," << spp << "," << min << "," << secs << "," << cpu << ","
          << st.camera_rays << "," << err << "," << s.estimated_relmse() << "," << sm << "," << ed << "," << cu << "," << sp << ","
          << noise << "\n";
    };
    row("reference", ref_spp, 64, t_ref, ref_st, 0);
    if (check_spp > 0) {
      RenderParams p = base;
      p.spp = p.min_spp = check_spp;
      p.seed = 3;
      RenderStats st;
      const auto [img, t] = run(p, st);
      row("check", check_spp, check_spp, t, st, relative_mse(img, ref));
    }
    for (int spp : uniform) {
      RenderParams p = base;
      p.spp = p.min_spp = spp;
      p.seed = 7;  // independent of the reference's samples
      RenderStats st;
      const auto [img, t] = run(p, st);
      row("uniform", spp, spp, t, st, relative_mse(img, ref));
    }
    for (int spp : adaptive) {
      RenderParams p = base;
      p.spp = spp;
      p.min_spp = min_spp;
      p.seed = 7;
      RenderStats st;
      const auto [img, t] = run(p, st);
      row("adaptive", spp, min_spp, t, st, relative_mse(img, ref));
    }
    for (int spp : no_split) {  // whether the split cells pay: edges stratified instead
      RenderParams p = base;
      p.spp = spp;
      p.min_spp = min_spp;
      p.split_pixels = false;
      p.seed = 7;
      RenderStats st;
      const auto [img, t] = run(p, st);
      row("nosplit", spp, min_spp, t, st, relative_mse(img, ref));
    }
    if (light == "direct")
      for (int spp : mc) {
        RenderParams p = base;
        p.method = RenderMethod::mc;
        p.gi.solve.bounces = 0;
        p.spp = p.min_spp = spp;
        p.seed = 7;
        RenderStats st;
        const auto [img, t] = run(p, st);
        row("mc", spp, spp, t, st, relative_mse(img, ref));
      }
  }
  std::printf("wrote %s\n", csv.c_str());
  return 0;
}
