// The uniform mesh of a given element count (no curves as constraints): the comparison
// baseline for the discontinuity mesh.
#include "face_mesher.hpp"

#include <limits>

namespace penumbra {

using namespace mesher;

DiscontinuityMesh build_uniform_mesh(const Polyhedra& mesh, size_t target_elements) {
  const auto t0 = std::chrono::steady_clock::now();
  double total = 0;
  for (const Face& f : mesh.faces) total += f.area;
  target_elements = std::max<size_t>(target_elements, 1);
  // Equilateral triangles of side h: area √3/4 h². Longest-edge bisection to h leaves
  // triangles smaller than that, so measure the count and rescale h (count ∝ 1/h²).
  double h = std::sqrt(4 * total / (std::sqrt(3.0) * double(target_elements)));
  DiscontinuityMesh best;
  double best_miss = INFINITY;
  for (int iter = 0; iter < 4; ++iter) {
    Refiner r{mesh, {}, 1.0};
    r.unit = std::max(mesh.diagonal(), 1e-300);
    MeshParams p;
    p.conform_to_curves = false;
    r.snap = p.snap * r.diagonal;
    triangulate(r, {}, p);
    r.rounds(std::numeric_limits<size_t>::max() / 4, [&](FaceMesher& fm, FaceH f) {
      double l = 0;
      for (int i = 0; i < 3; ++i) l = std::max(l, dist2(fm.pt(f, CDTP::cw(i)), fm.pt(f, CDTP::ccw(i))));
      return std::sqrt(l) * r.unit / h;
    });
    DiscontinuityMesh m = assemble(r, t0);
    const double n = double(m.elements.size());
    const double miss = std::fabs(n - double(target_elements)) / double(target_elements);
    if (miss < best_miss) { best_miss = miss; best = std::move(m); }
    if (miss < 0.05) break;
    h *= std::sqrt(n / double(target_elements));
  }
  best.stats.seconds = seconds_since(t0);
  return best;
}

}  // namespace penumbra
