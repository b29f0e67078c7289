#include "framebuffer_gl.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace penumbra {

Framebuffer::Framebuffer(int width, int height) : width_(width), height_(height) { allocate(); }

Framebuffer::~Framebuffer() { release(); }

void Framebuffer::allocate() {
  glGenFramebuffers(1, &fbo_);
  glGenRenderbuffers(1, &colour_);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, colour_);
  // Plain (not sRGB) RGBA8: the fragment shaders encode sRGB themselves, so the bytes
  // read back are exactly what the shader computed and what the PNG holds.
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width_, height_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width_, height_);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    release();
    throw std::runtime_error("OpenGL: cannot create a " + std::to_string(width_) + "x" + std::to_string(height_) +
                             " framebuffer (status 0x" + std::to_string(status) + ")");
  }
}

void Framebuffer::release() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (colour_) glDeleteRenderbuffers(1, &colour_);
  if (depth_) glDeleteRenderbuffers(1, &depth_);
  fbo_ = colour_ = depth_ = 0;
}

void Framebuffer::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  release();
  width_ = width;
  height_ = height;
  allocate();
}

void Framebuffer::bind_for_drawing() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

void Framebuffer::blit_to_window(int window_width, int window_height) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, window_width, window_height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

std::vector<uint8_t> Framebuffer::read_rgb8() const {
  const size_t row = size_t(width_) * 3;
  std::vector<uint8_t> bottom_up(row * size_t(height_)), top_down(bottom_up.size());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);   // rows of width × 3 bytes, no padding
  glReadPixels(0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  for (int y = 0; y < height_; ++y)
    std::memcpy(&top_down[size_t(y) * row], &bottom_up[size_t(height_ - 1 - y) * row], row);
  return top_down;
}

}  // namespace penumbra
