// Uniform refinement: element edges below the target, faces tiled exactly, elements of a
// face conforming (no T-junctions), vertices never shared between faces.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/viewer/uniform_mesh.hpp"

using namespace penumbra;

namespace {

const std::string kCornell = PENUMBRA_SOURCE_DIR "/scenes/cornell.gltf";

double longest_input_edge(const Polyhedra& poly, const Face& f) {
  double longest = 0;
  for (const auto& t : f.triangles)
    for (int e = 0; e < 3; ++e) longest = std::max(longest, length(poly.vertices[t[(e + 1) % 3]] - poly.vertices[t[e]]));
  return longest;
}

}  // namespace

TEST(UniformMesh, EveryElementEdgeIsShorterThanTheTargetAtTheSmallestLevel) {
  const Scene scene = load_gltf(kCornell);
  for (double target : {0.3, 0.05, scene.mesh.diagonal() / 64}) {
    const UniformMesh m = refine_uniformly(scene.mesh, target);
    EXPECT_EQ(m.capped_faces, 0);
    for (const auto& t : m.triangles)
      for (int e = 0; e < 3; ++e) EXPECT_LT(length(m.positions[t[(e + 1) % 3]] - m.positions[t[e]]), target);
    // One level fewer would not do (the level is the smallest that works).
    for (size_t f = 0; f < m.face_count(); ++f) {
      if (m.face_level[f] == 0) continue;
      EXPECT_GE(longest_input_edge(scene.mesh, scene.mesh.faces[f]) / double(1 << (m.face_level[f] - 1)), target);
    }
  }
}

TEST(UniformMesh, ElementsTileEachFaceWithItsWinding) {
  const Scene scene = load_gltf(kCornell);
  const UniformMesh m = refine_uniformly(scene.mesh, 0.04);
  ASSERT_EQ(m.face_count(), scene.mesh.faces.size());
  for (size_t f = 0; f < m.face_count(); ++f) {
    const Face& face = scene.mesh.faces[f];
    double area = 0;
    for (uint32_t t = m.face_first_triangle[f]; t < m.face_first_triangle[f + 1]; ++t) {
      const auto& tri = m.triangles[t];
      const Vec3 n = cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]);
      EXPECT_GT(dot(n, face.normal), 0) << "element " << t << " of face " << f << " is wound backwards";
      area += 0.5 * length(n);
    }
    EXPECT_NEAR(area, face.area, 1e-12 * std::max(1.0, face.area)) << "face " << f;
  }
}

TEST(UniformMesh, VerticesBelongToOneFaceAndLieOnItsPlane) {
  const Scene scene = load_gltf(kCornell);
  const UniformMesh m = refine_uniformly(scene.mesh, 0.04);
  for (size_t f = 0; f < m.face_count(); ++f) {
    const Face& face = scene.mesh.faces[f];
    for (uint32_t v = m.face_first_vertex[f]; v < m.face_first_vertex[f + 1]; ++v) {
      EXPECT_EQ(m.vertex_face[v], f);
      EXPECT_NEAR(dot(face.normal, m.positions[v]), face.offset, 1e-9);
    }
    for (uint32_t t = m.face_first_triangle[f]; t < m.face_first_triangle[f + 1]; ++t)
      for (uint32_t v : m.triangles[t]) {
        EXPECT_GE(v, m.face_first_vertex[f]);
        EXPECT_LT(v, m.face_first_vertex[f + 1]);
      }
  }
}

// Within a face, the elements form a triangulated disk: no duplicate vertices, every edge
// on one or two elements, and Euler's V − E + T = 1 — a T-junction (a vertex on an edge
// of a neighbour that does not use it) would break it.
TEST(UniformMesh, ElementsOfAFaceAreConforming) {
  const Scene scene = load_gltf(kCornell);
  const UniformMesh m = refine_uniformly(scene.mesh, 0.03);
  for (size_t f = 0; f < m.face_count(); ++f) {
    ASSERT_EQ(scene.mesh.faces[f].loops.size(), 1u) << "the Cornell box has no holes";
    std::set<std::array<double, 3>> seen;
    for (uint32_t v = m.face_first_vertex[f]; v < m.face_first_vertex[f + 1]; ++v) {
      const Vec3 p = m.positions[v];
      EXPECT_TRUE(seen.insert({p.x, p.y, p.z}).second) << "duplicate vertex in face " << f;
    }
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (uint32_t t = m.face_first_triangle[f]; t < m.face_first_triangle[f + 1]; ++t)
      for (int e = 0; e < 3; ++e) {
        const uint32_t a = m.triangles[t][e], b = m.triangles[t][(e + 1) % 3];
        ++uses[{std::min(a, b), std::max(a, b)}];
      }
    for (const auto& [edge, n] : uses) EXPECT_LE(n, 2);
    const long long V = m.face_first_vertex[f + 1] - m.face_first_vertex[f];
    const long long T = m.face_first_triangle[f + 1] - m.face_first_triangle[f];
    EXPECT_EQ(V - (long long)uses.size() + T, 1) << "face " << f;
  }
}

TEST(UniformMesh, ElementEdgesListsEachEdgeOnce) {
  const Scene scene = load_gltf(kCornell);
  const UniformMesh m = refine_uniformly(scene.mesh, 0.1);
  const auto edges = element_edges(m);
  std::set<std::array<uint32_t, 2>> unique(edges.begin(), edges.end());
  EXPECT_EQ(unique.size(), edges.size());
  // Per face V − E + T = 1, summed over the faces.
  EXPECT_EQ((long long)m.positions.size() - (long long)edges.size() + (long long)m.triangles.size(),
            (long long)m.face_count());
}

TEST(UniformMesh, LevelIsCappedAndCounted) {
  const Scene scene = load_gltf(kCornell);
  const UniformMesh m = refine_uniformly(scene.mesh, 1e-3, 2);
  EXPECT_EQ(m.capped_faces, int(scene.mesh.faces.size()));
  for (int level : m.face_level) EXPECT_EQ(level, 2);
  EXPECT_EQ(m.triangles.size(), 16 * 2 * scene.mesh.faces.size());   // two input triangles a face
}

TEST(UniformMesh, RejectsANonPositiveTarget) {
  const Scene scene = load_gltf(kCornell);
  EXPECT_THROW(refine_uniformly(scene.mesh, 0), std::invalid_argument);
}
