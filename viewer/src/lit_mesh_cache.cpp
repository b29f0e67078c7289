#include "penumbra/viewer/lit_mesh_cache.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <type_traits>

#include "penumbra/renderer/input_error.hpp"

namespace penumbra {
namespace {

constexpr char kMagic[8] = {'P', 'N', 'B', 'R', 'L', 'M', 'C', '\n'};
// Bump when the layout or the meaning of the values changes (a different mesher or light
// model must not be read back as if it were this one).
// 2: merged (adaptive) elements, the merge tolerance in the key, the curves.
// 3: indirect light (bounces and the radiosity budget in the key), the direct part per vertex.
constexpr uint32_t kVersion = 3;
constexpr uint32_t kByteOrder = 0x01020304;

class Writer {
 public:
  explicit Writer(std::ofstream& out) : out_(out) {}
  template <class T> void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T> void array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(uint64_t(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
  }

 private:
  std::ofstream& out_;
};

// Reads with bounds: a corrupt count can never make it allocate more than the file holds.
class Reader {
 public:
  Reader(std::ifstream& in, uint64_t size) : in_(in), left_(size) {}
  template <class T> bool pod(T& v) {
    if (left_ < sizeof v) return false;
    in_.read(reinterpret_cast<char*>(&v), sizeof v);
    left_ -= sizeof v;
    return bool(in_);
  }
  template <class T> bool array(std::vector<T>& v, uint64_t expected = UINT64_MAX) {
    uint64_t n = 0;
    if (!pod(n) || (expected != UINT64_MAX && n != expected) || n > left_ / sizeof(T)) return false;
    v.resize(size_t(n));
    in_.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(T)));
    left_ -= n * sizeof(T);
    return bool(in_);
  }
  uint64_t left() const { return left_; }

 private:
  std::ifstream& in_;
  uint64_t left_;
};

void write_key(Writer& w, const LitMeshCacheKey& k) {
  w.pod(k.scene_size); w.pod(k.scene_mtime); w.pod(k.max_edge); w.pod(k.max_level);
  w.pod(k.tolerance); w.pod(k.curves); w.pod(k.bounces); w.pod(k.gi_elements);
  w.pod(k.scene_faces); w.pod(k.scene_vertices); w.pod(k.scene_lights);
}

bool read_key(Reader& r, LitMeshCacheKey& k) {
  return r.pod(k.scene_size) && r.pod(k.scene_mtime) && r.pod(k.max_edge) && r.pod(k.max_level) &&
         r.pod(k.tolerance) && r.pod(k.curves) && r.pod(k.bounces) && r.pod(k.gi_elements) && r.pod(k.scene_faces) && r.pod(k.scene_vertices) &&
         r.pod(k.scene_lights);
}

// The mesh is self-consistent: indices in range, per-face tables monotone and closed,
// curves on existing faces and lights with known kinds and orders.
bool consistent(const LitMesh& m, uint32_t lights) {
  const UniformMesh& u = m.mesh;
  const size_t nv = u.positions.size(), nf = u.face_level.size();
  if (u.vertex_face.size() != nv || m.front.size() != nv || m.back.size() != nv) return false;
  if (u.face_first_vertex.size() != nf + 1 || u.face_first_triangle.size() != nf + 1) return false;
  if (u.face_first_vertex.back() != nv || u.face_first_triangle.back() != u.triangles.size()) return false;
  for (size_t f = 0; f < nf; ++f)
    if (u.face_first_vertex[f] > u.face_first_vertex[f + 1] || u.face_first_triangle[f] > u.face_first_triangle[f + 1])
      return false;
  for (uint32_t f : u.vertex_face)
    if (f >= nf) return false;
  for (const auto& t : u.triangles)
    for (uint32_t v : t)
      if (v >= nv) return false;
  for (const LitCurve& c : m.curves)
    if (c.face < 0 || size_t(c.face) >= nf || c.light < 0 || uint32_t(c.light) >= lights ||
        c.kind > SurfaceKind::face_crossing || c.order > Order::d2)
      return false;
  return true;
}

}  // namespace

const char* to_string(CacheStatus s) {
  switch (s) {
    case CacheStatus::loaded: return "loaded";
    case CacheStatus::missing: return "missing";
    case CacheStatus::stale: return "stale";
    case CacheStatus::corrupt: return "corrupt";
  }
  return "?";
}

LitMeshCacheKey lit_mesh_cache_key(const Scene& scene, const LitMeshParams& params) {
  namespace fs = std::filesystem;
  std::error_code ec;
  LitMeshCacheKey k;
  k.scene_size = fs::file_size(scene.path, ec);
  if (ec) throw InputError(scene.path + ": cannot stat: " + ec.message());
  k.scene_mtime = int64_t(fs::last_write_time(scene.path, ec).time_since_epoch().count());
  if (ec) throw InputError(scene.path + ": cannot stat: " + ec.message());
  k.max_edge = resolved_max_edge(scene, params);
  k.max_level = params.max_level;
  k.tolerance = params.tolerance;
  k.curves = params.curves ? 1 : 0;
  k.bounces = params.bounces;
  k.gi_elements = params.gi_elements;
  k.scene_faces = uint32_t(scene.mesh.faces.size());
  k.scene_vertices = uint32_t(scene.mesh.vertices.size());
  k.scene_lights = uint32_t(scene.lights.size());
  return k;
}

