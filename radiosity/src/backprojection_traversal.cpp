#include "penumbra/radiosity/backprojection_traversal.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <tuple>

#include "candidate_catalogue.hpp"
#include "candidate_validator.hpp"
#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/process_cpu.hpp"
#include "structure_store.hpp"
#include "traversal_context.hpp"
#include "penumbra/aspect/seconds_since.hpp"

namespace penumbra {

using namespace traversal;

namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kBeam = 24;       // second-step candidates expanded per region
constexpr int kHalvedFace = 2000;  // regions from which a face is walked as two halves

}  // namespace

BackprojectionTraversal::~BackprojectionTraversal() = default;
BackprojectionTraversal::BackprojectionTraversal(BackprojectionTraversal&&) noexcept = default;

// The walk: the oracle at one region per connected part of a face, then breadth first
// across the curves, each region derived from its resolved neighbours (docs/maths.md,
// "The traversal's invariants"); then the structure store.
BackprojectionTraversal::BackprojectionTraversal(const AspectGraph& graph, const TraversalOptions& options)
    : graph_(&graph) {
  const auto t_start = Clock::now();
  const double cpu_start = process_cpu_seconds();
  const Polyhedra& mesh = graph.mesh();
  const LightPolygon& L = graph.light();
  const auto& regions = graph.regions();
  const auto& curves = graph.curves();
  const size_t r = regions.size();
  stats_.regions = r;
  const Context C(mesh, L);
  const OccluderSet occluders(mesh, L);
  materialized_.assign(r, {});
  derived_from_.assign(r, -1);

  // Adjacency with the generators each crossing involves.
  const auto crossings = graph.crossings();
  std::vector<std::vector<std::pair<int, int>>> adjacent(r);  // (neighbour, crossing)
  // Per crossing: the generators each of its curves involves (distinct sets), and their union.
  std::vector<std::vector<std::vector<Generator>>> crossing_generators(crossings.size());
  std::vector<std::vector<Generator>> crossing_union(crossings.size());
  // Crossings along a face crossing (a face passing through the receiver, D0): on its far
  // side the receiver is inside that face's solid and sees nothing, for a reason the near
  // side does not share, so what the near side sees is no change away from nothing (an
  // empty neighbour there is no source; rays at σ's probes cannot refute nothing when the
  // part of σ seen is small).
  std::vector<char> along_face_crossing(crossings.size(), 0);
  // Crossings where a sliver of σ can open between two solids touching face to face
  // (Context::opens_contact_sliver): the oracle decides the region beyond.
  std::vector<char> opens_contact_sliver(crossings.size(), 0);
  // Crossings where one curve stands for several events at once (Context::several_events).
  std::vector<char> several_events(crossings.size(), 0);
  for (size_t k = 0; k < crossings.size(); ++k) {
    adjacent[crossings[k].a].push_back({crossings[k].b, int(k)});
    adjacent[crossings[k].b].push_back({crossings[k].a, int(k)});
  }
  tbb::parallel_for(size_t(0), crossings.size(), [&](size_t k) {
    auto& U = crossing_union[k];
    for (int c : crossings[k].curves) {
      if (c < 0 || c >= int(curves.size())) continue;
      along_face_crossing[k] |= curves[c].kind == SurfaceKind::face_crossing;
      opens_contact_sliver[k] |= C.opens_contact_sliver(curves[c]);
      several_events[k] |= C.several_events(curves[c]);
      std::vector<Generator> G{{Kind::horizon, 0}};
      C.generators_of(curves[c], G);
      std::sort(G.begin(), G.end());
      G.erase(std::unique(G.begin(), G.end()), G.end());
      U.insert(U.end(), G.begin(), G.end());
      crossing_generators[k].push_back(std::move(G));
    }
    auto& P = crossing_generators[k];
    std::sort(P.begin(), P.end());
    P.erase(std::unique(P.begin(), P.end()), P.end());
    std::sort(U.begin(), U.end());
    U.erase(std::unique(U.begin(), U.end()), U.end());
  });

  // Regions of a face are contiguous: walk each face on its own.
  std::vector<std::pair<int, int>> face_ranges;
  for (size_t i = 0; i < r;) {
    size_t j = i;
    while (j < r && regions[j].face == regions[i].face) ++j;
    face_ranges.push_back({int(i), int(j)});
    i = j;
  }
  // A face holding most of the regions (a floor under many occluders) would leave the
  // other core idle: it is cut in two halves at the median of its samples along its
  // longer extent, each walked on its own from its own root (the walk itself stays
  // sequential: which neighbours are resolved when a region is derived matters to the
  // validation, and walking one face in parallel waves left hundreds of regions wrong).
  // Regions across the cut are not each other's sources.
  std::vector<uint8_t> half(r, 0);
  struct Walk { int lo, hi; uint8_t half; };
  std::vector<Walk> walks;
  for (const auto& [lo, hi] : face_ranges) {
    if (hi - lo < kHalvedFace) { walks.push_back({lo, hi, 0}); continue; }
    Vec3 blo = regions[lo].sample, bhi = blo;
    for (int i = lo; i < hi; ++i) { blo = min(blo, regions[i].sample); bhi = max(bhi, regions[i].sample); }
    const Vec3 ext = bhi - blo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
    auto coord = [&](int i) { const Vec3& p = regions[i].sample; return axis == 0 ? p.x : axis == 1 ? p.y : p.z; };
    std::vector<double> c;
    for (int i = lo; i < hi; ++i) c.push_back(coord(i));
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    const double median = c[c.size() / 2];
    for (int i = lo; i < hi; ++i) half[i] = coord(i) >= median;
    walks.push_back({lo, hi, 0});
    walks.push_back({lo, hi, 1});
  }
  std::mutex stats_mutex;
  // One task per walk, largest first (a range partitioner put both halves of the floor
  // in one chunk, on one thread).
  std::vector<size_t> walk_order(walks.size());
  for (size_t w = 0; w < walks.size(); ++w) walk_order[w] = w;
  std::stable_sort(walk_order.begin(), walk_order.end(),
                   [&](size_t a, size_t b) { return walks[a].hi - walks[a].lo > walks[b].hi - walks[b].lo; });
  tbb::task_group walk_tasks;
  auto walk_one = [&](size_t w) {
    const double t_walk = thread_cpu_seconds();
    const auto [lo, hi, part] = walks[w];
    auto mine = [&](int id) { return half[id] == part; };
    size_t roots = 0, derived = 0, fallbacks = 0, ambiguous = 0, tested = 0, two_step = 0, arbitrated = 0, slivers = 0;
    double oracle_seconds = 0;
    // Reused by every region of the face.
    ValidatorMemo memo;
    CandidateSet cands, raw, second;
    std::vector<const Cycle*> parent_view;
    // The valid candidates of `set` (at most 8, in the set's order; those also in `skip`
    // were tested already); several are told apart by the true visibility where they
    // differ. Returns how many remain (1: `winner`, from `winner_source`).
    auto accept = [&](Validator& V, const CandidateSet& set, const CandidateSet* skip, std::vector<Structure>& valid,
                      std::vector<int>& valid_source, Structure& winner, int& winner_source) {
      for (const uint32_t i : set.sorted()) {
        const CandidateSet::Entry& e = set.entry(i);
        if (skip && skip->contains(set.view(e))) continue;
        ++tested;
        if (V.valid(set.view(e))) {
          valid.push_back(materialize(set.view(e)));
          valid_source.push_back(e.source);
          if (valid.size() >= 8) break;
        }
      }
      int accepted = int(valid.size());
      if (accepted > 1) {
        // Several fit: the true visibility where they differ decides.
        const int w = V.arbitrate(valid);
        if (w >= 0) {
          accepted = 1;
          ++arbitrated;
          valid = {valid[w]};
          valid_source = {valid_source[w]};
        }
      }
      if (accepted == 1) {
        winner = valid[0];
        winner_source = valid_source[0];
      }
      return accepted;
    };
    auto oracle = [&](int id) {
      const double t = thread_cpu_seconds();
      const Region& R = regions[id];
      materialized_[id] = canonical(structure_of(occluders.backprojection(R.sample, mesh.faces[R.face].normal, R.face)));
      oracle_seconds += thread_cpu_seconds() - t;
    };
    std::vector<char> resolved(size_t(hi - lo), 0), queued(size_t(hi - lo), 0);
    std::vector<int> tried_with(size_t(hi - lo), -1);  // resolved neighbours at the last failed try
    for (int root = lo; root < hi; ++root) {
      if (resolved[root - lo] || !mine(root)) continue;
      oracle(root);
      ++roots;
      resolved[root - lo] = 1;
      std::vector<int> queue;
      size_t head = 0;
      auto push_neighbours = [&](int id) {
        for (const auto& [nb, k] : adjacent[id])
          if (mine(nb) && !resolved[nb - lo] && !queued[nb - lo]) {
            queued[nb - lo] = 1;
            queue.push_back(nb);
          }
      };
      push_neighbours(root);
      while (head < queue.size()) {
        const int id = queue[head++];
        const Region& R = regions[id];
        // Generators and faces of every crossing into id from a resolved neighbour.
        std::vector<std::pair<int, int>> sources;  // (neighbour, crossing)
        std::vector<int> faces;
        bool unknown = false;
        auto add_faces = [&](Generator g) {
          if (g.kind == Kind::scene_edge)
            for (int f : mesh.edges[g.id].faces)
              if (C.face_occludes[f]) faces.push_back(f);
          if (g.kind == Kind::face_in_light_plane) faces.push_back(g.id);
        };
        for (const auto& [nb, k] : adjacent[id]) {
          if (!resolved[nb - lo]) continue;
          if (along_face_crossing[k] && materialized_[nb].empty()) continue;
          sources.push_back({nb, k});
          for (const Cycle& c : materialized_[nb])
            for (const Generator& g : c) {
              unknown |= g.kind == Kind::unknown;
              add_faces(g);
            }
          for (int c : crossings[k].curves) unknown |= c < 0;
          for (const Generator& g : crossing_union[k]) add_faces(g);
        }
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        int accepted = 0;
        int winner_source = -1;
        Structure winner;
        // Across the plane of two solids' faces touching at a shared corner a sliver of σ
        // can open whose closing edges no one crossed curve involves (Context::opens_contact_sliver):
        // no candidate can hold it, and it may miss every probe, so the oracle decides.
        bool sliver = false;
        for (const auto& [nb, k] : sources)
          sliver |= opens_contact_sliver[k] != 0;
        unknown |= sliver;
        if (L.height(R.sample) <= 0) {
          // On or behind σ's plane (the part of a receiver that σ's plane cuts off, across a
          // light-plane cut): nothing of σ is seen, whatever the neighbours see.
          accepted = 1;
        } else if (!unknown) {
          Validator V(C, memo, R.sample, mesh.faces[R.face].normal, R.face, std::move(faces));
          cands.clear();
          for (const auto& [nb, k] : sources) {
            for (const auto& G : crossing_generators[k])
              candidates(view_of(materialized_[nb], parent_view), G, nb, cands,
                         [&](const Cycle& tri) { return V.cycle_ok(tri); }, [&](Generator g) { return V.line_ok(g); });
            if (crossing_generators[k].size() > 1)
              quadrilaterals(view_of(materialized_[nb], parent_view), crossing_union[k], crossing_generators[k], nb, cands,
                             [&](const Cycle& q) { return V.cycle_ok(q); }, [&](Generator g) { return V.line_ok(g); });
          }
          std::vector<Structure> valid;
          std::vector<int> valid_source;
          accepted = accept(V, cands, nullptr, valid, valid_source, winner, winner_source);
          // Several events at once: curves that coincide (edges parallel to σ's), or one
          // curve standing for several events (Context::several_events: a corner shared by
          // two boxes crossing an edge, where the edge leaves one ring and a triangle of it
          // and the other fan's edges appears; coplanar edges of two solids, whose lines
          // and two others become concurrent at once, so a quadrilateral appears). There
          // one change may fit at the sample while the true one is two (the new ring can
          // miss every probe): the two-step candidates are found too, and the true
          // visibility decides between them.
          auto crosses_several_events = [&] {
            for (const auto& [nb, k] : sources)
              if (several_events[k]) return true;
            return false;
          };
          const bool first_winner = accepted == 1 && crosses_several_events();
          const Structure first = first_winner ? winner : Structure{};
          const int first_source = winner_source;
          if (accepted == 0 || first_winner) {
            valid.clear();
            valid_source.clear();
            // A second step from the candidates that repaired most of the parent's defects.
            std::vector<std::tuple<int, View, int>> scored;  // (defects, structure, source)
            std::map<int, int> parent_defects;
            for (const auto& [nb, k] : sources) parent_defects[nb] = V.defects(view_of(materialized_[nb], parent_view));
            raw.clear();  // one change, whether or not its cycles pass
            for (const auto& [nb, k] : sources)
              for (const auto& G : crossing_generators[k])
                candidates(view_of(materialized_[nb], parent_view), G, nb, raw, [](const Cycle&) { return true; },
                           [](Generator) { return true; });
            // In the order they came (the sort below decides, by defects then structure).
            for (size_t i = 0; i < raw.size(); ++i) {
              const CandidateSet::Entry& e = raw.entry(i);
              const int d = V.defects(raw.view(e));
              // Beside a valid one-step change the parent has no defects at the sample: the
              // first of the two true changes (a ring born too small for the probes) has a
              // few, those of its missing part.
              if (d <= parent_defects[e.source] + (first_winner ? 4 : 0)) scored.push_back({d, raw.view(e), e.source});
            }
            std::sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) {
              return std::get<0>(x) < std::get<0>(y) ||
                     (std::get<0>(x) == std::get<0>(y) && compare(std::get<1>(x), std::get<1>(y)) < 0);
            });
            if (scored.size() > kBeam) scored.resize(kBeam);
            second.clear();
            for (const auto& [d, s, src] : scored)
              for (const auto& [nb, k] : sources)
                if (nb == src)
                  for (const auto& G : crossing_generators[k])
                    candidates(s, G, src, second, [&](const Cycle& tri) { return V.cycle_ok(tri); },
                               [&](Generator g) { return V.line_ok(g); });
            accepted = accept(V, second, &cands, valid, valid_source, winner, winner_source);
            if (first_winner) {
              if (accepted == 0) {
                accepted = 1;
                winner = first;
                winner_source = first_source;
              } else {
                valid.insert(valid.begin(), first);
                valid_source.insert(valid_source.begin(), first_source);
                const int w = V.arbitrate(valid);
                accepted = w >= 0 ? 1 : int(valid.size());
                if (w >= 0) {
                  ++arbitrated;
                  two_step += w > 0;
                  winner = valid[w];
                  winner_source = valid_source[w];
                }
              }
            } else {
              two_step += accepted == 1;
            }
          }
        }
        if (accepted != 1 && !sliver) {
          // Try again once the walk has reached more of its neighbours.
          bool more = false;
          for (const auto& [nb, k] : adjacent[id]) more |= mine(nb) && !resolved[nb - lo];
          if (more && int(sources.size()) > tried_with[id - lo]) {
            tried_with[id - lo] = int(sources.size());
            queue.push_back(id);
            continue;
          }
        }
        if (accepted == 1) {
          materialized_[id] = std::move(winner);
          derived_from_[id] = winner_source;
          ++derived;
        } else {
          oracle(id);
          ++fallbacks;
          ambiguous += accepted > 1;
          slivers += sliver;
        }
        resolved[id - lo] = 1;
        push_neighbours(id);
      }
    }
    std::lock_guard lock(stats_mutex);
    stats_.roots += roots;
    stats_.derived += derived;
    stats_.fallbacks += fallbacks;
    stats_.ambiguous += ambiguous;
    stats_.candidates += tested;
    stats_.two_step += two_step;
    stats_.arbitrated += arbitrated;
    stats_.contact_slivers += slivers;
    stats_.seconds_oracle += oracle_seconds;
    stats_.seconds_walks += thread_cpu_seconds() - t_walk;
  };
  for (size_t w : walk_order) walk_tasks.run([&, w] { walk_one(w); });
  walk_tasks.wait();

  const auto t_store = Clock::now();
  store_ = std::make_unique<StructureStore>(materialized_, crossings, stats_);
  stats_.seconds_store = seconds_since(t_store);
  stats_.seconds = seconds_since(t_start);
  stats_.cpu_seconds = process_cpu_seconds() - cpu_start;

  if (options.check) {
    const auto t = Clock::now();
    std::vector<char> bad(r, 0);
    tbb::parallel_for(size_t(0), r, [&](size_t i) {
      const Region& R = regions[i];
      const Structure truth =
          canonical(structure_of(occluders.backprojection(R.sample, mesh.faces[R.face].normal, R.face)));
      bad[i] = truth != materialized_[i];
    });
    for (size_t i = 0; i < r; ++i)
      if (bad[i]) stats_.mismatched.push_back(int(i));
    stats_.checked = r;
    stats_.mismatches = stats_.mismatched.size();
    stats_.seconds_check = seconds_since(t);
  }
  if (!options.keep_materialized) {
    materialized_.clear();
    materialized_.shrink_to_fit();
  }
}

Structure BackprojectionTraversal::structure(int id) const { return store_->structure(id); }

uint32_t BackprojectionTraversal::walk_index(int id) const { return store_->index(id); }

std::vector<Ring> BackprojectionTraversal::visible_part(int face, Vec3 p, Vec3 n) const {
  const int r = graph_->locate(face, p);
  if (r < 0) return {};
  if (has_materialized()) return instantiate(materialized_[r], graph_->light(), graph_->mesh(), p, n);
  return instantiate(structure(r), graph_->light(), graph_->mesh(), p, n);
}

}  // namespace penumbra
