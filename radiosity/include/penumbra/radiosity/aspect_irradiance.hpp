// Direct irradiance through the σ-aspect graph: per query, locate the point's region,
// instantiate its structure at the point and apply Lambert — no brute force per query.
// The regions' structures come from the Gigus–Canny–Seidel traversal
// (backprojection_traversal.hpp): the oracle computes one region per face and the rest
// follow by crossing curves.
#pragma once
#include <memory>
#include <vector>
#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/radiosity/backprojection_traversal.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"

namespace penumbra {

struct AspectIrradianceOptions {
  /// Structures by the traversal (false: the graph's brute force at every region).
  bool traversal = true;
  /// Keep every region's structure in the graph (region(i).structure, the fastest query);
  /// false: queries retrieve the structure from the traversal's interval tree.
  bool materialize = true;
  /// Check every retrieved structure against the brute force (TraversalStats::mismatches).
  bool check = false;
  /// EEE casting parameters of every graph (AspectGraphOptions::eee).
  EeeParams eee;
  /// How every graph finds its curves (AspectGraphOptions::construction).
  Construction construction = Construction::reference;
};

class AspectIrradiance {
 public:
  /// Builds one aspect graph per light.
  AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights);
  AspectIrradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights, const AspectIrradianceOptions& options);

  Rgb irradiance(Vec3 p, Vec3 n, int face) const;
  double form_factor(size_t light, Vec3 p, Vec3 n, int face) const;

  const AspectGraph& graph(size_t light) const { return graphs_[light]; }
  size_t light_count() const { return graphs_.size(); }
  /// The traversal of light k (null when built with traversal = false).
  const BackprojectionTraversal* traversal(size_t light) const {
    return light < traversals_.size() ? traversals_[light].get() : nullptr;
  }

 private:
  std::vector<AreaLight> lights_;
  std::vector<AspectGraph> graphs_;
  std::vector<std::unique_ptr<BackprojectionTraversal>> traversals_;
  bool materialize_ = true;
};

}  // namespace penumbra
