// Which pixels need many samples: a pixel's box-filter integral is a smooth integrand
// (a few quadrature points suffice) unless its footprint — the image square
// [x, x+1] × [y, y+1] — contains something across which the shaded value jumps or kinks:
//
//  - edge: a visible jump of the shaded value. A visible face boundary or silhouette: every
//    mesh edge is projected into the image; a pixel whose footprint (grown by `margin`
//    pixels) the projected segment meets is an edge pixel when the edge is visible there: a
//    camera ray toward the segment's point in the pixel (the middle of its piece in the
//    pixel, else either end) hits nothing nearer than the point (relative tolerance
//    `depth_tolerance`). A visible D0 curve of some light's σ-aspect graph (a contact,
//    where the irradiance jumps), tested the same way. Or the pixel's first samples' camera
//    rays (the smooth rule's points) disagree — different faces, front and back, or hit and
//    miss — which catches what the projection could miss; or they see the back of a
//    double-sided face, which the graph does not cover (its shadows are not known), or a
//    face whose reflectance varies (a texture: its edges are not geometry).
//  - curve: a D1 or D2 curve (AspectGraph::curves(), a segment on one face) crosses the
//    visible part of the footprint: projected and tested the same way, and the face must be
//    seen from its front (the side the graph lights). The value is continuous there, its
//    first (D1) or second (D2) derivative is not: either breaks the polynomial model the
//    smooth rule is exact for.
//  - split: an edge or curve pixel whose visible segments lie on at most `split_max_lines`
//    straight lines (collinear segments count once), and whose split rule's points see one
//    face from one side in each cell between the lines extended across the pixel (not the
//    back of a double-sided face). Every jump and kink inside the footprint lies on one of
//    the lines, so each cell is smooth and split_pixel's rule integrates it.
//  - smooth: none of these.
#pragma once
#include <cstdint>
#include <vector>
#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/pixel_quadrature.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

enum class PixelClass : uint8_t { smooth, edge, curve, split };
const char* to_string(PixelClass c);

struct PixelClassifierParams {
  double margin = 1e-3;           ///< pixels: footprints are grown by this (projection rounding)
  double depth_tolerance = 1e-4;  ///< relative: a hit nearer than depth × (1 − this) hides a point
  /// Which curve orders make a pixel a curve pixel (bit 0: D0, bit 1: D1, bit 2: D2).
  unsigned curve_orders = 0b111;
  /// Pixels crossed by at most `split_max_lines` straight lines with a smooth value in
  /// every cell between them are integrated per cell (pixel_quadrature.hpp: split_pixel).
  bool split = true;
  int split_max_lines = 3;
};

/// Per-pixel flags (bits below) and the class they give.
struct PixelClassification {
  static constexpr uint8_t kEdge = 1;           ///< a visible projected mesh edge
  static constexpr uint8_t kSamplesDiffer = 2;  ///< the first samples see different things
  static constexpr uint8_t kJumpCurve = 4;      ///< a visible projected D0 curve
  static constexpr uint8_t kCurve = 8;          ///< a visible projected D1 or D2 curve
  static constexpr uint8_t kNoGraph = 16;       ///< the first samples see a face's back side
  static constexpr uint8_t kSplit = 32;         ///< a few straight lines cross: split cells
  static constexpr uint8_t kTexture = 64;       ///< the first samples see a textured face

  int width = 0, height = 0;
  std::vector<uint8_t> flags;
  std::vector<int> line_of;        ///< per pixel: its index into lines when split, else -1
  std::vector<std::vector<PixelLine>> lines;  ///< the split pixels' lines, local to their pixel
  long long visibility_rays = 0;   ///< rays toward projected edges and curves
  long long first_sample_rays = 0; ///< camera rays of the first samples
  double seconds = 0;

  PixelClass at(int x, int y) const {
    const uint8_t f = flags[size_t(y) * width + x];
    if (f & kSplit) return PixelClass::split;
    return (f & (kEdge | kSamplesDiffer | kJumpCurve | kNoGraph | kTexture)) ? PixelClass::edge
           : (f & kCurve)                                         ? PixelClass::curve
                                                                  : PixelClass::smooth;
  }
};

/// Classifies every pixel of a width × height image. `graphs` are the σ-aspect graphs of
/// the lights (empty: no curve test); `first_samples` are the positions whose camera rays
/// must agree for a pixel to stay smooth.
PixelClassification classify_pixels(const Scene& scene, const RayTracer& tracer, const PinholeCamera& camera,
                                    int width, int height, const std::vector<const AspectGraph*>& graphs,
                                    const std::vector<PixelSample>& first_samples,
                                    const PixelClassifierParams& params = {});

}  // namespace penumbra
