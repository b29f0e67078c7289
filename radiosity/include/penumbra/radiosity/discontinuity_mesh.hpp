// A mesh of every face that conforms to the discontinuity curves of the σ-aspect graphs:
// per face a CGAL constrained Delaunay triangulation with every curve as a constraint,
// refined where the direct light varies (an error estimate of linear interpolation), within
// an element budget. Nodes are shared across D1/D2 curves (the light is continuous there)
// and duplicated across D0 curves (contact: the light jumps), so shadows stay sharp.
// Interpolation over an element is linear in its three nodes.
#pragma once
#include <array>
#include <functional>
#include <memory>
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct MeshNode {
  Vec3 position;
  int face = -1;
};

struct MeshElement {
  std::array<int, 3> nodes{};   ///< counter-clockwise about the face's normal
  int face = -1;
  double area = 0;
};

struct MeshParams {
  size_t max_elements = 20000;    ///< budget over all faces
  double tolerance = 0.02;        ///< refine while linear interpolation misses the light by more (relative)
  bool conform_to_curves = true;  ///< false: ignore the curves (a plain mesh, for comparison)
};

struct MeshStats {
  size_t nodes = 0, elements = 0, constraint_segments = 0, d0_duplicated_nodes = 0, refinement_steps = 0;
  double seconds = 0;
};

struct DiscontinuityMesh {
  std::vector<MeshNode> nodes;
  std::vector<MeshElement> elements;
  std::vector<std::vector<int>> face_elements;   ///< per polyhedra face: its elements
  MeshStats stats;
};

/// `light(face, p)`: a scalar measure of the direct light at p on `face` (e.g. luminance of the
/// irradiance), used only to decide where to refine.
DiscontinuityMesh build_discontinuity_mesh(const Polyhedra& mesh, const std::vector<Curve>& curves,
                                           const std::function<double(int face, Vec3 p)>& light,
                                           const MeshParams& params);

/// Finds the element of a face containing a point, with barycentric coordinates.
class MeshLocator {
 public:
  MeshLocator(const Polyhedra& mesh, const DiscontinuityMesh& dmesh);
  ~MeshLocator();
  MeshLocator(MeshLocator&&) noexcept;
  /// The element of `face` containing p (the nearest one when p lies a rounding outside),
  /// or -1 when the face has no elements; writes p's barycentric coordinates in it.
  int locate(int face, Vec3 p, std::array<double, 3>& barycentric) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra
