#include "penumbra/radiosity/aspect_irradiance.hpp"

#include <numbers>

#include "penumbra/radiosity/lambert.hpp"

namespace penumbra {

AspectIrradiance::AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights) : lights_(lights) {
  graphs_.reserve(lights.size());
  for (const AreaLight& light : lights) graphs_.emplace_back(mesh, light.polygon);
}

double AspectIrradiance::form_factor(size_t k, Vec3 p, Vec3 n, int face) const {
  return penumbra::form_factor(p, n, graphs_[k].visible_part(face, p, n));
}

Rgb AspectIrradiance::irradiance(Vec3 p, Vec3 n, int face) const {
  Rgb e;
  for (size_t k = 0; k < graphs_.size(); ++k) {
    const double f = form_factor(k, p, n, face);
    if (f > 0) e += (std::numbers::pi * f) * lights_[k].radiance;
  }
  return e;
}

}  // namespace penumbra
