// A static centred interval tree on half-open integer intervals [lo, hi), each carrying a
// 32-bit value: stabbing queries in O(log n + k + B). Built once, then bit-packed
// (packed_bits.hpp), since it is what the traversal stores instead of every region's
// structure: an interval takes lo, hi and value at the widths the largest position and
// value need (2·13 + 12 bits on 40 random boxes, against 12 bytes plain); a node keeps the
// intervals containing its centre sorted by lo, plus, when they are more than B, their
// order by hi (indices at the width the largest node needs); sets of at most B intervals
// are leaves, scanned whole (B = 32). The nodes are laid out in preorder, so a left child
// is the next node and a node's intervals run up to the next node's first: a node stores
// only its centre, its first interval, its first by-hi index, its right child and whether
// it has a left one.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "packed_bits.hpp"

namespace penumbra {

class IntervalTree {
 public:
  struct Interval {
    uint32_t lo = 0, hi = 0, value = 0;
  };

  IntervalTree() = default;
  explicit IntervalTree(std::vector<Interval> intervals) {
    intervals.erase(std::remove_if(intervals.begin(), intervals.end(), [](const Interval& i) { return i.lo >= i.hi; }),
                    intervals.end());
    size_ = intervals.size();
    if (intervals.empty()) return;
    uint32_t max_pos = 0, max_value = 0;
    for (const Interval& i : intervals) { max_pos = std::max(max_pos, i.hi); max_value = std::max(max_value, i.value); }
    pos_bits_ = bits_for(max_pos);
    value_bits_ = bits_for(max_value);
    std::vector<Node> nodes;
    std::vector<Interval> entries;
    std::vector<uint32_t> by_hi;
    entries.reserve(size_);
    build(intervals, nodes, entries, by_hi);

    const unsigned iw = interval_bits();
    intervals_.reserve(entries.size() * iw);
    for (const Interval& e : entries) {
      intervals_.append(e.lo, pos_bits_);
      intervals_.append(e.hi, pos_bits_);
      intervals_.append(e.value, value_bits_);
    }
    by_hi_ = PackedInts::of(by_hi);
    node_count_ = uint32_t(nodes.size());
    begin_bits_ = bits_for(entries.size());
    hi_bits_ = bits_for(by_hi.size());
    child_bits_ = bits_for(nodes.size());
    nodes_.reserve(nodes.size() * node_bits());
    for (const Node& n : nodes) {
      nodes_.append(n.center, pos_bits_);
      nodes_.append(n.begin, begin_bits_);
      nodes_.append(n.hi_begin, hi_bits_);
      nodes_.append(n.right, child_bits_);
      nodes_.append(n.has_left, 1);
    }
  }

  /// Calls f(value) for every interval containing x.
  template <class F>
  void stab(uint32_t x, F&& f) const {
    if (size_ == 0) return;
    const unsigned iw = interval_bits(), nw = node_bits(), ps = pos_bits_, vs = value_bits_;
    auto lo = [&](size_t i) { return uint32_t(intervals_.get(i * iw, ps)); };
    auto hi = [&](size_t i) { return uint32_t(intervals_.get(i * iw + ps, ps)); };
    auto value = [&](size_t i) { return uint32_t(intervals_.get(i * iw + 2 * ps, vs)); };
    for (uint32_t n = 0;;) {
      size_t at = size_t(n) * nw;
      const uint32_t center = uint32_t(nodes_.get(at, ps));
      at += ps;
      const uint32_t b = uint32_t(nodes_.get(at, begin_bits_));
      const uint32_t e = n + 1 < node_count_ ? uint32_t(nodes_.get(at + nw, begin_bits_)) : uint32_t(size_);
      at += begin_bits_;
      const uint32_t count = e - b;
      if (count <= kLeaf) {
        for (uint32_t i = b; i < e; ++i)
          if (lo(i) <= x && x < hi(i)) f(value(i));
      } else if (x < center) {
        for (uint32_t i = b; i < e && lo(i) <= x; ++i) f(value(i));
      } else {
        const size_t h = nodes_.get(at, hi_bits_);
        for (uint32_t k = 0; k < count; ++k) {
          const uint32_t i = b + uint32_t(by_hi_[h + k]);
          if (hi(i) <= x) break;
          f(value(i));
        }
      }
      at += hi_bits_;
      if (x < center) {
        if (!nodes_.get(at + child_bits_, 1)) return;
        ++n;
      } else {
        n = uint32_t(nodes_.get(at, child_bits_));
        if (n == 0) return;  // the root is nobody's child: 0 means none
      }
    }
  }
  size_t size() const { return size_; }
  size_t nodes() const { return node_count_; }
  /// Heap bytes of the intervals; of the rest (the nodes, their by-hi orders and the object).
  size_t bytes_intervals() const { return intervals_.bytes(); }
  size_t bytes_nodes() const { return sizeof(*this) + nodes_.bytes() + by_hi_.bytes(); }
  size_t bytes() const { return bytes_intervals() + bytes_nodes(); }

