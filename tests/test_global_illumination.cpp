// Global illumination end to end (renderer/global_illumination.hpp): the radiosity
// solution on the discontinuity mesh against the project's own path tracer, the meshes
// against each other, bounce counts against the direct-only renders, and `penumbra bake`.
#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/lit_gltf.hpp"
#include "penumbra/renderer/lit_ply.hpp"
#include "penumbra/renderer/path_tracer.hpp"
#include "penumbra/renderer/render.hpp"
#include "surface_points.hpp"

using namespace penumbra;
using penumbra::testing::random_points;
namespace fs = std::filesystem;

namespace {

const std::string kScenes = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/";

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

struct LitScene {
  Scene scene;
  RayTracer tracer;
  AspectIrradiance direct;
  explicit LitScene(const std::string& path)
      : scene(load_gltf(path)), tracer(scene.mesh), direct(scene.mesh, scene.lights) {}
};

GlobalIlluminationParams quiet_params(size_t elements) {
  GlobalIlluminationParams p;
  p.mesh.max_elements = elements;
  p.solve_elements = elements;
  p.progress = false;
  return p;
}

fs::path test_dir() {
  const fs::path d = fs::temp_directory_path() / ("penumbra-gi-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args) {
  const std::string cmd = std::string(PENUMBRA_BINARY_DIR) + "/bin/penumbra " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

// The total irradiance E_d + E_i of `--method exact` (E_d exact from the σ-aspect graph, E_i
// interpolated from the radiosity solution on 4,000 elements) against the path tracer's
// unbiased estimate (4,096 paths: NEE + cosine bounces + Russian roulette) at 150 random
// points of the Cornell box away from face edges. The radiosity side's own errors (element
// means near concave corners, visibility sampling, linear interpolation) are what is
// measured: the summed indirect light must agree within 3%, 95% of the points within
// 5σ + 3% of E, every point within 5σ + 1% (measured: the largest difference is 5σ − 1.42%
// of E; the margin 2.4% of E) — except inside the light's footprint on the
// ceiling (the light hangs 0.1 mm under it: the ceiling there sees only the light's black
// back, and an element spanning the footprint interpolates light from its rim; the camera
// never sees it, the light is in front).
TEST(GlobalIllumination, CornellIrradianceMatchesPathTracer) {
  LitScene s(kScenes + "cornell.gltf");
  const GlobalIllumination gi(s.scene, s.tracer, s.direct, quiet_params(4000));
  const PathTracer pt(s.scene, s.tracer);
  const LightPolygon& light = s.scene.lights[0].polygon;
  Pcg32 rng(7);
  double sum_exact_indirect = 0, sum_pt_indirect = 0, sum_abs = 0, sum_e = 0, worst_excess = -INFINITY;
  int points = 0, within = 0, footprint = 0;
  for (const auto& q : random_points(s.scene, 150, 11, true, 0.02)) {
    const Face& face = s.scene.mesh.faces[q.face];
    if (dot(q.n, face.normal) < 0) continue;  // back sides: the mesh covers front sides only
    if (face.normal.y < -0.999 && light.contains(light.to_2d(q.p))) { ++footprint; continue; }
    const Rgb ed = s.direct.irradiance(q.p, q.n, q.face);
    const double exact = luminance(ed + gi.indirect(q.face, q.p));
    const RgbEstimate est = pt.irradiance(q.p, q.n, q.face, PathParams{}, 4096, rng);
    const double mc = luminance(est.value), sigma = luminance(est.sigma);
    const double diff = std::fabs(exact - mc);
    within += diff <= 5 * sigma + 0.03 * mc;
    worst_excess = std::max(worst_excess, (diff - 5 * sigma) / mc);
    EXPECT_LE(diff, 5 * sigma + 0.01 * mc) << "at (" << q.p.x << ", " << q.p.y << ", " << q.p.z << ") face "
                                           << q.face << ": exact " << exact << ", path tracer " << mc << " ± " << sigma;
    sum_exact_indirect += exact - luminance(ed);
    sum_pt_indirect += mc - luminance(ed);
    sum_abs += diff;
    sum_e += mc;
    ++points;
  }
  const double indirect_bias = (sum_exact_indirect - sum_pt_indirect) / sum_pt_indirect;
  std::printf("Cornell, %d points (%d in the light's footprint skipped): mean |E_exact - E_pt| / E = %.2f%%, "
              "within 5 sigma + 3%%: %d, largest (|E_exact - E_pt| - 5 sigma) / E = %+.2f%%, indirect light "
              "radiosity / path tracer - 1 = %+.2f%%\n",
              points, footprint, 100 * sum_abs / sum_e, within, 100 * worst_excess, 100 * indirect_bias);
  EXPECT_GT(points, 100);
  EXPECT_GE(within, int(0.95 * points));
  // Measured −0.84% (146 of 146 points within 5σ + 3%, mean |difference| 1.03% of E) on the
  // solve's mesh (D0 curves, even sizes); −1.2% with the direct light's element means taken
  // from the nodes; −2.8% when the solve mesh followed the direct light's refinement.
  EXPECT_LT(std::fabs(indirect_bias), 0.03);
}

// With the same budget, the mesh that follows the discontinuity curves reproduces the
// shadows better than a uniform one: the interpolated B against the exact ρ·E_d at random
// points (direct light only, so interpolation is the only error), on the floor, where the
// blocks' contact and penumbra boundaries are, and over every face. Measured at 4,000
// elements each: floor 0.60% vs 5.78%, every face 0.52% vs 1.75%.
TEST(GlobalIllumination, DiscontinuityMeshResolvesShadowsBetterThanUniform) {
  LitScene s(kScenes + "cornell.gltf");
  GlobalIlluminationParams p = quiet_params(4000);
  p.solve_elements = 1000;  // two passes: the shading mesh is the one that follows the curves
  p.mesh.tolerance = 1e-4;  // the budget, not the tolerance, stops the refinement: equal counts
  p.solve.bounces = 0;
  const GlobalIllumination dm(s.scene, s.tracer, s.direct, p);
  p.uniform_mesh = true;
  const GlobalIllumination um(s.scene, s.tracer, s.direct, p);
  int floor = -1;
  for (int f = 0; f < int(s.scene.mesh.faces.size()); ++f) {
    const Face& face = s.scene.mesh.faces[f];
    if (face.normal.y > 0.999 && (floor < 0 || face.offset < s.scene.mesh.faces[floor].offset)) floor = f;
  }
  ASSERT_GE(floor, 0);
  auto error = [&](const GlobalIllumination& gi, bool floor_only) {
    double sum = 0, sum_ref = 0;
    for (const auto& q : random_points(s.scene, 4000, 5, true, 0.0)) {
      if (q.n.x != s.scene.mesh.faces[q.face].normal.x || (floor_only && q.face != floor)) continue;
      const Rgb exact = s.scene.material(q.face).reflectance * s.direct.irradiance(q.p, q.n, q.face);
      sum += std::fabs(luminance(gi.radiosity(q.face, q.p)) - luminance(exact));
      sum_ref += luminance(exact);
    }
    return sum / sum_ref;
  };
  const double floor_dm = error(dm, true), floor_um = error(um, true), all_dm = error(dm, false),
               all_um = error(um, false);
  std::printf("mean |B_mesh - B_exact| / B, discontinuity mesh (%zu elements) vs uniform (%zu): floor %.2f%% vs "
              "%.2f%%, every face %.2f%% vs %.2f%%\n",
              dm.mesh().elements.size(), um.mesh().elements.size(), 100 * floor_dm, 100 * floor_um, 100 * all_dm,
              100 * all_um);
  EXPECT_LT(floor_dm, 0.5 * floor_um);
  EXPECT_LT(all_dm, 0.5 * all_um);
  // The two meshes' element counts for one budget: measured ratio 1.147, allowed ±0.05.
  const double ratio = double(dm.mesh().elements.size()) / double(um.mesh().elements.size());
  std::printf("element count ratio discontinuity / uniform %.3f\n", ratio);
  EXPECT_NEAR(ratio, 1.147, 0.05);
}

// --bounces 0 is the direct light alone: `--method exact` then renders exactly what
// `--method aspect` does, and `--method mc --bounces 0` agrees with both in the mean.
TEST(GlobalIllumination, ZeroBouncesIsDirectLight) {
  const Scene scene = load_gltf(kScenes + "cornell.gltf");
  RenderParams p;
  p.width = p.height = 24;
  p.spp = 1;
  p.progress = false;
  p.gi.solve.bounces = 0;
  p.method = RenderMethod::exact;
  const Image exact = render(scene, p);
  p.method = RenderMethod::aspect;
  const Image aspect = render(scene, p);
  ASSERT_EQ(exact.rgb.size(), aspect.rgb.size());
  for (size_t i = 0; i < exact.rgb.size(); ++i) ASSERT_EQ(exact.rgb[i], aspect.rgb[i]) << "pixel value " << i;
  p.method = RenderMethod::exact;
  p.gi.solve.bounces = -1;
  const Image full = render(scene, p);
  double direct_sum = 0, full_sum = 0;
  for (size_t i = 0; i < full.rgb.size(); ++i) {
    direct_sum += exact.rgb[i];
    full_sum += full.rgb[i];
  }
  std::printf("Cornell 24x24: image sum direct %.3f, with interreflection %.3f (+%.1f%%)\n", direct_sum, full_sum,
              100 * (full_sum / direct_sum - 1));
  // Measured +25.3% (deterministic: fixed seeds); allowed ±3%.
  EXPECT_NEAR(full_sum / direct_sum - 1, 0.253, 0.03);
}

// `penumbra bake` writes a PLY that reads back with every vertex finite and on its face;
// bad input is an error naming the file, never a crash.
TEST(GlobalIllumination, BakeWritesAReadablePly) {
  const fs::path dir = test_dir();
  const std::string out = (dir / "single.ply").string();
  ASSERT_EQ(run("bake " + kScenes + "single_occluder.gltf -o " + out + " --elements 1500 --solve-elements 600 --quiet"),
            0);
  const LitPly ply = read_lit_ply(out);
  const Scene scene = load_gltf(kScenes + "single_occluder.gltf");
  EXPECT_GT(ply.triangles.size(), 300u);   // the tolerance (0.005) stops it first: 643 measured
  EXPECT_LE(ply.triangles.size(), 1650u);  // the budget, 1500, holds
  ASSERT_EQ(ply.positions.size(), ply.radiance.size());
  double brightest = 0;
  for (size_t v = 0; v < ply.positions.size(); ++v) {
    ASSERT_GE(ply.face[v], 0);
    ASSERT_LT(ply.face[v], int(scene.mesh.faces.size()));
    const Face& f = scene.mesh.faces[ply.face[v]];
    EXPECT_NEAR(dot(f.normal, ply.positions[v]), f.offset, 1e-5 * scene.mesh.diagonal());
    EXPECT_GE(ply.radiance[v].r, 0);
    brightest = std::max(brightest, ply.radiance[v].g);
  }
  EXPECT_GT(brightest, 0);

  EXPECT_EQ(run("bake " + kScenes + "single_occluder.gltf"), 2);  // no -o
  EXPECT_EQ(run("bake " + kScenes + "single_occluder.gltf -o " + out + " --visibility-samples 3"), 2);
  EXPECT_EQ(run("bake " + (dir / "missing.gltf").string() + " -o " + out), 1);
  const std::string bad = (dir / "bad.ply").string();
  std::ofstream(bad) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n";
  try {
    read_lit_ply(bad);
    FAIL() << "a PLY without penumbra's vertex properties was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.ply"), std::string::npos) << e.what();
  }
}

// Every committed scene renders with full global illumination (`--method exact` and
// `--method radiosity`, small budgets): finite, non-negative pixels, within the element
// budget (the solve's mesh falls back to fewer curves when the conforming triangulation
// alone would exceed it: skew_bars' EEE polylines give 44,000 elements), and no more light
// absorbed than emitted.
class EveryScene : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryScene, RendersGlobalIlluminationWithoutNaN) {
  const Scene scene = load_gltf(kScenes + GetParam());
  RenderParams p;
  p.width = p.height = 20;
  p.spp = 1;
  p.progress = false;
  p.gi.mesh.max_elements = p.gi.solve_elements = 800;
  for (RenderMethod m : {RenderMethod::exact, RenderMethod::radiosity}) {
    p.method = m;
    RenderStats st;
    const Image img = render(scene, p, &st);
    double sum = 0;
    for (size_t i = 0; i < img.rgb.size(); ++i) {
      ASSERT_TRUE(std::isfinite(img.rgb[i]) && img.rgb[i] >= 0) << to_string(m) << " pixel value " << i;
      sum += img.rgb[i];
    }
    EXPECT_GT(st.elements, 0u);
    EXPECT_LE(st.solve_elements ? st.solve_elements : st.elements, 2 * p.gi.solve_elements);
    EXPECT_GE(st.absorbed_power.g, 0);
    EXPECT_LE(st.absorbed_power.g, st.emitted_power.g * (1 + 1e-6)) << "absorbed more than emitted";
    std::printf("%s %s: %zu elements, image sum %.4g, emitted %.4g, absorbed %.4g\n", GetParam(), to_string(m),
                st.elements, sum, st.emitted_power.g, st.absorbed_power.g);
  }
}

