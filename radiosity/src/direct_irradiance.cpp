#include "penumbra/radiosity/direct_irradiance.hpp"

#include <numbers>
#include "penumbra/radiosity/lambert.hpp"

namespace penumbra {

DirectIrradianceOracle::DirectIrradianceOracle(const Polyhedra& mesh,
                                               const std::vector<AreaLight>& lights)
    : lights_(lights) {
  occluders_.reserve(lights.size());
  for (const AreaLight& light : lights) occluders_.emplace_back(mesh, light.polygon);
}

std::vector<Ring> DirectIrradianceOracle::visible_part(size_t k, Vec3 p, Vec3 n, int receiver,
                                                       BackprojectionStats* stats) const {
  return occluders_[k].visible_part(p, n, receiver, stats);
}

double DirectIrradianceOracle::form_factor(size_t k, Vec3 p, Vec3 n, int receiver,
                                           BackprojectionStats* stats) const {
  if (receiver >= 0 && receiver == lights_[k].polygon.face) return 0;  // σ does not light itself
  return penumbra::form_factor(p, n, visible_part(k, p, n, receiver, stats));
}

double DirectIrradianceOracle::unoccluded_form_factor(size_t k, Vec3 p, Vec3 n) const {
  const LightPolygon& L = lights_[k].polygon;
  return L.height(p) > 0 ? penumbra::form_factor(p, n, L.loops) : 0.0;
}

Rgb DirectIrradianceOracle::irradiance(Vec3 p, Vec3 n, int receiver,
                                       BackprojectionStats* stats) const {
  Rgb e;
  for (size_t k = 0; k < lights_.size(); ++k) {
    const double f = form_factor(k, p, n, receiver, stats);
    if (f > 0) e += (std::numbers::pi * f) * lights_[k].radiance;
  }
  return e;
}

}  // namespace penumbra