 private:
  static constexpr uint32_t kLeaf = 32;
  struct Node {
    uint32_t center = 0, begin = 0, hi_begin = 0, right = 0;
    bool has_left = false;
  };
  unsigned interval_bits() const { return 2 * pos_bits_ + value_bits_; }
  unsigned node_bits() const { return pos_bits_ + begin_bits_ + hi_bits_ + child_bits_ + 1; }

  // Appends the subtree of `iv` in preorder: the node, its intervals, then its children.
  static uint32_t build(std::vector<Interval>& iv, std::vector<Node>& nodes, std::vector<Interval>& entries,
                        std::vector<uint32_t>& by_hi) {
    const uint32_t id = uint32_t(nodes.size());
    nodes.push_back({});
    if (iv.size() <= kLeaf) {
      nodes[id] = {0, uint32_t(entries.size()), 0, 0, false};
      entries.insert(entries.end(), iv.begin(), iv.end());
      return id;
    }
    // Centre: the median of the midpoints, which the median interval itself contains.
    std::vector<uint32_t> mids;
    mids.reserve(iv.size());
    for (const Interval& i : iv) mids.push_back(i.lo + (i.hi - 1 - i.lo) / 2);
    std::nth_element(mids.begin(), mids.begin() + mids.size() / 2, mids.end());
    const uint32_t c = mids[mids.size() / 2];
    std::vector<Interval> left, right, here;
    for (const Interval& i : iv) (i.hi <= c ? left : i.lo > c ? right : here).push_back(i);
    iv.clear();
    iv.shrink_to_fit();
    std::sort(here.begin(), here.end(), [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
    Node node{c, uint32_t(entries.size()), uint32_t(by_hi.size()), 0, !left.empty()};
    entries.insert(entries.end(), here.begin(), here.end());
    if (here.size() > kLeaf) {
      std::vector<uint32_t> order(here.size());
      for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return here[a].hi > here[b].hi; });
      by_hi.insert(by_hi.end(), order.begin(), order.end());
    }
    nodes[id] = node;
    if (!left.empty()) build(left, nodes, entries, by_hi);  // id + 1
    if (!right.empty()) nodes[id].right = build(right, nodes, entries, by_hi);
    return id;
  }

  BitVector intervals_;  // lo, hi (pos_bits each), value (value_bits), in node order
  BitVector nodes_;      // centre, first interval, first by-hi index, right child, has left
  PackedInts by_hi_;     // per node with more than kLeaf intervals: their order by hi, descending
  uint32_t node_count_ = 0;
  unsigned pos_bits_ = 1, value_bits_ = 1, begin_bits_ = 1, hi_bits_ = 1, child_bits_ = 1;
  size_t size_ = 0;
};

}  // namespace penumbra
