#include "penumbra/renderer/texture.hpp"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "penumbra/renderer/scene.hpp"

namespace penumbra {

double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

struct SceneTextures::Impl {
  OIIO::TextureSystem* system = nullptr;
  std::filesystem::path directory;
  std::vector<OIIO::TextureSystem::TextureHandle*> handles;
  ~Impl() {
    if (system) OIIO::TextureSystem::destroy(system);
    std::error_code ec;
    if (!directory.empty()) std::filesystem::remove_all(directory, ec);
  }
};

SceneTextures::SceneTextures() : impl_(std::make_unique<Impl>()) {
  // A private TextureSystem (not the process-wide shared one), so its cache dies with us.
  impl_->system = OIIO::TextureSystem::create(false);
  impl_->system->attribute("max_memory_MB", 512.0f);
  impl_->system->attribute("autotile", 64);
}

SceneTextures::~SceneTextures() = default;

int SceneTextures::add_image(const std::string& name, const std::string& format_hint,
                             const std::vector<unsigned char>& bytes, std::string& error) {
  static std::atomic<int> counter{0};
  TextureImageInfo info;
  info.name = name;
  info.mean = {1, 1, 1};
  if (impl_->directory.empty()) {
    impl_->directory = std::filesystem::temp_directory_path() /
                       ("penumbra-textures-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::create_directories(impl_->directory);
  }
  // The encoded bytes go to a file named by their format (magic number, else the hint's
  // extension), which OpenImageIO opens like any image file.
  std::string ext = std::filesystem::path(format_hint).extension().string();
  if (bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' && bytes[3] == 'G') ext = ".png";
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) ext = ".jpg";
  if (ext.empty() || ext.size() > 5) ext = ".png";
  const std::string id = std::to_string(images_.size());
  const std::string encoded = (impl_->directory / ("source" + id + ext)).string();
  {
    std::ofstream out(encoded, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) {
      error = "cannot write a temporary copy to " + encoded;
      return -1;
    }
  }
  auto in = OIIO::ImageInput::open(encoded);
  if (!in) {
    error = "cannot decode: " + OIIO::geterror();
    if (error.size() > 200) error.resize(200);
    return -1;
  }
  const OIIO::ImageSpec spec = in->spec();
  info.width = spec.width;
  info.height = spec.height;
  info.channels = spec.nchannels;
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    error = "empty image";
    return -1;
  }
  std::vector<float> pixels(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    error = "cannot read pixels: " + in->geterror();
    return -1;
  }
  in->close();
  // Linear RGB: grey (and grey + alpha) replicated, alpha dropped (surfaces are opaque).
  OIIO::ImageSpec out_spec(spec.width, spec.height, 3, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf linear(out_spec);
  std::vector<float> rgb(size_t(spec.width) * spec.height * 3);
  double sum[3] = {0, 0, 0};
  for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i)
    for (int c = 0; c < 3; ++c) {
      const int src = spec.nchannels >= 3 ? c : 0;
      const double v = srgb_to_linear(std::clamp<double>(pixels[i * spec.nchannels + src], 0.0, 1.0));
      rgb[i * 3 + c] = float(v);
      sum[c] += v;
    }
  linear.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, rgb.data());
  const double n = double(spec.width) * spec.height;
  info.mean = {sum[0] / n, sum[1] / n, sum[2] / n};

  const std::string file = (impl_->directory / ("image" + id + ".exr")).string();
  OIIO::ImageSpec tx_config;
  tx_config.attribute("maketx:filtername", "box");  // each MIP texel: the mean of the four below
  tx_config.attribute("tile_width", 64);
  tx_config.attribute("tile_height", 64);
  tx_config.attribute("compression", "zip");
  tx_config.attribute("maketx:fixnan", "none");
  if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, linear, file, tx_config)) {
    error = "cannot build its MIP-map: " + OIIO::geterror();
    return -1;
  }
  info.loaded = true;
  impl_->handles.push_back(impl_->system->get_texture_handle(OIIO::ustring(file)));
  images_.push_back(info);
  return int(images_.size() - 1);
}

