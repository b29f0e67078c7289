#include "penumbra/renderer/lit_ply.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "penumbra/renderer/image_io.hpp"
#include "penumbra/renderer/input_error.hpp"

namespace penumbra {
namespace {

int srgb8(double linear) { return int(std::lround(255.0f * srgb_encode(float(linear)))); }

const char* kVertexProperties[] = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue",
                                   "radiance_r", "radiance_g", "radiance_b", "face"};

}  // namespace

void write_lit_ply(const std::string& path, const LitPly& lit) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  out << "ply\nformat ascii 1.0\n";
  for (const std::string& c : lit.comments) out << "comment " << c << "\n";
  out << "element vertex " << lit.positions.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property float radiance_r\nproperty float radiance_g\nproperty float radiance_b\n"
      << "property int face\n"
      << "element face " << lit.triangles.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  char buf[512];
  for (size_t i = 0; i < lit.positions.size(); ++i) {
    const Vec3 p = lit.positions[i], n = lit.normals[i];
    const Rgb c = lit.radiance[i];
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.6g %.6g %.6g %d %d %d %.7g %.7g %.7g %d\n", p.x, p.y, p.z, n.x,
                  n.y, n.z, srgb8(c.r), srgb8(c.g), srgb8(c.b), c.r, c.g, c.b, lit.face[i]);
    out << buf;
  }
  for (const auto& t : lit.triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  if (!out) throw InputError(path + ": write failed");
}

LitPly read_lit_ply(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  LitPly lit;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& why) -> void {
    throw InputError(path + ":" + std::to_string(line_no) + ": " + why);
  };
  auto next = [&]() {
    if (!std::getline(in, line)) fail("unexpected end of file");
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  next();
  if (line != "ply") fail("not a PLY file (no 'ply' magic)");
  next();
  if (line != "format ascii 1.0") fail("expected 'format ascii 1.0' (a file written by penumbra bake)");
  long long vertices = -1, faces = -1;
  std::vector<std::string> props;
  for (;;) {
    next();
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    if (word == "comment") {
      lit.comments.push_back(line.size() > 8 ? line.substr(8) : "");
    } else if (word == "element") {
      std::string name;
      long long count = -1;
      ss >> name >> count;
      if (count < 0) fail("bad element line '" + line + "'");
      if (name == "vertex") vertices = count;
      else if (name == "face") faces = count;
      else fail("unexpected element '" + name + "'");
    } else if (word == "property") {
      std::string type, name;
      ss >> type >> name;
      if (faces < 0) props.push_back(name);
    } else if (word == "end_header") {
      break;
    } else {
      fail("unexpected header line '" + line + "'");
    }
  }
  if (vertices < 0 || faces < 0) fail("header lacks a vertex or a face element");
  if (!std::equal(props.begin(), props.end(), std::begin(kVertexProperties), std::end(kVertexProperties)) ||
      props.size() != std::size(kVertexProperties))
    fail("vertex properties are not those penumbra bake writes");
  for (long long i = 0; i < vertices; ++i) {
    next();
    std::istringstream ss(line);
    Vec3 p, n;
    int r, g, b, face;
    Rgb c;
    if (!(ss >> p.x >> p.y >> p.z >> n.x >> n.y >> n.z >> r >> g >> b >> c.r >> c.g >> c.b >> face))
      fail("bad vertex line");
    if (!is_finite(p) || !is_finite(n) || !std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b))
      fail("vertex " + std::to_string(i) + " is not finite");
    lit.positions.push_back(p);
    lit.normals.push_back(n);
    lit.radiance.push_back(c);
    lit.face.push_back(face);
  }
  for (long long i = 0; i < faces; ++i) {
    next();
    std::istringstream ss(line);
    int k;
    std::array<int, 3> t;
    if (!(ss >> k >> t[0] >> t[1] >> t[2]) || k != 3) fail("bad face line (expected '3 a b c')");
    for (int v : t)
      if (v < 0 || v >= vertices) fail("face " + std::to_string(i) + ": vertex index " + std::to_string(v) + " out of range");
    lit.triangles.push_back(t);
  }
  return lit;
}

}  // namespace penumbra
