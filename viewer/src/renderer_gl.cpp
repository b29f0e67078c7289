#include "renderer_gl.hpp"

#include <cmath>
#include <cstddef>
#include <vector>

#include "shaders.hpp"

namespace penumbra {
namespace {

// One interleaved vertex of the lit mesh (the layout of shaders::kMeshVertex).
struct MeshVertex {
  float position[3];
  float front[3];
  float back[3];
  float direct[3];
  float reflectance[3];
  uint32_t face;
  float plane[4];   // the face's normal and offset, relative to the scene's centre
};

struct LineVertex {
  float position[3];
  float colour[3];
  float dash;   // distance along a dashed curve, or −1 (solid)
  float priority;
};

void put(float* dst, Vec3 v) { dst[0] = float(v.x); dst[1] = float(v.y); dst[2] = float(v.z); }
void put(float* dst, Rgb c) { dst[0] = float(c.r); dst[1] = float(c.g); dst[2] = float(c.b); }

constexpr double kDashPixels = 6;

void float_attribute(GLuint index, size_t stride, size_t offset) {
  glEnableVertexAttribArray(index);
  glVertexAttribPointer(index, 3, GL_FLOAT, GL_FALSE, GLsizei(stride), reinterpret_cast<const void*>(offset));
}

}  // namespace

SceneRendererGl::SceneRendererGl(const Scene& scene, const LitMesh& lit)
    : scene_(scene), lit_(lit), origin_(0.5 * (scene.mesh.bounds.lo + scene.mesh.bounds.hi)),
      mesh_program_("lit mesh", shaders::kMeshVertex, shaders::kMeshFragment),
      line_program_("overlay lines", shaders::kLineVertex, shaders::kLineFragment),
      mesh_mvp_(mesh_program_.uniform("u_mvp")), mesh_shading_(mesh_program_.uniform("u_shading")),
      mesh_scale_(mesh_program_.uniform("u_scale")), mesh_eye_(mesh_program_.uniform("u_eye")), line_mvp_(line_program_.uniform("u_mvp")),
      line_eye_(line_program_.uniform("u_eye")), line_toward_eye_(line_program_.uniform("u_toward_eye")),
      line_dash_(line_program_.uniform("u_dash_period")) {
  const UniformMesh& m = lit.mesh;
  std::vector<MeshVertex> vertices(m.positions.size());
  for (size_t v = 0; v < vertices.size(); ++v) {
    MeshVertex& out = vertices[v];
    put(out.position, m.positions[v] - origin_);
    put(out.front, lit.front[v]);
    put(out.back, lit.back[v]);
    put(out.direct, lit.direct.empty() ? lit.front[v] : lit.direct[v]);
    put(out.reflectance, scene.material(int(m.vertex_face[v])).reflectance);
    out.face = m.vertex_face[v];
    const Face& face = scene.mesh.faces[m.vertex_face[v]];
    put(out.plane, face.normal);
    out.plane[3] = float(face.offset - dot(face.normal, origin_));
  }
  glGenVertexArrays(1, &mesh_vao_);
  glGenBuffers(1, &mesh_vbo_);
  glGenBuffers(1, &mesh_ibo_);
  glBindVertexArray(mesh_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(MeshVertex)), vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_ibo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.triangles.size() * sizeof(m.triangles[0])), m.triangles.data(),
               GL_STATIC_DRAW);
  float_attribute(0, sizeof(MeshVertex), offsetof(MeshVertex, position));
  float_attribute(1, sizeof(MeshVertex), offsetof(MeshVertex, front));
  float_attribute(2, sizeof(MeshVertex), offsetof(MeshVertex, back));
  float_attribute(3, sizeof(MeshVertex), offsetof(MeshVertex, reflectance));
  glEnableVertexAttribArray(4);
  glVertexAttribIPointer(4, 1, GL_UNSIGNED_INT, sizeof(MeshVertex),
                         reinterpret_cast<const void*>(offsetof(MeshVertex, face)));
  glEnableVertexAttribArray(5);
  glVertexAttribPointer(5, 4, GL_FLOAT, GL_FALSE, sizeof(MeshVertex), reinterpret_cast<const void*>(offsetof(MeshVertex, plane)));
  float_attribute(6, sizeof(MeshVertex), offsetof(MeshVertex, direct));
  glBindVertexArray(0);
  mesh_indices_ = GLsizei(m.triangles.size() * 3);
}

SceneRendererGl::~SceneRendererGl() {
  for (auto& l : overlays_)
    if (l) {
      glDeleteVertexArrays(1, &l->vao);
      glDeleteBuffers(1, &l->vbo);
    }
  glDeleteVertexArrays(1, &mesh_vao_);
  glDeleteBuffers(1, &mesh_vbo_);
  glDeleteBuffers(1, &mesh_ibo_);
}

