// The window: computes the lit mesh on a worker thread while the window shows progress
// in its title (and stays responsive: closing it cancels the work), then draws every frame
// into the offscreen framebuffer and blits it to the window. Input: orbit/pan/zoom with
// the mouse, toggles on keys (view_controls_help() lists them), picking by an Embree ray.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "framebuffer_gl.hpp"
#include "gl_context.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "renderer_gl.hpp"
#include "screenshot.hpp"
#include "view_modes.hpp"

namespace penumbra {
namespace {

using Clock = std::chrono::steady_clock;

std::string thousands(size_t n) {
  const std::string digits = std::to_string(n);
  std::string s;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) s += ',';
    s += digits[i];
  }
  return s;
}

class ViewerWindow {
 public:
  ViewerWindow(GlContext& context, const ViewOptions& o, const Scene& scene, const LitMesh& lit)
      : window_(context.window()), options_(o), scene_(scene), lit_(lit), settings_(o.settings),
        camera_(scene.camera, scene.mesh.bounds), fb_(std::max(1, framebuffer_size().first), std::max(1, framebuffer_size().second)),
        renderer_(scene, lit), scene_name_(std::filesystem::path(scene.path).filename().string()) {
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
      if (action == GLFW_PRESS) self(w).on_key(key);   // not on auto-repeat: toggles would flicker
    });
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int mods) {
      self(w).on_button(button, action, mods);
    });
    glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) { self(w).on_cursor(x, y); });
    glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) { self(w).camera_.zoom(dy); });
  }

  ~ViewerWindow() {
    // The callbacks point at this object: unhook them before it goes.
    glfwSetKeyCallback(window_, nullptr);
    glfwSetMouseButtonCallback(window_, nullptr);
    glfwSetCursorPosCallback(window_, nullptr);
    glfwSetScrollCallback(window_, nullptr);
    glfwSetWindowUserPointer(window_, nullptr);
  }

  int run() {
    glfwSwapInterval(1);
    long long frames = 0, frames_since_title = 0;
    double draw_ms = -1;
    auto title_time = Clock::now();
    update_title(-1, 0);
    while (!glfwWindowShouldClose(window_)) {
      glfwPollEvents();
      const auto [w, h] = framebuffer_size();
      if (w <= 0 || h <= 0) {   // minimised: nothing to draw until it comes back
        glfwWaitEvents();
        continue;
      }
      fb_.resize(w, h);
      // The frame time is the draw to completion (glFinish): GPU timer queries are not
      // trustworthy on every driver (Mesa's llvmpipe reports a fraction of the work), and
      // the time between swaps is the display's refresh when vsync holds the loop. Only
      // the first frame of each title period is timed so: a glFinish on every frame would
      // keep the driver from overlapping one frame's submission with the last one's work.
      const bool timed = frames_since_title == 0;
      const auto t0 = Clock::now();
      renderer_.draw(fb_, camera_.frame(), camera_.yfov(), settings_);
      if (timed) {
        glFinish();
        draw_ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
      }
      if (screenshot_requested_) {
        screenshot_requested_ = false;
        const std::string path = next_screenshot_path(scene_.path);
        try {
          save_screenshot(fb_, path);
          std::printf("screenshot %s (%dx%d)\n", path.c_str(), w, h);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "penumbra: warning: %s\n", e.what());
        }
        std::fflush(stdout);
      }
      fb_.blit_to_window(w, h);
      glfwSwapBuffers(window_);
      ++frames;
      ++frames_since_title;
      const double elapsed = std::chrono::duration<double>(Clock::now() - title_time).count();
      if (elapsed >= 0.5) {
        update_title(draw_ms, double(frames_since_title) / elapsed);
        title_time = Clock::now();
        frames_since_title = 0;
      }
      if (options_.frames > 0 && frames >= options_.frames) break;
    }
    if (const GLenum err = glGetError(); err != GL_NO_ERROR)
      std::fprintf(stderr, "penumbra: warning: OpenGL error 0x%04x while drawing\n", unsigned(err));
    if (!options_.quiet) std::fprintf(stderr, "penumbra: view: %lld frames drawn\n", frames);
    return 0;
  }

 private:
  static ViewerWindow& self(GLFWwindow* w) { return *static_cast<ViewerWindow*>(glfwGetWindowUserPointer(w)); }

  std::pair<int, int> framebuffer_size() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return {w, h};
  }

  // Cursor positions are in screen coordinates; the framebuffer may be larger (HiDPI).
  double pixel_scale() const {
    int ww = 0, wh = 0;
    glfwGetWindowSize(window_, &ww, &wh);
    return ww > 0 ? double(framebuffer_size().first) / ww : 1.0;
  }

  void on_key(int key) {
    for (const OverlayInfo& info : overlay_table())
      if (key == info.key[0]) settings_.overlays[size_t(info.id)] = !settings_.overlays[size_t(info.id)];
    switch (key) {
      case GLFW_KEY_1: settings_.shading = Shading::lit; break;
      case GLFW_KEY_2: settings_.shading = Shading::direct; break;
      case GLFW_KEY_3: settings_.shading = Shading::reflectance; break;
      case GLFW_KEY_4: settings_.shading = Shading::flat; break;
      case GLFW_KEY_EQUAL:   // '+' is shift + '=' on US layouts; '=' alone is accepted too
      case GLFW_KEY_KP_ADD: settings_.exposure += 0.5; break;
      case GLFW_KEY_MINUS:
      case GLFW_KEY_KP_SUBTRACT: settings_.exposure -= 0.5; break;
      case GLFW_KEY_0: settings_.exposure = 0; break;
      case GLFW_KEY_R: camera_.reset(); break;
      case GLFW_KEY_P:
      case GLFW_KEY_F12: screenshot_requested_ = true; break;
      case GLFW_KEY_H: std::fputs(view_controls_help().c_str(), stdout); std::fflush(stdout); break;
      case GLFW_KEY_ESCAPE:
      case GLFW_KEY_Q: glfwSetWindowShouldClose(window_, GLFW_TRUE); break;
      default: break;
    }
    update_title(last_frame_ms_, last_fps_);
  }

  void on_button(int button, int action, int mods) {
    double x = 0, y = 0;
    glfwGetCursorPos(window_, &x, &y);
    if (action == GLFW_PRESS) {
      drag_ = button == GLFW_MOUSE_BUTTON_LEFT && !(mods & GLFW_MOD_SHIFT) ? Drag::orbit : Drag::pan;
      press_x_ = last_x_ = x;
      press_y_ = last_y_ = y;
      return;
    }
    // A left click that did not move is a pick.
    if (button == GLFW_MOUSE_BUTTON_LEFT && drag_ == Drag::orbit && std::hypot(x - press_x_, y - press_y_) < 3)
      pick(x, y);
    drag_ = Drag::none;
  }

  void on_cursor(double x, double y) {
    const double s = pixel_scale();
    const double dx = (x - last_x_) * s, dy = (y - last_y_) * s;
    last_x_ = x;
    last_y_ = y;
    if (drag_ == Drag::orbit) camera_.orbit(dx, dy);
    if (drag_ == Drag::pan) camera_.pan(dx, dy, fb_.height());
  }

  void pick(double x, double y) {
    if (!tracer_) tracer_ = std::make_unique<RayTracer>(scene_.mesh);   // built on the first click
    const double s = pixel_scale();
    const PinholeCamera pinhole(camera_.camera(), fb_.width(), fb_.height());
    const RayHit hit = tracer_->intersect(pinhole.position(), pinhole.direction(x * s, y * s));
    if (!hit.hit) {
      picked_ = "no face under the cursor";
      std::printf("pick: no face under the cursor\n");
    } else {
      const Face& f = scene_.mesh.faces[hit.face];
      const Material& m = scene_.material(hit.face);
      const std::string name = m.name.empty() ? "(unnamed)" : m.name;
      char buf[256];
      std::snprintf(buf, sizeof buf, "face %d '%s' %.4g m²", hit.face, name.c_str(), f.area);
      picked_ = buf;
      std::printf("pick: face %d, material '%s' (reflectance %.3g %.3g %.3g%s), area %.6g m², normal (%.3g, %.3g, %.3g)",
                  hit.face, name.c_str(), m.reflectance.r, m.reflectance.g, m.reflectance.b,
                  m.emissive() ? ", emissive" : "", f.area, f.normal.x, f.normal.y, f.normal.z);
      if (scene_.face_light[hit.face] >= 0) std::printf(", light %d", scene_.face_light[hit.face]);
      std::printf(", at (%.4g, %.4g, %.4g)\n", hit.point.x, hit.point.y, hit.point.z);
    }
    std::fflush(stdout);
    update_title(last_frame_ms_, last_fps_);
  }

  void update_title(double frame_ms, double fps) {
    if (frame_ms >= 0) last_frame_ms_ = frame_ms;
    if (fps > 0) last_fps_ = fps;
    char timing[64] = "";
    if (last_frame_ms_ >= 0) std::snprintf(timing, sizeof timing, " — %.2f ms, %.0f fps", last_frame_ms_, last_fps_);
    char buf[512];
    std::snprintf(buf, sizeof buf, "penumbra view — %s — %s triangles, %s vertices%s — %s, exposure %+.1f%s%s",
                  scene_name_.c_str(), thousands(lit_.triangle_count()).c_str(),
                  thousands(lit_.vertex_count()).c_str(), timing, to_string(settings_.shading),
                  settings_.exposure, picked_.empty() ? "" : " — ", picked_.c_str());
    glfwSetWindowTitle(window_, buf);
  }

  enum class Drag { none, orbit, pan };
  GLFWwindow* window_;
  const ViewOptions& options_;
  const Scene& scene_;
  const LitMesh& lit_;
  ViewSettings settings_;
  OrbitCamera camera_;
  Framebuffer fb_;
  SceneRendererGl renderer_;
  std::string scene_name_, picked_;
  std::unique_ptr<RayTracer> tracer_;
  Drag drag_ = Drag::none;
  double press_x_ = 0, press_y_ = 0, last_x_ = 0, last_y_ = 0;
  double last_frame_ms_ = -1, last_fps_ = 0;
  bool screenshot_requested_ = false;
};

