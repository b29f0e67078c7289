// The glTF loader and the scene model (renderer/gltf_loader.hpp, scene.hpp): committed
// scenes, welding/merging on small generated fixtures, every kind of bad input (through the
// API and through the penumbra CLI), degenerate triangles, and the CLI's commands.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_fixture.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/render.hpp"
#include "penumbra/renderer/scene.hpp"

// Fixtures are built with designated initializers that leave the other fields at their
// defaults, which is what -Wextra's missing-field-initializers warns about.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

using namespace penumbra;
namespace fs = std::filesystem;
namespace fx = gltf_fixture;

namespace {

const fs::path kScenes = fs::path(PENUMBRA_SOURCE_DIR) / "scenes";
const fs::path kCli = fs::path(PENUMBRA_BINARY_DIR) / "bin" / "penumbra";
const std::string kCornell = (kScenes / "cornell.gltf").string();

// Removes this process's temporary directory after the last test.
class TempDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fx::temp_dir(), ec);
  }
};
[[maybe_unused]] auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempDirCleanup);

// This test's own directory: <tmp>/penumbra-tests-<pid>/<Suite>.<Test>.
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name) if (c == '/') c = '_';
  return fx::temp_dir(name);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// ---- geometry for the fixtures -------------------------------------------------------

using P = std::array<float, 3>;
using Corners = std::vector<P>;

// Two triangles (a, b, c), (a, c, d): counter-clockwise about the quad's normal.
Corners quad(P a, P b, P c, P d) { return {a, b, c, a, c, d}; }

Corners operator+(Corners a, const Corners& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The unit cube [0,1]³ as 12 triangles with split vertices (36 corners), wound outward.
Corners unit_cube() {
  return quad({0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}) +   // z = 0, normal -z
         quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}) +   // z = 1, +z
         quad({0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}) +   // y = 0, -y
         quad({0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}) +   // y = 1, +y
         quad({0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}) +   // x = 0, -x
         quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1});    // x = 1, +x
}

// A unit square in z = 0 at (x, y), facing +z.
Corners square(float x, float y) { return quad({x, y, 0}, {x + 1, y, 0}, {x + 1, y + 1, 0}, {x, y + 1, 0}); }

// One node with one non-indexed triangle-list mesh of `corners`, material 0 if any.
fx::Builder one_mesh(const Corners& corners, fx::Node node = {}, int material = -1) {
  fx::Builder b;
  node.mesh = b.mesh({{.positions = b.positions(corners), .material = material}});
  b.node(node);
  return b;
}

Scene load_fixture(const fx::Builder& b, const std::string& file = "scene.gltf") {
  return load_gltf(b.write_gltf(test_dir() / file));
}

// Every face normal points away from `centre` (a closed convex solid around it).
void expect_outward(const Scene& s, Vec3 centre) {
  for (size_t f = 0; f < s.mesh.faces.size(); ++f) {
    const Face& face = s.mesh.faces[f];
    const Vec3 mid = 0.5 * (face.bounds.lo + face.bounds.hi);
    EXPECT_GT(dot(face.normal, mid - centre), 0) << "face " << f << " points inward";
    EXPECT_GT(face.area, 0) << "face " << f << ": loop winding disagrees with the normal";
  }
}

// ---- the CLI --------------------------------------------------------------------------

struct CliResult {
  int code = -1;
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliResult run_cli(const std::vector<std::string>& args) {
  const fs::path dir = test_dir();
  std::string cmd = quote(kCli.string());
  for (const auto& a : args) cmd.append(" ").append(quote(a));
  cmd.append(" >").append(quote((dir / "cli.stdout").string()));
  cmd.append(" 2>").append(quote((dir / "cli.stderr").string()));
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "cli.stdout");
  r.err = slurp(dir / "cli.stderr");
  return r;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kCli)) << kCli << " is missing: build the 'penumbra' target first";
  }
};

// Loading `path` throws an InputError naming the file and every part of `element`, and
// `penumbra info path` exits non-zero with "error:" and the file name on stderr.
void expect_rejected(const std::string& path, const std::vector<std::string>& element) {
  try {
    const Scene s = load_gltf(path);
    ADD_FAILURE() << path << " loaded without an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(contains(msg, path)) << "message does not name the file: " << msg;
    for (const auto& part : element) EXPECT_TRUE(contains(msg, part)) << "no '" << part << "' in: " << msg;
  }
  ASSERT_TRUE(fs::exists(kCli)) << kCli << " is missing: build the 'penumbra' target first";
  const CliResult r = run_cli({"info", path});
  EXPECT_NE(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "error:")) << r.err;
  EXPECT_TRUE(contains(r.err, fs::path(path).filename().string())) << r.err;
}

