// A static centred interval tree on half-open integer intervals [lo, hi), each carrying a
// 32-bit value: stabbing queries in O(log n + k). Built once; 16 bytes per interval plus
// 16 per node (each node keeps its intervals twice, by lo ascending and by hi descending).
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
    by_lo_.reserve(size_);
    by_hi_.reserve(size_);
    if (!intervals.empty()) root_ = build(intervals);
    nodes_.shrink_to_fit();
  }

  /// Calls f(value) for every interval containing x.
  template <class F>
  void stab(uint32_t x, F&& f) const {
    for (int32_t n = root_; n >= 0;) {
      const Node& node = nodes_[n];
      if (x < node.center) {
        for (uint32_t i = node.begin, e = node.begin + node.count; i < e && by_lo_[i].key <= x; ++i) f(by_lo_[i].value);
        n = node.left;
      } else {
        for (uint32_t i = node.begin, e = node.begin + node.count; i < e && by_hi_[i].key > x; ++i) f(by_hi_[i].value);
        n = node.right;
      }
    }
  }

  size_t size() const { return size_; }
  size_t bytes() const {
    return sizeof(*this) + nodes_.capacity() * sizeof(Node) + (by_lo_.capacity() + by_hi_.capacity()) * sizeof(Entry);
  }

 private:
  struct Node {
    uint32_t center = 0, begin = 0, count = 0;
    int32_t left = -1, right = -1;
  };
  struct Entry {
    uint32_t key, value;
  };

  int32_t build(std::vector<Interval>& iv) {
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
    const int32_t id = int32_t(nodes_.size());
    nodes_.push_back({c, uint32_t(by_lo_.size()), uint32_t(here.size()), -1, -1});
    std::sort(here.begin(), here.end(), [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
    for (const Interval& i : here) by_lo_.push_back({i.lo, i.value});
    std::sort(here.begin(), here.end(), [](const Interval& a, const Interval& b) { return a.hi > b.hi; });
    for (const Interval& i : here) by_hi_.push_back({i.hi, i.value});
    if (!left.empty()) { const int32_t l = build(left); nodes_[id].left = l; }
    if (!right.empty()) { const int32_t r = build(right); nodes_[id].right = r; }
    return id;
  }

  std::vector<Node> nodes_;
  std::vector<Entry> by_lo_, by_hi_;
  int32_t root_ = -1;
  size_t size_ = 0;
};

}  // namespace penumbra
