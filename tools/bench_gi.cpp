// bench_gi: speed against error of every way Penumbra renders light, on committed scenes.
//
// Per scene: a converged reference — the path tracer (`--method mc`) at many paths per
// pixel for global illumination, the brute force for direct light — then each method at
// several settings, timed end to end (graph, mesh, solve and render included), its error
// the relative RMS of the pixel luminance against the reference over the pixels whose 3×3
// neighbourhood sees one face (geometric edges are left out: there the camera's
// anti-aliasing samples, not the light, decide). Writes a CSV and prints a table; the
// reference's own noise is estimated from two independent halves and printed (errors
// below it are not resolved). tools/plot_speed_error.sh draws the CSV. `--compare IMG
// --reference R1 --reference-b R2` measures one image against two independent reference
// halves with their noise removed (bench_gi_error.hpp).
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "bench_gi_error.hpp"
#include "command_line.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/geodesic_sphere.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/image_io.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/render.hpp"

using namespace penumbra;

namespace {


double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

// Pixels whose 3×3 neighbourhood of pixel-centre rays all hit the same face.
std::vector<char> interior_mask(const Scene& scene, int w, int h) {
  const RayTracer tracer(scene.mesh);
  const PinholeCamera cam(scene.camera, w, h);
  std::vector<int> face(size_t(w) * h, -1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const RayHit hit = tracer.intersect(cam.position(), cam.direction(x + 0.5, y + 0.5));
      face[size_t(y) * w + x] = hit.hit ? hit.face : -1;
    }
  std::vector<char> mask(face.size(), 0);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const int f = face[size_t(y) * w + x];
      bool same = f >= 0 && scene.face_light[f] < 0;  // lights are flat emission: no light error
      for (int dy = -1; dy <= 1 && same; ++dy)
        for (int dx = -1; dx <= 1 && same; ++dx) same = face[size_t(y + dy) * w + x + dx] == f;
      mask[size_t(y) * w + x] = same;
    }
  return mask;
}

double relative_rms(const Image& a, const Image& ref, const std::vector<char>& mask) {
  double se = 0, sum = 0;
  long n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const double d = luminance(&a.rgb[3 * i]) - luminance(&ref.rgb[3 * i]);
    se += d * d;
    sum += luminance(&ref.rgb[3 * i]);
    ++n;
  }
  return n && sum > 0 ? std::sqrt(se / n) / (sum / n) : 0;
}

// Mean over the masked pixels of |a − ref| / ref, and the bias Σ(a − ref) / Σ ref
// (luminance; pixels with ref ≤ 0 are left out of the mean).
std::pair<double, double> mean_relative_error_and_bias(const Image& a, const Image& ref, const std::vector<char>& mask) {
  double rel = 0, diff = 0, sum = 0;
  long n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const double r = luminance(&ref.rgb[3 * i]), d = luminance(&a.rgb[3 * i]) - r;
    diff += d;
    sum += r;
    if (r > 0) {
      rel += std::fabs(d) / r;
      ++n;
    }
  }
  return {n ? rel / n : 0, sum > 0 ? diff / sum : 0};
}

