// Screenshots: the framebuffer's 8-bit sRGB bytes written to a PNG as they are.
#pragma once
#include <string>
#include "framebuffer_gl.hpp"

namespace penumbra {

/// Reads `fb` back and writes it to `path` (PNG, 8-bit sRGB RGB). Throws
/// std::runtime_error naming the file on failure.
void save_screenshot(const Framebuffer& fb, const std::string& path);

/// "penumbra-<scene stem>-NNN.png" in the current directory: the first that does not
/// exist yet, so screenshots taken in one session never overwrite each other.
std::string next_screenshot_path(const std::string& scene_path);

}  // namespace penumbra
