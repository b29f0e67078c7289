// Planarity within export precision: which adjacent triangles form one planar face, and
// moving the vertices of such faces onto their fitted planes.
//
// Files store positions as float32 or with six significant digits, so a face modelled flat
// is flat only to about 1e-7..1e-6 of its size (see docs/planarity.md for the numbers). A
// patch whose every vertex lies within `tolerance` × its bounding-box diagonal of the
// patch's fitted plane is one planar face; its vertices are then projected onto the plane
// so that everything downstream (light polygons, Lambert's closed form, the σ-aspect graph)
// sees an exactly planar polygon up to rounding.
#pragma once
#include <array>
#include <vector>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

/// Triangle adjacency as build_polyhedra sees it: the neighbours a triangle may merge with
/// (shared edge traversed the other way, same group).
using TriangleNeighbours = std::vector<std::vector<int>>;

/// Grows planar patches over `neighbours`: a triangle joins a patch when its corners lie
/// within max(tolerance × diagonal(patch ∪ triangle), floor_distance) of the patch's
/// area-weighted plane and it faces the same way. A grown patch that is not planar within
/// the same bound at the end (its plane drifted) is split back into `strict_patch`'s
/// components. Returns a patch id per triangle (-1 for dead ones).
std::vector<int> grow_planar_patches(const std::vector<Vec3>& vertices,
                                     const std::vector<std::array<int, 3>>& triangles,
                                     const std::vector<bool>& alive, const TriangleNeighbours& neighbours,
                                     const std::vector<int>& strict_patch, double tolerance,
                                     double floor_distance);

/// A plane dot(normal, x) == offset.
struct Plane {
  Vec3 normal;
  double offset = 0;
};

struct PlaneSnapStats {
  int moved_vertices = 0;
  double largest_correction = 0;           ///< largest vertex move (absolute)
  double largest_relative_correction = 0;  ///< largest move / its face's diagonal
  double largest_residual = 0;             ///< largest distance left from an incident plane
};

/// Moves every vertex of a face in `snap` onto the planes of all faces using it: the
/// smallest move δ with n_i·(x+δ) = d_i for every incident plane i (least squares through
/// the pseudo-inverse of Σ n_i n_iᵀ; directions where the planes are nearly parallel,
/// eigenvalue below 1e-4, are left alone). `face_vertices[f]` lists the vertex ids of face
/// f, `face_diagonal[f]` its size.
PlaneSnapStats snap_to_planes(std::vector<Vec3>& vertices, const std::vector<Plane>& planes,
                              const std::vector<std::vector<int>>& face_vertices,
                              const std::vector<double>& face_diagonal, const std::vector<bool>& snap);

}  // namespace penumbra
