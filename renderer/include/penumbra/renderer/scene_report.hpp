// What `penumbra info` prints about a scene beyond its counts: planarity within export
// precision, textures, and the lights ranked by emitted power.
#pragma once
#include <cstdio>
#include <vector>
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// A light's emitted power π·A·L (one-sided Lambertian σ), per channel.
Rgb light_power(const AreaLight& light);
/// Luminance of an RGB triple (Rec. 709 weights): how lights are ranked by power.
double luminance(Rgb c);
/// Light indices, most powerful (luminance of π·A·L) first; ties by index.
std::vector<int> lights_by_power(const Scene& scene);

void print_scene_report(const Scene& scene, std::FILE* out);

}  // namespace penumbra
