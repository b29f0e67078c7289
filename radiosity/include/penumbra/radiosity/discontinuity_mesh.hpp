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
#include "penumbra/aspect/plane_frame.hpp"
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
  /// The error of an element is max |light − linear interpolation of its nodes| over its edge
  /// midpoints and centroid, divided by the largest light value seen anywhere in the scene.
  /// Base mesh first: split elements longer than base_edge × scene diagonal, using at most
  /// base_budget × max_elements elements.
  double base_edge = 1.0 / 12;
  double base_budget = 0.25;
  /// Grading of the base mesh toward the concave edges (two faces meeting each in front of the
  /// other: a box standing on the floor, a room's corners; on both faces): an element whose
  /// nearest vertex is at distance d from one aims at base_edge × clamp(d / grade_radius,
  /// grade_floor, 1), base_edge × scene diagonal, grade_radius × √(the scene's total face
  /// area) (a turned scene has another bounding box, the same areas). 0: no grading.
  double grade_radius = 0;
  double grade_floor = 0.5;
  /// Never split an edge shorter than this × scene diagonal (the light jumps across D0 curves
  /// and, without curves, across every shadow boundary: refinement must stop somewhere).
  double min_edge = 1e-4;
  /// Then shape: elements with an angle below min_angle (degrees) and edges longer than
  /// 4 × min_edge are split too, adding at most quality_budget × the elements so far.
  double min_angle = 20;
  double quality_budget = 0.3;
  /// Curve end points closer than this × scene diagonal to a face vertex or to another end
  /// point are moved onto it (their floating-point end points miss by roundings).
  double snap = 1e-9;
  /// Elements whose area is below this × their face's area are dropped (slivers between a
  /// constraint and a vertex a rounding off it; their total area is in MeshStats).
  double area_tolerance = 1e-12;
};

struct MeshStats {
  size_t nodes = 0, elements = 0, constraint_segments = 0, d0_duplicated_nodes = 0, refinement_steps = 0;
  double seconds = 0;
  size_t light_evaluations = 0, dropped_elements = 0, curves_dropped = 0;
  double dropped_area = 0;         ///< total area of the dropped slivers
  double max_error_estimate = 0;   ///< the largest element error left (relative, see MeshParams)
  double light_scale = 0;          ///< the largest light value seen (the error's denominator)
};

struct DiscontinuityMesh {
  std::vector<MeshNode> nodes;
  std::vector<MeshElement> elements;
  std::vector<std::vector<int>> face_elements;   ///< per polyhedra face: its elements
  double diagonal = 0;                            ///< the scene's bounding-box diagonal
  MeshStats stats;
};

/// `light(face, p)`: a scalar measure of the direct light at p on `face` (e.g. luminance of the
/// irradiance), used only to decide where to refine.
DiscontinuityMesh build_discontinuity_mesh(const Polyhedra& mesh, const std::vector<Curve>& curves,
                                           const std::function<double(int face, Vec3 p)>& light,
                                           const MeshParams& params);

/// "A point just inside an element", the one rule for where the light of a point on an
/// element's boundary (a corner, or an edge's midpoint) is evaluated — by the mesher's error
/// estimate, for the nodes' direct light, and by the solver's gathers (node_evaluation_points):
/// the fraction of the way from that point to the element's centroid, given `centroid_to_edges`
/// (the centroid's distance to the element's nearest edge) and the scene's `diagonal`. The
/// point then lies at least min(1e-7 × diagonal, 5% of centroid_to_edges) off the element's
/// edges through it, at most 5% of the way in:
/// - far enough from the edges, not merely from the corner: curves run along element edges,
///   and 1e-7 × diagonal is 100 times the σ-aspect graph's snap pixel (2^-30 × diagonal;
///   closer to a curve a region may be the neighbour's). In a needle along a D0 curve, 1e-7 ×
///   diagonal towards the centroid moves almost along the needle, and the light sampled there
///   is the other side's or the snap band's (DiscontinuityMesh.InterpolationWithinTolerance-
///   OnEveryScene, test_discontinuity_mesh.cpp, fails with that rule);
/// - close enough to stand for the vertex's value: at most 5% of the way (the
///   interpolation error the refinement aims at is 2%), and 1e-4 of the way wherever that is
///   already far enough (large elements), which is where the solver's gathers are measured
///   (test_indirect_reference.cpp; nearer, Cornell's image moves by up to 0.5% of a pixel
///   with no gain the reference can see).
/// Across a D0 curve each copy of a node so gets its own side's limit, and on a face's
/// boundary the face's own light (exactly on a face's edge the light can come out as that of
/// the grazing neighbour: 0 along the top edges of a block).
double just_inside_fraction(double centroid_to_edges, double diagonal);

/// Where to evaluate the light for corner `corner` of `element`: just_inside_fraction of the
/// way to its centroid.
Vec3 node_sample_point(const DiscontinuityMesh& dmesh, int element, int corner);

/// A plain quality mesh (similar-size triangles, no curves, no light) with about
/// `target_elements` elements over all faces, each face's share proportional to its area
/// (every face keeps at least its boundary's triangulation).
DiscontinuityMesh build_uniform_mesh(const Polyhedra& mesh, size_t target_elements);

/// The 2D frame of a face's plane used by the mesher and the locator: origin at the first
/// vertex of the first loop, u along its first edge, v = normal × u (so CCW in (u, v) is CCW
/// about the normal).
struct FaceFrame : PlaneFrame {
  static FaceFrame of(const Polyhedra& mesh, int face);
};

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
