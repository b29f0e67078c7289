// The smooth-model benchmark scene: a geodesic sphere (an icosahedron whose triangles are
// split in four `subdivisions` times and pushed onto the sphere: 20 · 4^s triangles, every
// edge convex, no two faces coplanar) of radius 0.6 m centred 1.2 m above a 6 × 6 m floor,
// under a 1 m square light at y = 3 (material 1), as box_stack.hpp's floor and light.
#pragma once
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

Scene geodesic_sphere(int subdivisions);

}  // namespace penumbra
