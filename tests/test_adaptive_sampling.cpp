// Adaptive pixel sampling (renderer/adaptive_sampling.hpp, pixel_classifier.hpp): the
// smooth-pixel quadrature against closed-form integrals, the classifier against a dense
// oracle (no pixel called smooth sees two faces or two regions of any light's σ-aspect
// graph), and adaptive renders against uniform high-spp renders of committed scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <vector>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/renderer/adaptive_sampling.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/pixel_classifier.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/render.hpp"

using namespace penumbra;

namespace {

const std::string kScenes = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/";

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

std::vector<AspectGraph> curve_graphs(const Scene& scene) {
  AspectGraphOptions go;
  go.brute_force_structures = false;  // curves and arrangements only
  std::vector<AspectGraph> graphs;
  graphs.reserve(scene.lights.size());
  for (const AreaLight& light : scene.lights) graphs.emplace_back(scene.mesh, light.polygon, go);
  return graphs;
}

// The oracle: what n × n ray samples inside pixel (x, y) see — one face from one side and,
// on that face, one region of every light's graph — or not.
bool dense_samples_agree(const Scene& scene, const RayTracer& tracer, const PinholeCamera& camera,
                         const std::vector<AspectGraph>& graphs, int x, int y, int n) {
  int face0 = -2;
  bool front0 = true;
  std::vector<int> regions0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec3 dir = camera.direction(x + (i + 0.5) / n, y + (j + 0.5) / n);
      const RayHit hit = tracer.intersect(camera.position(), dir);
      const int face = hit.hit ? hit.face : -1;
      const bool front = face < 0 || dot(dir, scene.mesh.faces[face].normal) <= 0;
      std::vector<int> regions;
      if (face >= 0 && front) {
        const Face& f = scene.mesh.faces[face];
        const Vec3 p = hit.point - (dot(f.normal, hit.point) - f.offset) * f.normal;
        for (const AspectGraph& g : graphs) regions.push_back(g.locate(face, p));
      }
      if (face0 == -2) {
        face0 = face;
        front0 = front;
        regions0 = regions;
      } else if (face != face0 || front != front0 || regions != regions0) {
        return false;
      }
    }
  return true;
}

}  // namespace

TEST(GaussLegendre, IntegratesPolynomialsUpToDegree2kMinus1) {
  for (int k = 1; k <= 8; ++k) {
    std::vector<double> u, w;
    gauss_legendre_01(k, u, w);
    for (int j = 0; j <= 2 * k; ++j) {
      double q = 0;
      for (int i = 0; i < k; ++i) q += w[i] * std::pow(u[i], j);
      const double exact = 1.0 / (j + 1);
      if (j <= 2 * k - 1)
        EXPECT_NEAR(q, exact, 1e-14) << "k " << k << " degree " << j;
      else
        EXPECT_GT(std::abs(q - exact), 1e-12) << "k " << k << ": degree 2k is not exact";
    }
  }
  // The pixel rule: weights sum to 1, ∫∫ x³y³ = 1/16 exactly at k = 2.
  double sum = 0, cubic = 0;
  for (const PixelSample& s : gauss_legendre_pixel(2)) {
    sum += s.weight;
    cubic += s.weight * std::pow(s.x, 3) * std::pow(s.y, 3);
  }
  EXPECT_NEAR(sum, 1, 1e-15);
  EXPECT_NEAR(cubic, 1.0 / 16, 1e-15);
}