Rgb SceneTextures::lookup(const TextureBinding& b, std::array<double, 2> uv, std::array<double, 2> d1,
                          std::array<double, 2> d2) const {
  if (b.image < 0 || b.image >= int(impl_->handles.size())) return {1, 1, 1};
  const auto& m = b.transform;
  const float s = float(m[0] * uv[0] + m[1] * uv[1] + m[2]);
  const float t = float(m[3] * uv[0] + m[4] * uv[1] + m[5]);
  const float dsdx = float(m[0] * d1[0] + m[1] * d1[1]), dtdx = float(m[3] * d1[0] + m[4] * d1[1]);
  const float dsdy = float(m[0] * d2[0] + m[1] * d2[1]), dtdy = float(m[3] * d2[0] + m[4] * d2[1]);
  OIIO::TextureOpt opt;
  auto wrap = [](TextureWrap w) {
    switch (w) {
      case TextureWrap::clamp: return OIIO::TextureOpt::WrapClamp;
      case TextureWrap::mirror: return OIIO::TextureOpt::WrapMirror;
      default: return OIIO::TextureOpt::WrapPeriodic;
    }
  };
  opt.swrap = wrap(b.wrap_s);
  opt.twrap = wrap(b.wrap_t);
  opt.interpmode = b.nearest ? OIIO::TextureOpt::InterpClosest : OIIO::TextureOpt::InterpBilinear;
  opt.mipmode = OIIO::TextureOpt::MipModeTrilinear;
  float out[3] = {1, 1, 1};
  if (!impl_->system->texture(impl_->handles[b.image], nullptr, opt, s, t, dsdx, dtdx, dsdy, dtdy, 3, out))
    return {1, 1, 1};
  return {out[0], out[1], out[2]};
}

namespace {

// Barycentric coordinates of p in triangle (a, b, c) (p in its plane).
std::array<double, 3> barycentric(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 n = cross(b - a, c - a);
  const double nn = dot(n, n);
  if (!(nn > 0)) return {1, 0, 0};
  const double wb = dot(cross(p - a, c - a), n) / nn;
  const double wc = dot(cross(b - a, p - a), n) / nn;
  return {1 - wb - wc, wb, wc};
}

// The face triangle p lies in (the nearest when outside all, as on a shared edge).
int locate_triangle(const Scene& scene, int face, Vec3 p) {
  const Face& f = scene.mesh.faces[face];
  int best = 0;
  double best_out = INFINITY;
  for (int i = 0; i < int(f.triangles.size()); ++i) {
    const auto& t = f.triangles[i];
    const auto w = barycentric(p, scene.mesh.vertices[t[0]], scene.mesh.vertices[t[1]], scene.mesh.vertices[t[2]]);
    const double out = std::max({-w[0], -w[1], -w[2], 0.0});
    if (out < best_out) { best_out = out; best = i; }
    if (out == 0) break;
  }
  return best;
}

struct SurfacePoint {
  const TriangleAttributes* attributes = nullptr;
  std::array<double, 3> w{1, 0, 0};
  std::array<Vec3, 3> corners;
};

SurfacePoint surface_point(const Scene& scene, int face, int triangle, Vec3 p) {
  const Face& f = scene.mesh.faces[face];
  if (triangle < 0 || triangle >= int(f.triangles.size())) triangle = locate_triangle(scene, face, p);
  SurfacePoint sp;
  const auto& t = f.triangles[triangle];
  for (int k = 0; k < 3; ++k) sp.corners[k] = scene.mesh.vertices[t[k]];
  sp.w = barycentric(p, sp.corners[0], sp.corners[1], sp.corners[2]);
  const int source = f.source_triangles[triangle];
  if (source < int(scene.triangle_attributes.size())) sp.attributes = &scene.triangle_attributes[source];
  return sp;
}

std::array<double, 2> uv_at(const SurfacePoint& sp, int set) {
  std::array<double, 2> uv{0, 0};
  if (!sp.attributes) return uv;
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 2; ++c) uv[c] += sp.w[k] * sp.attributes->uv[set][k][c];
  return uv;
}

