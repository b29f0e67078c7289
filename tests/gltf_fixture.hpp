// A tiny header-only builder of glTF 2.0 test files (standard library only).
//
//   gltf_fixture::Builder b;
//   int white = b.material({.base = {0.8, 0.8, 0.8}});
//   int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
//   int mesh = b.mesh({{.positions = pos, .material = white}});
//   b.node({.mesh = mesh, .translation = {{0, 0, 1}}});
//   std::string path = b.write_gltf(dir / "tri.gltf");   // or write_glb
//
// Every accessor gets its own tightly packed bufferView in buffer 0. Positions are float32
// VEC3 written as raw bits (so NaN and infinity can be stored); indices are uint32.
#pragma once
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace gltf_fixture {

namespace fs = std::filesystem;

/// temp_directory_path()/"penumbra-tests-<pid>"/sub, created if needed.
inline fs::path temp_dir(const std::string& sub = "") {
  fs::path d = fs::temp_directory_path() / ("penumbra-tests-" + std::to_string(::getpid()));
  if (!sub.empty()) d /= sub;
  fs::create_directories(d);
  return d;
}

/// Writes `text` as is (e.g. malformed JSON); returns the path.
inline std::string write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

/// A textureInfo: texture index, TEXCOORD set, optional KHR_texture_transform.
struct TextureRef {
  int texture = -1;
  int texcoord = 0;
  std::optional<std::array<double, 2>> offset, scale;
  std::optional<double> rotation;
};

struct Material {
  std::string name;
  std::array<double, 3> base{1, 1, 1};        ///< pbrMetallicRoughness.baseColorFactor (rgb, a = 1)
  std::array<double, 3> emissive{0, 0, 0};    ///< emissiveFactor
  std::optional<double> strength;             ///< KHR_materials_emissive_strength
  TextureRef base_texture;                    ///< baseColorTexture
  TextureRef emissive_texture;                ///< emissiveTexture
};

/// A glTF sampler (-1: the field is omitted).
struct Sampler {
  int mag = -1, min = -1, wrap_s = -1, wrap_t = -1;
};

struct Primitive {
  int positions = -1;     ///< accessor
  int indices = -1;       ///< accessor, or -1 (non-indexed)
  int mode = -1;          ///< glTF mode (0 points, 1 lines, 4 triangles...), -1: omitted
  int material = -1;      ///< -1: omitted
  int texcoord0 = -1;     ///< TEXCOORD_0 accessor, or -1
  int color0 = -1;        ///< COLOR_0 accessor, or -1
};

struct Node {
  std::string name;
  int mesh = -1;
  std::optional<std::array<double, 3>> translation, scale;
  std::optional<std::array<double, 4>> rotation;   ///< quaternion x, y, z, w
  std::optional<std::array<double, 16>> matrix;    ///< column-major
  std::vector<int> children;
};

class Builder {
 public:
  /// A float32 VEC3 accessor; `count` overrides the declared element count (to make an
  /// accessor run past the end of its data).
  int positions(const std::vector<std::array<float, 3>>& p, std::optional<size_t> count = {}) {
    std::vector<unsigned char> bytes(p.size() * 12);
    std::memcpy(bytes.data(), p.data(), bytes.size());
    return accessor(bytes, 5126, "VEC3", count.value_or(p.size()));
  }

  /// A uint32 SCALAR accessor.
  int indices(const std::vector<uint32_t>& i) {
    std::vector<unsigned char> bytes(i.size() * 4);
    std::memcpy(bytes.data(), i.data(), bytes.size());
    return accessor(bytes, 5125, "SCALAR", i.size());
  }

  /// A float32 VEC2 accessor (TEXCOORD_n).
  int texcoords(const std::vector<std::array<float, 2>>& uv) {
    std::vector<unsigned char> bytes(uv.size() * 8);
    std::memcpy(bytes.data(), uv.data(), bytes.size());
    return accessor(bytes, 5126, "VEC2", uv.size());
  }

  /// A float32 VEC3 accessor (COLOR_0).
  int colors(const std::vector<std::array<float, 3>>& c) {
    std::vector<unsigned char> bytes(c.size() * 12);
    std::memcpy(bytes.data(), c.data(), bytes.size());
    return accessor(bytes, 5126, "VEC3", c.size());
  }

  /// An image by uri (a relative file name, written by the caller).
  int image_uri(const std::string& uri) { return push(images_, ImageDef{uri, "", -1}); }
  /// An image embedded as a base64 data URI.
  int image_data_uri(const std::vector<unsigned char>& bytes, const std::string& mime = "image/png") {
    return push(images_, ImageDef{"data:" + mime + ";base64," + base64(bytes), "", -1});
  }
  /// An image stored in a bufferView of buffer 0 (the .glb BIN chunk when written as .glb).
  int image_buffer_view(const std::vector<unsigned char>& bytes, const std::string& mime = "image/png") {
    return push(images_, ImageDef{"", mime, view(bytes)});
  }
  int sampler(const Sampler& s) { return push(samplers_, s); }
  int texture(int image, int sampler = -1) { return push(textures_, std::array<int, 2>{image, sampler}); }

  int material(const Material& m) { return push(materials_, m); }
  int mesh(const std::vector<Primitive>& primitives, const std::string& name = "") {
    return push(meshes_, MeshDef{name, primitives});
  }
  /// Nodes that are nobody's child are the roots of the one scene.
  int node(const Node& n) { return push(nodes_, n); }

  /// The glTF JSON; `buffer_uri` empty means no uri (the GLB BIN chunk).
  std::string json(const std::string& buffer_uri) const {
    std::ostringstream o;
    o.precision(17);
    o << R"({"asset":{"version":"2.0","generator":"gltf_fixture"},"scene":0,"scenes":[{"nodes":[)";
    std::vector<bool> child(nodes_.size());
    for (const Node& n : nodes_)
      for (int c : n.children) child.at(c) = true;
    const char* sep = "";
    for (size_t i = 0; i < nodes_.size(); ++i)
      if (!child[i]) { o << sep << i; sep = ","; }
    o << "]}],\"nodes\":[";
    for (size_t i = 0; i < nodes_.size(); ++i) {
      const Node& n = nodes_[i];
      o << (i ? "," : "") << "{\"name\":\"" << n.name << '"';
      if (n.mesh >= 0) o << ",\"mesh\":" << n.mesh;
      if (n.translation) o << ",\"translation\":" << list(*n.translation);
      if (n.rotation) o << ",\"rotation\":" << list(*n.rotation);
      if (n.scale) o << ",\"scale\":" << list(*n.scale);
      if (n.matrix) o << ",\"matrix\":" << list(*n.matrix);
      if (!n.children.empty()) o << ",\"children\":" << list(n.children);
      o << '}';
    }
    o << "],\"meshes\":[";
    for (size_t i = 0; i < meshes_.size(); ++i) {
      o << (i ? "," : "") << "{\"name\":\"" << meshes_[i].name << "\",\"primitives\":[";
      for (size_t k = 0; k < meshes_[i].primitives.size(); ++k) {
        const Primitive& p = meshes_[i].primitives[k];
        o << (k ? "," : "") << "{\"attributes\":{\"POSITION\":" << p.positions;
        if (p.texcoord0 >= 0) o << ",\"TEXCOORD_0\":" << p.texcoord0;
        if (p.color0 >= 0) o << ",\"COLOR_0\":" << p.color0;
        o << '}';
        if (p.indices >= 0) o << ",\"indices\":" << p.indices;
        if (p.mode >= 0) o << ",\"mode\":" << p.mode;
        if (p.material >= 0) o << ",\"material\":" << p.material;
        o << '}';
      }
      o << "]}";
    }
    o << ']';
    if (!materials_.empty()) {
      o << ",\"materials\":[";
      for (size_t i = 0; i < materials_.size(); ++i) {
        const Material& m = materials_[i];
        o << (i ? "," : "") << "{\"name\":\"" << m.name << "\",\"pbrMetallicRoughness\":{\"baseColorFactor\":"
          << list(std::array<double, 4>{m.base[0], m.base[1], m.base[2], 1}) << ",\"metallicFactor\":0";
        if (m.base_texture.texture >= 0) o << ",\"baseColorTexture\":" << texture_info(m.base_texture);
        o << "},\"emissiveFactor\":" << list(m.emissive);
        if (m.emissive_texture.texture >= 0) o << ",\"emissiveTexture\":" << texture_info(m.emissive_texture);
        if (m.strength)
          o << ",\"extensions\":{\"KHR_materials_emissive_strength\":{\"emissiveStrength\":" << *m.strength << "}}";
        o << '}';
      }
      o << ']';
    }
    if (!images_.empty()) {
      o << ",\"images\":[";
      for (size_t i = 0; i < images_.size(); ++i) {
        o << (i ? "," : "") << '{';
        if (images_[i].view >= 0)
          o << "\"bufferView\":" << images_[i].view << ",\"mimeType\":\"" << images_[i].mime << '"';
        else
          o << "\"uri\":\"" << images_[i].uri << '"';
        o << '}';
      }
      o << ']';
    }
    if (!samplers_.empty()) {
      o << ",\"samplers\":[";
      for (size_t i = 0; i < samplers_.size(); ++i) {
        const Sampler& sm = samplers_[i];
        o << (i ? "," : "") << '{';
        const char* sep = "";
        for (auto [key, v] : {std::pair{"magFilter", sm.mag}, {"minFilter", sm.min}, {"wrapS", sm.wrap_s}, {"wrapT", sm.wrap_t}})
          if (v >= 0) { o << sep << '"' << key << "\":" << v; sep = ","; }
        o << '}';
      }
      o << ']';
    }
    if (!textures_.empty()) {
      o << ",\"textures\":[";
      for (size_t i = 0; i < textures_.size(); ++i) {
        o << (i ? "," : "") << "{\"source\":" << textures_[i][0];
        if (textures_[i][1] >= 0) o << ",\"sampler\":" << textures_[i][1];
        o << '}';
      }
      o << ']';
    }
    o << ",\"extensionsUsed\":[\"KHR_materials_emissive_strength\",\"KHR_texture_transform\"],\"accessors\":[";
    for (size_t i = 0; i < accessors_.size(); ++i)
      o << (i ? "," : "") << "{\"bufferView\":" << accessors_[i].view << ",\"componentType\":" << accessors_[i].component
        << ",\"count\":" << accessors_[i].count << ",\"type\":\"" << accessors_[i].type << "\"}";
    o << "],\"bufferViews\":[";
    for (size_t i = 0; i < views_.size(); ++i)
      o << (i ? "," : "") << "{\"buffer\":0,\"byteOffset\":" << views_[i][0] << ",\"byteLength\":" << views_[i][1] << '}';
    o << "],\"buffers\":[{\"byteLength\":" << bin_.size();
    if (!buffer_uri.empty()) o << ",\"uri\":\"" << buffer_uri << '"';
    o << "}]}";
    return o.str();
  }

  /// A .gltf with the buffer embedded as a base64 data URI.
  std::string write_gltf(const fs::path& path) const {
    return write_text(path, json("data:application/octet-stream;base64," + base64(bin_)));
  }

  /// A binary .glb: header, JSON chunk (space padded), BIN chunk (zero padded).
  std::string write_glb(const fs::path& path) const {
    std::string js = json("");
    js.resize((js.size() + 3) / 4 * 4, ' ');
    std::vector<unsigned char> bin = bin_;
    bin.resize((bin.size() + 3) / 4 * 4, 0);
    std::string out;
    auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    out += "glTF";
    u32(2);
    u32(uint32_t(12 + 8 + js.size() + 8 + bin.size()));
    u32(uint32_t(js.size()));
    u32(0x4E4F534A);  // "JSON"
    out += js;
    u32(uint32_t(bin.size()));
    u32(0x004E4942);  // "BIN\0"
    out.append(bin.begin(), bin.end());
    return write_text(path, out);
  }

 private:
  struct AccessorDef { int component; std::string type; size_t count; int view; };
  struct ImageDef { std::string uri, mime; int view; };
  struct MeshDef { std::string name; std::vector<Primitive> primitives; };

  template <class T> static int push(std::vector<T>& v, const T& x) { v.push_back(x); return int(v.size() - 1); }

  int view(const std::vector<unsigned char>& bytes) {
    const size_t offset = bin_.size();
    bin_.insert(bin_.end(), bytes.begin(), bytes.end());
    bin_.resize((bin_.size() + 3) / 4 * 4, 0);  // keep every view 4-byte aligned
    return push(views_, std::array<size_t, 2>{offset, bytes.size()});
  }

  int accessor(const std::vector<unsigned char>& bytes, int component, const char* type, size_t count) {
    return push(accessors_, AccessorDef{component, type, count, view(bytes)});
  }

  static std::string texture_info(const TextureRef& t) {
    std::ostringstream o;
    o.precision(17);
    o << "{\"index\":" << t.texture << ",\"texCoord\":" << t.texcoord;
    if (t.offset || t.scale || t.rotation) {
      o << ",\"extensions\":{\"KHR_texture_transform\":{";
      const char* sep = "";
      if (t.offset) { o << "\"offset\":" << list(*t.offset); sep = ","; }
      if (t.scale) { o << sep << "\"scale\":" << list(*t.scale); sep = ","; }
      if (t.rotation) o << sep << "\"rotation\":" << *t.rotation;
      o << "}}";
    }
    o << '}';
    return o.str();
  }

  template <class C> static std::string list(const C& c) {
    std::ostringstream o;
    o.precision(17);
    o << '[';
    for (size_t i = 0; i < c.size(); ++i) o << (i ? "," : "") << c[i];
    o << ']';
    return o.str();
  }

  static std::string base64(const std::vector<unsigned char>& in) {
    static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
      const uint32_t n = uint32_t(in[i]) << 16 | uint32_t(i + 1 < in.size() ? in[i + 1] : 0) << 8 |
                         uint32_t(i + 2 < in.size() ? in[i + 2] : 0);
      out += abc[n >> 18 & 63];
      out += abc[n >> 12 & 63];
      out += i + 1 < in.size() ? abc[n >> 6 & 63] : '=';
      out += i + 2 < in.size() ? abc[n & 63] : '=';
    }
    return out;
  }

  std::vector<unsigned char> bin_;
  std::vector<AccessorDef> accessors_;
  std::vector<std::array<size_t, 2>> views_;   ///< byte offset, length in bin_
  std::vector<ImageDef> images_;
  std::vector<Sampler> samplers_;
  std::vector<std::array<int, 2>> textures_;   ///< image, sampler
  std::vector<Material> materials_;
  std::vector<MeshDef> meshes_;
  std::vector<Node> nodes_;
};

}  // namespace gltf_fixture
