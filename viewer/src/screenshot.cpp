#include "screenshot.hpp"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "penumbra/renderer/image_io.hpp"

namespace penumbra {

void save_screenshot(const Framebuffer& fb, const std::string& path) {
  // The bytes are already sRGB (the shaders encode): write them untouched rather than
  // through write_image(), whose linear-float input would round-trip through a decode.
  const std::vector<uint8_t> rgb = fb.read_rgb8();
  create_parent_directories(path);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": cannot write: " + OIIO::geterror());
  OIIO::ImageSpec spec(fb.width(), fb.height(), 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  spec.attribute("Software", "Penumbra viewer");
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()))
    throw std::runtime_error(path + ": cannot write: " + out->geterror());
  out->close();
}

std::string next_screenshot_path(const std::string& scene_path) {
  const std::string stem = std::filesystem::path(scene_path).stem().string();
  for (int i = 1;; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "-%03d.png", i);
    const std::string path = "penumbra-" + stem + name;
    if (!std::filesystem::exists(path)) return path;
  }
}

}  // namespace penumbra
