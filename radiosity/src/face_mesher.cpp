// One face's constrained triangulation: which triangles are inside the face, which
// vertices lie on its boundary or on D0 curves, where Steiner points go.
#include "face_mesher.hpp"

#include <deque>

namespace penumbra::mesher {

// Odd count of boundary constraints through the edge (overlapping loops cancel), and
// whether a D0 curve runs along it.
void FaceMesher::classify(FaceH f, int i, bool& toggles, bool& d0) {
  toggles = d0 = false;
  if (!cdt.is_constrained(CDTP::Edge(f, i))) return;
  VertexH va = f->vertex(CDTP::cw(i)), vb = f->vertex(CDTP::ccw(i));
  int boundary = 0;
  for (auto it = cdt.contexts_begin(va, vb); it != cdt.contexts_end(va, vb); ++it) {
    auto found = kind.find(it->id().vl_ptr());
    if (found == kind.end()) continue;
    if (found->second == kBoundary) ++boundary;
    if (found->second == kD0) d0 = true;
  }
  toggles = boundary % 2 == 1;
}

bool FaceMesher::is_d0(FaceH f, int i) {
  bool t, d;
  classify(f, i, t, d);
  return d;
}

// Flood fill from the infinite face, counting boundary crossings; D0 flags on vertices.
void FaceMesher::mark() {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting = -1;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    v->info().on_d0 = v->info().on_boundary = false;
  std::deque<FaceH> queue;
  cdt.infinite_face()->info().nesting = 0;
  queue.push_back(cdt.infinite_face());
  while (!queue.empty()) {
    FaceH f = queue.front();
    queue.pop_front();
    for (int i = 0; i < 3; ++i) {
      FaceH n = f->neighbor(i);
      bool toggles, d0;
      classify(f, i, toggles, d0);
      if (d0) {
        f->vertex(CDTP::cw(i))->info().on_d0 = true;
        f->vertex(CDTP::ccw(i))->info().on_d0 = true;
      }
      if (toggles) {
        f->vertex(CDTP::cw(i))->info().on_boundary = true;
        f->vertex(CDTP::ccw(i))->info().on_boundary = true;
      }
      if (n->info().nesting != -1) continue;
      n->info().nesting = f->info().nesting + (toggles ? 1 : 0);
      // Breadth first within a level: same-level neighbours go first.
      if (toggles) queue.push_back(n); else queue.push_front(n);
    }
  }
  domain.clear();
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info().in_domain()) domain.push_back(f);
  elements = domain.size();
}

// A Steiner point a rounding beside a constrained edge goes exactly onto it (else it
// would make a second vertex at the same rounded place and slivers); one a rounding from a
// vertex is skipped.
// A refinement point within `snap` of a vertex is not inserted; within `snap` of a
// constrained edge it is moved exactly onto that edge's line. The edge may belong to a
// neighbour of the triangle holding the point (a point a rounding beside a D0 line falls
// into the thin triangle between the line and an earlier such point): left there, the
// points would grow a row of zero-area slivers along the line, and the nodes on it would
// lose their copy on the sliver side.
void FaceMesher::insert_steiner(Point2 p, double snap) {
  CDTP::Locate_type lt;
  int li;
  FaceH fh = cdt.locate(p, lt, li);
  if (lt == CDTP::VERTEX) return;
  if (lt == CDTP::FACE && !cdt.is_infinite(fh)) {
    const P2 q = approx(p);
    std::vector<FaceH> near{fh};
    for (int i = 0; i < 3; ++i) {
      auto fc = cdt.incident_faces(fh->vertex(i)), done = fc;
      do if (!cdt.is_infinite(fc)) near.push_back(fc); while (++fc != done);
    }
    double best = snap;
    const Point2* a = nullptr;
    const Point2* b = nullptr;
    for (FaceH g : near)
      for (int i = 0; i < 3; ++i) {
        if (dist2(q, pt(g, i)) <= snap * snap) return;
        if (!cdt.is_constrained(CDTP::Edge(g, i))) continue;
        const double d = seg_dist(q, pt(g, CDTP::cw(i)), pt(g, CDTP::ccw(i)));
        if (d <= best) {
          best = d;
          a = &g->vertex(CDTP::cw(i))->point();
          b = &g->vertex(CDTP::ccw(i))->point();
        }
      }
    if (a) p = K::Line_2(*a, *b).projection(p);
  }
  cdt.insert(p);
}

// The split point of a triangle: the midpoint of its longest edge, exact on constrained
// edges (so it splits the constraint instead of landing a rounding beside it).
Point2 split_point(FaceMesher& fm, FaceH f, double& longest) {
  int best = 0;
  longest = -1;
  for (int i = 0; i < 3; ++i) {
    const double l = dist2(fm.pt(f, CDTP::cw(i)), fm.pt(f, CDTP::ccw(i)));
    if (l > longest) { longest = l; best = i; }
  }
  longest = std::sqrt(longest);
  const Point2& a = f->vertex(CDTP::cw(best))->point();
  const Point2& b = f->vertex(CDTP::ccw(best))->point();
  if (fm.cdt.is_constrained(CDTP::Edge(f, best))) return CGAL::midpoint(a, b);
  const P2 pa = approx(a), pb = approx(b);
  return Point2(0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y));
}

}  // namespace penumbra::mesher
