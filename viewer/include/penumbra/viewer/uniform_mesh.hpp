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
// The viewer's lit mesh starts from it and merges triangles back where the light is linear
// (coarsen_where_linear; `--tolerance 0` keeps it uniform).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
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
  /// Subdivision levels per face: of the uniform grid (after coarsen_where_linear, the
  /// finest level its elements come from).
  std::vector<int> face_level;
  int capped_faces = 0;                             ///< faces that hit max_level

  size_t face_count() const { return face_level.size(); }
};

/// The grid of one input triangle (a, b, c) of a face at resolution n = 2^level: the vertex
/// id of grid point (i, j) — barycentric ((n − i − j) a + i b + j c) / n — for i, j ≥ 0,
/// i + j ≤ n. Grids of triangles sharing an edge share the vertices on it.
struct TriangleGrid {
  uint32_t face = 0;
  int n = 1;
  std::vector<uint32_t> ids;   ///< row j holds n − j + 1 ids, rows one after another
  static size_t row_start(int n, int j) { return size_t(j) * size_t(2 * n + 3 - j) / 2; }
  uint32_t at(int i, int j) const { return ids[row_start(n, j) + size_t(i)]; }
};

/// Refines every face of `mesh` so that each element edge is shorter than `max_edge`,
/// with at most `max_level` subdivision levels per face (4^max_level elements per input
/// triangle; faces that would need more are counted in capped_faces). If `grids` is given
/// it receives the grid of every input triangle, faces in order.
UniformMesh refine_uniformly(const Polyhedra& mesh, double max_edge, int max_level = 10,
                             std::vector<TriangleGrid>* grids = nullptr);

/// Whether an element with corners (a, b, c) may stand for the fine grid vertex v inside
/// it, v being at barycentric (wa, wb, wc) of the element: true when the value linearly
/// interpolated from a, b and c is close enough to v's own.
using LinearEnough = std::function<bool(uint32_t v, uint32_t a, uint32_t b, uint32_t c, double wa, double wb, double wc)>;

/// Adaptive coarsening of a uniform mesh (with its grids from refine_uniformly): each input
/// triangle becomes a quadtree of midpoint subdivision, an element kept whole wherever
/// `ok` holds for every fine vertex it covers and split toward the fine grid elsewhere.
/// Leaves are balanced (neighbours differ by at most one level along an edge) and closed
/// red-green style (a leaf with k split neighbours is cut into k + 1 triangles through the
/// midpoints they use), so the elements of a face stay conforming: no T-junctions. The
/// vertices kept are a subset of the fine ones, renumbered in order; `kept` (if given)
/// receives, for each new vertex, its id in `fine`.
UniformMesh coarsen_where_linear(const UniformMesh& fine, const std::vector<TriangleGrid>& grids,
                                 const LinearEnough& ok, std::vector<uint32_t>* kept = nullptr);

/// The unique edges of the elements (each face's edges once; faces share none), for the
/// wireframe overlay.
std::vector<std::array<uint32_t, 2>> element_edges(const UniformMesh& mesh);

}  // namespace penumbra