void SceneRendererGl::build_overlay(Overlay o) {
  const LineSet set = penumbra::build_overlay(o, scene_, lit_);
  std::vector<LineVertex> vertices(set.points.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    put(vertices[i].position, set.points[i] - origin_);
    put(vertices[i].colour, set.colours[i]);
    vertices[i].dash = float(set.dash[i]);
    vertices[i].priority = float(set.priority[i]);
  }
  auto lines = std::make_unique<Lines>();
  glGenVertexArrays(1, &lines->vao);
  glGenBuffers(1, &lines->vbo);
  glBindVertexArray(lines->vao);
  glBindBuffer(GL_ARRAY_BUFFER, lines->vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(LineVertex)), vertices.data(), GL_STATIC_DRAW);
  float_attribute(0, sizeof(LineVertex), offsetof(LineVertex, position));
  float_attribute(1, sizeof(LineVertex), offsetof(LineVertex, colour));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, sizeof(LineVertex), reinterpret_cast<const void*>(offsetof(LineVertex, dash)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                        reinterpret_cast<const void*>(offsetof(LineVertex, priority)));
  glBindVertexArray(0);
  lines->vertices = GLsizei(vertices.size());
  overlays_[size_t(o)] = std::move(lines);
}

void SceneRendererGl::draw(Framebuffer& target, const CameraFrame& camera, double yfov, const ViewSettings& s) {
  target.bind_for_drawing();
  glDisable(GL_FRAMEBUFFER_SRGB);   // the shaders encode; the target must store as is
  glDisable(GL_CULL_FACE);          // backs are drawn (black, or dimmed), as the renderer sees them
  glEnable(GL_DEPTH_TEST);
  glClearColor(0, 0, 0, 1);         // a ray that hits nothing is black offline too
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  double near = 0, far = 0;
  clip_planes(camera, scene_.mesh.bounds, near, far);
  const double aspect = double(target.width()) / double(target.height());
  const auto mvp = to_float(perspective_matrix(yfov, aspect, near, far) * view_matrix(camera, origin_));

  // Surfaces at their true depth; on an exact tie the first drawn stays.
  glDepthFunc(GL_LESS);
  mesh_program_.use();
  glUniformMatrix4fv(mesh_mvp_, 1, GL_FALSE, mvp.data());
  glUniform1i(mesh_shading_, int(s.shading));
  glUniform1f(mesh_scale_, float(std::exp2(s.exposure)));
  const Vec3 eye = camera.eye - origin_;
  glUniform3f(mesh_eye_, float(eye.x), float(eye.y), float(eye.z));
  glBindVertexArray(mesh_vao_);
  glDrawElements(GL_TRIANGLES, mesh_indices_, GL_UNSIGNED_INT, nullptr);

  // Lines a few pixels nearer than the surface they lie on (shaders::kLineVertex): four
  // pixels' worth of distance keeps a line in front of a face seen up to ~83° off its
  // normal, where the face's depth changes by up to 4 pixel widths over the half pixel
  // between the line and the pixel centre. Clamped so that small images do not pull lines
  // through nearby geometry (clip_planes leaves 10% of room in front of the scene).
  const double toward_eye = std::min(0.05, 8 * std::tan(0.5 * yfov) / target.height());
  glDepthFunc(GL_LEQUAL);
  line_program_.use();
  glUniformMatrix4fv(line_mvp_, 1, GL_FALSE, mvp.data());
  glUniform3f(line_eye_, float(eye.x), float(eye.y), float(eye.z));
  glUniform1f(line_toward_eye_, float(toward_eye));
  // Dashes of kDashPixels on and as many off, at the distance of the scene's centre (they
  // are laid out along the curve in scene units, so nearer ones look longer).
  const double centre_distance = std::max(1e-9, length(camera.eye - origin_));
  const double dash_period = 2 * kDashPixels * 2 * std::tan(0.5 * yfov) * centre_distance / target.height();
  glUniform1f(line_dash_, float(dash_period));
  for (const OverlayInfo& info : overlay_table()) {
    if (!s.overlays[size_t(info.id)]) continue;
    if (!overlays_[size_t(info.id)]) build_overlay(info.id);
    glBindVertexArray(overlays_[size_t(info.id)]->vao);
    glDrawArrays(GL_LINES, 0, overlays_[size_t(info.id)]->vertices);
  }
  glBindVertexArray(0);
}

}  // namespace penumbra
