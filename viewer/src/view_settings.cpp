#include "penumbra/viewer/view_settings.hpp"

namespace penumbra {

const char* to_string(Shading s) {
  switch (s) {
    case Shading::lit: return "lit";
    case Shading::direct: return "direct";
    case Shading::reflectance: return "reflectance";
    case Shading::flat: return "flat";
  }
  return "?";
}

bool parse_shading(const std::string& s, Shading& out) {
  for (Shading m : {Shading::lit, Shading::direct, Shading::reflectance, Shading::flat})
    if (s == to_string(m)) { out = m; return true; }
  return false;
}

}  // namespace penumbra
