#include "penumbra/renderer/scene_report.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace penumbra {

Rgb light_power(const AreaLight& light) { return (M_PI * light.polygon.area) * light.radiance; }

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

std::vector<int> lights_by_power(const Scene& scene) {
  std::vector<int> order(scene.lights.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return luminance(light_power(scene.lights[a])) > luminance(light_power(scene.lights[b]));
  });
  return order;
}

void print_scene_report(const Scene& scene, std::FILE* out) {
  const PlanarityReport& pl = scene.mesh.planarity;
  if (pl.snapped_faces == 0) {
    std::fprintf(out, "planarity    every face planar to 1e-9 of the scene (no vertex moved)\n");
  } else {
    std::fprintf(out,
                 "planarity    %d face(s) planar only within 1e-5 of their size (largest deviation %.3g of the "
                 "face): %d vertices projected onto the fitted planes, largest correction %.3g (%.3g of the "
                 "face), left off a plane by at most %.3g\n",
                 pl.snapped_faces, pl.largest_deviation, pl.moved_vertices, pl.largest_correction,
                 pl.largest_relative_correction, pl.largest_residual);
  }
  if (scene.textures) {
    const auto& images = scene.textures->images();
    std::fprintf(out, "textures     %zu image(s) decoded (sRGB to linear, MIP-mapped)\n", images.size());
    for (size_t i = 0; i < images.size(); ++i)
      std::fprintf(out, "  texture %zu: %s, %d x %d, %d channel(s), linear mean (%.4g, %.4g, %.4g)\n", i,
                   images[i].name.c_str(), images[i].width, images[i].height, images[i].channels, images[i].mean.r,
                   images[i].mean.g, images[i].mean.b);
    for (const Material& m : scene.materials)
      if (m.base_color_texture.active() || m.emissive_texture.active())
        std::fprintf(out, "  material '%s':%s%s\n", m.name.c_str(),
                     m.base_color_texture.active()
                         ? (" baseColorTexture = texture " + std::to_string(m.base_color_texture.image) +
                            " (TEXCOORD_" + std::to_string(m.base_color_texture.texcoord) + ")").c_str()
                         : "",
                     m.emissive_texture.active()
                         ? (" emissiveTexture = texture " + std::to_string(m.emissive_texture.image) +
                            " (averaged per light)").c_str()
                         : "");
  }
  double largest_deviation = 0;
  int textured_lights = 0;
  for (double d : scene.light_texture_deviation) {
    largest_deviation = std::max(largest_deviation, d);
    textured_lights += d > 0;
  }
  if (textured_lights > 0)
    std::fprintf(out,
                 "emission     %d light(s) with an emissive texture, each at its mean radiance; the texture "
                 "deviates from it by up to %.3g (relative)\n",
                 textured_lights, largest_deviation);
  const std::vector<int> order = lights_by_power(scene);
  double total = 0;
  for (const AreaLight& l : scene.lights) total += luminance(light_power(l));
  std::fprintf(out, "light power  (π·A·L, luminance; most powerful first)\n");
  double running = 0;
  const size_t shown = std::min<size_t>(order.size(), 20);
  for (size_t r = 0; r < shown; ++r) {
    const AreaLight& l = scene.lights[order[r]];
    const double p = luminance(light_power(l));
    running += p;
    std::fprintf(out, "  #%zu light %d: %.6g W (%.3g%%, cumulative %.4g%%)\n", r + 1, order[r], p,
                 total > 0 ? 100 * p / total : 0.0, total > 0 ? 100 * running / total : 0.0);
  }
  if (shown < order.size()) std::fprintf(out, "  ... %zu more lights\n", order.size() - shown);
}

}  // namespace penumbra
