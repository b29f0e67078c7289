// The lit mesh as glTF 2.0 binary (`penumbra bake SCENE -o LIT.glb`), for engines: one mesh
// of triangles (the discontinuity mesh: vertices per face, duplicated across D0 curves),
// drawn unlit (KHR_materials_unlit, base colour white) so that the vertex colour is the
// light:
//
//   POSITION, NORMAL (the face normal)  float VEC3
//   COLOR_0     float VEC3: the radiance leaving the front side, linear, clamped to [0, 1]
//               (glTF's colours are linear; an engine applies its own output transform)
//   _RADIANCE   float VEC3: the same radiance unclamped (W/(m²·sr) per unit light radiance)
//   _FACE       float SCALAR: the polyhedra face (`penumbra info` numbering), exact below 2^24
//   indices     unsigned int, three per element, counter-clockwise about the normal
//
// It holds what the PLY bake holds (lit_ply.hpp), so the same LitPly record is written and
// read; `penumbra view --lit LIT.glb` shows it.
#pragma once
#include <string>
#include "penumbra/renderer/lit_ply.hpp"

namespace penumbra {

/// Throws InputError naming the file when it cannot be written.
void write_lit_glb(const std::string& path, const LitPly& lit);

/// Reads a file written by write_lit_glb. Throws InputError naming the file when it is not
/// one (not glTF, no triangle mesh, missing or mismatched attributes, indices out of range,
/// non-finite values).
LitPly read_lit_glb(const std::string& path);

/// Reads either format by the file's extension (.glb: glTF binary, else PLY).
LitPly read_lit_mesh(const std::string& path);

}  // namespace penumbra
