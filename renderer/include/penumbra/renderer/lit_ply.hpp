// The lit mesh as a PLY file (`penumbra bake`): the radiosity solution on the discontinuity
// mesh, readable by any mesh viewer or engine (vertex colours in sRGB), and by
// `penumbra view --lit`, which then shows it instead of computing anything. ASCII PLY:
//
//   vertex: x y z (float), nx ny nz (the face normal), red green blue (uchar, sRGB of the
//           radiance, clamped to [0, 1] — no tone mapping), radiance_r radiance_g
//           radiance_b (float, linear W/(m²·sr) leaving the front side), face (int: the
//           polyhedra face, as `penumbra info` numbers them)
//   face:   vertex_indices (three per element, counter-clockwise about the normal)
//
// Vertices are per face (faces never share them) and duplicated across D0 curves, so
// contact shadows stay sharp when the file is drawn with per-vertex colours.
#pragma once
#include <array>
#include <string>
#include <vector>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

struct LitPly {
  std::vector<Vec3> positions, normals;
  std::vector<Rgb> radiance;                  ///< linear, per vertex
  std::vector<int> face;                      ///< per vertex
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::string> comments;          ///< provenance (scene, method, counts)
};

/// Throws InputError naming the file when it cannot be written.
void write_lit_ply(const std::string& path, const LitPly& lit);

/// Reads a file written by write_lit_ply. Throws InputError naming the file and the line
/// when it is not one (wrong header, missing properties, indices out of range, non-finite
/// values).
LitPly read_lit_ply(const std::string& path);

}  // namespace penumbra