std::vector<std::string> committed_scenes() {
  std::vector<std::string> out;
  for (const fs::path& dir : {kScenes, kScenes / "hard"})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

// ===== 1. Committed scenes ==============================================================

class CommittedScene : public ::testing::TestWithParam<std::string> {};

TEST_P(CommittedScene, LoadsWithLightsFacesAndFiniteVertices) {
  const Scene s = load_gltf(GetParam());
  EXPECT_GT(s.mesh.faces.size(), 0u);
  EXPECT_GE(s.lights.size(), 1u);
  for (const Vec3& v : s.mesh.vertices) ASSERT_TRUE(is_finite(v));
  for (const AreaLight& L : s.lights) {
    EXPECT_GT(L.polygon.area, 0);
    EXPECT_TRUE(s.materials[s.mesh.faces[L.polygon.face].group].emissive());
  }
  EXPECT_EQ(s.face_light.size(), s.mesh.faces.size());
}

INSTANTIATE_TEST_SUITE_P(Scenes, CommittedScene, ::testing::ValuesIn(committed_scenes()),
                         [](const auto& info) {
                           std::string n = fs::relative(info.param, kScenes).string();
                           for (char& c : n) if (!std::isalnum((unsigned char)c)) c = '_';
                           return n;
                         });

TEST(CommittedScenes, FolderHoldsTheDocumentedScenes) {
  // 5 top-level scenes (cornell, single_occluder, skew_bars, boxes_on_floor.glb, two_lights)
  // and 8 under hard/.
  EXPECT_GE(committed_scenes().size(), 13u);
}

TEST(CommittedScenes, CornellBoxHas18FacesOneLightAndTheGltfCamera) {
  const Scene s = load_gltf(kCornell);
  // 5 room faces (no front wall) + the light + 2 blocks × 6 faces.
  EXPECT_EQ(s.mesh.faces.size(), 18u);
  ASSERT_EQ(s.lights.size(), 1u);
  const AreaLight& L = s.lights[0];
  // The light is [0.213, 0.343] × [0.227, 0.332] m. Its corners are float32 in the file, so
  // the exact area of the stored quad is that of the float32-rounded extents; it differs
  // from 0.13 × 0.105 by 1.9e-9 (float32 spacing at 0.3 m is 3e-8).
  const double stored = (double(0.343f) - double(0.213f)) * (double(0.332f) - double(0.227f));
  EXPECT_NEAR(L.polygon.area, stored, 1e-12);
  EXPECT_NEAR(L.polygon.area, 0.13 * 0.105, 3e-9);
  EXPECT_NEAR(L.radiance.r, 17, 1e-9);
  EXPECT_NEAR(L.radiance.g, 12, 1e-9);
  EXPECT_NEAR(L.radiance.b, 4, 1e-9);
  EXPECT_NEAR(L.polygon.normal.y, -1, 1e-12);  // facing down
  // The published camera: 35 mm lens, 25 mm film, at (0.278, 0.273, -0.8) looking +z.
  const Camera& c = s.camera;
  EXPECT_TRUE(contains(c.source, "glTF node")) << c.source;
  EXPECT_NEAR(c.yfov, 2 * std::atan(0.0125 / 0.035), 1e-12);
  ASSERT_TRUE(c.aspect_ratio.has_value());
  EXPECT_DOUBLE_EQ(*c.aspect_ratio, 1.0);
  EXPECT_NEAR(c.position.x, 0.278, 1e-12);
  EXPECT_NEAR(c.position.y, 0.273, 1e-12);
  EXPECT_NEAR(c.position.z, -0.8, 1e-12);
  EXPECT_NEAR(c.forward.z, 1, 1e-12);
  EXPECT_NEAR(c.up.y, 1, 1e-12);
}

TEST(CommittedScenes, TwoLightsWithExternalBinHasTwoLights) {
  const Scene s = load_gltf((kScenes / "two_lights.gltf").string());
  EXPECT_EQ(s.lights.size(), 2u);
}

TEST(CommittedScenes, BoxesOnFloorGlbLoads) {
  const Scene s = load_gltf((kScenes / "boxes_on_floor.glb").string());
  // Floor + light + five boxes of 6 faces.
  EXPECT_GE(s.mesh.faces.size(), 32u);
  EXPECT_EQ(s.lights.size(), 1u);
}

// ===== 2. Welding and coplanar merging ==================================================

TEST(Loader, WeldsSplitCubeIntoSixFacesTwelveEdges) {
  // 12 triangles, 36 corners; the 8 cube corners each appear 4-6 times and weld to 8
  // vertices. The two triangles of each side are coplanar and share their diagonal: 6
  // faces. Euler: E = V + F - 2 = 8 + 6 - 2 = 12 edges, each between two perpendicular
  // faces, so none is flat.
  const Scene s = load_fixture(one_mesh(unit_cube()));
  const Polyhedra& m = s.mesh;
  EXPECT_EQ(s.input_triangles, 12u);
  EXPECT_EQ(m.welded_corners, 36);
  EXPECT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(m.edges.size(), 12u);
  for (const Edge& e : m.edges) {
    EXPECT_EQ(e.faces.size(), 2u);
    EXPECT_FALSE(e.flat);
  }
  for (const Face& f : m.faces) {
    ASSERT_EQ(f.loops.size(), 1u);
    EXPECT_EQ(f.loops[0].size(), 4u);
    EXPECT_TRUE(f.convex);
    EXPECT_NEAR(f.area, 1, 1e-12);
  }
  expect_outward(s, {0.5, 0.5, 0.5});
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(s.warnings.empty());
}

TEST(Loader, CoplanarSquaresOfTwoMaterialsStayTwoFacesWithOneFlatEdge) {
  // [0,1]×[0,1] and [1,2]×[0,1] in z = 0, one primitive each with its own material: faces
  // of different materials never merge, so 2 faces of 4 edges sharing the edge x = 1:
  // 4 + 4 - 1 = 7 edges; the shared one joins coplanar faces, so it is flat (casts nothing).
  fx::Builder b;
  const int red = b.material({.name = "red", .base = {0.8, 0.1, 0.1}});
  const int blue = b.material({.name = "blue", .base = {0.1, 0.1, 0.8}});
  b.node({.mesh = b.mesh({{.positions = b.positions(square(0, 0)), .material = red},
                          {.positions = b.positions(square(1, 0)), .material = blue}})});
  const Scene s = load_fixture(b);
  const Polyhedra& m = s.mesh;
  EXPECT_EQ(m.vertices.size(), 6u);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_NE(m.faces[0].group, m.faces[1].group);
  EXPECT_EQ(m.edges.size(), 7u);
  int flat = 0;
  for (const Edge& e : m.edges) {
    if (!e.flat) continue;
    ++flat;
    EXPECT_EQ(e.faces.size(), 2u);
    EXPECT_EQ(m.vertices[e.v0].x, 1);
    EXPECT_EQ(m.vertices[e.v1].x, 1);
  }
  EXPECT_EQ(flat, 1);
  EXPECT_EQ(s.materials[m.faces[0].group].name == "red" ? s.materials[m.faces[1].group].name : "",
            "blue");
}

TEST(Loader, MergesLShapeOfThreeSquaresIntoOneNonConvexFace) {
  // Unit squares at (0,0), (1,0), (0,1): 6 triangles, one material. The welded vertices
  // are the 3×3 grid without (2,2): 8, all on the outline (including the collinear (1,0)
  // and (0,1) and the reflex corner (1,1)), so one face whose one loop has 8 vertices.
  const Scene s = load_fixture(one_mesh(square(0, 0) + square(1, 0) + square(0, 1)));
  const Polyhedra& m = s.mesh;
  EXPECT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.faces.size(), 1u);
  const Face& f = m.faces[0];
  ASSERT_EQ(f.loops.size(), 1u);
  EXPECT_EQ(f.loops[0].size(), 8u);
  EXPECT_FALSE(f.convex);
  EXPECT_NEAR(f.area, 3, 1e-12);
  EXPECT_NEAR(f.normal.z, 1, 1e-12);
  EXPECT_EQ(f.triangles.size(), 6u);
  EXPECT_EQ(m.edges.size(), 8u);
}

