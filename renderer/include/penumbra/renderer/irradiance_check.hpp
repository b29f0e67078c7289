// Direct irradiance through the σ-aspect graph checked against the brute-force oracle at
// given points: what `penumbra irradiance --check` reports and what the randomized
// regression asserts. Per point and light the error is |F_graph − F_bruteforce| / F_full,
// F_full the form factor of the whole light from the point (no occluders), but at least 1e-6
// of the largest F_full of that light over the points (a point behind or on the light's
// plane, or with the light at its horizon, sees almost nothing even unoccluded). Points within the graph's chord band of an EEE curve (the polylines stand for
// conics to `chord_band` = 1e-6 × diagonal, so there the graph may take the structure
// across the curve) are counted apart and excluded from the worst error.
#pragma once
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <vector>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

struct CheckPoint {
  Vec3 p;    ///< on face `face` (projected onto its plane before use)
  int face;
};

struct IrradianceCheck {
  size_t points = 0;          ///< points × lights compared
  size_t in_band = 0;         ///< of them within the chord band of an EEE curve (not judged)
  size_t over = 0;            ///< judged ones whose error exceeds the tolerance
  double tolerance = 0;
  double worst = 0;           ///< the largest judged error
  double worst_in_band = 0;   ///< the largest error inside the band
  size_t worst_point = 0;     ///< index into the points of the largest judged error
  size_t worst_light = 0;
  double worst_graph = 0, worst_bruteforce = 0, worst_full = 0;  ///< its form factors
  /// Per point (index into the points), per light: F through the graph and by brute force.
  std::vector<std::vector<double>> graph, bruteforce;
  bool ok() const { return over == 0; }
};

/// `count` points uniform by area over every face that is not a light (lit or not), the
/// same for the same seed.
std::vector<CheckPoint> random_check_points(const Scene& scene, int count, uint64_t seed);

/// Compares `graph` (built on `mesh` for `lights`) with the brute force at every point.
/// Both cores (TBB).
IrradianceCheck check_irradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights,
                                 const AspectIrradiance& graph, const std::vector<CheckPoint>& points,
                                 double tolerance = 1e-9);

/// `penumbra irradiance --check`: builds the graphs, compares at the points, writes
/// 'x,y,z,face,light,F_graph,F_bruteforce,error' per point and light to `csv` (if not null)
/// and a summary to `report`: points, how many in the chord band, the worst error with its
/// point. Returns 0 when every judged error is within the tolerance, else 1.
int run_irradiance_check(const Scene& scene, const std::vector<CheckPoint>& points, double tolerance,
                         std::ostream* csv, std::ostream& report);

}  // namespace penumbra
