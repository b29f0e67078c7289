#include "penumbra/radiosity/hierarchy.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace penumbra {
namespace {

// The tree is built bottom-up into a scratch array (children before parents), then
// renumbered in pre-order so that a push (parents first) and a pull (children first) are
// plain forward and backward passes.
struct Builder {
  const Polyhedra& polyhedra;
  const DiscontinuityMesh& mesh;
  std::vector<HierarchyNode> nodes;

  int leaf(int e) {
    const MeshElement& el = mesh.elements[e];
    HierarchyNode n;
    n.element = e;
    n.face = el.face;
    n.area = el.area;
    const Vec3 a = mesh.nodes[el.nodes[0]].position, b = mesh.nodes[el.nodes[1]].position,
               c = mesh.nodes[el.nodes[2]].position;
    n.centroid = (1.0 / 3) * (a + b + c);
    n.radius = std::max({length(a - n.centroid), length(b - n.centroid), length(c - n.centroid)});
    n.axis = polyhedra.faces[el.face].normal;
    n.cone = 0;
    nodes.push_back(n);
    return int(nodes.size()) - 1;
  }

  int join(int a, int b) {
    const HierarchyNode &x = nodes[a], &y = nodes[b];
    HierarchyNode n;
    n.children = {a, b};
    n.face = x.face == y.face ? x.face : -1;
    n.area = x.area + y.area;
    n.centroid = n.area > 0 ? (x.area / n.area) * x.centroid + (y.area / n.area) * y.centroid
                            : 0.5 * (x.centroid + y.centroid);
    n.radius = std::max(length(x.centroid - n.centroid) + x.radius, length(y.centroid - n.centroid) + y.radius);
    if (n.face >= 0) {
      n.axis = x.axis;
      n.cone = 0;
    } else {
      const Vec3 sum = x.area * x.axis + y.area * y.axis;
      if (length(sum) < 1e-9 * (x.area + y.area)) {
        n.axis = x.axis;
        n.cone = std::numbers::pi;
      } else {
        n.axis = normalize(sum);
        auto angle = [&](Vec3 v) { return std::acos(std::clamp(dot(n.axis, v), -1.0, 1.0)); };
        n.cone = std::min(std::numbers::pi, std::max(angle(x.axis) + x.cone, angle(y.axis) + y.cone));
      }
    }
    nodes.push_back(n);
    return int(nodes.size()) - 1;
  }

  // Median split of items[lo, hi) by centroid along the widest axis of their centroids.
  int group(std::vector<int>& items, size_t lo, size_t hi) {
    if (hi - lo == 1) return items[lo];
    Box3 box;
    for (size_t i = lo; i < hi; ++i) box.extend(nodes[items[i]].centroid);
    const Vec3 d = box.diagonal();
    const int axis = d.x >= d.y && d.x >= d.z ? 0 : d.y >= d.z ? 1 : 2;
    const size_t mid = lo + (hi - lo) / 2;
    std::nth_element(items.begin() + lo, items.begin() + mid, items.begin() + hi,
                     [&](int a, int b) { return nodes[a].centroid[axis] < nodes[b].centroid[axis]; });
    const int left = group(items, lo, mid);
    const int right = group(items, mid, hi);
    return join(left, right);
  }
};

}  // namespace

Hierarchy build_hierarchy(const Polyhedra& polyhedra, const DiscontinuityMesh& mesh) {
  Builder b{polyhedra, mesh, {}};
  b.nodes.reserve(2 * mesh.elements.size());
  std::vector<int> face_roots;
  for (size_t f = 0; f < mesh.face_elements.size(); ++f) {
    std::vector<int> leaves;
    for (int e : mesh.face_elements[f])
      if (mesh.elements[e].area > 0) leaves.push_back(b.leaf(e));
    if (!leaves.empty()) face_roots.push_back(b.group(leaves, 0, leaves.size()));
  }
  Hierarchy h;
  h.face_roots = face_roots.size();
  h.leaf_of_element.assign(mesh.elements.size(), -1);
  if (face_roots.empty()) return h;
  const int scratch_root = b.group(face_roots, 0, face_roots.size());

  // Pre-order renumbering; leaves in visiting order form Hierarchy::order.
  h.nodes.reserve(b.nodes.size());
  std::vector<std::pair<int, int>> stack{{scratch_root, -1}};  // scratch index, new parent
  while (!stack.empty()) {
    const auto [s, parent] = stack.back();
    stack.pop_back();
    const int id = int(h.nodes.size());
    h.nodes.push_back(b.nodes[s]);
    HierarchyNode& n = h.nodes.back();
    n.parent = parent;
    if (parent >= 0) {
      HierarchyNode& p = h.nodes[parent];
      p.children[p.children[0] == -2 ? 0 : 1] = id;
    }
    if (n.leaf()) continue;
    const auto kids = n.children;
    n.children = {-2, -2};  // filled in as the children are numbered
    stack.push_back({kids[1], id});
    stack.push_back({kids[0], id});
  }
  h.root = 0;
  // Leaf ranges: a reverse pass (children after parents) accumulates them.
  for (int i = 0; i < int(h.nodes.size()); ++i) {
    HierarchyNode& n = h.nodes[i];
    if (!n.leaf()) continue;
    n.begin = int(h.order.size());
    n.end = n.begin + 1;
    h.order.push_back(n.element);
    h.leaf_of_element[n.element] = i;
  }
  for (int i = int(h.nodes.size()) - 1; i >= 0; --i) {
    HierarchyNode& n = h.nodes[i];
    if (n.leaf()) continue;
    n.begin = h.nodes[n.children[0]].begin;
    n.end = h.nodes[n.children[1]].end;
    if (n.face < 0) ++h.clusters;
  }
  h.area_prefix.assign(h.order.size() + 1, 0);
  for (size_t k = 0; k < h.order.size(); ++k) h.area_prefix[k + 1] = h.area_prefix[k] + mesh.elements[h.order[k]].area;
  return h;
}

}  // namespace penumbra
