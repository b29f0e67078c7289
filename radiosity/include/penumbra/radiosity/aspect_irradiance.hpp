// Direct irradiance through the σ-aspect graph: per query, locate the point's region,
// instantiate its structure at the point and apply Lambert — no brute force per query.
#pragma once
#include <memory>
#include <vector>
#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"

namespace penumbra {

class AspectIrradiance {
 public:
  /// Builds one aspect graph per light.
  AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights);

  Rgb irradiance(Vec3 p, Vec3 n, int face) const;
  double form_factor(size_t light, Vec3 p, Vec3 n, int face) const;

  const AspectGraph& graph(size_t light) const { return graphs_[light]; }
  size_t light_count() const { return graphs_.size(); }

 private:
  std::vector<AreaLight> lights_;
  std::vector<AspectGraph> graphs_;
};

}  // namespace penumbra
