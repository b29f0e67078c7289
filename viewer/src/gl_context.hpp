// A GLFW window with an OpenGL 3.3 core context, made current. Invisible for the headless
// screenshot mode (the context still needs a display: Xvfb + Mesa llvmpipe in tests).
// Owns GLFW's lifetime: the destructor destroys the window and calls glfwTerminate.
#pragma once
#include <string>
#include "gl.hpp"

namespace penumbra {

struct GlContextParams {
  int width = 1280, height = 720;
  std::string title = "penumbra view";
  bool visible = true;     ///< false: the headless screenshot mode
};

class GlContext {
 public:
  /// Throws std::runtime_error with a message for the user when there is no display or
  /// the driver offers no OpenGL 3.3 core context.
  explicit GlContext(const GlContextParams& params);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  GLFWwindow* window() const { return window_; }
  /// "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6"
  std::string description() const;

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace penumbra
