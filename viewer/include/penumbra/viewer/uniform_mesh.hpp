// Uniform refinement of the scene's polygonal faces into small triangles (elements).
//
// Each face's triangles are split by repeated midpoint subdivision — k levels make the
// regular grid of 4^k triangles per input triangle — with one level k per face, the
// smallest that makes every element edge shorter than the target length. One level per
// face means neighbouring triangles of a face split their shared edge at the same points,
// so elements of a face share vertices and the mesh is conforming inside the face (no
// T-junctions, no cracks). Vertices are never shared between faces: each face keeps its
// own flat normal, and light may be discontinuous across a face's boundary.
//
// This is the mesh the viewer shows until the discontinuity-conforming mesh of the
// radiosity module exists (DESIGN.md: triangulated arrangements of discontinuity curves).
#pragma once
#include <array>
#include <cstdint>
#include <vector>
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct UniformMesh {
  std::vector<Vec3> positions;                      ///< on the faces' planes
  std::vector<uint32_t> vertex_face;                ///< per vertex: its face
  std::vector<std::array<uint32_t, 3>> triangles;   ///< CCW about the face's normal
  /// Per face f: its vertices are [face_first_vertex[f], face_first_vertex[f + 1]) and its
  /// elements [face_first_triangle[f], face_first_triangle[f + 1]).
  std::vector<uint32_t> face_first_vertex, face_first_triangle;
  std::vector<int> face_level;                      ///< subdivision levels per face
  int capped_faces = 0;                             ///< faces that hit max_level

  size_t face_count() const { return face_level.size(); }
};

/// Refines every face of `mesh` so that each element edge is shorter than `max_edge`,
/// with at most `max_level` subdivision levels per face (4^max_level elements per input
/// triangle; faces that would need more are counted in capped_faces).
UniformMesh refine_uniformly(const Polyhedra& mesh, double max_edge, int max_level = 10);

/// The unique edges of the elements (each face's edges once; faces share none), for the
/// wireframe overlay.
std::vector<std::array<uint32_t, 2>> element_edges(const UniformMesh& mesh);

}  // namespace penumbra