// d(uv)/d(world) on the triangle, applied to a world displacement d in its plane.
std::array<double, 2> uv_differential(const SurfacePoint& sp, int set, Vec3 d) {
  if (!sp.attributes) return {0, 0};
  const auto w0 = barycentric(sp.corners[0] + d, sp.corners[0], sp.corners[1], sp.corners[2]);
  std::array<double, 2> out{0, 0};
  for (int k = 1; k < 3; ++k)
    for (int c = 0; c < 2; ++c) out[c] += w0[k] * (sp.attributes->uv[set][k][c] - sp.attributes->uv[set][0][c]);
  return out;
}

Rgb colour_at(const SurfacePoint& sp) {
  if (!sp.attributes) return {1, 1, 1};
  Rgb c;
  for (int k = 0; k < 3; ++k) c += sp.w[k] * sp.attributes->color[k];
  return c;
}

int texcoord_set(const TextureBinding& b) { return std::clamp(b.texcoord, 0, 1); }

// The texture at p with a footprint spanned by the world displacements d1, d2.
Rgb texture_at(const Scene& scene, const TextureBinding& b, const SurfacePoint& sp, Vec3 d1, Vec3 d2) {
  if (!b.active() || !scene.textures) return {1, 1, 1};
  const int set = texcoord_set(b);
  return scene.textures->lookup(b, uv_at(sp, set), uv_differential(sp, set, d1), uv_differential(sp, set, d2));
}

// Calls visit(point, d1, d2) at the centroids of a k×k subdivision of triangle (a, b, c),
// d1, d2 the sub-triangle's edge vectors (its footprint).
template <class Visit>
void subdivide(const std::array<Vec3, 3>& tri, int k, Visit&& visit) {
  const Vec3 e1 = (1.0 / k) * (tri[1] - tri[0]), e2 = (1.0 / k) * (tri[2] - tri[0]);
  for (int i = 0; i < k; ++i)
    for (int j = 0; i + j < k; ++j) {
      const Vec3 o = tri[0] + double(i) * e1 + double(j) * e2;
      visit(o + (1.0 / 3) * (e1 + e2), e1, e2);                    // upright
      if (i + j + 1 < k) visit(o + (2.0 / 3) * (e1 + e2), e1, e2);  // inverted (same area)
    }
}

// Sub-triangles per side so that each spans about one texel of binding b (at most 32).
int subdivision(const Scene& scene, const TextureBinding& b, const SurfacePoint& sp, const std::array<Vec3, 3>& tri) {
  if (!b.active() || !scene.textures || b.image >= int(scene.textures->images().size())) return 4;
  const auto& img = scene.textures->images()[b.image];
  double texels = 0;
  const int set = texcoord_set(b);
  for (int e = 0; e < 3; ++e) {
    const auto d = uv_differential(sp, set, tri[(e + 1) % 3] - tri[e]);
    const double su = d[0] * std::hypot(b.transform[0], b.transform[3]) * img.width;
    const double sv = d[1] * std::hypot(b.transform[1], b.transform[4]) * img.height;
    texels = std::max(texels, std::hypot(su, sv));
  }
  return std::clamp(int(std::ceil(texels)), 4, 32);
}

}  // namespace

bool reflectance_varies(const Scene& scene, int face) {
  const Material& m = scene.material(face);
  return m.base_color_texture.active() || m.vertex_colors;
}

