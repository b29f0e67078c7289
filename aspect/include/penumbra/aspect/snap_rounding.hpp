// Iterated snap rounding (Hobby 1999; Halperin & Packer 2002) of 2D segments on a grid of
// square "pixels". The discontinuity curves' end points are computed in floating point, so
// curves that meet in theory (a T-junction where one shadow line ends on another, three
// surfaces through one EEEE line, collinear pieces of one line from different surfaces) miss
// each other by a rounding. Snap rounding makes them meet: a pixel is *hot* when it holds a
// segment end point or an intersection of two segments, and every segment becomes the
// polyline through the centres of the hot pixels it meets, in order along it. The iterated
// variant re-routes every link of that polyline again until no link meets a hot pixel other
// than its two ends, so no vertex is left within half a pixel of an edge it is not on.
//
// Why not CGAL::snap_rounding_2: it is the same algorithm (tests/test_snap_rounding.cpp
// checks the outputs are equal), but its kd-tree queries on lazy exact points cost 11 s on
// the 8,400 segments of skew_bars' floor (2.3 s with a power-of-two pixel), and its pixels
// start at the origin, where a face's exact coordinates lie on pixel boundaries. This
// version buckets the hot pixels in a uniform grid and tests them with exact predicates on
// doubles: 0.13 s there. Decisions are exact: the crossings are the pairs whose boxes meet
// (CGAL's box intersection) and whose end points lie strictly on both sides of the other's
// line (filtered orientation on the doubles); a crossing's pixel comes from an interval
// enclosure of the point, or, where that reaches over a pixel boundary, from the exact
// point (Epeck) by exact comparisons; and a segment
// meets a pixel by CGAL's filtered orientation predicate against the pixel's corners (all
// doubles, because the pixel is a power of two and centres are representable).
#pragma once
#include <vector>

#include "penumbra/aspect/light_polygon.hpp"

namespace penumbra {

struct SnapSegment {
  Vec2 a, b;
};

struct SnapRoundingStats {
  long long hot_pixels = 0;
  long long intersections = 0;  ///< pairs of segments crossing at a point inside both
  long long links = 0;          ///< output polyline links
  long long reroutes = 0;       ///< links re-routed again by the iteration
};

/// The graph's snap pixel: the largest power of two not above 1e-9 × the scene diagonal
/// (a power of two, so that pixel corners and centres are exact doubles).
double snap_pixel(double scene_diagonal);

/// One output polyline per input segment, in input order, through hot-pixel centres. A
/// segment inside one pixel gives a single point. `pixel` must be a power of two (see
/// snap_pixel). The pixels are the half-open squares [i - 1/2, i + 1/2)·pixel ×
/// [j - 1/2, j + 1/2)·pixel, centred on multiples of the pixel: every point lies in exactly
/// one, and coordinates that are exact in the input (0, a face's corner, its edge on the
/// u axis) are centres, not boundaries — on a grid aligned with them, a curve meant to end
/// on a face edge and rounded to the other side of it would snap to a different pixel.
std::vector<std::vector<Vec2>> snap_round(const std::vector<SnapSegment>& segments, double pixel,
                                          SnapRoundingStats* stats = nullptr);

}  // namespace penumbra
