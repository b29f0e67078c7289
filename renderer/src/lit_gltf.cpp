#include "penumbra/renderer/lit_gltf.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "penumbra/renderer/input_error.hpp"

namespace penumbra {
namespace {

// Appends a tightly packed float accessor (its own buffer view) to the model.
int add_float_accessor(tinygltf::Model& model, const std::vector<float>& values, int type, int components,
                       bool with_bounds, int target) {
  tinygltf::Buffer& buffer = model.buffers[0];
  while (buffer.data.size() % 4) buffer.data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.data.size();
  view.byteLength = values.size() * sizeof(float);
  view.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
  buffer.data.insert(buffer.data.end(), bytes, bytes + view.byteLength);
  model.bufferViews.push_back(view);
  tinygltf::Accessor acc;
  acc.bufferView = int(model.bufferViews.size()) - 1;
  acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  acc.count = values.size() / components;
  acc.type = type;
  if (with_bounds) {  // POSITION requires min and max
    acc.minValues.assign(components, std::numeric_limits<double>::infinity());
    acc.maxValues.assign(components, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < values.size(); ++i) {
      acc.minValues[i % components] = std::min(acc.minValues[i % components], double(values[i]));
      acc.maxValues[i % components] = std::max(acc.maxValues[i % components], double(values[i]));
    }
  }
  model.accessors.push_back(acc);
  return int(model.accessors.size()) - 1;
}

// The floats of an accessor (FLOAT, tightly packed or strided), checked against the
// expected type.
std::vector<float> read_floats(const tinygltf::Model& model, int index, int type, int components,
                               const std::string& what, const std::string& path) {
  if (index < 0 || index >= int(model.accessors.size())) throw InputError(path + ": " + what + " has no accessor");
  const tinygltf::Accessor& acc = model.accessors[index];
  if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || acc.type != type)
    throw InputError(path + ": " + what + " is not a float accessor of " + std::to_string(components) +
                     " components");
  if (acc.bufferView < 0 || acc.bufferView >= int(model.bufferViews.size()))
    throw InputError(path + ": " + what + " has no buffer view");
  const tinygltf::BufferView& view = model.bufferViews[acc.bufferView];
  const tinygltf::Buffer& buffer = model.buffers.at(view.buffer);
  const size_t stride = view.byteStride ? view.byteStride : components * sizeof(float);
  const size_t start = view.byteOffset + acc.byteOffset;
  if (acc.count > 0 && start + (acc.count - 1) * stride + components * sizeof(float) > buffer.data.size())
    throw InputError(path + ": " + what + " runs past the end of its buffer");
  std::vector<float> out(acc.count * components);
  for (size_t i = 0; i < acc.count; ++i)
    std::memcpy(&out[i * components], buffer.data.data() + start + i * stride, components * sizeof(float));
  for (size_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(out[i])) throw InputError(path + ": " + what + " value " + std::to_string(i) + " is not finite");
  return out;
}

}  // namespace

