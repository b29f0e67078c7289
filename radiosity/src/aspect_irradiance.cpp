#include "penumbra/radiosity/aspect_irradiance.hpp"

#include <numbers>

#include "penumbra/radiosity/lambert.hpp"

namespace penumbra {

AspectIrradiance::AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights)
    : AspectIrradiance(mesh, lights, AspectIrradianceOptions{}) {}

AspectIrradiance::AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights,
                                   const AspectIrradianceOptions& options)
    : lights_(lights), materialize_(options.materialize || !options.traversal) {
  graphs_.reserve(lights.size());
  for (const AreaLight& light : lights) {
    AspectGraphOptions go;
    go.brute_force_structures = !options.traversal;
    go.eee = options.eee;
    go.construction = options.construction;
    graphs_.emplace_back(mesh, light.polygon, go);
    if (!options.traversal) continue;
    TraversalOptions to;
    to.check = options.check;
    to.keep_materialized = options.materialize;
    auto t = std::make_unique<BackprojectionTraversal>(graphs_.back(), to);
    const TraversalStats& st = t->stats();
    graphs_.back().set_traversal_stats(st.seconds, st.fallbacks, st.bytes_traversal, st.bytes_materialized);
    if (options.materialize) {
      auto structures = t->take_materialized();
      for (size_t i = 0; i < structures.size(); ++i) graphs_.back().set_structure(int(i), std::move(structures[i]));
    }
    traversals_.push_back(std::move(t));
  }
}

double AspectIrradiance::form_factor(size_t k, Vec3 p, Vec3 n, int face) const {
  if (materialize_) return penumbra::form_factor(p, n, graphs_[k].visible_part(face, p, n));
  const int r = graphs_[k].locate(face, p);
  if (r < 0) return 0;
  return penumbra::form_factor(p, n, instantiate(traversals_[k]->structure(r), graphs_[k].light(), graphs_[k].mesh(), p, n));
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