TEST(Loader, SquareWithSquareHoleIsOneFaceWithTwoLoops) {
  // [0,3]² minus [1,2]² in z = 0 as 4 trapezoids of 2 triangles (8 triangles, 8 vertices):
  // one face, an outer loop of 4 (counter-clockwise about +z) and a hole of 4 (clockwise),
  // area 9 - 1 = 8.
  const Corners c = quad({0, 0, 0}, {3, 0, 0}, {2, 1, 0}, {1, 1, 0}) +
                    quad({3, 0, 0}, {3, 3, 0}, {2, 2, 0}, {2, 1, 0}) +
                    quad({3, 3, 0}, {0, 3, 0}, {1, 2, 0}, {2, 2, 0}) +
                    quad({0, 3, 0}, {0, 0, 0}, {1, 1, 0}, {1, 2, 0});
  const Scene s = load_fixture(one_mesh(c));
  const Polyhedra& m = s.mesh;
  EXPECT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.faces.size(), 1u);
  const Face& f = m.faces[0];
  ASSERT_EQ(f.loops.size(), 2u);
  EXPECT_NEAR(f.area, 9.0 - 1.0, 1e-12);
  EXPECT_FALSE(f.convex);
  std::vector<double> areas;
  for (const auto& loop : f.loops) {
    EXPECT_EQ(loop.size(), 4u);
    std::vector<Vec3> pts;
    for (int v : loop) pts.push_back(m.vertices[v]);
    areas.push_back(signed_area(pts, f.normal));
  }
  std::sort(areas.begin(), areas.end());
  EXPECT_NEAR(areas[0], -1, 1e-12);  // the hole, clockwise
  EXPECT_NEAR(areas[1], 9, 1e-12);   // the outline, counter-clockwise
  EXPECT_EQ(m.edges.size(), 8u);
}