Image average(const Image& a, const Image& b) {
  Image out(a.width, a.height);
  for (size_t i = 0; i < a.rgb.size(); ++i) out.rgb[i] = 0.5f * (a.rgb[i] + b.rgb[i]);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int size = 64, ref_spp = 4096, spp = 256;
  bool quick = false, direct_only = false, gi_only = false;
  std::string csv = "speed_error.csv", reference_in, reference_b, reference_out, compare;
  size_t max_elements = 1000000;
  std::string methods = "mc,exact,exact-hier,radiosity,radiosity-uniform,radiosity-hier";
  std::vector<std::string> scenes;
  CLI::App app("Speed against error of exact, radiosity (discontinuity and uniform meshes; the all-pairs\n"
                "and the hierarchical solve: exact-hier, radiosity-hier) and Monte Carlo, for direct light\n"
                "and full global illumination; per row the relative RMS, the mean relative pixel error and\n"
                "the bias against the reference.",
                "bench_gi");
  app.add_option("SCENE", scenes,
                 "scenes (default scenes/cornell.gltf, scenes/boxes_on_floor.glb,\nscenes/single_occluder.gltf); geodesic:S is a geodesic sphere of 20·4^S faces on a\nfloor (renderer/geodesic_sphere.hpp)")
      ->type_name("");
  app.add_option("--size", size, "image width and height (default 64)")->type_name("N")->check(CLI::Range(8, 16384));
  app.add_option("--ref-spp", ref_spp, "paths per pixel of the global-illumination reference (default 4096)")
      ->type_name("N")
      ->check(CLI::Range(16, 1 << 24));
  app.add_option("--csv", csv, "write the rows here (default speed_error.csv)")->type_name("FILE");
  app.add_option("--spp", spp,
                 "camera samples per pixel of exact and radiosity (default 256: enough that\n"
                 "the sampling of shadow edges inside pixels stays below the methods' own\n"
                 "error; the reference and mc use their own counts)")
      ->type_name("N")
      ->check(CLI::PositiveNumber);
  app.add_flag("--direct-only", direct_only, "only the direct-light comparison (cheap at large sizes)");
  app.add_flag("--quick", quick, "fewer and cheaper settings (a smoke run)");
  app.add_flag("--gi-only", gi_only, "skip the direct-light rows");
  app.add_option("--reference", reference_in,
                 "the global-illumination reference of the first scene from F (an EXR written by\n"
                 "an earlier run with --save-reference); its noise is then unknown (printed as 0)")
      ->type_name("F");
  app.add_option("--save-reference", reference_out, "write the first scene's reference to F")->type_name("F");
  app.add_option("--compare", compare, "only print IMG's errors against --reference (first scene's mask) and exit")
      ->type_name("IMG");
  app.add_option("--reference-b", reference_b,
                 "with --compare: a second reference, independent of --reference (another seed, the\n"
                 "same paths per pixel); the two are averaged and their difference removes the\n"
                 "reference's noise from the errors (noise-corrected relative RMS, bias and mean\n"
                 "relative error, each with its standard error; radiosity/README.md)")
      ->type_name("F");
  int exact_lights = -1;
  std::vector<size_t> element_list;
  app.add_option("--elements", element_list,
                 "element budgets of the exact and exact-hier rows (comma-separated; default\n"
                 "500,1000,2000,4000,8000 and 1000,4000,16000,64000)")
      ->delimiter(',')
      ->type_name("LIST");
  app.add_option("--exact-lights", exact_lights,
                 "exact and radiosity: lights through their σ-aspect graphs, the rest sampled\n"
                 "(penumbra render's option; default all up to 64; 0: every light sampled)")
      ->type_name("N");
  app.add_option("--max-elements", max_elements, "skip exact/radiosity settings above N elements")->type_name("N");
  app.add_option("--methods", methods,
                 "only these global-illumination rows (comma-separated: mc, exact, exact-hier,\n"
                 "radiosity, radiosity-uniform, radiosity-hier)")
      ->type_name("LIST");
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  if (size < 8 || ref_spp < 16) { std::fprintf(stderr, "bench_gi: --size ≥ 8 and --ref-spp ≥ 16\n"); return 2; }
  methods = "," + methods + ",";
  auto wanted = [&](const std::string& m) { return methods.find("," + m + ",") != std::string::npos; };
  if (scenes.empty())
    scenes = {"scenes/cornell.gltf", "scenes/boxes_on_floor.glb", "scenes/single_occluder.gltf"};
  if (!reference_b.empty() && compare.empty()) {
    std::fprintf(stderr, "bench_gi: --reference-b is for --compare\n");
    return 2;
  }
  if (!compare.empty()) {
    if (reference_in.empty()) { std::fprintf(stderr, "bench_gi: --compare needs --reference\n"); return 2; }
    Scene scene;
    Image img, ref_a, ref_b;
    try {
      scene = load_gltf(scenes.front());
      img = read_image(compare);
      ref_a = read_image(reference_in);
      ref_b = reference_b.empty() ? ref_a : read_image(reference_b);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_gi: %s\n", e.what());
      return 1;
    }
    if (img.width != ref_a.width || img.height != ref_a.height) {
      std::fprintf(stderr, "bench_gi: %s and %s differ in size\n", compare.c_str(), reference_in.c_str());
      return 1;
    }
    if (ref_b.width != ref_a.width || ref_b.height != ref_a.height) {
      std::fprintf(stderr, "bench_gi: %s and %s differ in size\n", reference_b.c_str(), reference_in.c_str());
      return 1;
    }
    const Image ref = reference_b.empty() ? ref_a : average(ref_a, ref_b);
    const std::vector<char> mask = interior_mask(scene, ref.width, ref.height);
    if (!reference_b.empty()) {
      const NoiseCorrectedError c = noise_corrected_error(img, ref_a, ref_b, mask);
      std::printf("%s against the mean of %s and %s, %ld pixels (relative to the render, per pixel):\n",
                  compare.c_str(), reference_in.c_str(), reference_b.c_str(), c.pixels);
      std::printf("  reference noise %.3f%%; raw: relative RMS %.3f%%, mean relative error %.3f%%\n",
                  100 * c.reference_noise, 100 * c.raw_relative_rms, 100 * c.raw_mean_relative);
      std::printf("  noise-corrected: relative MSE %.3e ± %.1e, relative RMS %.3f%% ± %.3f%%, bias %+.3f%% ± %.3f%%\n",
                  c.relative_mse, c.relative_mse_se, 100 * c.relative_rms, 100 * c.relative_rms_se, 100 * c.bias,
                  100 * c.bias_se);
      std::printf("  total bias Σ(a − r)/Σr %+.3f%% ± %.3f%%\n", 100 * c.total_bias, 100 * c.total_bias_se);
      std::printf("  mean relative error ≤ %.3f%% ± %.3f%% (≤ RMS); %.3f%% ± %.3f%% if the errors are Gaussian\n",
                  100 * c.relative_rms, 100 * c.relative_rms_se, 100 * c.mean_relative_gaussian,
                  100 * c.mean_relative_gaussian_se);
      // Where the error is: the pixels whose corrected squared error e is largest (noisy one
      // by one, but a cluster of them names a place).
      std::vector<std::pair<double, size_t>> worst;
      for (size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        const double la = pixel_luminance(&img.rgb[3 * i]);
        if (!(la > 0)) continue;
        const double l1 = pixel_luminance(&ref_a.rgb[3 * i]), l2 = pixel_luminance(&ref_b.rgb[3 * i]);
        const double d = la - 0.5 * (l1 + l2);
        worst.push_back({(d * d - 0.25 * (l1 - l2) * (l1 - l2)) / (la * la), i});
      }
      std::sort(worst.rbegin(), worst.rend());
      std::printf("  largest corrected errors (x,y) (a − r)/a:");
      for (size_t k = 0; k < std::min<size_t>(8, worst.size()); ++k)
        std::printf(" (%zu,%zu) %+.1f%%", worst[k].second % ref.width, worst[k].second / ref.width,
                    100 * (pixel_luminance(&img.rgb[3 * worst[k].second]) -
                           pixel_luminance(&ref.rgb[3 * worst[k].second])) /
                        pixel_luminance(&img.rgb[3 * worst[k].second]));
      std::printf("\n");
    }
    const auto [mre, bias] = mean_relative_error_and_bias(img, ref, mask);
    std::printf("%s: relative RMS %.3e, mean relative error %.3f%%, bias %+.3f%%\n", compare.c_str(),
                relative_rms(img, ref, mask), 100 * mre, 100 * bias);
    // The bias by bands of rows (top first), over the same pixels: where in the image it is.
    const int bands = std::min(8, ref.height);
    for (int k = 0; k < bands; ++k) {
      std::vector<char> band(mask.size(), 0);
      const int y0 = k * ref.height / bands, y1 = (k + 1) * ref.height / bands;
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < ref.width; ++x) band[size_t(y) * ref.width + x] = mask[size_t(y) * ref.width + x];
      const auto [band_mre, band_bias] = mean_relative_error_and_bias(img, ref, band);
      std::printf("  rows %4d-%4d: mean relative error %.3f%%, bias %+.3f%%", y0, y1 - 1, 100 * band_mre,
                  100 * band_bias);
      if (!reference_b.empty()) {
        const NoiseCorrectedError c = noise_corrected_error(img, ref_a, ref_b, band);
        std::printf("; corrected relative RMS %.3f%% ± %.3f%%, per-pixel bias %+.3f%% ± %.3f%%", 100 * c.relative_rms,
                    100 * c.relative_rms_se, 100 * c.bias, 100 * c.bias_se);
      }
      std::printf("\n");
    }
    return 0;
  }
  std::ofstream out(csv);
  if (!out) { std::fprintf(stderr, "bench_gi: cannot write %s\n", csv.c_str()); return 1; }
  out << "scene,light,method,setting,seconds,relative_rms_error,elements,spp,reference_noise,mean_relative_error,"
         "bias\n";
  std::printf("%-16s %-6s %-18s %-26s %9s %10s %9s %9s %9s\n", "scene", "light", "method", "setting", "seconds",
              "rel. RMS", "mean rel.", "bias", "elements");

  for (const std::string& path : scenes) {
    Scene scene;
    try {
      // "geodesic:S": the smooth-model scene (renderer/geodesic_sphere.hpp), 20·4^S faces.
      if (path.rfind("geodesic:", 0) == 0) {
        scene = geodesic_sphere(std::stoi(path.substr(9)));
        scene.camera = default_camera(scene.mesh.bounds);  // as the glTF loader gives a scene without one
      } else {
        scene = load_gltf(path);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_gi: %s\n", e.what());
      return 1;
    }
    const std::string name = path.substr(path.find_last_of('/') + 1);
    const std::vector<char> mask = interior_mask(scene, size, size);
    RenderParams base;
    base.width = base.height = size;
    base.progress = false;
    base.exact_lights = exact_lights;
    auto run = [&](RenderParams p, RenderStats* st = nullptr) {
      const auto t0 = std::chrono::steady_clock::now();
      Image img = render(scene, p, st);
      return std::pair<Image, double>(std::move(img),
                                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    };
    const Image* current_ref = nullptr;  // the rows' mean relative error and bias are against it
    const Image* last = nullptr;
    auto row = [&](const char* light, const char* method, const std::string& setting, double secs, double err,
                   size_t elements, int spp, double noise) {
      std::pair<double, double> mb{0, 0};
      if (current_ref && last) mb = mean_relative_error_and_bias(*last, *current_ref, mask);
      std::printf("%-16s %-6s %-18s %-26s %9.3f %10.2e %8.3f%% %+8.3f%% %9zu\n", name.c_str(), light, method,
                  setting.c_str(), secs, err, 100 * mb.first, 100 * mb.second, elements);
      std::fflush(stdout);
      out << name << "," << light << "," << method << "," << setting << "," << secs << "," << err << "," << elements
          << "," << spp << "," << noise << "," << mb.first << "," << mb.second << "\n";
      last = nullptr;
    };

    // Direct light: the brute force is exact; every method sees the same 16 camera samples.
    const int direct_spp = 16;
    RenderParams p = base;
    if (!gi_only) {
    p.spp = direct_spp;
    p.gi.solve.bounces = 0;
    p.method = RenderMethod::bruteforce;
    const auto [direct_ref, t_bf] = run(p);
    row("direct", "bruteforce", "reference", t_bf, 0, 0, direct_spp, 0);
    p.method = RenderMethod::aspect;
    {
      const auto [img, t] = run(p);
      row("direct", "exact", "aspect graph", t, relative_rms(img, direct_ref, mask), 0, direct_spp, 0);
    }
    p.method = RenderMethod::mc;
    for (int ls : quick ? std::vector<int>{1, 16} : std::vector<int>{1, 4, 16, 64, 256, 1024}) {
      p.light_samples = ls;
      const auto [img, t] = run(p);
      row("direct", "mc", std::to_string(ls) + " light samples", t, relative_rms(img, direct_ref, mask), 0,
          direct_spp, 0);
    }
    }

    if (direct_only) continue;
    // Global illumination: the reference from two independent halves (their difference
    // estimates its noise: the RMS of the mean of two is half that of their difference).
    p = base;
    p.method = RenderMethod::mc;
    p.spp = quick ? 256 : ref_spp / 2;
    Image gi_ref;
    double ref_noise = 0;
    if (!reference_in.empty() && &path == &scenes.front()) {
      gi_ref = read_image(reference_in);
      if (gi_ref.width != size || gi_ref.height != size) {
        std::fprintf(stderr, "bench_gi: %s is not %dx%d\n", reference_in.c_str(), size, size);
        return 1;
      }
      row("gi", "mc", "reference from " + reference_in, 0, 0, 0, 0, 0);
    } else {
      p.seed = 1001;
      const auto [half_a, ta] = run(p);
      p.seed = 2002;
      const auto [half_b, tb] = run(p);
      gi_ref = average(half_a, half_b);
      ref_noise = 0.5 * relative_rms(half_a, half_b, mask);
      row("gi", "mc", "reference " + std::to_string(2 * p.spp) + " spp", ta + tb, 0, 0, 2 * p.spp, ref_noise);
      if (!reference_out.empty() && &path == &scenes.front()) write_image(gi_ref, reference_out);
    }
    current_ref = &gi_ref;
    for (int s : quick ? std::vector<int>{16, 64} : std::vector<int>{4, 16, 64, 256, 1024}) {
      if (!wanted("mc")) break;
      RenderParams q = base;
      q.method = RenderMethod::mc;
      q.spp = s;
      const auto [img, t] = run(q);
      last = &img;
      row("gi", "mc", std::to_string(s) + " spp", t, relative_rms(img, gi_ref, mask), 0, s, ref_noise);
    }
    for (RadiositySolver solver : {RadiositySolver::all_pairs, RadiositySolver::hierarchical})
      for (size_t elements : quick ? std::vector<size_t>{1000}
                             : !element_list.empty() ? element_list
                             : solver == RadiositySolver::all_pairs ? std::vector<size_t>{500, 1000, 2000, 4000, 8000}
                                                                    : std::vector<size_t>{1000, 4000, 16000, 64000}) {
        if (elements > max_elements || !wanted(solver == RadiositySolver::hierarchical ? "exact-hier" : "exact")) continue;
        RenderParams q = base;
        q.method = RenderMethod::exact;
        q.spp = spp;
        q.gi.mesh.max_elements = q.gi.solve_elements = elements;
        q.gi.mesh.tolerance = 1e-4;  // the budget, not the tolerance, sets the element count
        q.gi.solve.solver = solver;
        RenderStats st;
        const auto [img, t] = run(q, &st);
        last = &img;
        row("gi", solver == RadiositySolver::hierarchical ? "exact-hier" : "exact",
            std::to_string(elements) + " elements", t, relative_rms(img, gi_ref, mask), st.elements, spp, ref_noise);
      }
    for (int variant : {0, 1, 2})  // all-pairs, uniform all-pairs, hierarchical
      for (size_t elements : quick ? std::vector<size_t>{2000} : std::vector<size_t>{1000, 4000, 16000, 32000}) {
        if (elements > max_elements ||
            !wanted(variant == 1 ? "radiosity-uniform" : variant == 2 ? "radiosity-hier" : "radiosity"))
          continue;
        RenderParams q = base;
        q.method = RenderMethod::radiosity;
        q.spp = spp;
        q.gi.uniform_mesh = variant == 1;
        q.gi.mesh.max_elements = elements;
        q.gi.solve.solver = variant == 2 ? RadiositySolver::hierarchical : RadiositySolver::all_pairs;
        // The hierarchical solve is linear in the elements: it solves on the shading mesh.
        q.gi.solve_elements = variant == 2 ? elements : std::min<size_t>(elements, 4000);
        q.gi.mesh.tolerance = 1e-4;
        RenderStats st;
        const auto [img, t] = run(q, &st);
        last = &img;
        row("gi", variant == 1 ? "radiosity-uniform" : variant == 2 ? "radiosity-hier" : "radiosity",
            std::to_string(elements) + " elements", t, relative_rms(img, gi_ref, mask), st.elements, spp, ref_noise);
      }
  }
  std::printf("wrote %s\n", csv.c_str());
  return 0;
}
