// Closed test scenes for the radiosity solvers (a furnace box, a room with a floating
// block) and a plain subdivided mesh of them, shared by the solver tests.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>
#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/radiosity/discontinuity_mesh.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra::testing {

// Two triangles for the quad a b c d, wound so that their normal is `normal`.
inline void add_quad(TriangleSoup& soup, Vec3 a, Vec3 b, Vec3 c, Vec3 d, Vec3 normal, int group) {
  if (dot(cross(b - a, c - a), normal) < 0) std::swap(b, d);
  soup.triangles.push_back({a, b, c});
  soup.triangles.push_back({a, c, d});
  soup.group.push_back(group);
  soup.group.push_back(group);
}

// An axis-aligned box lo..hi: faces pointing inwards (a room) or outwards (a block).
// `group(k)` gives face k's material: k = 0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z side.
template <class Group>
void add_box(TriangleSoup& soup, Vec3 lo, Vec3 hi, bool inward, Group group) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Vec3 corner[4];
      for (int k = 0; k < 4; ++k) {
        Vec3 p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[u] = (k == 1 || k == 2) ? hi[u] : lo[u];
        p[v] = (k >= 2) ? hi[v] : lo[v];
        corner[k] = p;
      }
      Vec3 n;
      n[axis] = (side ? 1.0 : -1.0) * (inward ? -1.0 : 1.0);
      add_quad(soup, corner[0], corner[1], corner[2], corner[3], n, group(2 * axis + side));
    }
}

inline Scene make_scene(const TriangleSoup& soup, std::vector<Material> materials) {
  Scene scene;
  scene.path = "test";
  scene.materials = std::move(materials);
  std::vector<std::string> names(soup.triangles.size(), "triangle");
  finish_scene(scene, soup, names);
  return scene;
}

// A plain test mesh: every face's welded triangles split `levels` times at their edge
// midpoints; nodes shared within a face (identical midpoints from both sides).
inline DiscontinuityMesh subdivided_mesh(const Polyhedra& mesh, int levels) {
  DiscontinuityMesh out;
  out.diagonal = mesh.diagonal();
  out.face_elements.resize(mesh.faces.size());
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    std::map<std::tuple<double, double, double>, int> ids;
    auto node = [&](Vec3 p) {
      auto [it, fresh] = ids.insert({{p.x, p.y, p.z}, int(out.nodes.size())});
      if (fresh) out.nodes.push_back({p, f});
      return it->second;
    };
    std::function<void(Vec3, Vec3, Vec3, int)> split = [&](Vec3 a, Vec3 b, Vec3 c, int level) {
      if (level == 0) {
        MeshElement e;
        e.nodes = {node(a), node(b), node(c)};
        e.face = f;
        e.area = 0.5 * length(cross(b - a, c - a));
        out.face_elements[f].push_back(int(out.elements.size()));
        out.elements.push_back(e);
        return;
      }
      const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
      split(a, ab, ca, level - 1);
      split(ab, b, bc, level - 1);
      split(ca, bc, c, level - 1);
      split(ab, bc, ca, level - 1);
    };
    for (const auto& t : mesh.faces[f].triangles)
      split(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], levels);
  }
  out.stats.nodes = out.nodes.size();
  out.stats.elements = out.elements.size();
  return out;
}

// The unit room with every wall emitting Le = 1 and reflecting ρ.
inline Scene furnace(double rho) {
  TriangleSoup soup;
  add_box(soup, {0, 0, 0}, {1, 1, 1}, true, [](int k) { return k; });
  std::vector<Material> mats(6);
  for (auto& m : mats) {
    m.reflectance = {rho, rho, rho};
    m.emission = {1, 1, 1};
  }
  return make_scene(soup, mats);
}

// A closed room (ρ = 0.5 walls) with a ceiling light (Le = 1) and a block floating just
// above the floor (resting on it would hide the floor under it and the block's bottom from
// everything: no longer one enclosure).
inline Scene closed_room_with_block() {
  TriangleSoup soup;
  add_box(soup, {0, 0, 0}, {1, 1, 1}, true, [](int) { return 0; });
  add_box(soup, {0.3, 0.05, 0.35}, {0.6, 0.4, 0.65}, false, [](int) { return 0; });
  const double y = 0.999;  // the light hangs just under the ceiling, facing down
  add_quad(soup, {0.35, y, 0.35}, {0.65, y, 0.35}, {0.65, y, 0.65}, {0.35, y, 0.65}, {0, -1, 0}, 1);
  std::vector<Material> mats(2);
  mats[0].reflectance = {0.5, 0.5, 0.5};
  mats[1].reflectance = {0.2, 0.2, 0.2};
  mats[1].emission = {1, 1, 1};
  return make_scene(soup, mats);
}

/// The mesh the closed room is solved on: conforming to its contact curves, `max_elements`
/// split evenly (the whole budget for the base size, no light refinement).
inline DiscontinuityMesh contact_mesh(const Scene& room, size_t max_elements) {
  MeshParams mp;
  mp.max_elements = max_elements;
  mp.base_budget = 1.0;
  mp.base_edge = 1e-4;
  return build_discontinuity_mesh(room.mesh, contact_curves(room.mesh), {}, mp);
}

}  // namespace penumbra::testing
