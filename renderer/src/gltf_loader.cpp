#include "penumbra/renderer/gltf_loader.hpp"

#include <tiny_gltf.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <sstream>

#include "penumbra/renderer/input_error.hpp"

namespace penumbra {
namespace {

// Column-major 4×4 affine transform, as glTF stores it.
using Mat4 = std::array<double, 16>;

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[col * 4 + k];
      c[col * 4 + row] = s;
    }
  return c;
}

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
    // Textures are not used: skip decoding images (and failing on missing ones).
    gltf.SetImageLoader(
        [](tinygltf::Image*, const int, std::string*, std::string*, int, int,
           const unsigned char*, int, void*) { return true; },
        nullptr);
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
    const auto roots = root_nodes();
    for (int n : roots) visit(n, identity(), 0);
    if (soup_.triangles.empty()) fail("no triangles in the scene");
    scene_.path = path_;
    scene_.input_triangles = soup_.triangles.size();
    finish_scene(scene_, soup_, names_);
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
      if (m.pbrMetallicRoughness.baseColorTexture.index >= 0)
        scene_.warnings.push_back(path_ + ": " + where + ": baseColorTexture ignored (baseColorFactor used)");
      if (m.pbrMetallicRoughness.metallicFactor > 0)
        scene_.warnings.push_back(path_ + ": " + where + ": metallicFactor ignored (all surfaces are diffuse)");
      scene_.materials.push_back(mat);
    }
    default_material_ = int(scene_.materials.size());
    scene_.materials.push_back(Material{"default", {0.8, 0.8, 0.8}, {}, false});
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
    if (index < 0 || index >= int(model_.accessors.size())) fail(where + ": accessor " + std::to_string(index) + " out of range");
    const auto& acc = model_.accessors[index];
    const std::string aw = where + ": accessor " + std::to_string(index);
    if (acc.sparse.isSparse) fail(aw + ": sparse accessors are not supported");
    if (acc.type != type) fail(aw + (indices ? ": indices must be SCALAR" : ": POSITION must be VEC3"));
    if (acc.bufferView < 0 || acc.bufferView >= int(model_.bufferViews.size())) fail(aw + ": bufferView missing or out of range");
    const auto& view = model_.bufferViews[acc.bufferView];
    if (view.buffer < 0 || view.buffer >= int(model_.buffers.size())) fail(aw + ": buffer out of range");
    const auto& buf = model_.buffers[view.buffer].data;
    const int comps = indices ? 1 : 3;
    size_t csize = 0;
    switch (acc.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: csize = 4; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: csize = 4; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: csize = 2; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: csize = 1; break;
      default: fail(aw + ": unsupported component type " + std::to_string(acc.componentType));
    }
    if (!indices && acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) fail(aw + ": POSITION must be FLOAT");
    if (indices && acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) fail(aw + ": indices must be unsigned integers");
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
        out[i * comps + c] = v;
      }
    return out;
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
      for (size_t t = 0; t < tris.size(); ++t) {
        std::array<Vec3, 3> tri{world_pos[tris[t][0]], world_pos[tris[t][1]], world_pos[tris[t][2]]};
        if (mirrored) std::swap(tri[1], tri[2]);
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
};

}  // namespace

Scene load_gltf(const std::string& path) { return Loader(path).load(); }

}  // namespace penumbra
