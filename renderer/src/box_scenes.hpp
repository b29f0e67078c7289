// Private to renderer/src: what the procedural box scenes (random_boxes, box_stack,
// random_crowd) are built from: boxes (of add_quad, aspect/polyhedra.hpp) and two materials.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "penumbra/renderer/scene.hpp"

namespace penumbra::box_scenes {

/// The box [x0, x1] × [y0, y1] × [z0, z1] in the coordinates of `P` (local → world; a proper
/// rotation or none), faces outward (counter-clockwise seen from outside), group 0.
template <class Corner>
void box(TriangleSoup& s, const Corner& P, double x0, double x1, double y0, double y1, double z0, double z1) {
  add_quad(s, P(x0, y1, z0), P(x0, y1, z1), P(x1, y1, z1), P(x1, y1, z0), 0);  // top
  add_quad(s, P(x0, y0, z0), P(x1, y0, z0), P(x1, y0, z1), P(x0, y0, z1), 0);  // bottom
  add_quad(s, P(x0, y0, z1), P(x1, y0, z1), P(x1, y1, z1), P(x0, y1, z1), 0);  // +z
  add_quad(s, P(x1, y0, z0), P(x0, y0, z0), P(x0, y1, z0), P(x1, y1, z0), 0);  // -z
  add_quad(s, P(x1, y0, z1), P(x1, y0, z0), P(x1, y1, z0), P(x1, y1, z1), 0);  // +x
  add_quad(s, P(x0, y0, z0), P(x0, y0, z1), P(x0, y1, z1), P(x0, y1, z0), 0);  // -x
}

/// A one-sided untextured material.
inline Material plain_material(std::string name, Rgb reflectance, Rgb emission = {}) {
  Material m;
  m.name = std::move(name);
  m.reflectance = reflectance;
  m.emission = emission;
  return m;
}

/// The scene of `s`: group 0 white (reflectance 0.7), group 1 the light (radiance 10).
inline Scene make_scene(const TriangleSoup& s, std::string path) {
  Scene scene;
  scene.path = std::move(path);
  scene.materials = {plain_material("white", {0.7, 0.7, 0.7}), plain_material("light", {0, 0, 0}, {10, 10, 10})};
  std::vector<std::string> names(s.triangles.size(), "box");
  finish_scene(scene, s, names);
  return scene;
}

}  // namespace penumbra::box_scenes
