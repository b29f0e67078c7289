// The scene model the renderer owns: welded polyhedra, materials, lights, camera.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>
#include "penumbra/aspect/polyhedra.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/texture.hpp"

namespace penumbra {

struct Material {
  std::string name;
  Rgb reflectance{0.8, 0.8, 0.8};   ///< diffuse, from baseColorFactor
  Rgb emission;                     ///< radiance: emissiveFactor × emissive strength
  bool double_sided = false;
  TextureBinding base_color_texture;  ///< × reflectance (renderer/texture.hpp)
  TextureBinding emissive_texture;    ///< × emission, averaged per light σ
  bool vertex_colors = false;         ///< COLOR_0 × reflectance on some primitive using it
  bool emissive() const { return emission.r > 0 || emission.g > 0 || emission.b > 0; }
};

/// A pinhole camera; the image plane spans yfov vertically.
struct Camera {
  Vec3 position{0, 0, 0};
  Vec3 forward{0, 0, -1};
  Vec3 up{0, 1, 0};
  double yfov = 0.8;                  ///< radians
  std::optional<double> aspect_ratio; ///< width / height, when the file fixes it
  std::string source = "default";     ///< "gltf node N" or "default"
};

struct Scene {
  std::string path;
  Polyhedra mesh;                     ///< face.group is the material index
  std::vector<Material> materials;
  std::vector<AreaLight> lights;      ///< one per emissive planar connected patch
  std::vector<int> face_light;        ///< per face: its light index, or -1
  Camera camera;
  std::vector<std::string> warnings;
  size_t input_triangles = 0;
  /// Textures and per-triangle uv/colour (empty when no material needs them).
  std::shared_ptr<const SceneTextures> textures;
  std::vector<TriangleAttributes> triangle_attributes;   ///< per input triangle
  /// Per light whose emission is textured: the largest relative deviation of the texture
  /// from the light's mean radiance (the closed form needs one radiance per σ); else 0.
  std::vector<double> light_texture_deviation;

  const Material& material(int face) const { return materials[mesh.faces[face].group]; }
  /// A face's emitted radiance: its light σ's (textured emission averaged over σ), else the
  /// material's.
  Rgb emitted_radiance(int face) const {
    return face_light[face] >= 0 ? lights[face_light[face]].radiance : material(face).emission;
  }
};

/// Builds the scene model from loaded triangles: welds, merges, finds the lights.
/// Throws InputError if an emissive connected patch is not planar.
void finish_scene(Scene& scene, const TriangleSoup& soup, const std::vector<std::string>& triangle_names);

/// A default camera framing the scene's bounding box from the front (+z, looking -z).
Camera default_camera(const Box3& bounds);

/// The face a point lies on (within tol × diagonal of its plane and inside its polygon),
/// or -1.
int locate_face(const Scene& scene, Vec3 p, double tol = 1e-6);

}  // namespace penumbra
