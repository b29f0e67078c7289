// Small scenes built in code for the viewer's unit tests, with answers in closed form.
#pragma once
#include <string>
#include <vector>
#include "penumbra/renderer/scene.hpp"

namespace penumbra::testing_fixtures {

// A w × w floor (reflectance 0.5, y = 0, facing up) under a w × w light of radiance L at
// height h directly above it (facing down): every floor point sees the whole light, and
// its form factor is a sum of four corner rectangles (radiosity/lambert.hpp).
inline Scene floor_under_light(double w = 1.0, double h = 1.0, double L = 2.0) {
  Scene scene;
  scene.path = "floor_under_light (built in code)";
  scene.materials.resize(2);
  scene.materials[0].name = "white";
  scene.materials[0].reflectance = {0.5, 0.5, 0.5};
  scene.materials[1].name = "light";
  scene.materials[1].reflectance = {0, 0, 0};
  scene.materials[1].emission = {L, L, L};
  TriangleSoup soup;
  const Vec3 f00{0, 0, 0}, f10{w, 0, 0}, f11{w, 0, w}, f01{0, 0, w};
  // CCW about +y seen from above: (0,0,0) → (0,0,w) → (w,0,w) is counter-clockwise about +y.
  soup.triangles.push_back({f00, f01, f11});
  soup.triangles.push_back({f00, f11, f10});
  soup.group = {0, 0};
  const Vec3 l00{0, h, 0}, l10{w, h, 0}, l11{w, h, w}, l01{0, h, w};
  soup.triangles.push_back({l00, l10, l11});   // CCW about −y
  soup.triangles.push_back({l00, l11, l01});
  soup.group.push_back(1);
  soup.group.push_back(1);
  finish_scene(scene, soup, {"floor 0", "floor 1", "light 0", "light 1"});
  scene.camera = default_camera(scene.mesh.bounds);
  return scene;
}

}  // namespace penumbra::testing_fixtures
