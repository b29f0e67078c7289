// The hierarchy hierarchical radiosity links between: a binary tree whose leaves are the
// elements of a mesh (discontinuity_mesh.hpp). Each face's elements are grouped bottom-up
// into one subtree (the face's root), and the faces' roots are grouped into clusters by a
// spatial hierarchy over the scene. Every node carries what the link refinement bounds the
// transport kernel with: area, centroid, a bounding sphere about the centroid and a normal
// cone (every surface normal below the node within `cone` radians of `axis`; 0 on a face).
#pragma once
#include <array>
#include <vector>
#include "penumbra/aspect/polyhedra.hpp"
#include "penumbra/radiosity/discontinuity_mesh.hpp"

namespace penumbra {

struct HierarchyNode {
  std::array<int, 2> children{-1, -1};  ///< both -1 on a leaf
  int parent = -1;
  int face = -1;       ///< the polyhedra face when every leaf below lies on one face, else -1 (a cluster)
  int element = -1;    ///< a leaf: its mesh element, else -1
  int begin = 0, end = 0;  ///< the leaves below, as a range of Hierarchy::order
  double area = 0;
  Vec3 centroid;       ///< area-weighted (on the face's plane for a node of one face)
  double radius = 0;   ///< every point below lies within this of the centroid
  Vec3 axis;           ///< normal cone axis (unit)
  double cone = 0;     ///< normal cone half-angle, radians (π: any direction)
  bool leaf() const { return children[0] < 0; }
};

struct Hierarchy {
  std::vector<HierarchyNode> nodes;  ///< parents before their children (pre-order)
  int root = -1;
  std::vector<int> order;            ///< mesh elements; node n's leaves are order[begin, end)
  std::vector<int> leaf_of_element;  ///< mesh element → its leaf node (-1 for elements of zero area)
  std::vector<double> area_prefix;   ///< area_prefix[k] = Σ areas of order[0, k) (area sampling)
  size_t face_roots = 0, clusters = 0;
};

/// Groups each face's elements by recursive median splits of their centroids along the
/// widest axis, then the face roots the same way into clusters.
Hierarchy build_hierarchy(const Polyhedra& polyhedra, const DiscontinuityMesh& mesh);

}  // namespace penumbra