TEST(Loader, NodeTranslationRotationScalePlacesTheCube) {
  // T · R · S with S = (2, 1, 1), R = 90° about +z ((x, y) -> (-y, x)), T = (1, 2, 3):
  // [0,1]³ -> S: [0,2]×[0,1]×[0,1] -> R: [-1,0]×[0,2]×[0,1] -> T: [0,1]×[2,4]×[3,4].
  const double h = std::sqrt(0.5);
  const Scene s = load_fixture(
      one_mesh(unit_cube(), {.translation = {{1, 2, 3}}, .scale = {{2, 1, 1}}, .rotation = {{0, 0, h, h}}}));
  const Box3& bb = s.mesh.bounds;
  EXPECT_NEAR(bb.lo.x, 0, 1e-9);
  EXPECT_NEAR(bb.hi.x, 1, 1e-9);
  EXPECT_NEAR(bb.lo.y, 2, 1e-9);
  EXPECT_NEAR(bb.hi.y, 4, 1e-9);
  EXPECT_NEAR(bb.lo.z, 3, 1e-9);
  EXPECT_NEAR(bb.hi.z, 4, 1e-9);
  EXPECT_EQ(s.mesh.faces.size(), 6u);
  expect_outward(s, {0.5, 3, 3.5});
}

TEST(Loader, NodeMatrixUnderParentTranslationPlacesTheCube) {
  // Child matrix (column-major) x' = y + 10, y' = 3z, z' = x - 5, under a parent that
  // translates by (0, 0, 1): world = parent · child, so [0,1]³ -> [10,11]×[0,3]×[-4,-3].
  // (The wrong order child · parent would give y in [3, 6].)
  fx::Builder b;
  const int mesh = b.mesh({{.positions = b.positions(unit_cube())}});
  const int child = b.node({.name = "child", .mesh = mesh,
                            .matrix = {{0, 0, 1, 0, 1, 0, 0, 0, 0, 3, 0, 0, 10, 0, -5, 1}}});
  b.node({.name = "parent", .translation = {{0, 0, 1}}, .children = {child}});
  const Scene s = load_fixture(b);
  const Box3& bb = s.mesh.bounds;
  EXPECT_NEAR(bb.lo.x, 10, 1e-9);
  EXPECT_NEAR(bb.hi.x, 11, 1e-9);
  EXPECT_NEAR(bb.lo.y, 0, 1e-9);
  EXPECT_NEAR(bb.hi.y, 3, 1e-9);
  EXPECT_NEAR(bb.lo.z, -4, 1e-9);
  EXPECT_NEAR(bb.hi.z, -3, 1e-9);
  expect_outward(s, {10.5, 1.5, -3.5});
}

TEST(Loader, MirroringTransformKeepsOutwardNormals) {
  // Scale (-2, 1, 1) has a negative determinant: it reverses the triangles' winding, which
  // the loader must flip back so the mirrored cube [-2,0]×[0,1]×[0,1] still faces outward.
  const Scene s = load_fixture(one_mesh(unit_cube(), {.scale = {{-2, 1, 1}}}));
  EXPECT_NEAR(s.mesh.bounds.lo.x, -2, 1e-12);
  EXPECT_NEAR(s.mesh.bounds.hi.x, 0, 1e-12);
  ASSERT_EQ(s.mesh.faces.size(), 6u);
  expect_outward(s, {-1, 0.5, 0.5});
}

