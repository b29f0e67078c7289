// Images: linear float RGB, written as EXR (OpenEXR through OpenImageIO) and as an sRGB
// PNG preview.
#pragma once
#include <string>
#include <vector>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;   ///< row-major, top row first, 3 floats a pixel
  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(size_t(w) * h * 3, 0.0f) {}
  void set(int x, int y, Rgb c) {
    float* p = &rgb[(size_t(y) * width + x) * 3];
    p[0] = float(c.r); p[1] = float(c.g); p[2] = float(c.b);
  }
};

/// IEC 61966-2-1 encoding of a linear value, clamped to [0, 1] (non-finite: 0).
float srgb_encode(float linear);

/// Writes the image; the format follows the extension (.exr is float, others 8-bit sRGB).
/// Throws std::runtime_error naming the file on failure.
void write_image(const Image& image, const std::string& path);

/// Reads an image written by write_image (any format OpenImageIO reads) as linear RGB.
Image read_image(const std::string& path);

/// Creates the directory `path` is to be written in, if it has one (errors are left to the
/// write that follows).
void create_parent_directories(const std::string& path);

/// Relative mean squared error of a's luminance (Rec. 709) against ref's: Σ (L_a − L_ref)² /
/// Σ L_ref² over the pixels (0 for a black reference); the images have one size.
double relative_mse(const Image& a, const Image& ref);

}  // namespace penumbra
