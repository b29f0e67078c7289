// Uniform refinement: element edges below the target, faces tiled exactly, elements of a
// face conforming (no T-junctions), vertices never shared between faces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// Adaptive coarsening: the quadtree merges where the criterion allows, and whatever it
// merges, the elements of a face stay a conforming triangulated disk with its winding.
namespace {

struct Checked {
  size_t fine_triangles = 0;
  UniformMesh mesh;
  std::vector<uint32_t> kept;
};

Checked coarsen_cornell(double max_edge, const LinearEnough& ok) {
  const Scene scene = load_gltf(kCornell);
  std::vector<TriangleGrid> grids;
  const UniformMesh fine = refine_uniformly(scene.mesh, max_edge, 10, &grids);
  Checked c;
  c.fine_triangles = fine.triangles.size();
  c.mesh = coarsen_where_linear(fine, grids, ok, &c.kept);
  EXPECT_EQ(c.kept.size(), c.mesh.positions.size());
  for (size_t v = 0; v < c.kept.size(); ++v) {
    EXPECT_TRUE(c.mesh.positions[v] == fine.positions[c.kept[v]]);
    EXPECT_EQ(c.mesh.vertex_face[v], fine.vertex_face[c.kept[v]]);
    if (v > 0) {
      EXPECT_LT(c.kept[v - 1], c.kept[v]);   // renumbered in order
    }
  }
  return c;
}

// Conforming disk per face (V − E + T = 1, each edge on one or two elements, every vertex
// used), winding kept, area exact.
void expect_conforming(const Scene& scene, const UniformMesh& m) {
  ASSERT_EQ(m.face_count(), scene.mesh.faces.size());
  for (size_t f = 0; f < m.face_count(); ++f) {
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    std::set<uint32_t> used;
    double area = 0;
    for (uint32_t t = m.face_first_triangle[f]; t < m.face_first_triangle[f + 1]; ++t) {
      const auto& tri = m.triangles[t];
      const Vec3 n = cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]);
      EXPECT_GT(dot(n, scene.mesh.faces[f].normal), 0) << "element " << t << " of face " << f << " is wound backwards";
      area += 0.5 * length(n);
      for (int e = 0; e < 3; ++e) {
        const uint32_t a = tri[e], b = tri[(e + 1) % 3];
        EXPECT_GE(a, m.face_first_vertex[f]);
        EXPECT_LT(a, m.face_first_vertex[f + 1]);
        ++uses[{std::min(a, b), std::max(a, b)}];
        used.insert(a);
      }
    }
    EXPECT_NEAR(area, scene.mesh.faces[f].area, 1e-12 * std::max(1.0, scene.mesh.faces[f].area)) << "face " << f;
    for (const auto& [edge, n] : uses) EXPECT_LE(n, 2) << "face " << f;
    const long long V = m.face_first_vertex[f + 1] - m.face_first_vertex[f];
    const long long T = m.face_first_triangle[f + 1] - m.face_first_triangle[f];
    EXPECT_EQ(used.size(), size_t(V)) << "face " << f << " keeps a vertex no element uses";
    EXPECT_EQ(V - (long long)uses.size() + T, 1) << "face " << f << " has a T-junction";
  }
}

}  // namespace

TEST(CoarsenWhereLinear, EverythingLinearGivesBackTheInputTriangles) {
  const Scene scene = load_gltf(kCornell);
  const Checked c = coarsen_cornell(0.03, [](auto...) { return true; });
  EXPECT_EQ(c.mesh.triangles.size(), 2 * scene.mesh.faces.size());
  EXPECT_EQ(c.mesh.positions.size(), 4 * scene.mesh.faces.size());
  expect_conforming(scene, c.mesh);
}

TEST(CoarsenWhereLinear, NothingLinearKeepsTheUniformMesh) {
  const Scene scene = load_gltf(kCornell);
  const Checked c = coarsen_cornell(0.03, [](auto...) { return false; });
  EXPECT_EQ(c.mesh.triangles.size(), c.fine_triangles);
  expect_conforming(scene, c.mesh);
}

// A field with a kink along a line and a jump along another: merged elements may not
// straddle either, so the mesh is graded from the fine grid there to large elements far
// away — with green closures between levels, still conforming — and reproduces the field
// exactly at every fine vertex.
TEST(CoarsenWhereLinear, GradedMeshIsConformingAndExactWhereItMerges) {
  const Scene scene = load_gltf(kCornell);
  std::vector<TriangleGrid> grids;
  const UniformMesh fine = refine_uniformly(scene.mesh, 0.02, 10, &grids);
  auto field = [](Vec3 p) { return std::fabs(p.x - 0.31) + (p.z > 0.23 ? 1.0 : 0.0) + 0.5 * p.y; };
  std::vector<double> value(fine.positions.size());
  for (size_t v = 0; v < value.size(); ++v) value[v] = field(fine.positions[v]);
  const LinearEnough ok = [&](uint32_t v, uint32_t a, uint32_t b, uint32_t c, double wa, double wb, double wc) {
    return std::fabs(wa * value[a] + wb * value[b] + wc * value[c] - value[v]) <= 1e-9;
  };
  std::vector<uint32_t> kept;
  const UniformMesh m = coarsen_where_linear(fine, grids, ok, &kept);
  std::printf("%zu fine elements merged into %zu\n", fine.triangles.size(), m.triangles.size());
  EXPECT_LT(m.triangles.size(), fine.triangles.size() / 3);
  EXPECT_GT(m.triangles.size(), 2 * scene.mesh.faces.size());
  expect_conforming(scene, m);
  // Every fine vertex lies in an element of its face whose interpolation gives its value.
  for (size_t v = 0; v < fine.positions.size(); ++v) {
    const uint32_t f = fine.vertex_face[v];
    const Vec3 n = scene.mesh.faces[f].normal, p = fine.positions[v];
    bool found = false;
    for (uint32_t t = m.face_first_triangle[f]; t < m.face_first_triangle[f + 1] && !found; ++t) {
      const auto& tri = m.triangles[t];
      const Vec3 a = m.positions[tri[0]], b = m.positions[tri[1]], c = m.positions[tri[2]];
      const double area = dot(cross(b - a, c - a), n);
      const double wa = dot(cross(c - b, p - b), n) / area, wb = dot(cross(a - c, p - c), n) / area,
                   wc = dot(cross(b - a, p - a), n) / area;
      if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
      found = true;
      EXPECT_NEAR(wa * value[kept[tri[0]]] + wb * value[kept[tri[1]]] + wc * value[kept[tri[2]]], value[v], 1e-8)
          << "fine vertex " << v << " of face " << f;
    }
    EXPECT_TRUE(found) << "fine vertex " << v << " outside every element of its face";
  }
}