// While the worker computes: keep the window alive, show the percentage, let Esc/Q or the
// close button cancel. Returns the mesh, or nothing if the user closed the window.
std::optional<LitMesh> compute_with_progress(GLFWwindow* window, const std::string& scene_name,
                                             const LitMeshSource& source) {
  LitMeshProgress progress;
  std::optional<LitMesh> result;
  std::exception_ptr error;
  std::atomic<bool> finished{false};
  std::thread worker([&] {
    try {
      result = source(&progress);
    } catch (...) {
      error = std::current_exception();
    }
    finished = true;
    glfwPostEmptyEvent();   // wake the main loop now rather than at its next timeout
  });
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
    if (action == GLFW_PRESS && (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q)) glfwSetWindowShouldClose(w, GLFW_TRUE);
  });
  while (!finished) {
    glfwWaitEventsTimeout(0.1);
    if (glfwWindowShouldClose(window)) progress.cancel = true;
    const long long total = progress.total, done = progress.done;
    const int graphs = progress.graphs_total, graphs_done = progress.graphs_done;
    char title[256];
    if (total > 0 && done >= total && graphs > 0)
      std::snprintf(title, sizeof title, "penumbra view — %s — building the σ-aspect graphs: %d of %d light(s) done",
                    scene_name.c_str(), graphs_done, graphs);
    else
      std::snprintf(title, sizeof title, "penumbra view — %s — computing the lit mesh: %.0f%%", scene_name.c_str(),
                    total > 0 ? 100.0 * double(done) / double(total) : 0.0);
    glfwSetWindowTitle(window, title);
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, w, h);
    glClearColor(0.08f, 0.08f, 0.08f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glfwSwapBuffers(window);
  }
  worker.join();
  glfwSetKeyCallback(window, nullptr);
  if (error) std::rethrow_exception(error);
  if (progress.cancel) return std::nullopt;
  return result;
}

}  // namespace

int run_interactive(const ViewOptions& o, const Scene& scene, const LitMeshSource& source) {
  const std::string name = std::filesystem::path(scene.path).filename().string();
  GlContext context({o.width, o.height, "penumbra view — " + name, /*visible=*/true});
  const std::optional<LitMesh> lit = compute_with_progress(context.window(), name, source);
  if (!lit) return 0;   // closed while computing
  ViewerWindow viewer(context, o, scene, *lit);
  return viewer.run();
}

}  // namespace penumbra
