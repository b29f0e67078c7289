#include "penumbra/renderer/geodesic_sphere.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace penumbra {

Scene geodesic_sphere(int subdivisions) {
  const double g = 0.5 * (1 + std::sqrt(5.0));
  std::vector<Vec3> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<std::array<int, 3>> t = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                       {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (Vec3& p : v) p = normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;  // each edge split once, shared by its triangles
    auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalize(v[a] + v[b]));
      return mid[key] = int(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : t) {
      const int a = tri[0], b = tri[1], c = tri[2];
      const int ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
      next.push_back({a, ab, ca});
      next.push_back({b, bc, ab});
      next.push_back({c, ca, bc});
      next.push_back({ab, bc, ca});
    }
    t = std::move(next);
  }
  TriangleSoup s;
  auto add = [&](Vec3 a, Vec3 b, Vec3 c, int group) {
    s.triangles.push_back({a, b, c});
    s.group.push_back(group);
  };
  add({-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, 0);
  add({-3, 0, -3}, {3, 0, 3}, {3, 0, -3}, 0);
  add({-0.5, 3, -0.5}, {0.5, 3, -0.5}, {0.5, 3, 0.5}, 1);
  add({-0.5, 3, -0.5}, {0.5, 3, 0.5}, {-0.5, 3, 0.5}, 1);
  const Vec3 centre{0.1, 1.2, -0.05};  // off the light's axis, so no symmetry ties
  for (const auto& tri : t) add(centre + 0.6 * v[tri[0]], centre + 0.6 * v[tri[1]], centre + 0.6 * v[tri[2]], 0);
  Scene scene;
  scene.path = "geodesic_sphere_" + std::to_string(subdivisions);
  Material white, light;
  white.name = "white";
  white.reflectance = {0.7, 0.7, 0.7};
  light.name = "light";
  light.reflectance = {0, 0, 0};
  light.emission = {10, 10, 10};
  scene.materials = {white, light};
  std::vector<std::string> names(s.triangles.size(), "sphere");
  finish_scene(scene, s, names);
  return scene;
}

}  // namespace penumbra
