// Offline rendering: camera rays through Embree, stratified pixel samples with a box
// filter, pixel = emitted radiance where a light is seen, else reflectance × E / π.
#pragma once
#include <string>
#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/renderer/image_io.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

enum class DirectMethod { bruteforce, mc, aspect };
const char* to_string(DirectMethod m);
bool parse_direct_method(const std::string& s, DirectMethod& out);

struct RenderParams {
  int width = 256;
  int height = 0;              ///< 0: from the camera's aspect ratio, else square
  int spp = 4;                 ///< samples per pixel (stratified)
  DirectMethod method = DirectMethod::bruteforce;
  int light_samples = 64;      ///< Monte Carlo samples per light per shading point
  uint64_t seed = 1;
  bool progress = true;
};

struct RenderStats {
  double seconds = 0;
  long long camera_rays = 0;
  long long shading_points = 0;
  long long shadow_rays = 0;
  BackprojectionStats backprojection;
  double seconds_graph = 0;     ///< building the σ-aspect graphs (method aspect)
  size_t regions = 0, curves = 0;
};

/// Renders the direct light of the scene. Throws InputError if the scene has no light.
Image render(const Scene& scene, const RenderParams& params, RenderStats* stats = nullptr);

}  // namespace penumbra
