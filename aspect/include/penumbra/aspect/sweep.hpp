// The output-sensitive construction (Stewart & Ghali, Sections 4–5): the discontinuity
// surfaces that exist are read off backprojections instead of casting every candidate.
//
// - At a scene vertex v, ⟨e, v⟩ (scene edge e) and ⟨g, v⟩ (σ edge g) can exist only where
//   e's (g's) image bounds B(v), the part of σ visible from v (Lemma 1).
// - Along a scene edge e, B(x) is combinatorially constant between the points where e
//   crosses a surface; on each such open segment a vertex of B(x) names a surface through
//   e (Lemma 2): two scene edges' images meeting, ⟨e, e_a, e_b⟩ (EEE, or ⟨e, w⟩ when they
//   share a vertex w); a σ edge meeting an image, ⟨g, e_a, e⟩; a σ vertex s, ⟨s, e⟩.
//
// Every scene vertex is a vertex event, and each edge is walked away from σ from one
// edge event to the next. An edge event is where B(x) can change. Changes at B(x)'s own
// boundary are found from B(x): a vertex of B(x) (the meet of two generators' lines)
// meets a third line, a scene or σ vertex's image meets a generator's line, x crosses the
// plane of a face at a vertex of B(x)'s image or the plane of two parallel edges of B(x) —
// each the root of a quadratic or linear equation in the edge parameter over the features
// in the shaft from the edge to σ. Changes inside the occluded part (a hole opening where
// three occluders' images part) are where the edge crosses a surface generated nearer σ
// (along each critical line the generator is nearer than any point of the surface): the
// surfaces found so far are cast, where each crosses the edges is computed, and the edges
// cut by new crossings are walked again, until no walk finds a new surface. A crossing
// whose critical line through x passes through a face's interior before σ is no cut (the
// surface does not reach x, so B cannot change there). The one hidden change no cast
// surface need name first is a sliver opening between two parallel lines' images (σ's
// edges and scene edges seen as parallel lines, common in axis-aligned scenes): where x
// crosses the plane of two parallel shaft lines is a cut of every walk, and so is where
// the walked edge passes through another face (x enters a solid: B empty at once). B is computed
// at each segment from scratch (the brute-force oracle, backprojection.hpp, culled to the
// shaft by its bounding-box test) rather than carried across the event and updated; a
// segment's sample is moved towards its opening event until none of the new
// backprojection's own events falls before it, and a sample of an earlier round with
// nothing between the segment's opening and it stands for the segment.
//
// The surfaces found are cast by the reference casters (cast_ev_surfaces_listed,
// cast_eee_surfaces_listed), so each surface's curves are bit-identical to the reference
// construction's. The D1 planes of parallel edges e1 ∥ e2 are named by the triples that
// meet them (at x on the farther, e1's image is the plane's fixed line, so σ's edge or a
// third edge's image meets it at a vertex of B(x)). The families that are cheap to
// enumerate the reference way (O(n) candidates: faces seen edge-on, fans from where σ's
// edges pierce a face's plane, receiver-plane horizon events, face crossings) are cast
// by the reference enumeration, and every ⟨g, v⟩ and ⟨s, e⟩ (σ has a few features) is
// named outright, for those a degenerate B does not show. Planes holding several features
// at once — through a σ edge and a scene edge, or shared by touching faces of two solids —
// have critical lines that graze σ or the faces, where no B has area: their fans are
// enumerated from the configuration (sweep_degenerate_planes.cpp).
#pragma once
#include <array>
#include <memory>
#include <utility>
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/ev_caster.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

/// How a σ-aspect graph finds its curves: `reference` casts every candidate surface;
/// `sweep` casts only the surfaces the backprojections at vertices and along edges name.
/// Both give the same curves where tests/test_sweep.cpp says so.
enum class Construction : unsigned char { reference, sweep };

/// Surfaces named by their generating features, each once, sorted; the orders are those
/// the casters take (edge ids ascending within a triple).
struct SurfaceEnumeration {
  std::vector<std::pair<int, int>> light_vertex_edge;   ///< (σ vertex, scene edge)
  std::vector<std::pair<int, int>> light_edge_vertex;   ///< (σ edge, scene vertex)
  std::vector<std::pair<int, int>> scene_edge_vertex;   ///< (scene edge, scene vertex)
  std::vector<std::array<int, 3>> light_triples;         ///< (σ edge, e_b < e_c)
  std::vector<std::array<int, 3>> scene_triples;         ///< e_a < e_b < e_c
  /// Parallel pairs e1 < e2 met in a triple: their D1 plane, fanned from σ's edges and the
  /// scene edges piercing it.
  std::vector<std::pair<int, int>> parallel_pairs;
  size_t size() const {
    return light_vertex_edge.size() + light_edge_vertex.size() + scene_edge_vertex.size() + light_triples.size() +
           scene_triples.size() + parallel_pairs.size();
  }
};

struct SweepStats {
  long long vertex_events = 0;        ///< backprojections at scene vertices
  long long edge_walks = 0;           ///< edges walked (in front of σ, able to generate)
  long long edge_events = 0;          ///< segments sampled along edges (one backprojection each)
  long long refinements = 0;          ///< extra backprojections moving a sample towards its event
  long long reused_segments = 0;      ///< segments of a re-walked edge known from an earlier round
  long long plane_events = 0;         ///< cuts where a walk crosses the plane of two parallel shaft lines
  long long piercing_events = 0;      ///< cuts where a walked edge passes through another face
  long long unresolved = 0;           ///< segments whose sample could not be isolated (gave up)
  long long roots = 0;                ///< candidate event equations solved
  long long culled_events = 0;        ///< roots dropped: the edge or vertex off the silhouette
  long long backprojection_vertices = 0;  ///< summed over every backprojection computed
  long long backprojection_max = 0;       ///< the largest (vertices)
  long long shaft_edges = 0;          ///< summed candidate edges over walked edges
  long long rounds = 0;               ///< walks until no surface crossing an edge was new
  long long forced_events = 0;        ///< cut points from cast surfaces crossing edges
  double seconds_vertices = 0, seconds_edges = 0;
  void add(const SweepStats& o);
};

/// The enumerator's steps for one light (cast_swept_surfaces runs them to a fixed point).
class SweepEnumerator {
 public:
  SweepEnumerator(const Polyhedra& mesh, const LightPolygon& light);
  ~SweepEnumerator();
  /// Vertex events: the surfaces ⟨e, v⟩, ⟨g, v⟩ read off B(v) at every scene vertex.
  SurfaceEnumeration vertices(SweepStats& stats) const;
  /// Edge walks of `edges`, each cut at the backprojections' own events and at
  /// forced[e] (walk parameters; `forced` empty or one list per mesh edge).
  SurfaceEnumeration edges(const std::vector<int>& edges, const std::vector<std::vector<double>>& forced,
                           SweepStats& stats) const;
  /// Per mesh edge, the walk parameters where it may cross the surfaces of `curves`
  /// (curves grouped by surface, as the casters sort them): the plane or quadric of each
  /// surface whose features' and curves' box the edge meets.
  std::vector<std::vector<double>> crossings(const std::vector<Curve>& curves) const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// Every EV, EEE and face-crossing curve of σ, as the reference's cast_ev_surfaces +
/// cast_eee_surfaces + cast_face_crossings produce them, but casting only the enumerated
/// surfaces (plus the families listed in the header comment).
std::vector<Curve> cast_swept_surfaces(const Polyhedra& mesh, const LightPolygon& light, const EeeParams& eee,
                                       CastStats* cast_stats = nullptr, SweepStats* sweep_stats = nullptr);

}  // namespace penumbra