TEST(Loader, MirroredLightStillFacesTheSceneBelow) {
  // A light quad at y = 1 facing down (-y), mirrored by a node matrix y' = 3 - y: it lands
  // at y = 2 and must then face up (+y), since a reflection maps the orientation too.
  // Radiance = emissive strength 5 × factor (1, 0.5, 0.25).
  auto lamp = [](std::optional<std::array<double, 16>> matrix) {
    fx::Builder b;
    const int m = b.material({.name = "lamp", .base = {0, 0, 0}, .emissive = {1, 0.5, 0.25}, .strength = 5});
    const Corners down = quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1});
    b.node({.mesh = b.mesh({{.positions = b.positions(down), .material = m}}), .matrix = matrix});
    return b;
  };
  const Scene plain = load_fixture(lamp({}), "plain.gltf");
  ASSERT_EQ(plain.lights.size(), 1u);
  EXPECT_NEAR(plain.lights[0].polygon.normal.y, -1, 1e-12);  // the control: facing down

  const Scene s = load_fixture(lamp({{1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 3, 0, 1}}), "mirrored.gltf");
  ASSERT_EQ(s.lights.size(), 1u);
  const AreaLight& L = s.lights[0];
  EXPECT_NEAR(L.polygon.normal.y, 1, 1e-12);
  EXPECT_NEAR(L.polygon.height({0.5, 0, 0.5}), -2, 1e-12);  // the plane is y = 2
  EXPECT_NEAR(L.polygon.area, 1, 1e-12);
  EXPECT_NEAR(L.radiance.r, 5, 1e-12);
  EXPECT_NEAR(L.radiance.g, 2.5, 1e-12);
  EXPECT_NEAR(L.radiance.b, 1.25, 1e-12);
}

TEST(Loader, GlbAndGltfOfOneFixtureLoadAlike) {
  fx::Builder b = one_mesh(unit_cube(), {.translation = {{0, 1, 0}}});
  const Scene a = load_gltf(b.write_gltf(test_dir() / "cube.gltf"));
  const Scene g = load_gltf(b.write_glb(test_dir() / "cube.glb"));
  EXPECT_EQ(a.mesh.vertices.size(), g.mesh.vertices.size());
  EXPECT_EQ(a.mesh.faces.size(), g.mesh.faces.size());
  EXPECT_EQ(a.mesh.bounds.lo.y, g.mesh.bounds.lo.y);
  EXPECT_EQ(g.mesh.bounds.lo.y, 1);
}

TEST(Loader, IndexedPrimitiveWeldsLikeSplitOne) {
  // The cube's 8 corners shared through 36 uint32 indices gives the same welded mesh.
  const Corners split = unit_cube();
  std::vector<P> corners;
  std::vector<uint32_t> idx;
  for (const P& p : split) {
    auto it = std::find(corners.begin(), corners.end(), p);
    idx.push_back(uint32_t(it - corners.begin()));
    if (it == corners.end()) corners.push_back(p);
  }
  ASSERT_EQ(corners.size(), 8u);
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions(corners), .indices = b.indices(idx)}})});
  const Scene s = load_fixture(b);
  EXPECT_EQ(s.mesh.vertices.size(), 8u);
  EXPECT_EQ(s.mesh.faces.size(), 6u);
  EXPECT_EQ(s.mesh.edges.size(), 12u);
  expect_outward(s, {0.5, 0.5, 0.5});
}

// ===== 3. Bad input: InputError naming the file and element; the CLI exits non-zero =====

TEST(BadInput, MissingFileIsRejected) {
  expect_rejected((test_dir() / "missing.gltf").string(), {"no such file"});
}

TEST(BadInput, MalformedJsonIsRejected) {
  const std::string path = fx::write_text(test_dir() / "broken.gltf", R"({"asset": {"version": "2.0"}, "nodes": [)");
  expect_rejected(path, {"not a valid glTF"});
}

TEST(BadInput, TxtExtensionIsRejected) {
  const std::string gltf = one_mesh(square(0, 0)).write_gltf(test_dir() / "square.gltf");
  const std::string path = (test_dir() / "square.txt").string();
  fs::copy_file(gltf, path, fs::copy_options::overwrite_existing);
  expect_rejected(path, {"'.txt'"});
}

TEST(BadInput, IndexOutOfRangeNamesTheIndex) {
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}),
                           .indices = b.indices({0, 1, 7})}})});
  expect_rejected(b.write_gltf(test_dir() / "bad_index.gltf"), {"mesh 0", "primitive 0", "index 7"});
}

TEST(BadInput, NanCoordinateIsRejected) {
  const float nan = std::nanf("");
  expect_rejected(one_mesh({{0, 0, 0}, {1, nan, 0}, {0, 1, 0}}).write_gltf(test_dir() / "nan.gltf"),
                  {"mesh 0", "primitive 0", "vertex 1", "NaN"});
}

TEST(BadInput, InfiniteCoordinateIsRejected) {
  const float inf = INFINITY;
  expect_rejected(one_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, -inf}}).write_gltf(test_dir() / "inf.gltf"),
                  {"mesh 0", "primitive 0", "vertex 2", "infinite"});
}

TEST(BadInput, PointsPrimitiveIsNotATrianglePrimitive) {
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), .mode = 0}})});
  expect_rejected(b.write_gltf(test_dir() / "points.gltf"), {"mesh 0", "primitive 0", "not a triangle primitive"});
}

