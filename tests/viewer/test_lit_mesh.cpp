// The lit mesh (the stand-in for the radiosity solution) and its cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/viewer/lit_mesh.hpp"
#include "penumbra/viewer/lit_mesh_cache.hpp"
#include "scene_fixtures.hpp"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

// Form factor from a point of the floor to the light directly above the floor (same
// footprint [0, w]²): the four corner rectangles the point's normal splits it into.
double floor_form_factor(Vec3 p, double w, double h) {
  double f = 0;
  for (double a : {p.x, w - p.x})
    for (double b : {p.z, w - p.z})
      if (a > 0 && b > 0) f += corner_rectangle_form_factor(a, b, h);
  return f;
}

}  // namespace

// Radiance = reflectance × E / π = ρ L F at every floor vertex (closed form), the
// emission on the light, black backs for one-sided faces.
TEST(LitMesh, VertexRadianceIsReflectanceTimesExactIrradianceOverPi) {
  const double w = 1, h = 1, L = 2;
  const Scene scene = testing_fixtures::floor_under_light(w, h, L);
  LitMeshParams params;
  params.max_edge = 0.2;
  params.tolerance = 0;   // the uniform mesh: every vertex checked
  params.progress = false;
  LitMeshProgress progress;
  const LitMesh lit = compute_lit_mesh(scene, params, &progress);
  EXPECT_EQ(progress.done.load(), (long long)lit.vertex_count());
  EXPECT_EQ(progress.total.load(), (long long)lit.vertex_count());
  EXPECT_EQ(lit.nonfinite, 0);
  int floor_vertices = 0;
  for (size_t v = 0; v < lit.vertex_count(); ++v) {
    const int f = int(lit.mesh.vertex_face[v]);
    EXPECT_EQ(lit.back[v].r, 0);
    if (scene.face_light[f] >= 0) {
      EXPECT_EQ(lit.front[v].r, L);   // emission; σ does not light itself
      continue;
    }
    const double expected = 0.5 * L * floor_form_factor(lit.mesh.positions[v], w, h);
    EXPECT_NEAR(lit.front[v].r, expected, 1e-9) << "vertex at (" << lit.mesh.positions[v].x << ", "
                                                << lit.mesh.positions[v].z << ")";
    EXPECT_EQ(lit.front[v].g, lit.front[v].r);
    ++floor_vertices;
  }
  EXPECT_GE(floor_vertices, 36);
}

// Merged where the light is linear: every vertex of the uniform refinement is reproduced by
// the merged elements within the tolerance (relative, with the floor of LitMeshParams),
// while a shadow keeps the mesh fine around it.
TEST(LitMesh, MergedElementsReproduceTheUniformVerticesWithinTheTolerance) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/single_occluder.gltf");
  LitMeshParams params;
  params.max_edge = 0.1;
  params.progress = false;
  params.curves = false;
  params.tolerance = 0;
  const LitMesh fine = compute_lit_mesh(scene, params);
  params.tolerance = 0.005;
  const LitMesh lit = compute_lit_mesh(scene, params);
  EXPECT_EQ(lit.fine_triangles, fine.triangle_count());
  std::printf("%zu uniform elements merged into %zu\n", fine.triangle_count(), lit.triangle_count());
  EXPECT_LT(lit.triangle_count(), fine.triangle_count() / 2);
  double brightest = 0;
  for (size_t v = 0; v < fine.vertex_count(); ++v)
    if (!scene.material(int(fine.mesh.vertex_face[v])).emissive()) brightest = std::max(brightest, fine.front[v].r);
  ASSERT_GT(brightest, 0);
  int checked = 0;
  for (size_t v = 0; v < fine.vertex_count(); ++v) {
    const uint32_t f = fine.mesh.vertex_face[v];
    const Vec3 n = scene.mesh.faces[f].normal, p = fine.mesh.positions[v];
    bool found = false;
    for (uint32_t t = lit.mesh.face_first_triangle[f]; t < lit.mesh.face_first_triangle[f + 1] && !found; ++t) {
      const auto& tri = lit.mesh.triangles[t];
      const Vec3 a = lit.mesh.positions[tri[0]], b = lit.mesh.positions[tri[1]], c = lit.mesh.positions[tri[2]];
      const double area = dot(cross(b - a, c - a), n);
      const double wa = dot(cross(c - b, p - b), n) / area, wb = dot(cross(a - c, p - c), n) / area,
                   wc = dot(cross(b - a, p - a), n) / area;
      if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
      found = true;
      const double interp = wa * lit.front[tri[0]].r + wb * lit.front[tri[1]].r + wc * lit.front[tri[2]].r;
      const double exact = fine.front[v].r;
      EXPECT_LE(std::fabs(interp - exact), 0.005 * std::max(exact, 1e-3 * brightest) + 1e-12)
          << "fine vertex at (" << p.x << ", " << p.y << ", " << p.z << ")";
      ++checked;
    }
    EXPECT_TRUE(found);
  }
  EXPECT_EQ(checked, int(fine.vertex_count()));
}

