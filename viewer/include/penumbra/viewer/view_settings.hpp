// What the viewer shows: the shading mode, the exposure, the overlays that are on.
#pragma once
#include <array>
#include <string>
#include "penumbra/viewer/overlays.hpp"

namespace penumbra {

enum class Shading {
  lit,          ///< the lit mesh's radiance (key 1)
  direct,       ///< direct light only (key 2): lit without the radiosity solution's indirect light
  reflectance,  ///< the materials' diffuse reflectance, unlit (key 3)
  flat,         ///< a colour per face id (key 4)
};
const char* to_string(Shading s);
bool parse_shading(const std::string& s, Shading& out);

struct ViewSettings {
  Shading shading = Shading::lit;
  double exposure = 0;     ///< stops: lit radiance is scaled by 2^exposure before sRGB
  OverlaySet overlays{};   ///< all off
};

}  // namespace penumbra