TEST(BadInput, LinesPrimitiveIsNotATrianglePrimitive) {
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions(square(0, 0))},
                          {.positions = b.positions({{0, 0, 0}, {1, 0, 0}}), .mode = 1}})});
  expect_rejected(b.write_gltf(test_dir() / "lines.gltf"), {"mesh 0", "primitive 1", "not a triangle primitive"});
}

TEST(BadInput, IndexCountNotAMultipleOfThreeIsRejected) {
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}),
                           .indices = b.indices({0, 1, 2, 0})}})});
  expect_rejected(b.write_gltf(test_dir() / "four_indices.gltf"), {"mesh 0", "primitive 0", "not a multiple of 3"});
}

TEST(BadInput, SceneWithoutLightsCannotBeRendered) {
  // It loads (info works), but render() and `penumbra render` refuse it.
  const std::string path = one_mesh(unit_cube()).write_gltf(test_dir() / "dark.gltf");
  const Scene s = load_gltf(path);
  EXPECT_TRUE(s.lights.empty());
  try {
    RenderParams p;
    p.width = 4;
    p.progress = false;
    render(s, p);
    ADD_FAILURE() << "rendered a scene without lights";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), path)) << e.what();
    EXPECT_TRUE(contains(e.what(), "no emissive")) << e.what();
  }
  ASSERT_TRUE(fs::exists(kCli));
  const CliResult r = run_cli({"render", path, "-o", (test_dir() / "dark.exr").string(), "--quiet"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "error:")) << r.err;
  EXPECT_TRUE(contains(r.err, "dark.gltf")) << r.err;
  EXPECT_TRUE(contains(r.err, "no emissive")) << r.err;
  EXPECT_FALSE(fs::exists(test_dir() / "dark.exr"));
}

TEST(Loader, BentEmissivePatchIsOneLightPerPlanarPart) {
  // Two emissive triangles of one material sharing the edge x = 0 at a 90° angle: two σ.
  fx::Builder b;
  const int lamp = b.material({.name = "lamp", .emissive = {1, 1, 1}, .strength = 3});
  b.node({.mesh = b.mesh({{.positions = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 0, -1},     // y = 0, facing +y
                                                     {0, 0, 0}, {0, 0, -1}, {0, 1, 0}}),  // x = 0, facing +x
                           .material = lamp}}, "lamp")});
  const Scene s = load_gltf(b.write_gltf(test_dir() / "bent_light.gltf"));
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_NEAR(s.lights[0].polygon.area + s.lights[1].polygon.area, 1.0, 1e-12);
}

TEST(BadInput, MaterialIndexOutOfRangeIsRejected) {
  fx::Builder b;
  b.material({.name = "only"});
  b.node({.mesh = b.mesh({{.positions = b.positions(square(0, 0)), .material = 3}})});
  expect_rejected(b.write_gltf(test_dir() / "bad_material.gltf"), {"mesh 0", "primitive 0", "material 3"});
}

TEST(BadInput, AccessorPastTheEndOfItsBufferIsRejected) {
  // 3 positions of data (36 bytes) but the accessor claims 6 (72 bytes).
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 6)}})});
  expect_rejected(b.write_gltf(test_dir() / "short_buffer.gltf"), {"mesh 0", "accessor 0", "past the end"});
}

TEST(BadInput, AccessorPastTheEndOfAGlbBinChunkIsRejected) {
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 4)}})});
  expect_rejected(b.write_glb(test_dir() / "short_buffer.glb"), {"mesh 0", "accessor 0", "past the end"});
}

TEST(BadInput, MissingExternalBufferIsRejected) {
  // A valid document whose buffer is an external file that does not exist.
  const std::string path = fx::write_text(test_dir() / "no_bin.gltf", R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "buffers": [{"byteLength": 36, "uri": "no_such.bin"}]})");
  expect_rejected(path, {"no_such.bin"});
}

// Disabled: fails today (loader bug). An accessor count chosen so that count × 12 bytes
// wraps around 2⁶⁴ to 8 passes the "data runs past the end" check in read_accessor, and the
// loader then throws std::length_error ("cannot create std::vector larger than max_size()"),
// which names neither the file nor the accessor.
TEST(BadInput, AccessorCountThatOverflowsTheSizeCheckIsAnInputError) {
  fx::Builder b;
  const size_t wraps = 1537228672809129302ULL;  // 12 × wraps = 2⁶⁴ + 8
  b.node({.mesh = b.mesh({{.positions = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, wraps)}})});
  expect_rejected(b.write_gltf(test_dir() / "overflow.gltf"), {"mesh 0", "accessor 0", "past the end"});
}

// ===== 4. Degenerate triangles ==========================================================