// The curves are the σ-aspect graphs' own, light by light, in order.
TEST(LitMesh, CurvesAreEveryLightsAspectGraphCurves) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/two_lights.gltf");
  ASSERT_EQ(scene.lights.size(), 2u);
  LitMeshParams params;
  params.max_edge = 0.5;
  params.progress = false;
  LitMeshProgress progress;
  const LitMesh lit = compute_lit_mesh(scene, params, &progress);
  EXPECT_EQ(progress.graphs_total.load(), 2);
  EXPECT_EQ(progress.graphs_done.load(), 2);
  size_t i = 0;
  for (int k = 0; k < 2; ++k) {
    const AspectGraph graph(scene.mesh, scene.lights[size_t(k)].polygon);
    ASSERT_GT(graph.curves().size(), 0u);
    for (const Curve& c : graph.curves()) {
      ASSERT_LT(i, lit.curves.size());
      const LitCurve& l = lit.curves[i++];
      EXPECT_EQ(l.light, k);
      EXPECT_EQ(l.face, c.face);
      EXPECT_TRUE(l.a == c.a && l.b == c.b);
      EXPECT_EQ(l.kind, c.kind);
      EXPECT_EQ(l.order, c.order);
    }
  }
  EXPECT_EQ(i, lit.curves.size());
  params.curves = false;
  EXPECT_TRUE(compute_lit_mesh(scene, params).curves.empty());
}

TEST(LitMesh, DefaultTargetIsTheDiagonalOver64) {
  const Scene scene = testing_fixtures::floor_under_light();
  EXPECT_DOUBLE_EQ(resolved_max_edge(scene, {}), scene.mesh.diagonal() / 64);
  LitMeshParams p;
  p.max_edge = 0.25;
  EXPECT_EQ(resolved_max_edge(scene, p), 0.25);
}

TEST(LitMesh, CancelStopsTheWork) {
  const Scene scene = testing_fixtures::floor_under_light();
  LitMeshParams params;
  params.progress = false;
  LitMeshProgress progress;
  progress.cancel = true;
  const LitMesh lit = compute_lit_mesh(scene, params, &progress);
  EXPECT_EQ(progress.done.load(), 0);
  EXPECT_GT(lit.vertex_count(), 0u);
}

class LitMeshCache : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PENUMBRA_BINARY_DIR) / "tests" / "viewer" / "work" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::copy_file(PENUMBRA_SOURCE_DIR "/scenes/single_occluder.gltf", dir_ / "scene.gltf");
    scene_ = load_gltf((dir_ / "scene.gltf").string());
    params_.max_edge = 0.5;
    params_.progress = false;
    lit_ = compute_lit_mesh(scene_, params_);
    path_ = (dir_ / "lit.cache").string();
  }
  fs::path dir_;
  Scene scene_;
  LitMeshParams params_;
  LitMesh lit_;
  std::string path_;
};

