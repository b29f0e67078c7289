#include "penumbra/renderer/gltf_loader.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <sstream>

#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/mat4.hpp"

namespace penumbra {
namespace {

// Column-major 4×4 affine transform, as glTF stores it.

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Vec3 transform_point(const Mat4& m, Vec3 p) {
  return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12],
          m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
          m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

Vec3 transform_vector(const Mat4& m, Vec3 d) {
  return {m[0] * d.x + m[4] * d.y + m[8] * d.z, m[1] * d.x + m[5] * d.y + m[9] * d.z,
          m[2] * d.x + m[6] * d.y + m[10] * d.z};
}

double determinant3(const Mat4& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
         m[8] * (m[1] * m[6] - m[5] * m[2]);
}

class Loader {
 public:
  explicit Loader(std::string path) : path_(std::move(path)) {}

  Scene load() {
    namespace fs = std::filesystem;
    if (!fs::exists(path_)) fail("cannot open: no such file");
    if (fs::is_directory(path_)) fail("cannot open: is a directory");
    tinygltf::TinyGLTF gltf;
    // Keep each image's encoded bytes (file, data URI or bufferView); OpenImageIO decodes
    // those a material uses (texture.hpp). A missing file is tinygltf's warning, not an error.
    gltf.SetImageLoader(
        [](tinygltf::Image*, const int index, std::string*, std::string*, int, int,
           const unsigned char* bytes, int size, void* self) {
          auto& store = static_cast<Loader*>(self)->image_bytes_;
          if (index >= int(store.size())) store.resize(index + 1);
          store[index].assign(bytes, bytes + size);
          return true;
        },
        this);
    std::string err, warn;
    const std::string ext = fs::path(path_).extension().string();
    bool ok = false;
    if (ext == ".glb" || ext == ".GLB")
      ok = gltf.LoadBinaryFromFile(&model_, &err, &warn, path_);
    else if (ext == ".gltf" || ext == ".GLTF")
      ok = gltf.LoadASCIIFromFile(&model_, &err, &warn, path_);
    else
      fail("unknown file type '" + ext + "' (expected .gltf or .glb)");
    if (!ok) fail("not a valid glTF 2.0 file: " + trim(err.empty() ? warn : err));
    if (!warn.empty()) scene_.warnings.push_back(path_ + ": " + trim(warn));

    read_materials();
    needs_attributes_ = textures_ != nullptr;
    for (const auto& mesh : model_.meshes)
      for (const auto& prim : mesh.primitives) needs_attributes_ = needs_attributes_ || prim.attributes.count("COLOR_0");
    const auto roots = root_nodes();
    for (int n : roots) visit(n, identity(), 0);
    if (soup_.triangles.empty()) fail("no triangles in the scene");
    scene_.path = path_;
    scene_.input_triangles = soup_.triangles.size();
    finish_scene(scene_, soup_, names_);
    if (needs_attributes_) scene_.triangle_attributes = std::move(attributes_);
    average_emissive_textures();
    if (!camera_found_) scene_.camera = default_camera(scene_.mesh.bounds);
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_ + ": " + what); }

  static std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (char& c : s) if (c == '\n') c = ';';
    return s;
  }

  static Rgb rgb(const std::vector<double>& v, Rgb fallback) {
    return v.size() >= 3 ? Rgb{v[0], v[1], v[2]} : fallback;
  }

