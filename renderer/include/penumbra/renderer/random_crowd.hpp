// The randomized regression's scene: n boxes of random size (0.1–0.5 m a side), each turned
// by a random angle about a random axis, frame origins uniform in a 4 × 1.6 × 4 m volume above a
// 6 × 6 m floor, under a 1.6 m square light at y = 2.6 (material 1): they touch, cut through
// each other and the floor. Every fourth box brings a partner built in the same local frame
// that shares exactly (bit for bit: the same corner coordinates) one of its edges, one of
// its faces (whole or a part of it) or one corner — the non-manifold contacts that random
// placement never produces. The same n and seed give the same scene.
#pragma once
#include <cstdint>
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

Scene random_crowd(int n, uint64_t seed);

}  // namespace penumbra