void write_lit_glb(const std::string& path, const LitPly& lit) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "penumbra bake";
  if (!lit.comments.empty()) {
    std::string all;
    for (const auto& c : lit.comments) all += (all.empty() ? "" : "; ") + c;
    model.asset.extras = tinygltf::Value(tinygltf::Value::Object{{"penumbra", tinygltf::Value(all)}});
  }
  model.buffers.resize(1);
  model.extensionsUsed.push_back("KHR_materials_unlit");

  const size_t n = lit.positions.size();
  std::vector<float> pos, nrm, color, radiance, face;
  pos.reserve(3 * n);
  for (size_t v = 0; v < n; ++v) {
    for (int k = 0; k < 3; ++k) {
      pos.push_back(float(lit.positions[v][k]));
      nrm.push_back(float(lit.normals[v][k]));
    }
    const Rgb r = lit.radiance[v];
    for (double c : {r.r, r.g, r.b}) {
      color.push_back(float(std::clamp(c, 0.0, 1.0)));
      radiance.push_back(float(c));
    }
    face.push_back(float(lit.face[v]));
  }
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = add_float_accessor(model, pos, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["NORMAL"] = add_float_accessor(model, nrm, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["COLOR_0"] = add_float_accessor(model, color, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["_RADIANCE"] =
      add_float_accessor(model, radiance, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["_FACE"] = add_float_accessor(model, face, TINYGLTF_TYPE_SCALAR, 1, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  {
    tinygltf::Buffer& buffer = model.buffers[0];
    while (buffer.data.size() % 4) buffer.data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.data.size();
    view.byteLength = lit.triangles.size() * 3 * sizeof(uint32_t);
    view.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
    for (const auto& t : lit.triangles)
      for (int v : t) {
        const uint32_t i = uint32_t(v);
        const auto* b = reinterpret_cast<const unsigned char*>(&i);
        buffer.data.insert(buffer.data.end(), b, b + 4);
      }
    model.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = int(model.bufferViews.size()) - 1;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.count = lit.triangles.size() * 3;
    acc.type = TINYGLTF_TYPE_SCALAR;
    model.accessors.push_back(acc);
    prim.indices = int(model.accessors.size()) - 1;
  }
  tinygltf::Material mat;
  mat.name = "penumbra_lit";
  mat.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
  mat.pbrMetallicRoughness.metallicFactor = 0;
  mat.pbrMetallicRoughness.roughnessFactor = 1;
  mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object{});
  model.materials.push_back(mat);
  prim.material = 0;
  tinygltf::Mesh mesh;
  mesh.name = "lit";
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = "lit";
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, path, /*embedImages=*/true, /*embedBuffers=*/true, /*prettyPrint=*/false,
                                   /*writeBinary=*/true))
    throw InputError(path + ": cannot write the glTF file");
}

LitPly read_lit_glb(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&model, &err, &warn, path))
    throw InputError(path + ": not a readable glTF binary" + (err.empty() ? "" : ": " + err));
  if (model.meshes.size() != 1 || model.meshes[0].primitives.size() != 1)
    throw InputError(path + ": expected one mesh of one primitive (a penumbra bake)");
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  if (prim.mode != TINYGLTF_MODE_TRIANGLES) throw InputError(path + ": the primitive is not triangles");
  auto attribute = [&](const char* name) {
    const auto it = prim.attributes.find(name);
    if (it == prim.attributes.end()) throw InputError(path + ": no " + std::string(name) + " attribute (not a penumbra bake)");
    return it->second;
  };
  const std::vector<float> pos = read_floats(model, attribute("POSITION"), TINYGLTF_TYPE_VEC3, 3, "POSITION", path);
  const std::vector<float> nrm = read_floats(model, attribute("NORMAL"), TINYGLTF_TYPE_VEC3, 3, "NORMAL", path);
  const std::vector<float> rad = read_floats(model, attribute("_RADIANCE"), TINYGLTF_TYPE_VEC3, 3, "_RADIANCE", path);
  const std::vector<float> face = read_floats(model, attribute("_FACE"), TINYGLTF_TYPE_SCALAR, 1, "_FACE", path);
  const size_t n = pos.size() / 3;
  if (nrm.size() != 3 * n || rad.size() != 3 * n || face.size() != n)
    throw InputError(path + ": the vertex attributes have different counts");
  LitPly lit;
  for (size_t v = 0; v < n; ++v) {
    lit.positions.push_back({pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]});
    lit.normals.push_back({nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]});
    lit.radiance.push_back({rad[3 * v], rad[3 * v + 1], rad[3 * v + 2]});
    if (face[v] < 0 || face[v] != std::floor(face[v]))
      throw InputError(path + ": vertex " + std::to_string(v) + " has face " + std::to_string(face[v]));
    lit.face.push_back(int(face[v]));
  }
  if (prim.indices < 0 || prim.indices >= int(model.accessors.size())) throw InputError(path + ": no indices");
  const tinygltf::Accessor& acc = model.accessors[prim.indices];
  if (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || acc.type != TINYGLTF_TYPE_SCALAR ||
      acc.count % 3 || acc.bufferView < 0 || acc.bufferView >= int(model.bufferViews.size()))
    throw InputError(path + ": the indices are not unsigned int triples");
  const tinygltf::BufferView& view = model.bufferViews[acc.bufferView];
  const tinygltf::Buffer& buffer = model.buffers.at(view.buffer);
  const size_t start = view.byteOffset + acc.byteOffset;
  if (start + acc.count * 4 > buffer.data.size()) throw InputError(path + ": the indices run past their buffer");
  for (size_t t = 0; t < acc.count / 3; ++t) {
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      uint32_t i;
      std::memcpy(&i, buffer.data.data() + start + (3 * t + k) * 4, 4);
      if (i >= n) throw InputError(path + ": element " + std::to_string(t) + " has vertex " + std::to_string(i) +
                                   " of " + std::to_string(n));
      tri[k] = int(i);
    }
    lit.triangles.push_back(tri);
  }
  if (model.asset.extras.IsObject() && model.asset.extras.Has("penumbra"))
    lit.comments.push_back(model.asset.extras.Get("penumbra").Get<std::string>());
  return lit;
}

LitPly read_lit_mesh(const std::string& path) {
  const bool glb = path.size() >= 4 && (path.compare(path.size() - 4, 4, ".glb") == 0 ||
                                        path.compare(path.size() - 4, 4, ".GLB") == 0);
  return glb ? read_lit_glb(path) : read_lit_ply(path);
}

}  // namespace penumbra
