// The box-stack benchmark scene: `layers` layers of k × k axis-aligned boxes (6 faces each)
// floating above a 6 × 6 m floor under a 1 m square light at y = 3 (material 1), as in the
// issue's discontinuity-meshing comparisons: 1,200 / 3,072 / 4,800 / 6,912 box faces are
// 2 layers of k = 10 / 16 / 20 / 24. Boxes fill half of each grid cell, layer i's bottom at
// 0.4 + 0.6 i m, heights 0.3 m; layers are offset by a quarter cell so each shadows the next.
#pragma once
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

Scene box_stack(int k, int layers);

}  // namespace penumbra
