// A static centred interval tree on half-open integer intervals [lo, hi), each carrying a
// 32-bit value: stabbing queries in O(log n + k + B). Built once. Every interval is stored
// once: 8 bytes (lo, hi and value bit-packed) when their ranges fit in 64 bits, else 12;
// a node keeps the intervals containing its centre sorted by lo, plus, when they are more
// than B, their order by hi (4 bytes each); sets of at most B intervals are leaves,
// scanned whole (B = 32).
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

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
    entries_.reserve(size_);
    uint32_t max_pos = 0, max_value = 0;
    for (const Interval& i : intervals) { max_pos = std::max(max_pos, i.hi); max_value = std::max(max_value, i.value); }
    if (!intervals.empty()) root_ = build(intervals);
    nodes_.shrink_to_fit();
    by_hi_.shrink_to_fit();
    auto bits = [](uint32_t v) { unsigned b = 1; while (b < 32 && (uint64_t(1) << b) <= v) ++b; return b; };
    pos_bits_ = bits(max_pos);
    value_bits_ = bits(max_value);
    if (2 * pos_bits_ + value_bits_ <= 64) {
      packed_.reserve(entries_.size());
      for (const Interval& i : entries_)
        packed_.push_back(uint64_t(i.lo) | (uint64_t(i.hi) << pos_bits_) | (uint64_t(i.value) << (2 * pos_bits_)));
      entries_.clear();
      entries_.shrink_to_fit();
    }
  }

  /// Calls f(value) for every interval containing x.
  template <class F>
  void stab(uint32_t x, F&& f) const {
    if (!packed_.empty()) {
      const uint64_t pm = (uint64_t(1) << pos_bits_) - 1;
      const unsigned ps = pos_bits_, vs = 2 * pos_bits_;
      stab_with(x, f, [&](uint32_t i) {
        const uint64_t w = packed_[i];
        return Interval{uint32_t(w & pm), uint32_t((w >> ps) & pm), uint32_t(w >> vs)};
      });
    } else {
      stab_with(x, f, [&](uint32_t i) { return entries_[i]; });
    }
  }
  size_t size() const { return size_; }
  /// The intervals' storage; the rest (nodes, their by-hi orders, the object itself).
  size_t bytes_intervals() const { return entries_.capacity() * sizeof(Interval) + packed_.capacity() * sizeof(uint64_t); }
  size_t bytes_nodes() const { return sizeof(*this) + nodes_.capacity() * sizeof(Node) + by_hi_.capacity() * sizeof(uint32_t); }
  size_t bytes() const { return bytes_intervals() + bytes_nodes(); }

 private:
  static constexpr uint32_t kLeaf = 32;
  struct Node {
    uint32_t center = 0, begin = 0, count = 0, hi_begin = 0;
    int32_t left = -1, right = -1;
    bool leaf = false;
  };

  template <class F, class At>
  void stab_with(uint32_t x, F& f, At&& at) const {
    for (int32_t n = root_; n >= 0;) {
      const Node& node = nodes_[n];
      const uint32_t b = node.begin;
      if (node.leaf || node.count <= kLeaf) {
        for (uint32_t i = 0; i < node.count; ++i) {
          const Interval e = at(b + i);
          if (e.lo <= x && x < e.hi) f(e.value);
        }
        if (node.leaf) return;
      } else if (x < node.center) {
        for (uint32_t i = 0; i < node.count; ++i) {
          const Interval e = at(b + i);
          if (e.lo > x) break;
          f(e.value);
        }
      } else {
        const uint32_t* h = by_hi_.data() + node.hi_begin;
        for (uint32_t i = 0; i < node.count; ++i) {
          const Interval e = at(b + h[i]);
          if (e.hi <= x) break;
          f(e.value);
        }
      }
      n = x < node.center ? node.left : node.right;
    }
  }

  int32_t build(std::vector<Interval>& iv) {
    const int32_t id = int32_t(nodes_.size());
    nodes_.push_back({});
    if (iv.size() <= kLeaf) {
      nodes_[id] = {0, uint32_t(entries_.size()), uint32_t(iv.size()), 0, -1, -1, true};
      entries_.insert(entries_.end(), iv.begin(), iv.end());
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
    Node node{c, uint32_t(entries_.size()), uint32_t(here.size()), uint32_t(by_hi_.size()), -1, -1, false};
    entries_.insert(entries_.end(), here.begin(), here.end());
    if (here.size() > kLeaf) {
      std::vector<uint32_t> order(here.size());
      for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return here[a].hi > here[b].hi; });
      by_hi_.insert(by_hi_.end(), order.begin(), order.end());
    }
    nodes_[id] = node;
    if (!left.empty()) { const int32_t l = build(left); nodes_[id].left = l; }
    if (!right.empty()) { const int32_t r = build(right); nodes_[id].right = r; }
    return id;
  }

  std::vector<Node> nodes_;
  std::vector<Interval> entries_;   // unpacked, when the ranges do not fit 64 bits
  std::vector<uint64_t> packed_;    // lo | hi << pos_bits | value << 2·pos_bits
  unsigned pos_bits_ = 32, value_bits_ = 32;
  std::vector<uint32_t> by_hi_;
  int32_t root_ = -1;
  size_t size_ = 0;
};

}  // namespace penumbra
