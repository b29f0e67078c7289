// Query points from a CSV file (`penumbra irradiance --points`): one point a line, 'x,y,z'
// (further columns ignored, an optional header line, blank lines skipped), each located on
// the face of the scene it lies on.
#pragma once
#include <string>
#include <vector>
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

struct SurfacePoint {
  Vec3 p;
  int face = -1;
};

/// Reads and locates every point. Throws InputError naming the file and line for an
/// unreadable file, a malformed line, a non-finite coordinate or a point on no face.
std::vector<SurfacePoint> read_points_csv(const std::string& path, const Scene& scene);

}  // namespace penumbra
