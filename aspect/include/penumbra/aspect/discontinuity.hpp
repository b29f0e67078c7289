// Discontinuity surfaces and the curves they trace on faces (Stewart & Ghali, Section 2):
// kinds, orders and the generating features, with ids shared by `info` and `mesh` JSON.
#pragma once
#include <array>
#include <string>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

/// A feature that defines a surface: σ's vertices and edges (σ's loops flattened, the same
/// numbering as Generator::light_edge), the mesh's vertices and edges (Polyhedra ids), or a
/// mesh face (for the fans in a face's plane through one of its vertices).
struct Feature {
  enum class Type : unsigned char { light_vertex, light_edge, scene_vertex, scene_edge, scene_face };
  Type type = Type::scene_vertex;
  int id = -1;
  auto operator<=>(const Feature&) const = default;
};

enum class SurfaceKind : unsigned char {
  ev_light_vertex,   ///< ⟨σ vertex, scene edge⟩: an umbra/penumbra boundary
  ev_light_edge,     ///< ⟨σ edge, scene vertex⟩
  ev_scene,          ///< ⟨scene edge, scene vertex⟩, and ⟨face plane, vertex⟩: lines through a
                     ///< vertex in the plane of one of its faces, where that face turns
                     ///< edge-on and the silhouette passes from one of its edges to another
  eee_light_edge,    ///< ⟨σ edge, scene edge, scene edge⟩
  eee_scene,         ///< three scene edges
  face_crossing,     ///< a face passing through the receiver (interpenetrating solids): D0
};

/// The number of SurfaceKind values (stats arrays).
constexpr int kSurfaceKinds = 6;

/// Across the curve the irradiance is discontinuous in value (D0: contact with the receiver),
/// in first derivative (D1: two defining edges parallel) or in second derivative (D2).
enum class Order : unsigned char { d0, d1, d2 };

/// A piece of a discontinuity curve on one face: a straight segment for EV surfaces.
struct Curve {
  int face = -1;
  Vec3 a, b;
  SurfaceKind kind = SurfaceKind::ev_scene;
  Order order = Order::d2;
  std::array<Feature, 3> generators{};
  int generator_count = 2;
};

const char* to_string(SurfaceKind k);
const char* to_string(Order o);
std::string to_string(const Feature& f);

}  // namespace penumbra
