#include "gl_context.hpp"

#include <cstdlib>
#include <stdexcept>

namespace penumbra {
namespace {

std::string g_last_error;   // GLFW reports errors through a callback, not return values

void on_glfw_error(int code, const char* text) { g_last_error = text ? text : std::to_string(code); }

bool have_display_variable() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

[[noreturn]] void fail_no_display(bool visible) {
  if (visible)
    throw std::runtime_error("cannot open a window: no display (set DISPLAY or use --screenshot under xvfb-run)");
  throw std::runtime_error(
      "cannot create an OpenGL context: no display (the screenshot mode still needs one: run it under "
      "xvfb-run -a, which provides a virtual X server)");
}

}  // namespace

GlContext::GlContext(const GlContextParams& p) {
  glfwSetErrorCallback(on_glfw_error);
  // Checked first: without it GLFW's own message ("The DISPLAY environment variable is
  // missing") does not tell the user what to do.
  if (!have_display_variable()) fail_no_display(p.visible);
  if (!glfwInit()) {
    const char* d = std::getenv("DISPLAY");
    throw std::runtime_error(std::string(p.visible ? "cannot open a window" : "cannot create an OpenGL context") +
                             ": cannot connect to display '" + (d ? d : "") + "' (GLFW: " + g_last_error + ")");
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, p.visible ? GLFW_TRUE : GLFW_FALSE);
  // The viewer draws into its own framebuffer object and encodes sRGB itself; the window's
  // buffer only receives a blit, so it needs no depth and no multisampling.
  glfwWindowHint(GLFW_DEPTH_BITS, 0);
  glfwWindowHint(GLFW_SAMPLES, 0);
  window_ = glfwCreateWindow(p.width, p.height, p.title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = g_last_error;
    glfwTerminate();
    throw std::runtime_error("cannot create an OpenGL 3.3 core context (GLFW: " + why + ")");
  }
  glfwMakeContextCurrent(window_);
  if (epoxy_gl_version() < 33) {
    const std::string got = std::to_string(epoxy_gl_version());
    glfwDestroyWindow(window_);
    glfwTerminate();
    throw std::runtime_error("the OpenGL driver offers version " + got.substr(0, 1) + "." + got.substr(1) +
                             ", the viewer needs 3.3 core");
  }
}

GlContext::~GlContext() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
  glfwSetErrorCallback(nullptr);
}

std::string GlContext::description() const {
  auto str = [](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return std::string(s ? s : "?");
  };
  return str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
}

}  // namespace penumbra