// No pixel called smooth has two faces, both sides of one, or two regions of any light's
// graph among 8 × 8 samples, on committed scenes (degenerate ones included); and the
// oracle bites: without the curve test, smooth pixels straddle regions.
TEST(PixelClassifier, NoSmoothPixelSeesTwoFacesOrTwoRegions) {
  const int w = 96, h = 72, n = 8;
  for (const char* name : {"single_occluder.gltf", "floor_box_bar.gltf", "cornell.gltf", "boxes_on_floor.glb",
                           "two_lights.gltf", "hard/t_junctions.gltf", "hard/sliver.gltf",
                           "hard/receiver_coplanar_with_light.gltf", "hard/parallel_edges.gltf"}) {
    const Scene scene = load_gltf(kScenes + name);
    const RayTracer tracer(scene.mesh);
    const PinholeCamera camera(scene.camera, w, h);
    const std::vector<AspectGraph> graphs = curve_graphs(scene);
    std::vector<const AspectGraph*> ptrs;
    for (const AspectGraph& g : graphs) ptrs.push_back(&g);
    const PixelClassification c = classify_pixels(scene, tracer, camera, w, h, ptrs, gauss_legendre_pixel(2));
    long long smooth = 0, wrong = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (c.at(x, y) != PixelClass::smooth) continue;
        ++smooth;
        if (!dense_samples_agree(scene, tracer, camera, graphs, x, y, n)) ++wrong;
      }
    EXPECT_EQ(wrong, 0) << name << ": smooth pixels with two faces or regions (of " << smooth << " smooth)";
    EXPECT_GT(smooth, w * h / 10) << name << ": the classifier should find smooth pixels";
    if (std::string(name) == "single_occluder.gltf") {
      PixelClassifierParams no_curves;
      no_curves.curve_orders = 0;
      const PixelClassification nc =
          classify_pixels(scene, tracer, camera, w, h, ptrs, gauss_legendre_pixel(2), no_curves);
      long long straddling = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (nc.at(x, y) == PixelClass::smooth && !dense_samples_agree(scene, tracer, camera, graphs, x, y, n))
            ++straddling;
      EXPECT_GT(straddling, 20) << "without curves, penumbra pixels must be called smooth";
    }
  }
}

// A pixel crossed by a shadow boundary (an umbra/penumbra curve of the plate on the floor)
// gets the maximum, stratified; a pixel inside one region gets the smooth rule's samples.
TEST(AdaptiveSampling, ShadowBoundaryPixelGetsMoreSamplesThanRegionInterior) {
  const Scene scene = load_gltf(kScenes + "single_occluder.gltf");
  RenderParams p;
  p.width = 128;
  p.height = 96;
  p.spp = 64;
  p.min_spp = 4;
  p.method = RenderMethod::aspect;
  p.progress = false;
  RenderStats st;
  render(scene, p, &st);
  ASSERT_EQ(st.pixel_class.size(), size_t(p.width) * p.height);
  const RayTracer tracer(scene.mesh);
  const PinholeCamera camera(scene.camera, p.width, p.height);
  const std::vector<AspectGraph> graphs = curve_graphs(scene);
  int floor = -1;  // the face the camera sees at the image centre's bottom: the floor
  for (size_t f = 0; f < scene.mesh.faces.size(); ++f)
    if (scene.mesh.faces[f].normal.y > 0.99 && scene.mesh.faces[f].offset < 1e-9) floor = int(f);
  ASSERT_GE(floor, 0);
  int boundary_pixels = 0, interior_pixels = 0;
  for (const Curve& c : graphs[0].curves()) {
    if (c.face != floor || c.kind != SurfaceKind::ev_light_vertex) continue;
    const Vec3 m = 0.5 * (c.a + c.b);
    double px, py;
    camera.project(m, px, py);
    if (px < 0 || py < 0 || px >= p.width || py >= p.height) continue;
    const RayHit hit = tracer.intersect(camera.position(), normalize(m - camera.position()));
    if (!hit.hit || hit.face != floor) continue;  // hidden by the plate
    const size_t i = size_t(int(py)) * p.width + int(px);
    // Stratified (a quarter of the maximum for a curve) or split in closed form (18–24 points).
    EXPECT_TRUE(st.pixel_class[i] == PixelClass::curve || st.pixel_class[i] == PixelClass::split)
        << "pixel " << int(px) << "," << int(py);
    EXPECT_GE(st.pixel_samples[i], 16);
    ++boundary_pixels;
  }
  EXPECT_GE(boundary_pixels, 4);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const size_t i = size_t(y) * p.width + x;
      if (!dense_samples_agree(scene, tracer, camera, graphs, x, y, 8)) continue;
      // Deep inside: the 3 × 3 neighbourhood agrees too, so no curve passes between samples.
      bool deep = x > 0 && y > 0 && x + 1 < p.width && y + 1 < p.height;
      for (int dy = -1; dy <= 1 && deep; ++dy)
        for (int dx = -1; dx <= 1 && deep; ++dx)
          deep = dense_samples_agree(scene, tracer, camera, graphs, x + dx, y + dy, 4);
      if (!deep) continue;
      const RayHit hit = tracer.intersect(camera.position(), camera.direction(x + 0.5, y + 0.5));
      if (!hit.hit || hit.face != floor) continue;
      ++interior_pixels;
      EXPECT_EQ(st.pixel_class[i], PixelClass::smooth) << "pixel " << x << "," << y;
      EXPECT_LE(st.pixel_samples[i], 4 + 16);
    }
  EXPECT_GT(interior_pixels, 1000);
}

