// Draws the lit mesh and the overlays with OpenGL 3.3 core: one vertex array for the
// elements, one per overlay (built on first use), two programs (shaders.hpp).
#pragma once
#include <array>
#include <memory>
#include "framebuffer_gl.hpp"
#include "gl_program.hpp"
#include "penumbra/viewer/lit_mesh.hpp"
#include "penumbra/viewer/orbit_camera.hpp"
#include "penumbra/viewer/view_settings.hpp"

namespace penumbra {

class SceneRendererGl {
 public:
  /// Uploads the lit mesh. `scene` and `lit` must outlive the renderer (overlays are
  /// built from them when first shown).
  SceneRendererGl(const Scene& scene, const LitMesh& lit);
  ~SceneRendererGl();
  SceneRendererGl(const SceneRendererGl&) = delete;
  SceneRendererGl& operator=(const SceneRendererGl&) = delete;

  /// Draws one frame into `target` as seen from `camera` (vertical field of view yfov,
  /// aspect = the target's width / height).
  void draw(Framebuffer& target, const CameraFrame& camera, double yfov, const ViewSettings& settings);

 private:
  struct Lines {
    GLuint vao = 0, vbo = 0;
    GLsizei vertices = 0;
  };
  void build_overlay(Overlay o);

  const Scene& scene_;
  const LitMesh& lit_;
  Vec3 origin_;                  ///< vertices are uploaded relative to this point
  GlProgram mesh_program_, line_program_;
  GLint mesh_mvp_, mesh_shading_, mesh_scale_, mesh_eye_, line_mvp_, line_eye_, line_toward_eye_, line_dash_;
  GLuint mesh_vao_ = 0, mesh_vbo_ = 0, mesh_ibo_ = 0;
  GLsizei mesh_indices_ = 0;
  std::array<std::unique_ptr<Lines>, kOverlayCount> overlays_;
};

}  // namespace penumbra
