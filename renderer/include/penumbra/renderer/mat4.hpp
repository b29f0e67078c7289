// A column-major 4×4 matrix in double: glTF's node transforms, the viewer's OpenGL matrices.
#pragma once
#include <array>

namespace penumbra {

using Mat4 = std::array<double, 16>;

/// The product a·b.
inline Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[col * 4 + k];
      c[col * 4 + row] = s;
    }
  return c;
}

}  // namespace penumbra