// The adaptive image (at most 256 spp, 4 in smooth pixels) equals a uniform 4096-spp
// image within the stated relMSE, on a direct
// light scene and on the Cornell box with global illumination (small images: the uniform
// reference's own error at the edges falls as spp^-3/2 and must stay below what is
// measured). Its smooth pixels add below 1e-8 to the relMSE (direct light, floor_box_bar:
// 1.2e-11 measured) or 5e-8 (the Cornell box's global illumination: 3.0e-8 measured; its
// indirect light is quadratic-plus-bubble per element, with kinks at element edges that
// are finer than these 32x32 pixels and that the Gauss rule does not see); it is more accurate than the
// uniform image at its maximum spp, at under a fifth of the samples; the image's error
// estimate is within a factor 10 of the measured error.
TEST(AdaptiveSampling, MatchesUniformHighSpp) {
  for (const auto& [name, method, width, height, ref_spp, max_relmse, max_smooth_relmse] :
       {std::tuple{"floor_box_bar.gltf", RenderMethod::aspect, 64, 48, 4096, 2e-6, 1e-8},
        std::tuple{"cornell.gltf", RenderMethod::exact, 32, 32, 4096, 5e-6, 5e-8}}) {
    const Scene scene = load_gltf(kScenes + name);
    RenderParams p;
    p.width = width;
    p.height = height;
    p.method = method;
    p.progress = false;
    p.spp = p.min_spp = ref_spp;
    RenderStats sr;
    const Image ref = render(scene, p, &sr);
    p.spp = p.min_spp = 256;
    p.seed = 9;
    RenderStats su;
    const Image uniform = render(scene, p, &su);
    p.min_spp = 4;
    RenderStats st;
    const Image img = render(scene, p, &st);
    const double err = relative_mse(img, ref), err_uniform = relative_mse(uniform, ref);
    double se[4] = {0, 0, 0, 0}, s2 = 0;
    for (size_t i = 0; i < st.pixel_class.size(); ++i) {
      const double lr = luminance(&ref.rgb[3 * i]), d = luminance(&img.rgb[3 * i]) - lr;
      se[int(st.pixel_class[i])] += d * d;
      s2 += lr * lr;
    }
    std::printf("%s: relMSE %.2e (uniform 256: %.2e; estimate %.2e; reference's estimate %.2e), by class: smooth "
                "%.2e edge %.2e curve %.2e split %.2e; %.2f samples per pixel\n",
                name, err, err_uniform, st.sampling.estimated_relmse(), sr.sampling.estimated_relmse(), se[0] / s2,
                se[1] / s2, se[2] / s2, se[3] / s2, double(st.camera_rays) / (width * height));
    EXPECT_LT(err, max_relmse) << name;
    EXPECT_LT(se[0] / s2, max_smooth_relmse) << name << ": smooth pixels";
    EXPECT_LT(err, err_uniform) << name;
    EXPECT_LT(st.camera_rays, su.camera_rays / 5) << name << ": adaptive saves samples";
    // Where the reference resolves the adaptive image's error (floor_box_bar: the uniform
    // 256-spp error over (4096/256)^3/2 = 64 is 6e-8, below the 1.9e-7 measured; on the
    // Cornell box the light's bright edges keep the reference's own error at about the
    // 1.4e-6 measured — 1e-5 against 1024 spp, 3e-7 against 16384 in a direct-light run),
    // the error estimate is within a factor 10 of it.
    const double est = st.sampling.estimated_relmse();
    if (std::string(name) == "floor_box_bar.gltf") {
      EXPECT_GT(est, err / 10) << name;
      EXPECT_LT(est, err * 10) << name;
    }
  }
}

