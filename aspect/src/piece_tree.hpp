// A bounding-volume hierarchy over the face pieces' boxes (front_pieces.hpp), for the two
// questions the casters ask of every piece: which pieces a fan's plane crosses (the EV
// caster's traces) and which pieces a critical line may land on (the EEE caster's
// landing). Without it both casters test every piece for every fan and every sample, O(F)
// each, so their time per output feature grows with the scene.
//
// The tree only narrows the loop: a query returns, in ascending index order, a superset of
// the pieces the caster's own test can accept, and the caster runs that same test on them.
// A piece left out is one the test would have skipped (and a skipped piece changes no state
// of the loop), so the casters' results are bit for bit those of the loop over every piece.
// Why the superset holds is said at each query. Private to aspect/src.
#pragma once
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "penumbra/aspect/front_pieces.hpp"

namespace penumbra {

class PieceTree {
 public:
  PieceTree() = default;
  /// Boxes grown by `pad` on every side (the casters pass 1e-9 × the scene's diagonal, their
  /// own tolerance; it only has to exceed the rounding of the box tests below, ~1e-16 of
  /// the scene's size).
  PieceTree(const std::vector<FacePiece>& pieces, double pad) {
    boxes_.reserve(pieces.size());
    for (const FacePiece& p : pieces) {
      Box3 b = p.bounds;
      b.lo = b.lo - Vec3{pad, pad, pad};
      b.hi = b.hi + Vec3{pad, pad, pad};
      boxes_.push_back(b);
    }
    order_.resize(pieces.size());
    std::iota(order_.begin(), order_.end(), 0);
    if (order_.empty()) return;
    nodes_.resize(1);
    build(0, 0, int(order_.size()));
  }

  /// Every piece whose box the plane {x : n·(x − o) = 0} meets, ascending. Superset: the EV
  /// caster keeps a piece whose point distances n·(p − o) reach below −eps and above +eps;
  /// its box holds those points, so the box's exact distances span [< −eps, > eps], and the
  /// box test below, off by rounding only, still finds it on both sides of 0.
  void crossing_plane(Vec3 n, Vec3 o, std::vector<int>& out) const {
    out.clear();
    if (nodes_.empty()) return;
    const double no = dot(n, o);
    auto meets = [&](const Box3& b) {
      const Vec3 c = 0.5 * (b.lo + b.hi), h = 0.5 * (b.hi - b.lo);
      const double dist = dot(n, c) - no, r = std::fabs(n.x) * h.x + std::fabs(n.y) * h.y + std::fabs(n.z) * h.z;
      return dist - r <= 0 && dist + r >= 0;
    };
    visit(meets, out);
  }

  /// Every piece whose box the ray x + s·d, s ≥ s0, meets, ascending. Superset: the EEE
  /// caster accepts a piece only at a point q = x + s·d with s > s0 that lies inside the
  /// piece's polygon by its tolerance, so inside the piece's box; the slab test below,
  /// off by rounding only, finds that s within every slab of the padded box.
  void along_ray(Vec3 x, Vec3 d, double s0, std::vector<int>& out) const {
    out.clear();
    if (nodes_.empty()) return;
    const double xs[3] = {x.x, x.y, x.z}, ds[3] = {d.x, d.y, d.z};
    auto meets = [&](const Box3& b) {
      const double lo[3] = {b.lo.x, b.lo.y, b.lo.z}, hi[3] = {b.hi.x, b.hi.y, b.hi.z};
      double t0 = s0, t1 = INFINITY;
      for (int k = 0; k < 3; ++k) {
        if (ds[k] == 0) {
          if (xs[k] < lo[k] || xs[k] > hi[k]) return false;
          continue;
        }
        double a = (lo[k] - xs[k]) / ds[k], c = (hi[k] - xs[k]) / ds[k];
        if (a > c) std::swap(a, c);
        t0 = std::max(t0, a);
        t1 = std::min(t1, c);
        if (t0 > t1) return false;
      }
      return true;
    };
    visit(meets, out);
  }

 private:
  struct Node {
    Box3 box;
    int begin, end;   // its pieces: order_[begin, end)
    int left = -1;    // children left, left + 1 (leaf: -1)
  };
  static constexpr int kLeaf = 4;

  // Node `id` over order_[begin, end): split at the median of the box centres along their
  // longest extent, the two children side by side (left, left + 1).
  void build(int id, int begin, int end) {
    Box3 box, centres;
    for (int i = begin; i < end; ++i) {
      box.extend(boxes_[order_[i]]);
      centres.extend(0.5 * (boxes_[order_[i]].lo + boxes_[order_[i]].hi));
    }
    nodes_[id] = {box, begin, end, -1};
    if (end - begin <= kLeaf) return;
    const Vec3 ext = centres.diagonal();
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
    auto centre = [&](int i) {
      const Box3& b = boxes_[i];
      return axis == 0 ? b.lo.x + b.hi.x : axis == 1 ? b.lo.y + b.hi.y : b.lo.z + b.hi.z;
    };
    const int mid = (begin + end) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int a, int b) { return centre(a) < centre(b) || (centre(a) == centre(b) && a < b); });
    const int left = int(nodes_.size());
    nodes_.resize(nodes_.size() + 2);
    nodes_[id].left = left;
    build(left, begin, mid);
    build(left + 1, mid, end);
  }

  template <class Meets>
  void visit(Meets&& meets, std::vector<int>& out) const {
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (!meets(node.box)) continue;
      if (node.left < 0) {
        for (int i = node.begin; i < node.end; ++i)
          if (meets(boxes_[order_[i]])) out.push_back(order_[i]);
        continue;
      }
      stack[top++] = node.left;
      stack[top++] = node.left + 1;
    }
    std::sort(out.begin(), out.end());
  }

  std::vector<Box3> boxes_;  // per piece, padded
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace penumbra
