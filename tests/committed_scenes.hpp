// The committed scenes the per-scene tests run on: scenes/ and scenes/hard/, sorted, and
// their names as test parameters.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace penumbra::testing {

inline std::vector<std::string> committed_scenes() {
  std::vector<std::string> out;
  for (const char* dir : {"scenes", "scenes/hard"})
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(PENUMBRA_SOURCE_DIR) / dir))
      if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

/// A committed scene's test name: its file's stem, "hard_" before those of scenes/hard/.
inline std::string committed_scene_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = std::filesystem::path(info.param).stem().string();
  if (info.param.find("/hard/") != std::string::npos) name = "hard_" + name;
  return name;
}

}  // namespace penumbra::testing