TEST(Degenerate, TrianglesAreDroppedWithAWarningNamingThem) {
  // Mesh 0: a unit square (2 triangles). Mesh 1 ('junk'), indexed: triangle 0 is a proper
  // triangle at z = 1, triangle 1 has three collinear corners (zero area), triangle 2 has
  // two equal corners. 5 triangles in, 2 dropped, 2 faces left.
  fx::Builder b;
  b.node({.mesh = b.mesh({{.positions = b.positions(square(0, 0))}}, "floor")});
  const int junk_pos = b.positions({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {0, 0, 2}, {0.5, 0.5, 2}, {1, 1, 2}});
  b.node({.mesh = b.mesh({{.positions = junk_pos, .indices = b.indices({0, 1, 2, 3, 4, 5, 3, 3, 4})}}, "junk")});
  const std::string path = b.write_gltf(test_dir() / "degenerate.gltf");
  const Scene s = load_gltf(path);
  EXPECT_EQ(s.input_triangles, 5u);
  EXPECT_EQ(s.mesh.dropped_triangles.size(), 2u);
  EXPECT_EQ(s.mesh.faces.size(), 2u);
  ASSERT_EQ(s.warnings.size(), 1u);
  const std::string& w = s.warnings[0];
  EXPECT_TRUE(contains(w, path)) << w;
  EXPECT_TRUE(contains(w, "dropped 2 degenerate")) << w;
  EXPECT_TRUE(contains(w, "mesh 1 ('junk'), primitive 0, triangle 1")) << w;
}

TEST(Degenerate, SceneOfOnlyDegenerateTrianglesIsAnInputError) {
  const Corners c = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2},   // collinear
                     {0, 0, 0}, {0, 0, 0}, {1, 0, 0}};  // two equal corners
  expect_rejected(one_mesh(c).write_gltf(test_dir() / "all_degenerate.gltf"), {"degenerate"});
}

// ===== 5. The CLI =======================================================================

TEST_F(Cli, InfoOnCornellBoxPrints18Faces) {
  const CliResult r = run_cli({"info", kCornell});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "faces        18")) << r.out;
  EXPECT_TRUE(contains(r.out, "lights       1")) << r.out;
}

TEST_F(Cli, HelpExitsZero) {
  const CliResult top = run_cli({"--help"});
  EXPECT_EQ(top.code, 0);
  EXPECT_TRUE(contains(top.out, "usage: penumbra")) << top.out;
  const CliResult render = run_cli({"render", "--help"});
  EXPECT_EQ(render.code, 0);
  EXPECT_TRUE(contains(render.out, "usage: penumbra render")) << render.out;
}

// Every subcommand's --help is generated (CLI11) and lists its options; every usage error
// (a missing required option or argument, a value out of range or not among the choices,
// an unknown command) exits 2 naming what was wrong, and reads no scene.
TEST_F(Cli, EveryCommandHasHelpAndUsageErrorsExitTwo) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> options = {
      {"render", {"--output", "--width", "--height", "--spp", "--method", "--bounces", "--elements", "--solve-elements", "--solve-grade",
                  "--mesh-tolerance", "--uniform-mesh", "--visibility-samples", "--light-samples", "--seed", "--png",
                  "--quiet"}},
      {"irradiance", {"--points", "--output", "--method", "--light-samples", "--seed", "--quiet"}},
      {"info", {}},
      {"mesh", {"--output", "--obj", "--light", "--stats", "--quiet"}},
      {"bake", {"--output", "--bounces", "--elements", "--solve-elements", "--solve-grade", "--mesh-tolerance", "--uniform-mesh",
                "--visibility-samples", "--quiet"}},
      {"view", {"--max-edge", "--tolerance", "--no-curves", "--bounces", "--gi-elements", "--lit", "--cache", "--size",
                "--shading", "--exposure", "--overlay", "--screenshot", "--frames", "--quiet"}}};
  for (const auto& [cmd, opts] : options) {
    const CliResult r = run_cli({cmd, "--help"});
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_TRUE(contains(r.out, "usage: penumbra " + cmd)) << r.out;
    for (const std::string& o : opts) EXPECT_TRUE(contains(r.out, o)) << cmd << " --help lacks " << o;
  }
  const std::string out = (test_dir() / "x.exr").string();
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"render", kCornell},                                   // no -o
           {"render", kCornell, "-o", out, "--width", "0"},        // out of range
           {"render", kCornell, "-o", out, "--spp", "many"},       // not a number
           {"render", kCornell, "-o", out, "--method", "magic"},   // not a method
           {"render", kCornell, "-o", out, "--visibility-samples", "3"},
           {"render", "-o", out},                                  // no SCENE
           {"irradiance", kCornell},                               // no --points
           {"mesh", kCornell, "--light", "-1"},
           {"frobnicate", kCornell}}) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args[0] << " " << (args.size() > 2 ? args.back() : "") << ": " << r.err;
    EXPECT_FALSE(r.err.empty());
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, UnknownOptionExitsTwo) {
  const CliResult r = run_cli({"info", kCornell, "--frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--frobnicate")) << r.err;
}

