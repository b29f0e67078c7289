// Textured and vertex-coloured surfaces: glTF's baseColorTexture × baseColorFactor × COLOR_0
// (and emissiveTexture) through OpenImageIO's TextureSystem (mip-mapped, filtered, cached).
//
// Images are decoded once (PNG, JPEG, anything OpenImageIO reads; their bytes from a file, a
// data URI or a .glb bufferView are copied into a private temporary directory, removed with
// the SceneTextures), converted from sRGB to linear with glTF's transfer function (the
// filtering then averages light, not code values) and written there as a tiled, box-filtered
// MIP-mapped float OpenEXR texture that the TextureSystem reads.
//
// Two kinds of evaluation:
//  - at a point (a camera sample): the texture filtered over the sample's footprint on the
//    surface (the solid angle one sample stands for, projected onto the face);
//  - over a triangle (a radiosity element, an emissive patch): the area-weighted mean, by
//    a uniform subdivision into sub-triangles about one texel across (at most 32² of them),
//    each looked up at its centroid with a footprint of its own size.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

struct Scene;

/// glTF's sRGB decoding (KHR_texture / the glTF 2.0 spec's transfer function).
double srgb_to_linear(double encoded);

enum class TextureWrap { repeat, clamp, mirror };

/// A material's use of one texture: which image, which TEXCOORD set, the sampler and the
/// KHR_texture_transform (uv' = [a b c; d e f]·(u, v, 1)).
struct TextureBinding {
  int image = -1;                      ///< index into SceneTextures' images; -1: none
  int texcoord = 0;                    ///< TEXCOORD_n
  std::array<double, 6> transform{1, 0, 0, 0, 1, 0};
  TextureWrap wrap_s = TextureWrap::repeat, wrap_t = TextureWrap::repeat;
  bool nearest = false;                ///< sampler magFilter NEAREST
  bool active() const { return image >= 0; }
};

/// Per input triangle: corner texture coordinates (TEXCOORD_0, TEXCOORD_1) and COLOR_0.
struct TriangleAttributes {
  std::array<std::array<std::array<float, 2>, 3>, 2> uv{};
  std::array<Rgb, 3> color{Rgb{1, 1, 1}, Rgb{1, 1, 1}, Rgb{1, 1, 1}};
};

struct TextureImageInfo {
  std::string name;                    ///< where it came from (uri, "data URI", "bufferView N")
  int width = 0, height = 0, channels = 0;
  bool loaded = false;
  Rgb mean;                            ///< linear mean over all texels (1 when not loaded)
};

/// The scene's decoded images and their TextureSystem.
class SceneTextures {
 public:
  SceneTextures();
  ~SceneTextures();
  SceneTextures(const SceneTextures&) = delete;
  SceneTextures& operator=(const SceneTextures&) = delete;

  /// Decodes an encoded image (PNG, JPEG...) given its bytes; `name` is what `info` shows,
  /// `format_hint` a file name whose extension picks the reader. Returns the image id, or -1
  /// with `error` set when the bytes cannot be decoded.
  int add_image(const std::string& name, const std::string& format_hint, const std::vector<unsigned char>& bytes,
                std::string& error);

  const std::vector<TextureImageInfo>& images() const { return images_; }

  /// The linear RGB of binding `b` at uv (before the binding's transform), filtered over the
  /// footprint spanned by the uv derivatives (du1, dv1) and (du2, dv2).
  Rgb lookup(const TextureBinding& b, std::array<double, 2> uv, std::array<double, 2> d1,
             std::array<double, 2> d2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<TextureImageInfo> images_;
};

/// Whether face f's reflectance varies over it (a texture or vertex colours).
bool reflectance_varies(const Scene& scene, int face);

/// The reflectance at p on face f: factor × COLOR_0 × baseColorTexture. `triangle` is the
/// index into the face's triangles p lies in (-1: located here). `ray_dir`, `distance` and
/// `spread` (radians one camera sample stands for) give the filter footprint; spread 0 means
/// a point lookup.
Rgb reflectance_at(const Scene& scene, int face, int triangle, Vec3 p, Vec3 ray_dir = {}, double distance = 0,
                   double spread = 0);

/// The area-weighted mean reflectance over a triangle lying in face f.
Rgb mean_reflectance(const Scene& scene, int face, const std::array<Vec3, 3>& triangle);

/// The area-weighted mean of the emissive texture over face f (1 when untextured), and the
/// largest relative deviation of its sub-triangle values from that mean.
Rgb mean_emission_texture(const Scene& scene, int face, double* largest_deviation = nullptr);

}  // namespace penumbra