INSTANTIATE_TEST_SUITE_P(CommittedScenes, EveryScene,
                         ::testing::Values("cornell.gltf", "boxes_on_floor.glb", "single_occluder.gltf",
                                           "two_lights.gltf", "skew_bars.gltf", "hard/edge_in_light_plane.gltf",
                                           "hard/offset_1e4.gltf", "hard/parallel_edges.gltf",
                                           "hard/receiver_coplanar_with_light.gltf", "hard/sliver.gltf",
                                           "hard/t_junctions.gltf", "hard/touching_light_plane.gltf",
                                           "hard/vertex_on_ev_plane.gltf"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string s = info.param;
                           s = s.substr(0, s.find('.'));
                           for (char& c : s) if (c == '/') c = '_';
                           return s;
                         });

// `penumbra bake -o LIT.glb` writes glTF 2.0 binary that tinygltf loads back: one triangle
// primitive with as many vertices and elements as the PLY bake of the same scene and
// options, COLOR_0 the PLY's linear radiance clamped to [0, 1], drawn unlit
// (KHR_materials_unlit); read_lit_glb returns the PLY's record.
TEST(GlobalIllumination, BakeWritesGltfBinary) {
  const fs::path dir = test_dir();
  const std::string glb = (dir / "single.glb").string(), ply = (dir / "single_for_glb.ply").string();
  const std::string args = kScenes + "single_occluder.gltf --elements 1500 --solve-elements 600 --quiet -o ";
  ASSERT_EQ(run("bake " + args + glb), 0);
  ASSERT_EQ(run("bake " + args + ply), 0);
  const LitPly ref = read_lit_ply(ply);

  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, glb)) << err;
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
  ASSERT_TRUE(prim.attributes.count("POSITION") && prim.attributes.count("COLOR_0") && prim.attributes.count("NORMAL"));
  EXPECT_NE(std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_materials_unlit"),
            model.extensionsUsed.end());
  ASSERT_GE(prim.material, 0);
  EXPECT_TRUE(model.materials[prim.material].extensions.count("KHR_materials_unlit"));
  const tinygltf::Accessor& color = model.accessors[prim.attributes.at("COLOR_0")];
  const tinygltf::Accessor& position = model.accessors[prim.attributes.at("POSITION")];
  const tinygltf::Accessor& indices = model.accessors[prim.indices];
  EXPECT_EQ(position.count, ref.positions.size());
  EXPECT_EQ(color.count, ref.positions.size());
  EXPECT_EQ(indices.count, 3 * ref.triangles.size());
  ASSERT_EQ(color.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  ASSERT_EQ(color.type, TINYGLTF_TYPE_VEC3);
  const tinygltf::BufferView& view = model.bufferViews[color.bufferView];
  const unsigned char* data = model.buffers[view.buffer].data.data() + view.byteOffset + color.byteOffset;
  double brightest = 0;
  for (size_t v = 0; v < color.count; ++v) {
    float c[3];
    std::memcpy(c, data + 12 * v, 12);
    const Rgb want = ref.radiance[v];
    ASSERT_NEAR(c[0], std::clamp(want.r, 0.0, 1.0), 1e-6 + 1e-6 * want.r) << "vertex " << v;
    ASSERT_NEAR(c[1], std::clamp(want.g, 0.0, 1.0), 1e-6 + 1e-6 * want.g) << "vertex " << v;
    ASSERT_NEAR(c[2], std::clamp(want.b, 0.0, 1.0), 1e-6 + 1e-6 * want.b) << "vertex " << v;
    brightest = std::max(brightest, double(c[1]));
  }
  EXPECT_GT(brightest, 0);
  const LitPly back = read_lit_glb(glb);
  ASSERT_EQ(back.triangles, ref.triangles);
  ASSERT_EQ(back.face, ref.face);
  for (size_t v = 0; v < back.positions.size(); ++v) {
    EXPECT_NEAR(back.radiance[v].g, ref.radiance[v].g, 1e-6 * (1 + ref.radiance[v].g));
    EXPECT_NEAR(length(back.positions[v] - ref.positions[v]), 0, 1e-6 * (1 + length(ref.positions[v])));
  }
  // Not a bake: an error naming the file.
  const std::string bad = (dir / "bad.glb").string();
  std::ofstream(bad) << "glTF but not really";
  try {
    read_lit_glb(bad);
    FAIL() << "a broken .glb was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.glb"), std::string::npos) << e.what();
  }
}