// Rendered at 1 and at 4 minimum samples, the image differs only where the classification
// says smooth, there by less than the stated tolerance; elsewhere it is identical (the same
// stratified samples).
TEST(AdaptiveSampling, MinSpp1And4DifferOnlyOnSmoothPixels) {
  const Scene scene = load_gltf(kScenes + "floor_box_bar.gltf");
  RenderParams p;
  p.width = 128;
  p.height = 96;
  p.spp = 64;
  p.method = RenderMethod::aspect;
  p.progress = false;
  p.min_spp = 1;
  RenderStats st1, st4;
  const Image a = render(scene, p, &st1);
  p.min_spp = 4;
  const Image b = render(scene, p, &st4);
  // The 1-point rule's error against the 4-point one: relative luminance per smooth pixel
  // (measured 5.3e-3 at most: pixels beside the box's contact shadow, where the irradiance
  // varies fastest) and over all smooth pixels together (relMSE).
  const double tolerance = 1e-2, tolerance_relmse = 1e-6;
  double se = 0, s2 = 0;
  double max_smooth = 0;
  long long smooth = 0, differ_elsewhere = 0, classes_differ = 0;
  for (size_t i = 0; i < st1.pixel_class.size(); ++i) {
    const double la = luminance(&a.rgb[3 * i]), lb = luminance(&b.rgb[3 * i]);
    const bool s1 = st1.pixel_class[i] == PixelClass::smooth, s4 = st4.pixel_class[i] == PixelClass::smooth;
    if (s1 != s4) ++classes_differ;
    if (s1 && s4) {
      ++smooth;
      const double rd = std::abs(la - lb) / std::max(lb, 1e-6);
      se += (la - lb) * (la - lb);
      s2 += lb * lb;
      max_smooth = std::max(max_smooth, rd);
    } else if (!s1 && !s4) {
      for (int ch = 0; ch < 3; ++ch)
        if (a.rgb[3 * i + ch] != b.rgb[3 * i + ch]) { ++differ_elsewhere; break; }
    }
  }
  EXPECT_EQ(differ_elsewhere, 0);
  EXPECT_LT(max_smooth, tolerance);
  EXPECT_LT(se / s2, tolerance_relmse);
  EXPECT_GT(smooth, (long long)st1.pixel_class.size() / 4);
  // One sample's ray (min-spp 1) sees less than four: a few pixels may change class.
  EXPECT_LT(classes_differ, (long long)st1.pixel_class.size() / 100);
  std::printf("smooth pixels %lld, max relative difference %.2e, relMSE of the difference %.2e, classes differ at %lld\n",
              smooth, max_smooth, se / s2, classes_differ);
}

// `penumbra render --min-spp` takes a square (the k × k rule) and reports the classes.
TEST(AdaptiveSamplingCli, MinSppIsASquareAndTheStatsArePrinted) {
  const std::string bin = std::string(PENUMBRA_BINARY_DIR) + "/bin/penumbra render " + kScenes +
                          "single_occluder.gltf -o " + ::testing::TempDir() + "adaptive_cli.exr --width 32 ";
  auto run = [](const std::string& cmd, std::string& err) {
    const std::string log = ::testing::TempDir() + "adaptive_cli.log";
    const int rc = std::system((cmd + " > /dev/null 2> " + log).c_str());
    std::ifstream in(log);
    err.assign(std::istreambuf_iterator<char>(in), {});
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  std::string err;
  EXPECT_EQ(run(bin + "--min-spp 3", err), 2);
  EXPECT_NE(err.find("--min-spp"), std::string::npos) << err;
  EXPECT_NE(err.find("must be a square"), std::string::npos) << err;
  EXPECT_EQ(run(bin + "--method aspect --spp 16 --min-spp 4", err), 0) << err;
  EXPECT_NE(err.find("pixels smooth"), std::string::npos) << err;
  EXPECT_NE(err.find("estimated relMSE"), std::string::npos) << err;
}

// bruteforce classifies from curve-only graphs, aspect from its own: the same pixels, the
// same sample positions, so the two exact methods' adaptive images agree to the graph's
// precision (1e-6 relative on every pixel, as the uniform renders do).
TEST(AdaptiveSampling, BruteForceAndAspectClassifyAlike) {
  const Scene scene = load_gltf(kScenes + "single_occluder.gltf");
  RenderParams p;
  p.width = 48;
  p.height = 36;
  p.spp = 16;
  p.min_spp = 4;
  p.progress = false;
  p.method = RenderMethod::bruteforce;
  RenderStats sb, sa;
  const Image b = render(scene, p, &sb);
  p.method = RenderMethod::aspect;
  const Image a = render(scene, p, &sa);
  ASSERT_EQ(sb.pixel_class, sa.pixel_class);
  EXPECT_EQ(sb.camera_rays, sa.camera_rays);
  long long smooth = 0;
  for (PixelClass c : sa.pixel_class) smooth += c == PixelClass::smooth;
  EXPECT_GT(smooth, (long long)sa.pixel_class.size() / 2);
  for (size_t i = 0; i < a.rgb.size(); ++i)
    EXPECT_NEAR(a.rgb[i], b.rgb[i], 1e-6 * std::max(1.0f, std::abs(b.rgb[i]))) << "value " << i;
}
