// The σ-aspect graph written out: JSON for programs (per face: id, 3D polygon, curves with
// kind/order/generators and 3D end points, regions with id, an interior sample point and
// its backprojection structure) and OBJ line elements for any mesh viewer.
#pragma once
#include <ostream>
#include <vector>
#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// `graphs[k]` is the graph of scene.lights[lights[k]]. Numbers are written as the shortest
/// decimal that reads back to the same double; a number that is not finite as null.
void write_aspect_json(std::ostream& out, const Scene& scene, const std::vector<const AspectGraph*>& graphs,
                       const std::vector<int>& lights);

/// Every curve as an OBJ line element, grouped by light ("g light_K") and order
/// ("usemtl D0|D1|D2").
void write_curves_obj(std::ostream& out, const std::vector<const AspectGraph*>& graphs, const std::vector<int>& lights);

}  // namespace penumbra
