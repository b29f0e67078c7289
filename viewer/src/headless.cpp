// The headless screenshot mode: an invisible window's context, a framebuffer object of
// the requested size, N frames timed with glFinish (so the time is the rasteriser's, not
// only the submission's), one PNG. No input is read: it runs in CI under xvfb-run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "framebuffer_gl.hpp"
#include "gl_context.hpp"
#include "renderer_gl.hpp"
#include "screenshot.hpp"
#include "view_modes.hpp"
#include "penumbra/aspect/seconds_since.hpp"

namespace penumbra {

int run_headless(const ViewOptions& o, const Scene& scene, const LitMeshSource& source) {
  using clock = std::chrono::steady_clock;
  const int frames = std::max(1, o.frames);
  // The context first: without a display the user learns it before the light is computed.
  auto t = clock::now();
  GlContext context({o.width, o.height, "penumbra view (headless)", /*visible=*/false});
  const double context_s = seconds_since(t);

  t = clock::now();
  const LitMesh lit = source(nullptr);
  const double mesh_s = seconds_since(t);

  t = clock::now();
  Framebuffer fb(o.width, o.height);
  SceneRendererGl renderer(scene, lit);
  glFinish();
  const double upload_s = seconds_since(t);

  const OrbitCamera camera(scene.camera, scene.mesh.bounds);
  std::vector<double> ms;
  ms.reserve(size_t(frames));
  for (int i = 0; i < frames; ++i) {
    t = clock::now();
    renderer.draw(fb, camera.frame(), camera.yfov(), o.settings);
    glFinish();
    ms.push_back(1e3 * seconds_since(t));
  }
  if (const GLenum err = glGetError(); err != GL_NO_ERROR)
    std::fprintf(stderr, "penumbra: warning: OpenGL error 0x%04x while drawing\n", unsigned(err));
  save_screenshot(fb, o.screenshot);

  // The first frame also compiles the shaders in the driver and builds the overlays: it
  // is reported apart, and the mean is over the others when there are others.
  const double first = ms.front();
  double mean = first;
  if (ms.size() > 1) {
    mean = 0;
    for (size_t i = 1; i < ms.size(); ++i) mean += ms[i];
    mean /= double(ms.size() - 1);
  }
  std::vector<double> sorted(ms.begin() + (ms.size() > 1), ms.end());
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::fprintf(stderr, "penumbra: view: %s: %dx%d, %zu triangles, %zu vertices, shading %s, overlays %s\n",
               o.screenshot.c_str(), o.width, o.height, lit.triangle_count(), lit.vertex_count(),
               to_string(o.settings.shading), to_string(o.settings.overlays).c_str());
  std::fprintf(stderr, "  mean frame time %.3f ms (%d frames; median %.3f ms, first frame %.3f ms) on %s\n", mean,
               frames, median, first, context.description().c_str());
  if (!o.quiet)
    std::fprintf(stderr,
                 "  startup: scene %.3f s, OpenGL context %.3f s, lit mesh %.3f s, upload %.3f s, "
                 "first frame %.3f s\n",
                 o.scene_seconds, context_s, mesh_s, upload_s, first / 1e3);
  return 0;
}

}  // namespace penumbra
