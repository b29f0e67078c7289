// glTF 2.0 scenes (.gltf with external or embedded buffers, .glb) through tinygltf.
#pragma once
#include <string>
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// Loads a scene; throws InputError naming the file and element on bad input.
/// Degenerate triangles are dropped with a warning (Scene::warnings).
Scene load_gltf(const std::string& path);

}  // namespace penumbra
