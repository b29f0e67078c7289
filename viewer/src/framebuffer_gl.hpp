// An offscreen render target: 8-bit RGBA colour (the shaders write sRGB-encoded values)
// and a 24-bit depth buffer. The viewer always draws here — the window gets a blit, the
// screenshot mode a read-back — so the tested path is the path users see.
#pragma once
#include <cstdint>
#include <vector>
#include "gl.hpp"

namespace penumbra {

class Framebuffer {
 public:
  Framebuffer(int width, int height);
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  /// Reallocates the buffers if the size changed (window resize).
  void resize(int width, int height);
  void bind_for_drawing() const;
  /// Copies the colour to the default framebuffer (the window), same size.
  void blit_to_window(int window_width, int window_height) const;
  /// The colour as 8-bit RGB, top row first (OpenGL's rows are bottom first).
  std::vector<uint8_t> read_rgb8() const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void allocate();
  void release();
  int width_, height_;
  GLuint fbo_ = 0, colour_ = 0, depth_ = 0;
};

}  // namespace penumbra