CacheStatus load_lit_mesh_cache(const std::string& path, const LitMeshCacheKey& key, LitMesh& out,
                                std::string* why) {
  namespace fs = std::filesystem;
  auto explain = [&](CacheStatus s, const std::string& reason) {
    if (why) *why = reason;
    return s;
  };
  std::error_code ec;
  if (!fs::exists(path, ec)) return explain(CacheStatus::missing, "no such file");
  const uint64_t size = fs::file_size(path, ec);
  if (ec) return explain(CacheStatus::corrupt, "cannot stat: " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) return explain(CacheStatus::corrupt, "cannot open");
  Reader r(in, size);
  char magic[8];
  uint32_t version = 0, order = 0;
  if (!r.pod(magic) || std::memcmp(magic, kMagic, 8) != 0) return explain(CacheStatus::corrupt, "not a lit mesh cache");
  if (!r.pod(version) || !r.pod(order)) return explain(CacheStatus::corrupt, "truncated header");
  if (order != kByteOrder) return explain(CacheStatus::stale, "written on a machine of another byte order");
  if (version != kVersion)
    return explain(CacheStatus::stale, "format version " + std::to_string(version) + ", this viewer writes " +
                                           std::to_string(kVersion));
  LitMeshCacheKey stored;
  if (!read_key(r, stored)) return explain(CacheStatus::corrupt, "truncated header");
  if (stored.scene_size != key.scene_size || stored.scene_mtime != key.scene_mtime)
    return explain(CacheStatus::stale, "the scene file changed");
  if (std::memcmp(&stored.max_edge, &key.max_edge, sizeof(double)) != 0 || stored.max_level != key.max_level ||
      std::memcmp(&stored.tolerance, &key.tolerance, sizeof(double)) != 0 || stored.curves != key.curves ||
      stored.bounces != key.bounces || stored.gi_elements != key.gi_elements)
    return explain(CacheStatus::stale, "computed with other options (--max-edge " + std::to_string(stored.max_edge) +
                                           ", --tolerance " + std::to_string(stored.tolerance) +
                                           (stored.curves ? "" : ", no curves") + ")");
  if (stored.scene_faces != key.scene_faces || stored.scene_vertices != key.scene_vertices ||
      stored.scene_lights != key.scene_lights)
    return explain(CacheStatus::stale, "the scene loads to another mesh");

  LitMesh m;
  m.max_edge = key.max_edge;
  int32_t capped = 0, nonfinite = 0;
  uint64_t fine_triangles = 0;
  const bool ok = r.array(m.mesh.positions) && r.array(m.mesh.vertex_face, m.mesh.positions.size()) &&
                  r.array(m.front, m.mesh.positions.size()) && r.array(m.back, m.mesh.positions.size()) &&
                  r.array(m.direct, m.mesh.positions.size()) &&
                  r.array(m.mesh.triangles) && r.pod(fine_triangles) && r.array(m.curves) &&
                  r.array(m.mesh.face_level, key.scene_faces) &&
                  r.array(m.mesh.face_first_vertex, uint64_t(key.scene_faces) + 1) &&
                  r.array(m.mesh.face_first_triangle, uint64_t(key.scene_faces) + 1) && r.pod(capped) &&
                  r.pod(nonfinite) && r.left() == 0;
  if (!ok) return explain(CacheStatus::corrupt, "truncated or malformed data");
  if (!consistent(m, key.scene_lights)) return explain(CacheStatus::corrupt, "inconsistent mesh tables");
  m.fine_triangles = size_t(fine_triangles);
  m.mesh.capped_faces = capped;
  m.nonfinite = nonfinite;
  out = std::move(m);
  return CacheStatus::loaded;
}

void save_lit_mesh_cache(const std::string& path, const LitMeshCacheKey& key, const LitMesh& m) {
  namespace fs = std::filesystem;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write the lit mesh cache");
    Writer w(out);
    w.pod(kMagic); w.pod(kVersion); w.pod(kByteOrder);
    write_key(w, key);
    w.array(m.mesh.positions); w.array(m.mesh.vertex_face); w.array(m.front); w.array(m.back); w.array(m.direct);
    w.array(m.mesh.triangles); w.pod(uint64_t(m.fine_triangles)); w.array(m.curves); w.array(m.mesh.face_level);
    w.array(m.mesh.face_first_vertex); w.array(m.mesh.face_first_triangle);
    w.pod(int32_t(m.mesh.capped_faces)); w.pod(int32_t(m.nonfinite));
    out.close();
    if (!out) throw std::runtime_error(path + ": cannot write the lit mesh cache");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write the lit mesh cache: " + ec.message());
  }
}

}  // namespace penumbra
