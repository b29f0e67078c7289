#include "penumbra/renderer/point_csv.hpp"

#include <cstdlib>
#include <fstream>

#include "penumbra/renderer/input_error.hpp"

namespace penumbra {
namespace {

// Parses 'x,y,z' at the start of `line` (spaces allowed around the numbers); false if the
// line does not start so.
bool parse_xyz(std::string& line, double v[3]) {
  char* s = line.data();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    v[k] = std::strtod(s, &end);
    if (end == s) return false;
    s = end;
    while (*s == ' ' || *s == '\t') ++s;
    if (k < 2) {
      if (*s != ',') return false;
      ++s;
    }
  }
  return *s == 0 || *s == ',';
}

}  // namespace

std::vector<SurfacePoint> read_points_csv(const std::string& path, const Scene& scene) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::vector<SurfacePoint> points;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    double v[3];
    if (!parse_xyz(line, v)) {
      if (points.empty() && line_no == 1) continue;  // a header line
      throw InputError(path + ":" + std::to_string(line_no) + ": expected 'x,y,z', got '" + line + "'");
    }
    const Vec3 p{v[0], v[1], v[2]};
    if (!is_finite(p)) throw InputError(path + ":" + std::to_string(line_no) + ": coordinate is not finite");
    const int face = locate_face(scene, p);
    if (face < 0)
      throw InputError(path + ":" + std::to_string(line_no) + ": point (" + std::to_string(v[0]) + ", " +
                       std::to_string(v[1]) + ", " + std::to_string(v[2]) + ") lies on no face of " + scene.path);
    points.push_back({p, face});
  }
  return points;
}

}  // namespace penumbra