TEST_F(Cli, IrradiancePointOnNoFaceNamesCsvLine) {
  // Lines 1-2 are on the floor (y = 0); line 3 is outside the box.
  const std::string csv = fx::write_text(test_dir() / "IN.csv", "0.05,0,0.05\n0.5,0,0.1\n5,5,5\n");
  const CliResult r = run_cli({"irradiance", kCornell, "--points", csv, "--quiet"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "error:")) << r.err;
  EXPECT_TRUE(contains(r.err, "IN.csv:3")) << r.err;
}

TEST_F(Cli, IrradianceOnCornellFloorGivesFiniteNonNegativeValues) {
  // Floor points clear of both blocks' footprints; a header line first.
  const std::vector<Vec3> pts = {{0.05, 0, 0.05}, {0.5, 0, 0.1}, {0.1, 0, 0.45}, {0.53, 0, 0.53}};
  std::string csv = "x,y,z\n";
  for (const Vec3& p : pts) csv += std::to_string(p.x) + "," + std::to_string(p.y) + "," + std::to_string(p.z) + "\n";
  const std::string in = fx::write_text(test_dir() / "floor.csv", csv);
  const CliResult r = run_cli({"irradiance", kCornell, "--points", in, "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream out(r.out);
  std::string line;
  ASSERT_TRUE(std::getline(out, line));
  EXPECT_EQ(line, "x,y,z,face,E_r,E_g,E_b");
  const Scene s = load_gltf(kCornell);
  const int floor = locate_face(s, {0.05, 0, 0.05});
  ASSERT_GE(floor, 0);
  double total = 0;
  size_t n = 0;
  while (std::getline(out, line)) {
    ASSERT_LT(n, pts.size()) << "extra line: " << line;
    double x, y, z, er, eg, eb;
    int face;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%d,%lf,%lf,%lf", &x, &y, &z, &face, &er, &eg, &eb), 7) << line;
    EXPECT_NEAR(x, pts[n].x, 1e-12);
    EXPECT_EQ(y, 0);
    EXPECT_NEAR(z, pts[n].z, 1e-12);
    EXPECT_EQ(face, floor) << line;
    for (double e : {er, eg, eb}) {
      EXPECT_TRUE(std::isfinite(e)) << line;
      EXPECT_GE(e, 0) << line;
      total += e;
    }
    ++n;
  }
  EXPECT_EQ(n, pts.size());
  EXPECT_GT(total, 0);  // the light sees most of the floor
}

// `penumbra mesh`: the σ-aspect graph as JSON (faces, curves with kind/order/generators,
// regions with a sample point and a structure), the curves as OBJ lines, and --stats with
// the traversal's counts; an out-of-range --light is an input error.
TEST_F(Cli, MeshWritesJsonObjAndStats) {
  const fs::path dir = test_dir();
  const std::string json = (dir / "graph.json").string(), obj = (dir / "curves.obj").string();
  const CliResult r = run_cli({"mesh", (kScenes / "single_occluder.gltf").string(), "-o", json, "--obj", obj, "--stats"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string j = slurp(json), o = slurp(obj);
  for (const char* key : {"\"faces\"", "\"curves\"", "\"regions\"", "\"structure\"", "\"order\"", "\"kind\""})
    EXPECT_NE(j.find(key), std::string::npos) << key;
  size_t lines = 0;
  for (size_t at = o.find("\nl "); at != std::string::npos; at = o.find("\nl ", at + 1)) ++lines;
  EXPECT_GT(lines, 4u);
  EXPECT_NE(r.err.find("structures by traversal"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("chord tolerance"), std::string::npos) << r.err;
  // The file is JSON (nlohmann parses it) and holds as many regions and curves per light as
  // the graph's own statistics say.
  const nlohmann::json doc = nlohmann::json::parse(j);
  ASSERT_FALSE(doc["lights"].empty());
  for (const auto& light : doc["lights"]) {
    size_t regions = 0, curves = 0;
    for (const auto& face : light["faces"]) {
      regions += face["regions"].size();
      curves += face["curves"].size();
      for (const auto& region : face["regions"])
        for (const auto& x : region["sample"]) EXPECT_TRUE(x.is_number()) << region;
    }
    EXPECT_EQ(regions, light["stats"]["regions"].get<size_t>());
    EXPECT_EQ(curves, light["stats"]["curves"].get<size_t>());
  }
  const CliResult bad = run_cli({"mesh", (kScenes / "single_occluder.gltf").string(), "--light", "7", "--stats"});
  EXPECT_EQ(bad.code, 1) << bad.err;
}
