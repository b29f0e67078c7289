#include "structure_store.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <map>
#include <tuple>
#include <type_traits>

#include "traversal_cycles.hpp"

namespace penumbra {

using namespace traversal;

size_t structure_bytes(const Structure& s) {
  size_t b = sizeof(Structure) + s.capacity() * sizeof(Cycle);
  for (const Cycle& c : s) b += c.capacity() * sizeof(Generator);
  return b;
}

size_t structure_heap_bytes(const Structure& s) {
  auto chunk = [](size_t n) { return n == 0 ? size_t(0) : std::max<size_t>(32, (n + 8 + 15) / 16 * 16); };
  size_t b = sizeof(Structure) + chunk(s.capacity() * sizeof(Cycle));
  for (const Cycle& c : s) b += chunk(c.capacity() * sizeof(Generator));
  return b;
}

// Features: a dart g → next for every consecutive pair (occurrence-numbered), and for a
// generator that occurs more than once, its predecessor–successor triples too, which say
// how to go on at it when the cycles are rebuilt.

namespace {

struct FeatureKey {
  uint32_t a, b, c, k;
  bool operator==(const FeatureKey&) const = default;
};
struct FeatureHash {
  size_t operator()(const FeatureKey& f) const {
    uint64_t h = (uint64_t(f.a) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(f.b) + 0x7F4A7C15ull + (uint64_t(f.c) << 21)) ^
                 (uint64_t(f.k) << 47);
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    return size_t(h ^ (h >> 32));
  }
};

std::vector<FeatureKey> features_of(const Structure& s) {
  std::map<Generator, int> count;
  for (const Cycle& c : s)
    for (const Generator& g : c) ++count[g];
  std::vector<std::array<uint32_t, 3>> raw;
  for (const Cycle& c : s) {
    const size_t m = c.size();
    for (size_t i = 0; i < m; ++i) {
      raw.push_back({pack(c[i]), pack(c[(i + 1) % m]), kNone});
      if (count[c[i]] > 1) raw.push_back({pack(c[(i + m - 1) % m]), pack(c[i]), pack(c[(i + 1) % m])});
    }
  }
  std::sort(raw.begin(), raw.end());
  std::vector<FeatureKey> out;
  for (size_t i = 0; i < raw.size(); ++i) {
    uint32_t k = 0;
    if (i > 0 && raw[i] == raw[i - 1]) k = out.back().k + 1;
    out.push_back({raw[i][0], raw[i][1], raw[i][2], k});
  }
  return out;
}

size_t symmetric_difference(const std::vector<uint32_t>& x, const std::vector<uint32_t>& y) {
  size_t i = 0, j = 0, d = 0;
  while (i < x.size() && j < y.size()) {
    if (x[i] == y[j]) { ++i; ++j; }
    else if (x[i] < y[j]) { ++i; ++d; }
    else { ++j; ++d; }
  }
  return d + (x.size() - i) + (y.size() - j);
}

}  // namespace

bool StructureStore::rebuild(const std::vector<Feature>& fs, Structure& out) {
  out.clear();
  // Darts sorted by (from, to, k) and triples by (prev, at, next, k): the darts out of a
  // generator, and the triples at it, are contiguous ranges.
  std::vector<const Feature*> darts, triples;
  darts.reserve(fs.size());
  for (const Feature& f : fs) (f.c == kNone ? darts : triples).push_back(&f);
  auto less = [](const Feature* x, const Feature* y) { return std::tie(x->a, x->b, x->c, x->k) < std::tie(y->a, y->b, y->c, y->k); };
  std::sort(darts.begin(), darts.end(), less);
  std::sort(triples.begin(), triples.end(), less);
  std::vector<char> used(darts.size(), 0), tused(triples.size(), 0);
  auto from = [&](uint32_t g) {
    return std::equal_range(darts.begin(), darts.end(), g, [](const auto& x, const auto& y) {
      if constexpr (std::is_same_v<std::decay_t<decltype(x)>, uint32_t>) return x < y->a;
      else return x->a < y;
    });
  };
  for (size_t start = 0; start < darts.size(); ++start) {
    if (used[start]) continue;
    used[start] = 1;
    Cycle cycle{unpack(darts[start]->a)};
    uint32_t prev = darts[start]->a, cur = darts[start]->b;
    for (size_t guard = 0;; ++guard) {
      if (guard > darts.size()) return false;
      // The darts out of cur: unused ones, and the start dart (closing the cycle).
      const auto [lo, hi] = from(cur);
      int choice = -1, options = 0;
      uint32_t next = kNone;
      for (auto it = lo; it != hi; ++it) {
        const size_t d = size_t(it - darts.begin());
        if (used[d] && d != start) continue;
        if (options == 0) { ++options; next = darts[d]->b; choice = int(d); }
        else if (darts[d]->b != next) ++options;
        else if (size_t(choice) == start) choice = int(d);  // an unused copy before closing
      }
      // The triples at (prev, cur): a contiguous range.
      const auto [tlo, thi] = std::equal_range(
          triples.begin(), triples.end(), std::pair(prev, cur), [](const auto& x, const auto& y) {
            if constexpr (std::is_same_v<std::decay_t<decltype(x)>, std::pair<uint32_t, uint32_t>>)
              return x < std::pair(y->a, y->b);
            else return std::pair(x->a, x->b) < y;
          });
      if (options > 1) {  // a repeated generator: the triple (prev, cur, next) decides
        int t_choice = -1, t_options = 0;
        for (auto it = tlo; it != thi; ++it) {
          const size_t t = size_t(it - triples.begin());
          if (tused[t]) continue;
          if (t_choice < 0 || triples[t]->c != triples[t_choice]->c) ++t_options;
          if (t_choice < 0) t_choice = int(t);
        }
        if (t_options != 1) return false;
        tused[t_choice] = 1;
        next = triples[t_choice]->c;
        choice = -1;
        for (auto it = lo; it != hi; ++it) {
          const size_t d = size_t(it - darts.begin());
          if (darts[d]->b == next && !used[d]) { choice = int(d); break; }
        }
        if (choice < 0 && darts[start]->a == cur && darts[start]->b == next) choice = int(start);
        if (choice < 0) return false;
      } else if (options == 1) {
        for (auto it = tlo; it != thi; ++it) {  // keeps the accounting exact
          const size_t t = size_t(it - triples.begin());
          if (!tused[t] && triples[t]->c == next) { tused[t] = 1; break; }
        }
      } else {
        return false;
      }
      if (size_t(choice) == start) break;
      used[choice] = 1;
      cycle.push_back(unpack(cur));
      prev = cur;
      cur = next;
    }
    out.push_back(std::move(cycle));
  }
  out = canonical(std::move(out));
  return true;
}

StructureStore::StructureStore(const std::vector<Structure>& structures, const std::vector<RegionCrossing>& crossings,
                               TraversalStats& stats) {
  const size_t r = structures.size();
  // Features of every region, interned.
  std::unordered_map<FeatureKey, uint32_t, FeatureHash> intern;
  std::vector<Feature> table;
  std::vector<std::vector<uint32_t>> feats(r);
  for (size_t i = 0; i < r; ++i) {
    for (const FeatureKey& f : features_of(structures[i])) {
      auto [it, fresh] = intern.emplace(f, uint32_t(table.size()));
      if (fresh) table.push_back({f.a, f.b, f.c, f.k});
      feats[i].push_back(it->second);
    }
    std::sort(feats[i].begin(), feats[i].end());
  }
  // Spanning forest of least total change (Kruskal): between adjacent regions, and between
  // regions next to each other in the order of their feature sets (alike structures on
  // other faces); a region joins the empty root at the cost of all its features.
  std::vector<int> parent(r, -1);
  std::vector<std::vector<int>> children(r);
  std::vector<int> top;
  {
    struct E { uint32_t w; int a, b; };
    std::vector<E> edges;
    for (const auto& c : crossings) edges.push_back({uint32_t(symmetric_difference(feats[c.a], feats[c.b])), c.a, c.b});
    std::vector<int> by_features(r);
    for (size_t i = 0; i < r; ++i) by_features[i] = int(i);
    std::sort(by_features.begin(), by_features.end(), [&](int x, int y) { return feats[x] < feats[y]; });
    for (size_t i = 0; i + 1 < r; ++i) {
      const int x = by_features[i], y = by_features[i + 1];
      edges.push_back({uint32_t(symmetric_difference(feats[x], feats[y])), x, y});
    }
    for (size_t i = 0; i < r; ++i) edges.push_back({uint32_t(feats[i].size()), int(i), int(r)});  // r: the root
    std::sort(edges.begin(), edges.end(), [](const E& x, const E& y) { return x.w < y.w; });
    std::vector<int> uf(r + 1);
    for (size_t i = 0; i <= r; ++i) uf[i] = int(i);
    auto find = [&](int x) {
      while (uf[x] != x) x = uf[x] = uf[uf[x]];
      return x;
    };
    std::vector<std::vector<int>> tree(r + 1);
    for (const E& e : edges) {
      const int x = find(e.a), y = find(e.b);
      if (x == y) continue;
      uf[x] = y;
      tree[e.a].push_back(e.b);
      tree[e.b].push_back(e.a);
    }
    // Orient from the root.
    std::vector<char> seen(r + 1, 0);
    std::vector<int> stack{int(r)};
    seen[r] = 1;
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (int y : tree[x]) {
        if (seen[y]) continue;
        seen[y] = 1;
        if (x == int(r)) top.push_back(y);
        else { parent[y] = x; children[x].push_back(y); }
        stack.push_back(y);
      }
    }
  }
  // Preorder, and the intervals over which each feature is present. An interval closed at
  // index i and reopened at i goes on (siblings that both gain a feature share one); to
  // make that common, siblings are visited in the order of what they gain.
  auto diff = [](const std::vector<uint32_t>& x, const std::vector<uint32_t>& y, std::vector<uint32_t>& only_x) {
    only_x.clear();
    std::set_difference(x.begin(), x.end(), y.begin(), y.end(), std::back_inserter(only_x));
  };
  static const std::vector<uint32_t> kEmpty;
  {
    std::vector<std::vector<uint32_t>> gains(r);
    tbb::parallel_for(size_t(0), r, [&](size_t i) { diff(feats[i], parent[i] >= 0 ? feats[parent[i]] : kEmpty, gains[i]); });
    auto by_gain = [&](int x, int y) { return gains[x] < gains[y] || (gains[x] == gains[y] && x < y); };
    for (auto& c : children) std::sort(c.begin(), c.end(), by_gain);
    std::sort(top.begin(), top.end(), by_gain);
  }
  std::vector<uint32_t> preorder(r, 0);
  std::vector<IntervalTree::Interval> intervals;
  std::vector<uint32_t> open(table.size(), kNone), closed(table.size(), kNone);
  uint32_t counter = 0;
  auto flush = [&](uint32_t f) {
    if (open[f] < closed[f]) intervals.push_back({open[f], closed[f], f});
    open[f] = closed[f] = kNone;
  };
  auto close = [&](uint32_t f) {
    if (open[f] != kNone) closed[f] = counter;
  };
  auto start = [&](uint32_t f) {
    if (closed[f] == counter) { closed[f] = kNone; return; }  // the interval goes on
    if (closed[f] != kNone) flush(f);
    open[f] = counter;
  };
  struct Frame { int id; size_t child; };
  std::vector<uint32_t> gone, born;
  for (int root : top) {
    std::vector<Frame> stack{{root, 0}};
    auto enter = [&](int id) {
      preorder[id] = counter;
      const auto& up = parent[id] >= 0 ? feats[parent[id]] : kEmpty;
      diff(up, feats[id], gone);
      for (uint32_t f : gone) close(f);
      diff(feats[id], up, born);
      for (uint32_t f : born) start(f);
      ++counter;
    };
    auto leave = [&](int id) {
      const auto& up = parent[id] >= 0 ? feats[parent[id]] : kEmpty;
      diff(feats[id], up, born);
      for (uint32_t f : born) close(f);
      diff(up, feats[id], gone);
      for (uint32_t f : gone) start(f);
    };
    enter(root);
    while (!stack.empty()) {
      Frame& fr = stack.back();
      if (fr.child < children[fr.id].size()) {
        const int c = children[fr.id][fr.child++];
        enter(c);
        stack.push_back({c, 0});
      } else {
        leave(fr.id);
        stack.pop_back();
      }
    }
  }
  for (uint32_t f = 0; f < uint32_t(table.size()); ++f)
    if (closed[f] != kNone) flush(f);
  stats.intervals = intervals.size();
  tree_ = IntervalTree(std::move(intervals));
  preorder_ = PackedInts::of(preorder);
  // The feature table over the distinct generators.
  for (const Feature& f : table)
    for (uint32_t g : {f.a, f.b, f.c})
      if (g != kNone) generators_.push_back(g);
  std::sort(generators_.begin(), generators_.end());
  generators_.erase(std::unique(generators_.begin(), generators_.end()), generators_.end());
  generators_.shrink_to_fit();
  generator_bits_ = bits_for(generators_.size());
  uint32_t max_k = 0;
  for (const Feature& f : table) max_k = std::max(max_k, f.k);
  occurrence_bits_ = bits_for(max_k);
  features_.reserve(table.size() * (3 * generator_bits_ + occurrence_bits_));
  auto index_of = [&](uint32_t g) {
    if (g == kNone) return uint64_t(generators_.size());
    return uint64_t(std::lower_bound(generators_.begin(), generators_.end(), g) - generators_.begin());
  };
  for (const Feature& f : table) {
    features_.append(index_of(f.a), generator_bits_);
    features_.append(index_of(f.b), generator_bits_);
    features_.append(index_of(f.c), generator_bits_);
    features_.append(f.k, occurrence_bits_);
  }
  // Regions the stored features do not rebuild (ambiguous, or not their structure) keep it
  // whole: checked through the very query that answers them.
  {
    std::vector<char> exception(r, 0);
    tbb::parallel_for(size_t(0), r, [&](size_t i) {
      Structure s;
      exception[i] = !from_tree(int(i), s) || s != structures[i];
    });
    for (size_t i = 0; i < r; ++i)
      if (exception[i]) exceptions_.emplace(int(i), structures[i]);
  }
  stats.features = table.size();
  stats.exceptions = exceptions_.size();
  for (size_t i = 0; i < r; ++i) {
    stats.bytes_materialized += structure_bytes(structures[i]);
    stats.bytes_materialized_heap += structure_heap_bytes(structures[i]);
  }
  // Everything structure() reads, the members' own bytes included.
  stats.bytes_intervals = tree_.bytes_intervals();
  stats.bytes_tree_nodes = tree_.bytes_nodes();
  stats.bytes_features = sizeof(generators_) + generators_.capacity() * sizeof(uint32_t) + sizeof(features_) +
                          features_.bytes() + sizeof(generator_bits_) + sizeof(occurrence_bits_);
  stats.bytes_index = sizeof(preorder_) + preorder_.bytes();
  stats.bytes_exceptions = sizeof(exceptions_);
  for (const auto& [id, s] : exceptions_) stats.bytes_exceptions += sizeof(int) + structure_bytes(s) + 16;
  stats.bytes_traversal = stats.bytes_intervals + stats.bytes_tree_nodes + stats.bytes_features +
                           stats.bytes_index + stats.bytes_exceptions;
}

StructureStore::Feature StructureStore::feature(uint32_t f) const {
  const unsigned gb = generator_bits_;
  const size_t at = size_t(f) * (3 * gb + occurrence_bits_);
  auto generator = [&](size_t i) {
    const uint64_t x = features_.get(i, gb);
    return x < generators_.size() ? generators_[x] : kNone;
  };
  return {generator(at), generator(at + gb), generator(at + 2 * gb), uint32_t(features_.get(at + 3 * gb, occurrence_bits_))};
}

bool StructureStore::from_tree(int id, Structure& out) const {
  // rebuild() sorts the features by their full key, distinct within a region: the order
  // the tree reports them in does not matter.
  std::vector<Feature> fs;
  fs.reserve(64);
  tree_.stab(uint32_t(preorder_[id]), [&](uint32_t f) { fs.push_back(feature(f)); });
  return rebuild(fs, out);
}

Structure StructureStore::structure(int id) const {
  if (auto it = exceptions_.find(id); it != exceptions_.end()) return it->second;
  Structure s;
  from_tree(id, s);
  return s;
}

}  // namespace penumbra
