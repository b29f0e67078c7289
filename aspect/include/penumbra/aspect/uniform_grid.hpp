// A uniform grid over a rectangle of the plane whose cells list the items whose boxes
// overlap them, in the order they were inserted: point location by bucketing. A point or
// box outside the rectangle is clamped to the border cells.
// Used by the graph's point location, MeshLocator and the mesher's end-point snapping.
// Snap rounding's hot pixels (aspect/src/snap_rounding.cpp) are a different structure: a
// sparse set of exact integer pixels (the pixel of a point decided by exact comparisons),
// bucketed by bit shifts of those integers into a table built once, and asked for the
// pixels a segment meets in order along it; a double-valued grid that clamps would lose the
// exactness the snapping relies on.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace penumbra {

class UniformGrid {
 public:
  UniformGrid() = default;
  /// nx × ny cells of cw × ch from the corner (x0, y0).
  UniformGrid(double x0, double y0, double cw, double ch, int nx, int ny)
      : x0_(x0), y0_(y0), cw_(cw), ch_(ch), nx_(nx), ny_(ny), cells_(size_t(nx) * size_t(ny)) {}

  bool empty() const { return cells_.empty(); }
  int column(double x) const { return std::clamp(int(std::floor((x - x0_) / cw_)), 0, nx_ - 1); }
  int row(double y) const { return std::clamp(int(std::floor((y - y0_) / ch_)), 0, ny_ - 1); }

  /// Lists `item` in every cell the box [ax, bx] × [ay, by] overlaps.
  void insert(int item, double ax, double ay, double bx, double by) {
    const int i0 = column(ax), i1 = column(bx), j0 = row(ay), j1 = row(by);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) cells_[size_t(j) * nx_ + i].push_back(item);
  }
  /// The items of the cell holding (x, y).
  const std::vector<int>& at(double x, double y) const { return cells_[size_t(row(y)) * nx_ + column(x)]; }

 private:
  double x0_ = 0, y0_ = 0, cw_ = 1, ch_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> cells_;
};

}  // namespace penumbra
