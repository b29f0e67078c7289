#include "penumbra/radiosity/aspect_irradiance.hpp"

#include <numbers>

#include "penumbra/radiosity/lambert.hpp"

namespace penumbra {

AspectIrradiance::AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights)
    : AspectIrradiance(mesh, lights, AspectIrradianceOptions{}) {}

AspectIrradiance::AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights,
                                   const AspectIrradianceOptions& options)
    : lights_(lights) {
  graphs_.reserve(lights.size());
  for (const AreaLight& light : lights) {
    AspectGraphOptions go;
    go.brute_force_structures = !options.traversal;
    go.eee = options.eee;
    go.construction = options.construction;
    graphs_.push_back(std::make_unique<AspectGraph>(mesh, light.polygon, go));
    if (!options.traversal) continue;
    TraversalOptions to;
    to.check = options.check;
    to.keep_materialized = options.materialize;
    traversals_.push_back(std::make_unique<BackprojectionTraversal>(*graphs_.back(), to));
  }
}

std::vector<Ring> AspectIrradiance::visible_part(size_t k, Vec3 p, Vec3 n, int face) const {
  return k < traversals_.size() ? traversals_[k]->visible_part(face, p, n) : graphs_[k]->visible_part(face, p, n);
}

double AspectIrradiance::form_factor(size_t k, Vec3 p, Vec3 n, int face) const {
  return penumbra::form_factor(p, n, visible_part(k, p, n, face));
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