TEST_F(LitMeshCache, RoundTripIsBitExact) {
  const LitMeshCacheKey key = lit_mesh_cache_key(scene_, params_);
  save_lit_mesh_cache(path_, key, lit_);
  LitMesh back;
  ASSERT_EQ(load_lit_mesh_cache(path_, key, back), CacheStatus::loaded);
  ASSERT_EQ(back.vertex_count(), lit_.vertex_count());
  EXPECT_EQ(back.mesh.triangles, lit_.mesh.triangles);
  EXPECT_EQ(back.mesh.vertex_face, lit_.mesh.vertex_face);
  EXPECT_EQ(back.mesh.face_first_vertex, lit_.mesh.face_first_vertex);
  EXPECT_EQ(back.mesh.face_level, lit_.mesh.face_level);
  EXPECT_EQ(back.fine_triangles, lit_.fine_triangles);
  ASSERT_GT(lit_.curves.size(), 0u);
  ASSERT_EQ(back.curves.size(), lit_.curves.size());
  for (size_t i = 0; i < lit_.curves.size(); ++i) {
    EXPECT_TRUE(back.curves[i].a == lit_.curves[i].a && back.curves[i].b == lit_.curves[i].b);
    EXPECT_EQ(back.curves[i].kind, lit_.curves[i].kind);
    EXPECT_EQ(back.curves[i].order, lit_.curves[i].order);
    EXPECT_EQ(back.curves[i].face, lit_.curves[i].face);
    EXPECT_EQ(back.curves[i].light, lit_.curves[i].light);
  }
  for (size_t v = 0; v < lit_.vertex_count(); ++v) {
    EXPECT_TRUE(back.mesh.positions[v] == lit_.mesh.positions[v]);
    EXPECT_EQ(back.front[v].r, lit_.front[v].r);
    EXPECT_EQ(back.front[v].b, lit_.front[v].b);
  }
  EXPECT_FALSE(fs::exists(path_ + ".tmp"));
}

TEST_F(LitMeshCache, MissingStaleAndCorruptAreTold) {
  LitMeshCacheKey key = lit_mesh_cache_key(scene_, params_);
  LitMesh out;
  std::string why;
  EXPECT_EQ(load_lit_mesh_cache(path_, key, out, &why), CacheStatus::missing);
  save_lit_mesh_cache(path_, key, lit_);

  LitMeshCacheKey other = key;
  other.scene_mtime += 1;
  EXPECT_EQ(load_lit_mesh_cache(path_, other, out, &why), CacheStatus::stale);
  EXPECT_NE(why.find("scene file changed"), std::string::npos) << why;
  other = key;
  other.max_edge = std::nextafter(key.max_edge, 1.0);   // options compare bit for bit
  EXPECT_EQ(load_lit_mesh_cache(path_, other, out, &why), CacheStatus::stale);
  LitMeshParams p = params_;
  p.max_edge = 0.25;
  EXPECT_FALSE(lit_mesh_cache_key(scene_, p) == key);
  p = params_;
  p.tolerance = 0.01;
  EXPECT_EQ(load_lit_mesh_cache(path_, lit_mesh_cache_key(scene_, p), out, &why), CacheStatus::stale);
  EXPECT_NE(why.find("other options"), std::string::npos) << why;
  p = params_;
  p.curves = false;
  EXPECT_EQ(load_lit_mesh_cache(path_, lit_mesh_cache_key(scene_, p), out, &why), CacheStatus::stale);

  // Truncated: every prefix is rejected, none crashes or allocates wildly.
  const auto size = fs::file_size(path_);
  for (uintmax_t cut : {uintmax_t(0), uintmax_t(7), uintmax_t(40), size / 2, size - 1}) {
    fs::copy_file(path_, path_ + ".cut", fs::copy_options::overwrite_existing);
    fs::resize_file(path_ + ".cut", cut);
    EXPECT_EQ(load_lit_mesh_cache(path_ + ".cut", key, out, &why), CacheStatus::corrupt) << "cut at " << cut;
  }
  // A flipped index: the tables are checked, not trusted.
  {
    std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-int(sizeof(int32_t) * 2 + 1), std::ios::end);   // inside face_first_triangle
    f.put(char(0x7f));
  }
  EXPECT_EQ(load_lit_mesh_cache(path_, key, out, &why), CacheStatus::corrupt);
  {
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    f << "not a cache at all";
  }
  EXPECT_EQ(load_lit_mesh_cache(path_, key, out, &why), CacheStatus::corrupt);
}

TEST_F(LitMeshCache, KeyFollowsTheSceneFile) {
  const LitMeshCacheKey a = lit_mesh_cache_key(scene_, params_);
  fs::last_write_time(dir_ / "scene.gltf", fs::last_write_time(dir_ / "scene.gltf") + std::chrono::seconds(5));
  const LitMeshCacheKey b = lit_mesh_cache_key(scene_, params_);
  EXPECT_NE(a.scene_mtime, b.scene_mtime);
  EXPECT_EQ(a.scene_size, b.scene_size);
  fs::remove(dir_ / "scene.gltf");
  EXPECT_THROW(lit_mesh_cache_key(scene_, params_), std::runtime_error);
}
