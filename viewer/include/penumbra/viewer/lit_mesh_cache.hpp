// A binary cache of the lit mesh, so reopening a scene does not recompute its light.
//
// Format (native byte order, checked by a marker): magic "PNBRLMC\n", format version,
// then the key — scene file size and modification time, the resolved max edge, the max
// level, the merge tolerance, whether curves were built, the scene's face, vertex and
// light counts — then the arrays of LitMesh, the discontinuity curves included (so a
// cached start builds no σ-aspect graph). A cache whose key differs from the current one
// is stale and is recomputed, never trusted.
#pragma once
#include <cstdint>
#include <string>
#include "penumbra/viewer/lit_mesh.hpp"

namespace penumbra {

struct LitMeshCacheKey {
  uint64_t scene_size = 0;
  int64_t scene_mtime = 0;     ///< std::filesystem::file_time_type ticks
  double max_edge = 0;         ///< compared bit for bit
  int32_t max_level = 0;
  double tolerance = 0;        ///< compared bit for bit
  int32_t curves = 0;          ///< 1 if the σ-aspect graphs' curves are in the file
  int32_t bounces = 0;         ///< the radiosity solution's bounces (0: direct light only)
  uint64_t gi_elements = 0;    ///< its element budget
  uint32_t scene_faces = 0, scene_vertices = 0, scene_lights = 0;
  bool operator==(const LitMeshCacheKey&) const = default;
};

/// The key for this scene file and parameters. Throws InputError if the file is gone.
LitMeshCacheKey lit_mesh_cache_key(const Scene& scene, const LitMeshParams& params);

enum class CacheStatus { loaded, missing, stale, corrupt };
const char* to_string(CacheStatus s);

/// Loads `path` into `out` if it exists, is well formed and matches `key`. `why` (if
/// given) explains a stale or corrupt cache.
CacheStatus load_lit_mesh_cache(const std::string& path, const LitMeshCacheKey& key, LitMesh& out,
                                std::string* why = nullptr);

/// Writes the cache (to a temporary file renamed into place, so a reader never sees half
/// a file). Throws std::runtime_error naming the file on failure.
void save_lit_mesh_cache(const std::string& path, const LitMeshCacheKey& key, const LitMesh& mesh);

}  // namespace penumbra