  void read_materials() {
    for (size_t i = 0; i < model_.materials.size(); ++i) {
      const auto& m = model_.materials[i];
      const std::string where = "material " + std::to_string(i) + (m.name.empty() ? "" : " ('" + m.name + "')");
      Material mat;
      mat.name = m.name.empty() ? "material " + std::to_string(i) : m.name;
      mat.reflectance = rgb(m.pbrMetallicRoughness.baseColorFactor, {1, 1, 1});
      Rgb e = rgb(m.emissiveFactor, {0, 0, 0});
      double strength = 1;
      auto ext = m.extensions.find("KHR_materials_emissive_strength");
      if (ext != m.extensions.end() && ext->second.Has("emissiveStrength"))
        strength = ext->second.Get("emissiveStrength").GetNumberAsDouble();
      mat.emission = strength * e;
      mat.double_sided = m.doubleSided;
      for (double c : {mat.reflectance.r, mat.reflectance.g, mat.reflectance.b, mat.emission.r,
                       mat.emission.g, mat.emission.b, strength})
        if (!std::isfinite(c) || c < 0) fail(where + ": colour or strength negative or not finite");
      if (mat.reflectance.r > 1 || mat.reflectance.g > 1 || mat.reflectance.b > 1)
        fail(where + ": baseColorFactor above 1 (reflectance must be at most 1)");
      mat.base_color_texture = binding(m.pbrMetallicRoughness.baseColorTexture, where + ": baseColorTexture", "baseColorFactor");
      mat.emissive_texture = binding(m.emissiveTexture, where + ": emissiveTexture", "emissiveFactor");
      if (m.pbrMetallicRoughness.metallicFactor > 0)
        scene_.warnings.push_back(path_ + ": " + where + ": metallicFactor ignored (all surfaces are diffuse)");
      scene_.materials.push_back(mat);
    }
    default_material_ = int(scene_.materials.size());
    Material fallback;
    fallback.name = "default";
    fallback.reflectance = {0.8, 0.8, 0.8};
    scene_.materials.push_back(fallback);
  }

  // Decodes image `index` once (its bytes kept by the image callback); -1 when it cannot be.
  int decoded_image(int index, const std::string& where, const std::string& fallback) {
    auto [it, fresh] = image_ids_.emplace(index, -1);
    if (!fresh) return it->second;
    const auto& img = model_.images[index];
    std::string name = "image " + std::to_string(index);
    if (!img.name.empty()) name += " ('" + img.name + "')";
    std::string source = !img.uri.empty() && img.uri.rfind("data:", 0) != 0 ? img.uri
                         : img.bufferView >= 0 ? "bufferView " + std::to_string(img.bufferView) : "data URI";
    name += " from " + source;
    const std::string hint = !img.uri.empty() && img.uri.rfind("data:", 0) != 0 ? img.uri
                             : img.mimeType == "image/jpeg" ? "image.jpg" : "image.png";
    if (index >= int(image_bytes_.size()) || image_bytes_[index].empty()) {
      scene_.warnings.push_back(path_ + ": " + where + ": " + name + " is missing or unreadable (" + fallback + " used)");
      return -1;
    }
    if (!textures_) textures_ = std::make_shared<SceneTextures>();
    std::string error;
    const int id = textures_->add_image(name, hint, image_bytes_[index], error);
    if (id < 0) {
      scene_.warnings.push_back(path_ + ": " + where + ": " + name + ": " + error + " (" + fallback + " used)");
      return -1;
    }
    it->second = id;
    return id;
  }

