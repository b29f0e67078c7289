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

}  // namespace penumbra
