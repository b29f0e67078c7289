// The reference construction of EV discontinuity curves (Section 3 of the seed): every
// candidate ⟨edge, vertex⟩ surface — σ's vertices with scene edges, σ's edges with scene
// vertices, scene edges with scene vertices — is enumerated, culled conservatively, and
// cast: in the surface's plane Π every critical line passes through one pivot point, so the
// surface is a fan of lines. The fan is cut into elementary angular intervals at every
// angle where the combinatorics along the lines can change (endpoints and crossings of the
// faces' traces in Π); inside one interval the segment from σ to the generator is either
// clear or blocked, and the first face met beyond the generator is one face: the curve
// there is the straight piece of that face's trace between the interval's two bounding
// lines. This is the upper envelope on the surface, computed exactly up to the rounding
// of the breakpoint angles.
#pragma once
#include <utility>
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct CastStats {
  long long candidates[kSurfaceKinds] = {};   ///< examined, per SurfaceKind
  long long surfaces[kSurfaceKinds] = {};     ///< that exist (produce at least one curve), per kind
  long long curves[kSurfaceKinds] = {};       ///< curve pieces, per kind
  long long critical_parameters = 0;          ///< EEE: where a surface's landing may change
  void add(const CastStats& o) {
    critical_parameters += o.critical_parameters;
    for (int k = 0; k < kSurfaceKinds; ++k) {
      candidates[k] += o.candidates[k]; surfaces[k] += o.surfaces[k]; curves[k] += o.curves[k];
    }
  }
};

/// All EV curves of light σ on the faces of `mesh` (in parallel over candidates).
std::vector<Curve> cast_ev_surfaces(const Polyhedra& mesh, const LightPolygon& light, CastStats* stats = nullptr);

/// Named surfaces to cast (aspect/sweep.hpp finds them): (σ vertex, edge), (σ edge,
/// vertex), (edge, vertex) pairs, parallel edge pairs. A null list casts that family in
/// full, as cast_ev_surfaces does; `other_families` casts the remaining families (faces
/// edge-on, receiver-plane horizon events) by the reference enumeration.
struct EvSurfaceList {
  const std::vector<std::pair<int, int>>* light_vertex_edge = nullptr;
  const std::vector<std::pair<int, int>>* light_edge_vertex = nullptr;
  const std::vector<std::pair<int, int>>* scene_edge_vertex = nullptr;
  /// Parallel edge pairs (e1 < e2) whose D1 plane is fanned from where σ's edges and the
  /// other scene edges pierce it; null: every pair (with other_families).
  const std::vector<std::pair<int, int>>* parallel_pairs = nullptr;
  bool other_families = true;
};

/// The listed surfaces only, cast exactly as cast_ev_surfaces casts them (same curves).
std::vector<Curve> cast_ev_surfaces_listed(const Polyhedra& mesh, const LightPolygon& light, const EvSurfaceList& list,
                                           CastStats* stats = nullptr);

}  // namespace penumbra
