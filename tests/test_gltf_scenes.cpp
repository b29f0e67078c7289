// Real glTF scenes (issue 15): planarity within export precision, emissive meshes, textures.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "gltf_fixture.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/render.hpp"
#include "penumbra/renderer/scene.hpp"
#include "penumbra/renderer/scene_report.hpp"
#include "penumbra/renderer/texture.hpp"

#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

using namespace penumbra;
namespace fs = std::filesystem;
namespace fx = gltf_fixture;

namespace {

fs::path test_dir() { return fx::temp_dir("gltf_scenes"); }

// Removes this process's fixture files after the last test.
class TempDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    const fs::path dir = test_dir();
    fs::remove_all(dir, ec);
    fs::remove(dir.parent_path(), ec);  // only when nothing else is left in it
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempDirCleanup);

// Emitted power of every light: Σ π L A (one-sided Lambertian emitters).
Rgb emitted_power(const Scene& s) {
  Rgb p;
  for (const AreaLight& l : s.lights) p += (M_PI * l.polygon.area) * l.radiance;
  return p;
}

// A floor under a curved emissive lamp: `segments` strips around half a cylinder of radius
// r and length len, facing outward-down, one primitive, one material.
fx::Builder curved_lamp(int segments, double r, double len, double radiance) {
  fx::Builder b;
  const int white = b.material({.name = "floor", .base = {0.5, 0.5, 0.5}});
  const int lamp = b.material({.name = "lamp", .emissive = {1, 1, 1}, .strength = radiance});
  b.node({.mesh = b.mesh({{.positions = b.positions({{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {-2, 0, -2}, {2, 0, 2}, {2, 0, -2}}),
                           .material = white}}, "floor")});
  std::vector<std::array<float, 3>> p;
  for (int k = 0; k < segments; ++k) {
    // Angles from 0 to π below the axis (y = 1): points (r cos a, 1 - r sin a, z).
    const double a0 = M_PI * k / segments, a1 = M_PI * (k + 1) / segments;
    const std::array<float, 3> p00{float(r * std::cos(a0)), float(1 - r * std::sin(a0)), float(-len / 2)};
    const std::array<float, 3> p01{float(r * std::cos(a0)), float(1 - r * std::sin(a0)), float(len / 2)};
    const std::array<float, 3> p10{float(r * std::cos(a1)), float(1 - r * std::sin(a1)), float(-len / 2)};
    const std::array<float, 3> p11{float(r * std::cos(a1)), float(1 - r * std::sin(a1)), float(len / 2)};
    // Outward normal (cos a, -sin a, 0): winding p00, p11, p10 is counter-clockwise about it.
    for (auto q : {p00, p11, p10, p00, p01, p11}) p.push_back(q);
  }
  b.node({.mesh = b.mesh({{.positions = b.positions(p), .material = lamp}}, "lamp")});
  return b;
}

}  // namespace

TEST(EmissiveMesh, ACurvedLampIsOneLightPerPlanarPatchWithItsPowerPreserved) {
  const int segments = 12;
  const double r = 0.2, len = 1.0, L = 7;
  const Scene s = load_gltf(curved_lamp(segments, r, len, L).write_gltf(test_dir() / "curved_lamp.gltf"));
  ASSERT_EQ(s.lights.size(), size_t(segments));
  // Σ π L A over the lights = π L × the strips' area (chord × length each).
  const double chord = 2 * r * std::sin(M_PI / segments / 2);
  const double expected = M_PI * L * segments * chord * len;
  const Rgb p = emitted_power(s);
  EXPECT_NEAR(p.r, expected, 1e-6 * expected);
  EXPECT_NEAR(p.g, expected, 1e-6 * expected);
  for (const AreaLight& l : s.lights) {
    EXPECT_DOUBLE_EQ(l.radiance.r, L);
    EXPECT_NEAR(l.polygon.area, chord * len, 1e-6);
    // Each σ faces outward and down from the axis.
    Vec3 c;
    for (const Vec3& q : l.polygon.loops[0]) c += (1.0 / l.polygon.loops[0].size()) * q;
    EXPECT_GT(dot(l.polygon.normal, Vec3{c.x, c.y - 1, 0}), 0);
  }
}

