// Scene preparation on plain geometry: weld the split vertices exporters write, merge
// coplanar adjacent triangles into polygonal faces, and index the edges between faces.
// Knows nothing of files or materials: a triangle's `group` is an opaque tag (the caller's
// material), and triangles merge only within one group.
#pragma once
#include <string>
#include <vector>
#include <array>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

/// Triangles as the loader reads them: three corner positions each, no sharing.
struct TriangleSoup {
  std::vector<std::array<Vec3, 3>> triangles;
  std::vector<int> group;   ///< per triangle; triangles of different groups never merge
};

/// Appends quad abcd (counter-clockwise seen from its front) as triangles abc, acd of `group`.
inline void add_quad(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, int group = 0) {
  s.triangles.push_back({a, b, c});
  s.group.push_back(group);
  s.triangles.push_back({a, c, d});
  s.group.push_back(group);
}

struct PolyhedraParams {
  /// Vertices closer than this × the scene's bounding-box diagonal are one vertex.
  double weld_tolerance = 1e-9;
  /// Adjacent triangles merge when the sine of the angle between their normals is below
  /// this and each lies within weld_tolerance × diagonal of the other's plane.
  double coplanar_tolerance = 1e-9;
  /// A patch of adjacent same-group triangles is one planar face when every corner lies
  /// within this × the patch's bounding-box diagonal of its fitted plane; its vertices are
  /// then moved onto that plane. 1e-5 covers positions written with six significant digits
  /// or as float32 (docs/planarity.md) and changes irradiance by about as little.
  double planarity_tolerance = 1e-5;
  /// Triangles whose area is below this × diagonal² are degenerate and dropped.
  double degenerate_area = 1e-14;
};

/// A planar polygonal face: boundary loops of vertex ids. Outer loops run counter-clockwise
/// about `normal` (right-hand rule), holes clockwise, so the region is the signed sum.
struct Face {
  std::vector<std::vector<int>> loops;
  Vec3 normal;                 ///< unit; the side the face is lit from and seen from
  double offset = 0;           ///< plane: dot(normal, x) == offset
  int group = 0;
  double area = 0;
  Box3 bounds;
  bool convex = false;         ///< a single convex loop (no holes)
  std::vector<std::array<int, 3>> triangles;  ///< the welded input triangles, same winding
  std::vector<int> source_triangles;          ///< indices into TriangleSoup::triangles
};

/// An undirected edge of the welded mesh with the faces whose boundary uses it.
struct Edge {
  int v0 = 0, v1 = 0;
  std::vector<int> faces;
  /// Not a real edge, casts nothing: all incident faces coplanar, or the edge lies inside
  /// another face (two of its triangles meet along it: the edge of two solids' coincident
  /// faces back to back, under their union's face merged across it).
  bool flat = false;
};

/// What planarity within export precision did (planar_patches.hpp).
struct PlanarityReport {
  int snapped_faces = 0;                   ///< faces planar only within the relaxed tolerance
  int moved_vertices = 0;
  double largest_deviation = 0;            ///< before: largest vertex distance from its face's plane / face diagonal
  double largest_correction = 0;           ///< largest vertex move (scene units)
  double largest_relative_correction = 0;  ///< largest move / the face's diagonal
  double largest_residual = 0;             ///< after: largest distance of a moved vertex from an incident plane
};

struct Polyhedra {
  std::vector<Vec3> vertices;
  std::vector<Face> faces;
  std::vector<Edge> edges;
  std::vector<int> triangle_face;        ///< per input triangle: its face, or -1 if dropped
  std::vector<int> dropped_triangles;    ///< degenerate input triangles
  int welded_corners = 0;                ///< input corners (3 per triangle)
  PlanarityReport planarity;
  Box3 bounds;
  double diagonal() const { return length(bounds.diagonal()); }
  Vec3 vertex(int face, int loop, int k) const { return vertices[faces[face].loops[loop][k]]; }
};

/// Welds, merges and indexes. Degenerate triangles are dropped (listed in
/// `dropped_triangles`), never an error: the caller decides whether to warn.
Polyhedra build_polyhedra(const TriangleSoup& soup, const PolyhedraParams& params = {});

/// Per edge: 1 when convex (each incident face lies below the other's plane), when its two
/// faces are coplanar with opposite normals (a line through it runs between them), or on
/// fewer or more than two faces; 0 when reflex. A line through a reflex edge always enters
/// its solid.
std::vector<char> convex_edges(const Polyhedra& mesh);

/// Signed area of a loop of 3D points about `normal` (positive: counter-clockwise).
double signed_area(const std::vector<Vec3>& loop, Vec3 normal);

}  // namespace penumbra