Rgb reflectance_at(const Scene& scene, int face, int triangle, Vec3 p, Vec3 ray_dir, double distance,
                   double spread) {
  const Material& m = scene.material(face);
  if (!reflectance_varies(scene, face)) return m.reflectance;
  const SurfacePoint sp = surface_point(scene, face, triangle, p);
  Rgb rho = m.reflectance;
  if (m.vertex_colors) rho = rho * colour_at(sp);
  if (!m.base_color_texture.active()) return rho;
  // The footprint: two rays `spread` apart at `distance`, landing on the face's plane.
  Vec3 d1, d2;
  if (spread > 0 && distance > 0) {
    const Vec3 n = scene.mesh.faces[face].normal;
    const Vec3 dir = normalize(ray_dir);
    const Vec3 a = normalize(std::fabs(dir.x) < 0.9 ? cross(dir, Vec3{1, 0, 0}) : cross(dir, Vec3{0, 1, 0}));
    const Vec3 b = cross(dir, a);
    double along = dot(dir, n);  // the neighbouring ray meets the plane δ = dd − (n·dd / n·dir)·dir away
    if (std::fabs(along) < 1e-3) along = along < 0 ? -1e-3 : 1e-3;
    const Vec3 da = (distance * spread) * a, db = (distance * spread) * b;
    d1 = da - (dot(n, da) / along) * dir;
    d2 = db - (dot(n, db) / along) * dir;
  }
  return rho * texture_at(scene, m.base_color_texture, sp, d1, d2);
}

Rgb mean_reflectance(const Scene& scene, int face, const std::array<Vec3, 3>& tri) {
  const Material& m = scene.material(face);
  if (!reflectance_varies(scene, face)) return m.reflectance;
  const Vec3 centroid = (1.0 / 3) * (tri[0] + tri[1] + tri[2]);
  const int k = subdivision(scene, m.base_color_texture, surface_point(scene, face, -1, centroid), tri);
  Rgb sum;  // the k² sub-triangles have equal areas: their plain mean is the area mean
  int count = 0;
  subdivide(tri, k, [&](Vec3 q, Vec3 e1, Vec3 e2) {
    const SurfacePoint sp = surface_point(scene, face, -1, q);
    Rgb rho = m.reflectance;
    if (m.vertex_colors) rho = rho * colour_at(sp);
    if (m.base_color_texture.active()) rho = rho * texture_at(scene, m.base_color_texture, sp, e1, e2);
    sum += rho;
    ++count;
  });
  return count ? (1.0 / count) * sum : m.reflectance;
}

Rgb mean_emission_texture(const Scene& scene, int face, double* largest_deviation) {
  const Material& m = scene.material(face);
  if (largest_deviation) *largest_deviation = 0;
  if (!m.emissive_texture.active() || !scene.textures) return {1, 1, 1};
  const Face& f = scene.mesh.faces[face];
  std::vector<std::pair<Rgb, double>> values;  // sub-triangle value, area
  double area = 0;
  Rgb sum;
  for (int t = 0; t < int(f.triangles.size()); ++t) {
    std::array<Vec3, 3> tri;
    for (int k = 0; k < 3; ++k) tri[k] = scene.mesh.vertices[f.triangles[t][k]];
    const double a = 0.5 * length(cross(tri[1] - tri[0], tri[2] - tri[0]));
    const SurfacePoint sp0 = surface_point(scene, face, t, (1.0 / 3) * (tri[0] + tri[1] + tri[2]));
    const int k = subdivision(scene, m.emissive_texture, sp0, tri);
    const double piece = a / (k * k);
    subdivide(tri, k, [&](Vec3 q, Vec3 e1, Vec3 e2) {
      const SurfacePoint sp = surface_point(scene, face, t, q);
      const Rgb v = texture_at(scene, m.emissive_texture, sp, e1, e2);
      values.push_back({v, piece});
      sum += piece * v;
      area += piece;
    });
  }
  if (!(area > 0)) return {1, 1, 1};
  const Rgb mean = (1.0 / area) * sum;
  if (largest_deviation) {
    const double scale = std::max({mean.r, mean.g, mean.b, 1e-300});
    for (const auto& [v, a] : values)
      *largest_deviation = std::max(
          *largest_deviation,
          std::max({std::fabs(v.r - mean.r), std::fabs(v.g - mean.g), std::fabs(v.b - mean.b)}) / scale);
  }
  return mean;
}

}  // namespace penumbra
