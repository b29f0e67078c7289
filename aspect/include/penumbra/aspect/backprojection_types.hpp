// Plain types of a backprojection: rings on σ's plane and what generates each edge.
#pragma once
#include <vector>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

/// A ring of points on σ's plane: outer boundaries CCW about σ's normal, holes CW.
using Ring = std::vector<Vec3>;

/// What an edge of the backprojection lies on. Its line in σ's plane at a point q:
/// - light_edge k: σ's k-th edge (loops flattened in order), fixed;
/// - scene_edge e: Π(q, e) ∩ plane(σ), the central projection of mesh edge e from q;
/// - horizon: q's tangent plane ∩ plane(σ);
/// - face_in_light_plane f: face f's plane ∩ plane(σ), where an occluder crosses σ's plane;
/// - unknown: none of these matched exactly (only for rounding-degenerate input).
struct Generator {
  enum class Kind : unsigned char { light_edge, scene_edge, horizon, face_in_light_plane, unknown };
  Kind kind = Kind::unknown;
  int id = -1;
  auto operator<=>(const Generator&) const = default;
};

/// The visible part with, for each ring edge i (ring[i] → ring[i+1]), its generator.
struct Backprojection {
  std::vector<Ring> rings;
  std::vector<std::vector<Generator>> generators;
};

}  // namespace penumbra