// ===== Textures ============================================================================

namespace {

// An 8-bit sRGB PNG of w × h RGB texels drawn from a fixed seed; returns its bytes.
std::vector<unsigned char> write_png(const fs::path& path, int w, int h, unsigned seed) {
  std::vector<unsigned char> px(size_t(w) * h * 3);
  unsigned state = seed;
  for (auto& c : px) {
    state = state * 1664525u + 1013904223u;
    c = (unsigned char)(20 + (state >> 24) % 230);
  }
  auto out = OIIO::ImageOutput::create(path.string());
  EXPECT_TRUE(out);
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  EXPECT_TRUE(out->open(path.string(), spec));
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
  out->close();
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The file's texels as linear RGB, decoded here from the 8-bit values OpenImageIO reads
// back (glTF's sRGB transfer function, written out independently of the renderer's).
std::vector<Rgb> linear_texels(const fs::path& path, int& w, int& h) {
  auto in = OIIO::ImageInput::open(path.string());
  EXPECT_TRUE(in);
  w = in->spec().width;
  h = in->spec().height;
  std::vector<unsigned char> px(size_t(w) * h * 3);
  EXPECT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
  auto decode = [](unsigned char c) {
    const double v = c / 255.0;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  std::vector<Rgb> out;
  for (size_t i = 0; i < size_t(w) * h; ++i) out.push_back({decode(px[3 * i]), decode(px[3 * i + 1]), decode(px[3 * i + 2])});
  return out;
}

struct QuadOptions {
  int image_kind = 0;                 ///< 0: external file, 1: data URI, 2: bufferView
  bool textured = true;
  fx::Sampler sampler{9728, -1, -1, -1};  // NEAREST magnification
  fx::TextureRef ref;
  std::array<double, 3> factor{1, 1, 1};
  std::optional<std::array<float, 3>> vertex_colour;
};

// A 2 × 2 m quad in z = 0 facing +z with uv (0,0) at its top-left corner (−1, 1) and (1,1)
// at (1, −1), lit by a 0.5 m square light at y = 3, z = 2 facing −z (outside the camera's
// view of the quad); the texture `png` (a file name next to the scene) on the quad.
fx::Builder textured_quad(const std::string& png, const std::vector<unsigned char>& bytes, const QuadOptions& o) {
  fx::Builder b;
  fx::Material m{.name = "quad", .base = o.factor};
  if (o.textured) {
    const int image = o.image_kind == 0   ? b.image_uri(png)
                      : o.image_kind == 1 ? b.image_data_uri(bytes)
                                          : b.image_buffer_view(bytes);
    m.base_texture = o.ref;
    m.base_texture.texture = b.texture(image, b.sampler(o.sampler));
  }
  const int quad = b.material(m);
  const int lamp = b.material({.name = "lamp", .emissive = {1, 1, 1}, .strength = 20});
  fx::Primitive p{.positions = b.positions({{-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}, {-1, 1, 0}, {1, -1, 0}, {1, 1, 0}}),
                  .material = quad};
  p.texcoord0 = b.texcoords({{0, 0}, {0, 1}, {1, 1}, {0, 0}, {1, 1}, {1, 0}});
  if (o.vertex_colour) p.color0 = b.colors(std::vector<std::array<float, 3>>(6, *o.vertex_colour));
  b.node({.mesh = b.mesh({p}, "quad")});
  b.node({.mesh = b.mesh({{.positions = b.positions({{-0.25, 3, 2}, {-0.25, 3.5, 2}, {0.25, 3.5, 2},
                                                     {-0.25, 3, 2}, {0.25, 3.5, 2}, {0.25, 3, 2}}),
                           .material = lamp}}, "lamp")});
  return b;
}

// Texel (column, row) of a w × h texture under the quad's uv at a point of z = 0, or -1.
std::pair<int, int> texel_at(Vec3 p, int w, int h) {
  const double u = (p.x + 1) / 2, v = (1 - p.y) / 2;
  if (!(u > 0 && u < 1 && v > 0 && v < 1)) return {-1, -1};
  return {int(u * w), int(v * h)};
}

}  // namespace

TEST(Texture, SrgbDecodingFollowsGltfTransferFunction) {
  EXPECT_EQ(srgb_to_linear(0), 0);
  EXPECT_DOUBLE_EQ(srgb_to_linear(1), 1);
  EXPECT_DOUBLE_EQ(srgb_to_linear(0.04), 0.04 / 12.92);                         // linear toe
  EXPECT_NEAR(srgb_to_linear(0.5), 0.214041140482232, 1e-12);                   // ((0.555)/1.055)^2.4
  EXPECT_NEAR(srgb_to_linear(128 / 255.0), 0.21586050011389926, 1e-12);
  EXPECT_NEAR(srgb_to_linear(0.04045 - 1e-9), srgb_to_linear(0.04045 + 1e-9), 1e-8);  // continuous
}

TEST(Texture, TexturedQuadRendersTexelColoursTimesIrradianceOverPi) {
  const fs::path dir = test_dir();
  const auto bytes = write_png(dir / "checker.png", 4, 4, 7);
  int w = 0, h = 0;
  const std::vector<Rgb> texels = linear_texels(dir / "checker.png", w, h);
  ASSERT_EQ(w, 4);
  const Scene textured = load_gltf(textured_quad("checker.png", bytes, {}).write_gltf(dir / "textured.gltf"));
  QuadOptions white_options;
  white_options.textured = false;
  const Scene white = load_gltf(textured_quad("checker.png", bytes, white_options).write_gltf(dir / "white.gltf"));
  ASSERT_TRUE(textured.textures);
  ASSERT_EQ(textured.textures->images().size(), 1u);
  EXPECT_EQ(textured.textures->images()[0].width, 4);
  RenderParams rp;
  rp.width = rp.height = 96;
  rp.spp = 4;
  rp.method = RenderMethod::aspect;
  rp.progress = false;
  const Image a = render(textured, rp), b = render(white, rp);
  // Pixels whose four corners land in one texel: every camera sample sees that texel, so
  // textured / white = the texel's linear value (the same samples, the same E).
  const PinholeCamera camera(white.camera, rp.width, rp.height);
  auto on_quad = [&](double x, double y) {
    const Vec3 d = camera.direction(x, y), o = camera.position();
    return o + (-o.z / d.z) * d;
  };
  int checked = 0;
  double worst = 0;
  for (int y = 0; y < rp.height; ++y)
    for (int x = 0; x < rp.width; ++x) {
      const auto t = texel_at(on_quad(x, y), w, h);
      if (t.first < 0 || t != texel_at(on_quad(x + 1, y), w, h) || t != texel_at(on_quad(x, y + 1), w, h) ||
          t != texel_at(on_quad(x + 1, y + 1), w, h))
        continue;
      const float* pa = &a.rgb[(size_t(y) * rp.width + x) * 3];
      const float* pb = &b.rgb[(size_t(y) * rp.width + x) * 3];
      const Rgb texel = texels[t.second * w + t.first];
      const double expect[3] = {texel.r, texel.g, texel.b};
      for (int c = 0; c < 3; ++c) {
        ASSERT_GT(pb[c], 0) << x << "," << y;
        worst = std::max(worst, std::fabs(pa[c] / pb[c] - expect[c]) / expect[c]);
      }
      ++checked;
    }
  EXPECT_GT(checked, 400);
  EXPECT_LT(worst, 1e-5) << "over " << checked << " pixels";
  std::printf("%d pixels inside one texel: largest relative error of textured/white against the texel %.2g\n",
              checked, worst);
}

TEST(Texture, EmbeddedExternalAndGlbImagesLoadAlike) {
  const fs::path dir = test_dir();
  const auto bytes = write_png(dir / "tex3.png", 3, 5, 11);
  int w = 0, h = 0;
  const std::vector<Rgb> texels = linear_texels(dir / "tex3.png", w, h);
  for (int kind = 0; kind < 3; ++kind) {
    QuadOptions o;
    o.image_kind = kind;
    const auto b = textured_quad("tex3.png", bytes, o);
    const Scene s = kind == 2 ? load_gltf(b.write_glb(dir / "kind2.glb"))
                              : load_gltf(b.write_gltf(dir / ("kind" + std::to_string(kind) + ".gltf")));
    ASSERT_TRUE(s.textures) << kind;
    ASSERT_EQ(s.textures->images().size(), 1u);
    EXPECT_EQ(s.textures->images()[0].width, 3);
    EXPECT_EQ(s.textures->images()[0].height, 5);
    // Texel (1, 3)'s centre: uv (0.5, 0.7) → the point (0, −0.4, 0).
    const int f = locate_face(s, {0, -0.4, 0});
    ASSERT_GE(f, 0);
    const Rgb r = reflectance_at(s, f, -1, {0, -0.4, 0});
    EXPECT_NEAR(r.r, texels[3 * w + 1].r, 1e-6) << kind;
    EXPECT_NEAR(r.b, texels[3 * w + 1].b, 1e-6) << kind;
  }
}

TEST(Texture, MissingImageIsAWarningNamingItAndTheFactorIsUsed) {
  QuadOptions o;
  o.factor = {0.3, 0.4, 0.5};
  const Scene s = load_gltf(textured_quad("no_such_image.png", {}, o).write_gltf(test_dir() / "missing_image.gltf"));
  bool named = false;
  for (const std::string& w : s.warnings) named = named || w.find("no_such_image.png") != std::string::npos;
  EXPECT_TRUE(named);
  const int f = locate_face(s, {0, 0, 0});
  EXPECT_FALSE(reflectance_varies(s, f));
  EXPECT_DOUBLE_EQ(reflectance_at(s, f, -1, {0, 0, 0}).g, 0.4);
  // Undecodable bytes: a warning naming the image too.
  const fs::path bad = test_dir() / "garbage.png";
  fx::write_text(bad, "not a png at all");
  const Scene g = load_gltf(textured_quad("garbage.png", {}, o).write_gltf(test_dir() / "garbage_image.gltf"));
  named = false;
  for (const std::string& w : g.warnings) named = named || w.find("garbage.png") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Texture, TextureTransformWrapModesFactorAndVertexColours) {
  const fs::path dir = test_dir();
  const auto bytes = write_png(dir / "tex4.png", 4, 4, 5);
  int w = 0, h = 0;
  const std::vector<Rgb> texels = linear_texels(dir / "tex4.png", w, h);
  auto reflectance = [&](const QuadOptions& o, Vec3 p, const std::string& file) {
    const Scene s = load_gltf(textured_quad("tex4.png", bytes, o).write_gltf(dir / file));
    return reflectance_at(s, locate_face(s, p), -1, p);
  };
  // KHR_texture_transform: scale 0.25 and offset (0.5, 0.25) map the quad's centre, uv
  // (0.5, 0.5), to (0.625, 0.375): texel (2, 1).
  QuadOptions o;
  o.ref.scale = std::array<double, 2>{0.25, 0.25};
  o.ref.offset = std::array<double, 2>{0.5, 0.25};
  EXPECT_NEAR(reflectance(o, {0, 0, 0}, "transform.gltf").g, texels[1 * w + 2].g, 1e-6);
  // Rotation by π/2 with offset (0, 1): uv (u, v) → (v, 1 − u) (the extension's example);
  // the point uv (0.125, 0.375) → (0.375, 0.875): texel (1, 3).
  QuadOptions rot;
  rot.ref.rotation = M_PI / 2;
  rot.ref.offset = std::array<double, 2>{0, 1};
  EXPECT_NEAR(reflectance(rot, {-0.75, 0.25, 0}, "rotation.gltf").r, texels[3 * w + 1].r, 1e-6);
  // Wrap modes: scale 2 puts the quad's point uv (0.7, 0.1) at (1.4, 0.2): repeat → texel
  // (1, 0), clamp → (3, 0), mirror → (2, 0).
  const Vec3 p{0.4, 0.8, 0};
  const int wraps[3] = {10497, 33071, 33648};
  const int column[3] = {1, 3, 2};
  for (int k = 0; k < 3; ++k) {
    QuadOptions wo;
    wo.ref.scale = std::array<double, 2>{2, 2};
    wo.sampler.wrap_s = wo.sampler.wrap_t = wraps[k];
    EXPECT_NEAR(reflectance(wo, p, "wrap" + std::to_string(k) + ".gltf").r, texels[column[k]].r, 1e-6) << k;
  }
  // baseColorFactor × COLOR_0 × texture.
  QuadOptions c;
  c.factor = {0.5, 0.8, 1};
  c.vertex_colour = std::array<float, 3>{0.25f, 1, 0.5f};
  const Rgb r = reflectance(c, {-0.75, 0.75, 0}, "colour.gltf");  // texel (0, 0)
  EXPECT_NEAR(r.r, 0.5 * 0.25 * texels[0].r, 1e-6);
  EXPECT_NEAR(r.g, 0.8 * texels[0].g, 1e-6);
  EXPECT_NEAR(r.b, 0.5 * texels[0].b, 1e-6);
}

TEST(Texture, TextureMappedFaceReflectsItsAreaWeightedMeanInTheSolve) {
  const fs::path dir = test_dir();
  const auto bytes = write_png(dir / "tex8.png", 8, 8, 3);
  int w = 0, h = 0;
  const std::vector<Rgb> texels = linear_texels(dir / "tex8.png", w, h);
  Rgb mean;
  for (const Rgb& t : texels) mean += (1.0 / texels.size()) * t;
  QuadOptions o;
  o.sampler = {};  // bilinear, repeat: the interpolant's mean over one period is the texel mean
  o.factor = {0.9, 0.9, 0.9};
  const Scene s = load_gltf(textured_quad("tex8.png", bytes, o).write_gltf(dir / "solve.gltf"));
  const RayTracer tracer(s.mesh);
  const AspectIrradiance aspect(s.mesh, s.lights);
  GlobalIlluminationParams gp;
  gp.mesh.max_elements = 600;
  gp.solve_elements = 600;
  gp.progress = false;
  const GlobalIllumination gi(s, tracer, aspect, gp);
  const auto& rho = gi.element_reflectance();
  ASSERT_EQ(rho.size(), gi.mesh().elements.size());
  const int quad = locate_face(s, {0, 0, 0});
  Rgb sum;
  double area = 0;
  int elements = 0;
  for (size_t e = 0; e < rho.size(); ++e) {
    const MeshElement& el = gi.mesh().elements[e];
    if (el.face != quad) continue;
    sum += el.area * rho[e];
    area += el.area;
    ++elements;
  }
  EXPECT_GT(elements, 50);
  EXPECT_NEAR(area, 4, 1e-9);
  const Rgb solve_mean = (1.0 / area) * sum;
  std::printf("%d elements: area-weighted mean reflectance / (factor x texel mean) - 1 = %.2g, %.2g, %.2g\n", elements,
              solve_mean.r / (0.9 * mean.r) - 1, solve_mean.g / (0.9 * mean.g) - 1, solve_mean.b / (0.9 * mean.b) - 1);
  EXPECT_NEAR(solve_mean.r, 0.9 * mean.r, 2e-4 * mean.r);
  EXPECT_NEAR(solve_mean.g, 0.9 * mean.g, 2e-4 * mean.g);
  EXPECT_NEAR(solve_mean.b, 0.9 * mean.b, 2e-4 * mean.b);
  // Not one lookup at the centroid: the elements' values differ (the texture varies).
  double lo = INFINITY, hi = 0;
  for (size_t e = 0; e < rho.size(); ++e)
    if (gi.mesh().elements[e].face == quad) { lo = std::min(lo, rho[e].r); hi = std::max(hi, rho[e].r); }
  EXPECT_GT(hi - lo, 0.05);
}

TEST(EmissiveMesh, AnEmissiveTextureIsAveragedPerLightWithPowerPreserved) {
  // The lamp of textured_quad given the 2 × 2 texture as its emissiveTexture: σ's radiance is
  // strength × the texture's mean (the lamp's uv spans the texture once), the deviation noted.
  const fs::path dir = test_dir();
  const auto bytes = write_png(dir / "tex2.png", 2, 2, 9);
  int w = 0, h = 0;
  const std::vector<Rgb> texels = linear_texels(dir / "tex2.png", w, h);
  Rgb mean;
  for (const Rgb& t : texels) mean += 0.25 * t;
  fx::Builder b;
  const int image = b.image_data_uri(bytes);
  fx::Material lamp{.name = "lamp", .emissive = {1, 1, 1}, .strength = 10};
  lamp.emissive_texture.texture = b.texture(image);
  const int m = b.material(lamp);
  const int floor = b.material({.name = "floor"});
  fx::Primitive p{.positions = b.positions({{-0.5, 2, -0.5}, {0.5, 2, -0.5}, {0.5, 2, 0.5}, {-0.5, 2, -0.5}, {0.5, 2, 0.5}, {-0.5, 2, 0.5}}),
                  .material = m};
  p.texcoord0 = b.texcoords({{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}});
  b.node({.mesh = b.mesh({p}, "lamp")});
  b.node({.mesh = b.mesh({{.positions = b.positions({{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {-2, 0, -2}, {2, 0, 2}, {2, 0, -2}}),
                           .material = floor}}, "floor")});
  const Scene s = load_gltf(b.write_gltf(dir / "textured_lamp.gltf"));
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_NEAR(s.lights[0].radiance.r, 10 * mean.r, 2e-3 * 10 * mean.r);
  EXPECT_NEAR(s.lights[0].radiance.g, 10 * mean.g, 2e-3 * 10 * mean.g);
  const Rgb power = emitted_power(s);
  EXPECT_NEAR(power.b, M_PI * 1.0 * 10 * mean.b, 2e-3 * M_PI * 10 * mean.b);
  ASSERT_EQ(s.light_texture_deviation.size(), 1u);
  EXPECT_GT(s.light_texture_deviation[0], 0.01);
  std::printf("emissive texture: radiance / (strength x texel mean) - 1 = %.2g, deviation noted %.3g\n",
              s.lights[0].radiance.r / (10 * mean.r) - 1, s.light_texture_deviation[0]);
  // `info` lists the texture with its size, the deviation and the light's power.
  char* text = nullptr;
  size_t size = 0;
  std::FILE* out = open_memstream(&text, &size);
  print_scene_report(s, out);
  std::fclose(out);
  const std::string report(text, size);
  std::free(text);
  EXPECT_NE(report.find("texture 0: image 0 from data URI, 2 x 2"), std::string::npos) << report;
  EXPECT_NE(report.find("deviates from it by up to"), std::string::npos) << report;
  EXPECT_NE(report.find("#1 light 0"), std::string::npos) << report;
}

// ===== Many lights =========================================================================

namespace {

// Six square lights of different sizes and strengths at y = 2 facing down over a 4 × 4 m
// floor with a 0.6 m box in the middle.
fx::Builder six_lights() {
  fx::Builder b;
  const int white = b.material({.name = "white", .base = {0.7, 0.7, 0.7}});
  b.node({.mesh = b.mesh({{.positions = b.positions({{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {-2, 0, -2}, {2, 0, 2}, {2, 0, -2}}),
                           .material = white}}, "floor")});
  // The box: five faces (its bottom rests on the floor), outward.
  const float lo = -0.3f, hi = 0.3f, top = 0.6f;
  b.node({.mesh = b.mesh({{.positions = b.positions({
                               {lo, top, lo}, {lo, top, hi}, {hi, top, hi}, {lo, top, lo}, {hi, top, hi}, {hi, top, lo},  // +y
                               {lo, 0, hi}, {hi, 0, hi}, {hi, top, hi}, {lo, 0, hi}, {hi, top, hi}, {lo, top, hi},        // +z
                               {hi, 0, lo}, {lo, 0, lo}, {lo, top, lo}, {hi, 0, lo}, {lo, top, lo}, {hi, top, lo},        // -z
                               {hi, 0, hi}, {hi, 0, lo}, {hi, top, lo}, {hi, 0, hi}, {hi, top, lo}, {hi, top, hi},        // +x
                               {lo, 0, lo}, {lo, 0, hi}, {lo, top, hi}, {lo, 0, lo}, {lo, top, hi}, {lo, top, lo}}),      // -x
                           .material = white}}, "box")});
  const double strengths[6] = {30, 2, 12, 0.5, 6, 1};
  const float sizes[6] = {0.4f, 0.3f, 0.5f, 0.2f, 0.25f, 0.6f};
  const float xs[6] = {-1.2f, 0, 1.2f, -1.2f, 0, 1.2f}, zs[6] = {-0.8f, -0.8f, -0.8f, 0.8f, 0.8f, 0.8f};
  for (int k = 0; k < 6; ++k) {
    const int lamp = b.material({.name = "lamp" + std::to_string(k), .emissive = {1, 0.9, 0.8}, .strength = strengths[k]});
    const float h = sizes[k] / 2, x = xs[k], z = zs[k];
    b.node({.mesh = b.mesh({{.positions = b.positions({{x - h, 2, z - h}, {x + h, 2, z - h}, {x + h, 2, z + h},
                                                       {x - h, 2, z - h}, {x + h, 2, z + h}, {x - h, 2, z + h}}),
                             .material = lamp}})});
  }
  return b;
}

double relative_rms_difference(const Image& a, const Image& b) {
  double diff = 0, energy = 0;
  for (size_t i = 0; i + 2 < a.rgb.size(); i += 3) {
    auto y = [](const Image& im, size_t j) { return 0.2126 * im.rgb[j] + 0.7152 * im.rgb[j + 1] + 0.0722 * im.rgb[j + 2]; };
    diff += (y(a, i) - y(b, i)) * (y(a, i) - y(b, i));
    energy += y(b, i) * y(b, i);
  }
  return std::sqrt(diff / energy);
}

}  // namespace

TEST(ManyLights, SampledLightsAgreeWithAllExactWithinTheStatedError) {
  const Scene s = load_gltf(six_lights().write_gltf(test_dir() / "six_lights.gltf"));
  ASSERT_EQ(s.lights.size(), 6u);
  for (RenderMethod method : {RenderMethod::aspect, RenderMethod::exact}) {
    RenderParams rp;
    rp.width = rp.height = 48;
    rp.spp = 4;
    rp.method = method;
    rp.bounces = method == RenderMethod::exact ? 1 : 0;
    rp.elements = rp.solve_elements = 400;
    // One mesh for both runs: the discontinuity mesh follows the exact lights' curves, so
    // with fewer exact lights it would differ by its own discretisation, not by the sampling.
    rp.uniform_mesh = true;
    rp.progress = false;
    RenderStats all_stats, split_stats;
    const Image all = render(s, rp, &all_stats);
    EXPECT_EQ(all_stats.lights_exact, 6);
    EXPECT_EQ(all_stats.lights_sampled, 0);
    rp.exact_lights = 2;
    const Image split = render(s, rp, &split_stats);
    EXPECT_EQ(split_stats.lights_exact, 2);
    EXPECT_EQ(split_stats.lights_sampled, 4);
    // The two most powerful: strength × area = 30·0.16 = 4.8 and 12·0.25 = 3, of 10.05 in all.
    const double total = 30 * 0.16 + 2 * 0.09 + 12 * 0.25 + 0.5 * 0.04 + 6 * 0.0625 + 1 * 0.36;
    EXPECT_NEAR(split_stats.exact_power_fraction, (4.8 + 3) / total, 1e-6);
    EXPECT_GT(split_stats.sampled_error, 0);
    const double diff = relative_rms_difference(split, all);
    EXPECT_LT(diff, 2 * split_stats.sampled_error) << to_string(method) << ": stated " << split_stats.sampled_error;
    EXPECT_GT(diff, 0);
    std::printf("%s: stated error %.3g, measured %.3g (exact power %.3g)\n", to_string(method),
                split_stats.sampled_error, diff, split_stats.exact_power_fraction);
  }
}
