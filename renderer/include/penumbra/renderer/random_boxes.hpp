// The scaling scene of the benchmarks and tests: n boxes (random size, yaw and height; a
// third resting on the floor) on a 6 × 6 m floor under a 1 m square light at y = 3, the light
// as material 1. The same n and seed give the same scene.
#pragma once
#include <cstdint>
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

Scene random_boxes(int n, uint64_t seed);

}  // namespace penumbra