  TextureBinding binding(const tinygltf::TextureInfo& info, const std::string& where, const std::string& fallback) {
    TextureBinding b;
    if (info.index < 0) return b;
    if (info.index >= int(model_.textures.size())) fail(where + ": texture " + std::to_string(info.index) + " out of range");
    const auto& tex = model_.textures[info.index];
    if (tex.source < 0 || tex.source >= int(model_.images.size())) {
      scene_.warnings.push_back(path_ + ": " + where + ": texture " + std::to_string(info.index) +
                                " has no image (" + fallback + " used)");
      return b;
    }
    b.texcoord = info.texCoord;
    auto tt = info.extensions.find("KHR_texture_transform");
    double offset[2] = {0, 0}, scale[2] = {1, 1}, rotation = 0;
    if (tt != info.extensions.end()) {
      const auto& v = tt->second;
      auto pair = [&](const char* key, double* out) {
        if (!v.Has(key)) return;
        const auto& a = v.Get(key);
        if (a.IsArray() && a.ArrayLen() == 2)
          for (int k = 0; k < 2; ++k) out[k] = a.Get(k).GetNumberAsDouble();
      };
      pair("offset", offset);
      pair("scale", scale);
      if (v.Has("rotation")) rotation = v.Get("rotation").GetNumberAsDouble();
      if (v.Has("texCoord")) b.texcoord = v.Get("texCoord").GetNumberAsInt();
    }
    // KHR_texture_transform: uv' = T·R·S·uv with R = [cos sin; −sin cos] (the extension's
    // GLSL, column-major).
    const double c = std::cos(rotation), s = std::sin(rotation);
    b.transform = {c * scale[0], s * scale[1], offset[0], -s * scale[0], c * scale[1], offset[1]};
    for (double x : b.transform)
      if (!std::isfinite(x)) fail(where + ": KHR_texture_transform is not finite");
    if (b.texcoord < 0 || b.texcoord > 1) {
      scene_.warnings.push_back(path_ + ": " + where + ": TEXCOORD_" + std::to_string(b.texcoord) +
                                " is not supported (TEXCOORD_0 and _1 are; " + fallback + " used)");
      return b;
    }
    if (tex.sampler >= 0 && tex.sampler < int(model_.samplers.size())) {
      const auto& smp = model_.samplers[tex.sampler];
      auto wrap = [](int w) {
        return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE      ? TextureWrap::clamp
               : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureWrap::mirror
                                                             : TextureWrap::repeat;
      };
      b.wrap_s = wrap(smp.wrapS);
      b.wrap_t = wrap(smp.wrapT);
      b.nearest = smp.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    b.image = decoded_image(tex.source, where, fallback);
    return b;
  }

  // Each light σ gets its material's emission × the emissive texture's mean over σ.
  void average_emissive_textures() {
    if (!textures_) return;
    scene_.textures = textures_;
    scene_.light_texture_deviation.assign(scene_.lights.size(), 0.0);
    for (size_t k = 0; k < scene_.lights.size(); ++k) {
      const int f = scene_.lights[k].polygon.face;
      if (!scene_.material(f).emissive_texture.active()) continue;
      const Rgb mean = mean_emission_texture(scene_, f, &scene_.light_texture_deviation[k]);
      scene_.lights[k].radiance = scene_.lights[k].radiance * mean;
    }
  }

  std::vector<int> root_nodes() {
    if (!model_.scenes.empty()) {
      int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
      if (s >= int(model_.scenes.size())) fail("scene index " + std::to_string(s) + " out of range");
      return model_.scenes[s].nodes;
    }
    std::vector<bool> child(model_.nodes.size(), false);
    for (const auto& n : model_.nodes)
      for (int c : n.children)
        if (c >= 0 && c < int(child.size())) child[c] = true;
    std::vector<int> roots;
    for (size_t i = 0; i < child.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
    return roots;
  }

  Mat4 local_transform(const tinygltf::Node& node, const std::string& where) {
    Mat4 m = identity();
    if (node.matrix.size() == 16) {
      for (int i = 0; i < 16; ++i) m[i] = node.matrix[i];
    } else {
      if (!node.matrix.empty()) fail(where + ": matrix must have 16 numbers");
      Mat4 t = identity(), r = identity(), s = identity();
      if (node.translation.size() == 3) { t[12] = node.translation[0]; t[13] = node.translation[1]; t[14] = node.translation[2]; }
      if (node.scale.size() == 3) { s[0] = node.scale[0]; s[5] = node.scale[1]; s[10] = node.scale[2]; }
      if (node.rotation.size() == 4) {
        double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
        const double len = std::sqrt(x * x + y * y + z * z + w * w);
        if (!(len > 0)) fail(where + ": rotation quaternion is zero or not finite");
        x /= len; y /= len; z /= len; w /= len;
        r = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
             2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
             2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
             0, 0, 0, 1};
      }
      m = multiply(t, multiply(r, s));
    }
    for (double v : m)
      if (!std::isfinite(v)) fail(where + ": transform is not finite");
    return m;
  }

  void visit(int index, const Mat4& parent, int depth) {
    if (index < 0 || index >= int(model_.nodes.size())) fail("node index " + std::to_string(index) + " out of range");
    if (depth > 256) fail("node " + std::to_string(index) + ": hierarchy deeper than 256 (a cycle?)");
    const auto& node = model_.nodes[index];
    const std::string where = "node " + std::to_string(index) + (node.name.empty() ? "" : " ('" + node.name + "')");
    const Mat4 world = multiply(parent, local_transform(node, where));
    if (node.mesh >= 0) {
      if (node.mesh >= int(model_.meshes.size())) fail(where + ": mesh index out of range");
      add_mesh(node.mesh, world, where);
    }
    if (node.camera >= 0 && !camera_found_) {
      if (node.camera >= int(model_.cameras.size())) fail(where + ": camera index out of range");
      const auto& cam = model_.cameras[node.camera];
      if (cam.type == "perspective") {
        Camera c;
        c.position = transform_point(world, {0, 0, 0});
        c.forward = normalize(transform_vector(world, {0, 0, -1}));
        c.up = normalize(transform_vector(world, {0, 1, 0}));
        c.yfov = cam.perspective.yfov;
        if (cam.perspective.aspectRatio > 0) c.aspect_ratio = cam.perspective.aspectRatio;
        c.source = "glTF " + where;
        if (!(c.yfov > 0 && c.yfov < 3.14) || !is_finite(c.position) || !is_finite(c.forward))
          fail(where + ": camera " + std::to_string(node.camera) + ": invalid perspective camera");
        scene_.camera = c;
        camera_found_ = true;
      } else {
        scene_.warnings.push_back(path_ + ": " + where + ": " + cam.type + " camera ignored (perspective only)");
      }
    }
    for (int c : node.children) visit(c, world, depth + 1);
  }

  // Reads accessor `index` as `count` elements of `comps` components into doubles.
  std::vector<double> read_accessor(int index, int type, const std::string& where, bool indices) {
    return read_elements(index, where, indices ? "indices" : "POSITION", {type}, indices ? 1 : 3,
                         indices ? Components::unsigned_int : Components::float_only);
  }

  enum class Components { float_only, unsigned_int, float_or_normalized };

  // Reads accessor `index` as doubles, `comps` per element (the accessor's type must be one
  // of `types`); normalized unsigned bytes/shorts map to [0, 1].
  std::vector<double> read_elements(int index, const std::string& where, const std::string& what,
                                    const std::vector<int>& types, int comps, Components kind) {
    if (index < 0 || index >= int(model_.accessors.size())) fail(where + ": accessor " + std::to_string(index) + " out of range");
    const auto& acc = model_.accessors[index];
    const std::string aw = where + ": accessor " + std::to_string(index);
    if (acc.sparse.isSparse) fail(aw + ": sparse accessors are not supported");
    if (std::find(types.begin(), types.end(), acc.type) == types.end())
      fail(aw + (what == "indices" ? ": indices must be SCALAR"
                 : what == "POSITION" ? ": POSITION must be VEC3"
                                     : ": " + what + " has the wrong type"));
    if (acc.type == TINYGLTF_TYPE_VEC4) comps = 4;
    if (acc.bufferView < 0 || acc.bufferView >= int(model_.bufferViews.size())) fail(aw + ": bufferView missing or out of range");
    const auto& view = model_.bufferViews[acc.bufferView];
    if (view.buffer < 0 || view.buffer >= int(model_.buffers.size())) fail(aw + ": buffer out of range");
    const auto& buf = model_.buffers[view.buffer].data;
    size_t csize = 0;
    switch (acc.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: csize = 4; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: csize = 4; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: csize = 2; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: csize = 1; break;
      default: fail(aw + ": unsupported component type " + std::to_string(acc.componentType));
    }
    const bool is_float = acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    if (kind == Components::float_only && !is_float) fail(aw + ": " + what + " must be FLOAT");
    if (kind == Components::unsigned_int && is_float) fail(aw + ": indices must be unsigned integers");
    if (kind == Components::float_or_normalized && !is_float &&
        (!acc.normalized || acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      fail(aw + ": " + what + " must be FLOAT or normalized unsigned byte/short");
    const double scale = kind != Components::float_or_normalized || is_float ? 1.0
                         : acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 1.0 / 255 : 1.0 / 65535;
    const size_t elem = comps * csize;
    const size_t stride = view.byteStride ? view.byteStride : elem;
    if (stride < elem) fail(aw + ": byteStride " + std::to_string(stride) + " is smaller than one element (" + std::to_string(elem) + " bytes)");
    const size_t start = view.byteOffset + acc.byteOffset;
    if (view.byteOffset > buf.size() || view.byteLength > buf.size() - view.byteOffset)
      fail(aw + ": bufferView " + std::to_string(acc.bufferView) + " runs past the end of its buffer");
    if (acc.count > 0) {
      // Divide rather than multiply: a huge count must not wrap around size_t.
      const bool fits = acc.byteOffset <= view.byteLength && elem <= view.byteLength - acc.byteOffset &&
                        acc.count - 1 <= (view.byteLength - acc.byteOffset - elem) / stride;
      if (!fits)
        fail(aw + ": " + std::to_string(acc.count) + " elements run past the end of bufferView " +
             std::to_string(acc.bufferView) + " (" + std::to_string(view.byteLength) + " bytes)");
    }
    std::vector<double> out(acc.count * comps);
    for (size_t i = 0; i < acc.count; ++i)
      for (int c = 0; c < comps; ++c) {
        const unsigned char* p = buf.data() + start + i * stride + c * csize;
        double v = 0;
        switch (acc.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); v = f; break; }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u; std::memcpy(&u, p, 4); v = u; break; }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t u; std::memcpy(&u, p, 2); v = u; break; }
          default: v = *p;
        }
        out[i * comps + c] = scale * v;
      }
    return out;
  }

  // TEXCOORD_n (VEC2) and COLOR_0 (VEC3/VEC4, alpha dropped) per vertex, or empty.
  struct VertexAttributes {
    std::array<std::vector<double>, 2> uv;
    std::vector<double> color;
    int color_comps = 3;
  };
  VertexAttributes read_vertex_attributes(const tinygltf::Primitive& prim, size_t nv, const std::string& where) {
    VertexAttributes va;
    for (int set = 0; set < 2; ++set) {
      auto it = prim.attributes.find("TEXCOORD_" + std::to_string(set));
      if (it == prim.attributes.end()) continue;
      va.uv[set] = read_elements(it->second, where, "TEXCOORD_" + std::to_string(set), {TINYGLTF_TYPE_VEC2}, 2,
                                 Components::float_or_normalized);
      if (va.uv[set].size() != 2 * nv) fail(where + ": TEXCOORD_" + std::to_string(set) + " count differs from POSITION's");
      for (double x : va.uv[set])
        if (!std::isfinite(x)) fail(where + ": TEXCOORD_" + std::to_string(set) + " is not finite");
    }
    auto it = prim.attributes.find("COLOR_0");
    if (it != prim.attributes.end()) {
      va.color_comps = model_.accessors.at(it->second).type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
      va.color = read_elements(it->second, where, "COLOR_0", {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4}, 3,
                               Components::float_or_normalized);
      if (va.color.size() != size_t(va.color_comps) * nv) fail(where + ": COLOR_0 count differs from POSITION's");
      for (double x : va.color)
        if (!std::isfinite(x) || x < 0 || x > 1) fail(where + ": COLOR_0 outside [0, 1]");
    }
    return va;
  }

  void add_mesh(int mesh_index, const Mat4& world, const std::string& node_where) {
    const auto& mesh = model_.meshes[mesh_index];
    const bool mirrored = determinant3(world) < 0;  // a mirror flips the winding
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const auto& prim = mesh.primitives[pi];
      const std::string where = node_where + ", mesh " + std::to_string(mesh_index) +
                                (mesh.name.empty() ? "" : " ('" + mesh.name + "')") +
                                ", primitive " + std::to_string(pi);
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
        fail(where + ": mode " + std::to_string(mode) + " is not a triangle primitive (points and lines are not surfaces)");
      auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) fail(where + ": no POSITION attribute");
      const auto pos = read_accessor(pos_it->second, TINYGLTF_TYPE_VEC3, where, false);
      const size_t nv = pos.size() / 3;
      std::vector<size_t> idx;
      if (prim.indices >= 0) {
        for (double v : read_accessor(prim.indices, TINYGLTF_TYPE_SCALAR, where, true)) idx.push_back(size_t(v));
      } else {
        for (size_t i = 0; i < nv; ++i) idx.push_back(i);
      }
      for (size_t k = 0; k < idx.size(); ++k)
        if (idx[k] >= nv)
          fail(where + ": index " + std::to_string(idx[k]) + " (at position " + std::to_string(k) + ") out of range (" + std::to_string(nv) + " vertices)");
      std::vector<std::array<size_t, 3>> tris;
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (idx.size() % 3 != 0) fail(where + ": " + std::to_string(idx.size()) + " indices is not a multiple of 3");
        for (size_t k = 0; k + 2 < idx.size(); k += 3) tris.push_back({idx[k], idx[k + 1], idx[k + 2]});
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t k = 0; k + 2 < idx.size(); ++k)
          tris.push_back(k % 2 == 0 ? std::array<size_t, 3>{idx[k], idx[k + 1], idx[k + 2]}
                                    : std::array<size_t, 3>{idx[k + 1], idx[k], idx[k + 2]});
      } else {
        for (size_t k = 1; k + 1 < idx.size(); ++k) tris.push_back({idx[0], idx[k], idx[k + 1]});
      }
      int material = prim.material;
      if (material >= int(model_.materials.size())) fail(where + ": material " + std::to_string(material) + " out of range");
      if (material < 0) material = default_material_;
      std::vector<Vec3> world_pos(nv);
      for (size_t v = 0; v < nv; ++v) {
        const Vec3 local{pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
        if (!is_finite(local)) fail(where + ": vertex " + std::to_string(v) + " has a NaN or infinite coordinate");
        world_pos[v] = transform_point(world, local);
        if (!is_finite(world_pos[v])) fail(where + ": vertex " + std::to_string(v) + " is not finite after its node transform");
      }
      VertexAttributes va;
      if (needs_attributes_) va = read_vertex_attributes(prim, nv, where);
      if (!va.color.empty()) scene_.materials[material].vertex_colors = true;
      for (size_t t = 0; t < tris.size(); ++t) {
        std::array<Vec3, 3> tri{world_pos[tris[t][0]], world_pos[tris[t][1]], world_pos[tris[t][2]]};
        std::array<size_t, 3> corner = tris[t];
        if (mirrored) { std::swap(tri[1], tri[2]); std::swap(corner[1], corner[2]); }
        if (needs_attributes_) {
          TriangleAttributes a;
          for (int k = 0; k < 3; ++k) {
            for (int set = 0; set < 2; ++set)
              if (!va.uv[set].empty())
                a.uv[set][k] = {float(va.uv[set][2 * corner[k]]), float(va.uv[set][2 * corner[k] + 1])};
            if (!va.color.empty()) {
              const double* c = &va.color[va.color_comps * corner[k]];
              a.color[k] = {c[0], c[1], c[2]};
            }
          }
          attributes_.push_back(a);
        }
        soup_.triangles.push_back(tri);
        soup_.group.push_back(material);
        names_.push_back(where + ", triangle " + std::to_string(t));
      }
    }
  }

  std::string path_;
  tinygltf::Model model_;
  Scene scene_;
  TriangleSoup soup_;
  std::vector<std::string> names_;
  int default_material_ = 0;
  bool camera_found_ = false;
  std::vector<std::vector<unsigned char>> image_bytes_;   ///< per glTF image, from the image callback
  std::map<int, int> image_ids_;                          ///< glTF image → SceneTextures id (-1: failed)
  std::shared_ptr<SceneTextures> textures_;
  bool needs_attributes_ = false;
  std::vector<TriangleAttributes> attributes_;            ///< per soup triangle, when needed
};

}  // namespace

Scene load_gltf(const std::string& path) { return Loader(path).load(); }

}  // namespace penumbra
