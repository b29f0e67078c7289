// The viewer seen from outside: run `penumbra view` and `penumbra render` as a user would
// (under xvfb-run with Mesa's software rasteriser, see CMakeLists.txt), read the PNGs and
// compare pixels against the offline renderer and the scene's projected geometry.
#include <gtest/gtest.h>
#include <OpenImageIO/imageio.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/image_io.hpp"
#include "penumbra/renderer/ray_tracer.hpp"

namespace fs = std::filesystem;
using namespace penumbra;

namespace {

const std::string kCornell = PENUMBRA_SOURCE_DIR "/scenes/cornell.gltf";

// A clean directory per test, so runs never see each other's files.
fs::path workdir(const std::string& name) {
  const fs::path d = fs::path(PENUMBRA_BINARY_DIR) / "tests" / "viewer" / "work" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CommandResult {
  int code = -1;
  std::string out, err;
};

// Runs `penumbra ARGS` in `dir` (with `prefix`, e.g. "env -u DISPLAY", before it).
CommandResult penumbra_cmd(const fs::path& dir, const std::string& args, const std::string& prefix = "") {
  const std::string cmd = "cd '" + dir.string() + "' && " + prefix + " '" PENUMBRA_EXE "' " + args +
                          " > stdout.txt 2> stderr.txt";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

struct Png {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  const uint8_t* at(int x, int y) const { return &rgb[(size_t(y) * width + x) * 3]; }
};

Png read_png(const fs::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw std::runtime_error(path.string() + ": cannot read: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<uint8_t> all(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, all.data()))
    throw std::runtime_error(path.string() + ": cannot read: " + in->geterror());
  Png p;
  p.width = spec.width;
  p.height = spec.height;
  p.rgb.resize(size_t(p.width) * p.height * 3);
  for (size_t i = 0; i < size_t(p.width) * p.height; ++i)
    for (int c = 0; c < 3; ++c) p.rgb[3 * i + c] = all[i * spec.nchannels + std::min(c, spec.nchannels - 1)];
  return p;
}

// The pinhole projection, written from the definition of PinholeCamera::direction
// (renderer/src/camera.cpp) and checked against it: a world point → continuous pixel
// coordinates (y down), false if the point is not in front of the camera.
class Projector {
 public:
  Projector(const Camera& c, int width, int height)
      : pinhole_(c, width, height), eye_(c.position), tan_half_(std::tan(0.5 * c.yfov)),
        aspect_(double(width) / height), width_(width), height_(height) {
    f_ = normalize(c.forward);
    r_ = normalize(cross(f_, c.up));
    u_ = cross(r_, f_);
  }
  bool project(Vec3 p, double& x, double& y) const {
    const Vec3 d = p - eye_;
    const double z = dot(d, f_);
    if (z <= 0) return false;
    x = (dot(d, r_) / z / (tan_half_ * aspect_) + 1) * 0.5 * width_;
    y = (1 - dot(d, u_) / z / tan_half_) * 0.5 * height_;
    // Self-check: the offline camera's ray through (x, y) must point at p.
    const Vec3 back = pinhole_.direction(x, y);
    if (length(back - normalize(d)) > 1e-9) throw std::logic_error("Projector disagrees with PinholeCamera");
    return true;
  }
  const PinholeCamera& pinhole() const { return pinhole_; }

 private:
  PinholeCamera pinhole_;
  Vec3 eye_, f_, r_, u_;
  double tan_half_, aspect_;
  int width_, height_;
};

/// Screenshots of scene_path at N × N with the overlay (dir/with.png) and without it
/// (dir/without.png); a failed command fails the test and its missing image throws.
std::pair<Png, Png> overlay_screenshots(const fs::path& dir, const std::string& scene_path, const std::string& overlay,
                                        int N) {
  const std::string size = std::to_string(N) + "x" + std::to_string(N);
  const std::string common = "view '" + scene_path + "' --size " + size + " --cache lit.cache --quiet";
  const CommandResult with = penumbra_cmd(dir, common + " --overlay " + overlay + " --screenshot with.png");
  EXPECT_EQ(with.code, 0) << with.err;
  const CommandResult without = penumbra_cmd(dir, common + " --screenshot without.png");
  EXPECT_EQ(without.code, 0) << without.err;
  return {read_png(dir / "with.png"), read_png(dir / "without.png")};
}

double distance_to_segment(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (ax + t * dx), py - (ay + t * dy));
}

/// An overlay changes pixels only along its projected segments: none more than 1.5 px from
/// every segment, every pixel farther than 3 px unchanged (more than half of the N × N
/// image), and more than min_changed pixels changed in all.
template <class Segments>
void expect_changes_only_near(const Png& a, const Png& b, int N, const Segments& segments, const char* kind,
                              int min_changed) {
  int far = 0, changed = 0, stray = 0;
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) {
      double d = INFINITY;
      for (const auto& s : segments) d = std::min(d, distance_to_segment(x + 0.5, y + 0.5, s.ax, s.ay, s.bx, s.by));
      const bool differs = !std::equal(a.at(x, y), a.at(x, y) + 3, b.at(x, y));
      changed += differs;
      if (d > 3) {
        ++far;
        EXPECT_FALSE(differs) << "pixel (" << x << ", " << y << ") is " << d << " px from every " << kind
                              << " but changed";
      }
      if (differs && d > 1.5) ++stray;
    }
  std::printf("%d pixels changed by the overlay; %d pixels farther than 3 px from every %s, unchanged\n", changed, far,
              kind);
  EXPECT_EQ(stray, 0) << "pixels changed more than 1.5 px away from every projected " << kind;
  EXPECT_GT(far, N * N / 2);
  EXPECT_GT(changed, min_changed);
}

int srgb_byte_diff(const uint8_t* a, const uint8_t* b) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a[c]) - int(b[c])));
  return d;
}

}  // namespace

// 1. Where the direct light is smooth, the viewer's per-vertex interpolation equals the
// offline renderer's per-pixel exact light.
TEST(ViewerScreenshot, MatchesOfflineRenderWhereTheLightIsSmooth) {
  const fs::path dir = workdir("match");
  constexpr int N = 128;
  const CommandResult offline = penumbra_cmd(dir, "render '" + kCornell + "' -o offline.exr --width 128 --height 128 "
                                        "--spp 16 --png offline.png --quiet");
  ASSERT_EQ(offline.code, 0) << offline.err;
  const CommandResult view = penumbra_cmd(dir, "view '" + kCornell + "' --screenshot view.png --size 128x128");
  ASSERT_EQ(view.code, 0) << view.err;
  EXPECT_NE(view.err.find("mean frame time"), std::string::npos) << view.err;

  const Image linear = read_image((dir / "offline.exr").string());
  const Png off = read_png(dir / "offline.png"), vw = read_png(dir / "view.png");
  ASSERT_EQ(vw.width, N);
  ASSERT_EQ(vw.height, N);
  ASSERT_EQ(off.width, N);

  // The floor (normal +y, lowest) and the back wall (normal −z, farthest).
  const Scene scene = load_gltf(kCornell);
  int floor = -1, back = -1;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f) {
    const Face& face = scene.mesh.faces[f];
    if (face.normal.y > 0.999 && (floor < 0 || face.offset < scene.mesh.faces[floor].offset)) floor = f;
    if (face.normal.z < -0.999 && (back < 0 || face.offset < scene.mesh.faces[back].offset)) back = f;
  }
  ASSERT_GE(floor, 0);
  ASSERT_GE(back, 0);

  // The face seen through every pixel centre, with the offline renderer's own camera.
  const RayTracer tracer(scene.mesh);
  const PinholeCamera camera(scene.camera, N, N);
  std::vector<int> face_at(size_t(N) * N, -1);
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) {
      const RayHit h = tracer.intersect(camera.position(), camera.direction(x + 0.5, y + 0.5));
      face_at[size_t(y) * N + x] = h.hit ? h.face : -1;
    }

  // Tolerance: 3/255 per sRGB channel. Both images round to 8 bits (½ LSB each, so up to 1
  // apart for the same value). The viewer interpolates linearly between vertices at most
  // max edge = diagonal/64 ≈ 15 mm ≈ 2.5 px apart here. Where the exact image stays within
  // 2% of a plane over a 5×5 window, its curvature bounds the interpolation error
  // (h²/8 · f'') to about 0.4 × that residual, < 0.8% of the value: under half an LSB at
  // these levels (sRGB 0.3–0.6). The offline 16-sample box filter averages a field that
  // is linear to that order over a pixel, so it equals the centre value the viewer
  // samples. That makes 1.5 LSB; the rest is margin for the GPU's float pow() and
  // rasteriser interpolation against the CPU's double.
  constexpr int kTolerance = 3;
  int checked = 0, worst = 0, on_floor = 0, on_wall = 0;
  double sum = 0;
  for (int y = 2; y < N - 2; ++y)
    for (int x = 2; x < N - 2; ++x) {
      const int f = face_at[size_t(y) * N + x];
      if (f != floor && f != back) continue;
      // Smooth: one face under the whole 5×5 window (away from geometric edges), and the
      // exact image there within 2% of its best-fitting plane (a gradient is smooth; a
      // shadow boundary or a kink is not).
      bool smooth = true;
      for (int dy = -2; dy <= 2 && smooth; ++dy)
        for (int dx = -2; dx <= 2 && smooth; ++dx) smooth = face_at[size_t(y + dy) * N + x + dx] == f;
      for (int c = 0; c < 3 && smooth; ++c) {
        auto value = [&](int dx, int dy) { return double(linear.rgb[(size_t(y + dy) * N + x + dx) * 3 + c]); };
        // Least squares on the symmetric grid: a = mean, b = Σ dx·v / Σ dx², c alike.
        double a = 0, b = 0, g = 0;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            a += value(dx, dy) / 25;
            b += dx * value(dx, dy) / 50;
            g += dy * value(dx, dy) / 50;
          }
        double residual = 0;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) residual = std::max(residual, std::fabs(value(dx, dy) - (a + b * dx + g * dy)));
        smooth = value(0, 0) > 0.01 && residual < 0.02 * value(0, 0);
      }
      if (!smooth) continue;
      const int d = srgb_byte_diff(vw.at(x, y), off.at(x, y));
      EXPECT_LE(d, kTolerance) << "pixel (" << x << ", " << y << ") on " << (f == floor ? "the floor" : "the back wall")
                               << ": viewer " << int(vw.at(x, y)[0]) << " " << int(vw.at(x, y)[1]) << " "
                               << int(vw.at(x, y)[2]) << ", offline " << int(off.at(x, y)[0]) << " "
                               << int(off.at(x, y)[1]) << " " << int(off.at(x, y)[2]);
      worst = std::max(worst, d);
      sum += d;
      ++checked;
      (f == floor ? on_floor : on_wall)++;
    }
  std::printf("compared %d smooth lit pixels (%d floor, %d back wall): max difference %d/255, mean %.3f/255\n",
              checked, on_floor, on_wall, worst, checked ? sum / checked : 0.0);
  EXPECT_GE(checked, 50);
  EXPECT_GE(on_floor, 10);
  EXPECT_GE(on_wall, 10);
}

// 2. The outline overlay draws the faces' polygon loops, projected with the offline
// camera, and nothing else.
TEST(ViewerScreenshot, OutlinesLieOnTheProjectedFaceEdges) {
  const fs::path dir = workdir("outlines");
  constexpr int N = 256;
  const auto [a, b] = overlay_screenshots(dir, kCornell, "outlines", N);
  ASSERT_EQ(a.width, N);
  ASSERT_EQ(b.width, N);

  const Scene scene = load_gltf(kCornell);
  const Projector proj(scene.camera, N, N);
  const RayTracer tracer(scene.mesh);
  const Vec3 eye = scene.camera.position;
  struct Segment { double ax, ay, bx, by; Vec3 a, b; int face; };
  std::vector<Segment> segments;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f)
    for (const auto& loop : scene.mesh.faces[f].loops)
      for (size_t k = 0; k < loop.size(); ++k) {
        Segment s{};
        s.a = scene.mesh.vertices[loop[k]];
        s.b = scene.mesh.vertices[loop[(k + 1) % loop.size()]];
        s.face = f;
        ASSERT_TRUE(proj.project(s.a, s.ax, s.ay));   // the whole box is in front of the camera
        ASSERT_TRUE(proj.project(s.b, s.bx, s.by));
        segments.push_back(s);
      }

  // Nothing in front of p (at distance `dist` from the eye) along the ray through pixel
  // position (x, y), beyond a 5 cm slack for the faces meeting at an edge.
  auto unoccluded = [&](double x, double y, double dist) {
    const RayHit h = tracer.intersect(eye, proj.pinhole().direction(x, y));
    return h.hit && h.t > dist - 0.05;
  };
  // The tall block's top: the highest upward face. Its edges are above the eye, so the top
  // itself is unseen, but its front edges are the block's visible silhouette.
  int tall_top = -1;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f)
    if (scene.mesh.faces[f].normal.y > 0.999 &&
        (tall_top < 0 || scene.mesh.faces[f].offset > scene.mesh.faces[tall_top].offset))
      tall_top = f;
  const uint8_t cyan[3] = {0, 255, 255};   // overlays.cpp: outlines are (0, 1, 1)
  int tested = 0, found = 0, tall_top_tested = 0;
  for (const Segment& s : segments) {
    const Vec3 m = 0.5 * (s.a + s.b);
    double mx, my;
    proj.project(m, mx, my);
    if (std::hypot(s.bx - s.ax, s.by - s.ay) < 8 || mx < 3 || my < 3 || mx > N - 3 || my > N - 3) continue;
    // The midpoint and its surroundings 1.5 px across the edge must be in plain view.
    const double len = std::hypot(s.bx - s.ax, s.by - s.ay);
    const double nx = -(s.by - s.ay) / len, ny = (s.bx - s.ax) / len;
    const double dist = length(m - eye);
    if (!unoccluded(mx, my, dist) || !unoccluded(mx + 1.5 * nx, my + 1.5 * ny, dist) ||
        !unoccluded(mx - 1.5 * nx, my - 1.5 * ny, dist))
      continue;
    ++tested;
    tall_top_tested += s.face == tall_top;
    bool hit = false;
    for (int dy = -1; dy <= 1 && !hit; ++dy)
      for (int dx = -1; dx <= 1 && !hit; ++dx) {
        const int x = int(std::floor(mx)) + dx, y = int(std::floor(my)) + dy;
        hit = std::equal(cyan, cyan + 3, a.at(x, y));
      }
    found += hit;
    EXPECT_TRUE(hit) << "no outline pixel within 1 px of the projected midpoint (" << mx << ", " << my
                     << ") of an edge of face " << s.face << " ('" << scene.material(s.face).name << "')";
  }
  std::printf("%d visible face edges tested (%d of the tall block's top), outline found at %d projected midpoints\n",
              tested, tall_top_tested, found);
  EXPECT_GE(tested, 12);
  EXPECT_GE(tall_top_tested, 2);

  // Pixels differ only along projected edges, and never far from them.
  expect_changes_only_near(a, b, N, segments, "face edge", 4 * N);
}

// 2b. The curves overlay draws every light's σ-aspect graph curves (built here with the
// aspect module itself), projected with the offline camera, in the legend's colours: EV
// curves solid, EEE curves dashed in a lighter shade — and nothing else.
namespace {

struct CurveCheck {
  int ev_tested = 0, ev_on_floor = 0, eee_samples = 0, eee_coloured = 0;
};

void check_curves_overlay(const std::string& scene_path, const std::string& name, CurveCheck& out) {
  const fs::path dir = workdir(name);
  constexpr int N = 256;
  const auto [a, b] = overlay_screenshots(dir, scene_path, "curves", N);
  ASSERT_EQ(a.width, N);
  ASSERT_EQ(b.width, N);

  // The legend (README, --help): by order D0 magenta, D1 orange, D2 green; EEE halfway to
  // white.
  auto legend = [](Order o, bool eee) -> std::array<uint8_t, 3> {
    switch (o) {
      case Order::d0: return eee ? std::array<uint8_t, 3>{255, 128, 255} : std::array<uint8_t, 3>{255, 0, 255};
      case Order::d1: return eee ? std::array<uint8_t, 3>{255, 192, 128} : std::array<uint8_t, 3>{255, 128, 0};
      case Order::d2: break;
    }
    return eee ? std::array<uint8_t, 3>{128, 255, 128} : std::array<uint8_t, 3>{0, 255, 0};
  };
  const Scene scene = load_gltf(scene_path);
  ASSERT_FALSE(scene.lights.empty());
  const Projector proj(scene.camera, N, N);
  const RayTracer tracer(scene.mesh);
  const Vec3 eye = scene.camera.position;
  // Where curves coincide the more singular one shows (README): D0 over D1 over D2, EV over
  // EEE.
  struct Segment { double ax, ay, bx, by; Vec3 a, b; int face; bool eee; std::array<uint8_t, 3> colour; int rank; };
  std::vector<Segment> segments;
  int eee_pieces = 0;
  for (const AreaLight& light : scene.lights) {
    const AspectGraph graph(scene.mesh, light.polygon);
    for (const Curve& c : graph.curves()) {
      Segment s{};
      s.a = c.a;
      s.b = c.b;
      s.face = c.face;
      s.eee = c.kind == SurfaceKind::eee_light_edge || c.kind == SurfaceKind::eee_scene;
      s.colour = legend(c.order, s.eee);
      s.rank = 2 * (2 - int(c.order)) + (s.eee ? 0 : 1);
      eee_pieces += s.eee;
      ASSERT_TRUE(proj.project(s.a, s.ax, s.ay));   // all inside the box, in front of the camera
      ASSERT_TRUE(proj.project(s.b, s.bx, s.by));
      segments.push_back(s);
    }
  }
  ASSERT_GT(segments.size(), 50u);

  auto unoccluded = [&](double x, double y, double dist) {
    const RayHit h = tracer.intersect(eye, proj.pinhole().direction(x, y));
    return h.hit && h.t > dist - 0.05;
  };
  auto colour_near = [&](double x, double y, const std::array<uint8_t, 3>& c) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int px = int(std::floor(x)) + dx, py = int(std::floor(y)) + dy;
        if (px >= 0 && py >= 0 && px < N && py < N && std::equal(c.begin(), c.end(), a.at(px, py))) return true;
      }
    return false;
  };
  // In plain view: nothing in front of the point itself (a curve need not lie on an edge, so
  // unlike the outlines it gets no slack but 2 mm), nor of its surroundings 1.5 px across
  // the segment beyond the 5 cm of the faces meeting at an edge.
  auto in_view = [&](const Segment& s, Vec3 p, double px, double py) {
    const double len = std::hypot(s.bx - s.ax, s.by - s.ay);
    const double nx = -(s.by - s.ay) / len, ny = (s.bx - s.ax) / len;
    const double dist = length(p - eye);
    if (!(px > 3 && py > 3 && px < N - 3 && py < N - 3)) return false;
    const RayHit h = tracer.intersect(eye, proj.pinhole().direction(px, py));
    return h.hit && h.t > dist - 0.002 && unoccluded(px + 1.5 * nx, py + 1.5 * ny, dist) &&
           unoccluded(px - 1.5 * nx, py - 1.5 * ny, dist);
  };
  // The colour expected near (x, y) on segment s: its own, or that of a curve of higher rank
  // passing within a pixel there.
  auto shows = [&](const Segment& s, double x, double y) {
    if (colour_near(x, y, s.colour)) return true;
    for (const Segment& o : segments)
      if (o.rank > s.rank && distance_to_segment(x, y, o.ax, o.ay, o.bx, o.by) < 1 && colour_near(x, y, o.colour))
        return true;
    return false;
  };

  // EV curves: solid, so their colour is at (within 1 px of) every visible midpoint.
  int tested = 0, found = 0, on_floor = 0;
  int floor = -1;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f)
    if (scene.mesh.faces[f].normal.y > 0.999 && (floor < 0 || scene.mesh.faces[f].offset < scene.mesh.faces[floor].offset))
      floor = f;
  for (const Segment& s : segments) {
    if (s.eee || std::hypot(s.bx - s.ax, s.by - s.ay) < 8) continue;
    const Vec3 m = 0.5 * (s.a + s.b);
    double mx, my;
    proj.project(m, mx, my);
    if (!in_view(s, m, mx, my)) continue;
    ++tested;
    on_floor += s.face == floor;
    const bool hit = shows(s, mx, my);
    found += hit;
    EXPECT_TRUE(hit) << "no pixel of the curve's colour (" << int(s.colour[0]) << ", " << int(s.colour[1]) << ", "
                     << int(s.colour[2]) << ") within 1 px of the projected midpoint (" << mx << ", " << my
                     << ") of a curve on face " << s.face << " ('" << scene.material(s.face).name << "')";
  }
  std::printf("%d visible EV curves tested (%d on the floor), their colour found at %d projected midpoints\n", tested,
              on_floor, found);
  out.ev_tested = tested;
  out.ev_on_floor = on_floor;

  // EEE curves: dashed, so along the visible ones their colour shows on some stretches and
  // not on others (sampled every half pixel).
  int eee_samples = 0, eee_coloured = 0;
  for (const Segment& s : segments) {
    if (!s.eee) continue;
    const int steps = int(std::ceil(2 * std::hypot(s.bx - s.ax, s.by - s.ay)));
    for (int k = 0; k <= steps; ++k) {
      const double t = steps ? double(k) / steps : 0.5;
      const Vec3 p = s.a + t * (s.b - s.a);
      double px, py;
      proj.project(p, px, py);
      if (std::hypot(s.bx - s.ax, s.by - s.ay) < 1e-6 || !in_view(s, p, px, py)) continue;
      ++eee_samples;
      eee_coloured += colour_near(px, py, s.colour);
    }
  }
  std::printf("%d EEE curve pieces; %d visible sample points along them, %d with the EEE colour within 1 px\n",
              eee_pieces, eee_samples, eee_coloured);
  out.eee_samples = eee_samples;
  out.eee_coloured = eee_coloured;

  // Pixels differ only along projected curves, and never far from them.
  expect_changes_only_near(a, b, N, segments, "curve", N);
}

}  // namespace

TEST(ViewerScreenshot, CurvesLieOnTheProjectedDiscontinuityCurves) {
  // The Cornell box: EV curves (its EEE ones are all hidden under the tall block here),
  // many of them the long shadow lines on the floor.
  CurveCheck c;
  check_curves_overlay(kCornell, "curves", c);
  EXPECT_GE(c.ev_tested, 10);
  EXPECT_GE(c.ev_on_floor, 5);
}

TEST(ViewerScreenshot, EeeCurvesAreDashed) {
  // A scene with EEE curves in view: their colour shows along them, with gaps.
  CurveCheck c;
  check_curves_overlay(PENUMBRA_SOURCE_DIR "/scenes/hard/vertex_on_ev_plane.gltf", "curves_eee", c);
  EXPECT_GE(c.ev_tested, 1);
  ASSERT_GE(c.eee_samples, 20) << "no EEE curve in view";
  EXPECT_GT(c.eee_coloured, c.eee_samples / 5) << "EEE curves are not drawn";
  EXPECT_LT(c.eee_coloured, c.eee_samples * 9 / 10) << "EEE curves are not dashed";
}

// 3. The command line: help, no display, bad input.
TEST(ViewerCli, HelpListsEveryKeyAndOption) {
  const fs::path dir = workdir("help");
  const CommandResult r = penumbra_cmd(dir, "view --help");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto keys_at = r.out.find("\nkeys:\n");
  ASSERT_NE(keys_at, std::string::npos) << r.out;
  const std::string keys = r.out.substr(keys_at);
  for (const std::string key : {"W", "E", "C", "L", "1", "2", "3", "4", "+", "-", "R", "P", "F12", "Esc", "Q"}) {
    // A key entry: at the start of a line (after the indent), possibly in a list "P, F12".
    const std::regex entry("\\n  (\\S+, )*" + std::regex_replace(key, std::regex("[+]"), "\\+") + "(,|\\s)");
    EXPECT_TRUE(std::regex_search(keys, entry)) << "key " << key << " missing from the help";
  }
  for (const std::string word : {"--screenshot", "--frames", "--size", "--overlay", "--exposure", "--shading",
                                 "--max-edge", "--tolerance", "--no-curves", "--cache", "wireframe", "outlines", "curves", "lights",
                                 "D0", "D1", "D2", "magenta", "orange", "green", "EV", "EEE", "dashed", "reflectance", "flat",
                                 "orbit", "pan", "zoom", "pick", "direct", "without its indirect"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word << " missing from the help";
}

TEST(ViewerCli, WithoutADisplayExitsOneWithAClearMessage) {
  const fs::path dir = workdir("nodisplay");
  const CommandResult window = penumbra_cmd(dir, "view '" + kCornell + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(window.code, 1) << window.err;
  EXPECT_NE(window.err.find("penumbra: error: cannot open a window: no display"), std::string::npos) << window.err;
  const CommandResult headless =
      penumbra_cmd(dir, "view '" + kCornell + "' --screenshot x.png", "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(headless.code, 1) << headless.err;
  EXPECT_NE(headless.err.find("no display"), std::string::npos) << headless.err;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST(ViewerCli, BadInputExitsWithTheToolsCodes) {
  const fs::path dir = workdir("badinput");
  const CommandResult missing = penumbra_cmd(dir, "view no_such_scene.gltf --screenshot x.png");
  EXPECT_EQ(missing.code, 1) << missing.err;
  EXPECT_NE(missing.err.find("penumbra: error: no_such_scene.gltf"), std::string::npos) << missing.err;
  const CommandResult garbage = penumbra_cmd(dir, "view '" + std::string(PENUMBRA_SOURCE_DIR) + "/scenes/README.md' --screenshot x.png");
  EXPECT_EQ(garbage.code, 1) << garbage.err;
  for (const std::string& args : std::vector<std::string>{"view", "view '" + kCornell + "' --shading bogus", "view '" + kCornell + "' --size 12",
                                 "view '" + kCornell + "' --overlay bogus", "view '" + kCornell + "' --tolerance -1",
                                 "view '" + kCornell + "' --bogus"}) {
    const CommandResult r = penumbra_cmd(dir, args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
  }
}

// The window mode itself (no input can be scripted here): it opens a visible window on
// the virtual display, computes the mesh with the progress shown, draws, and closes
// cleanly after --frames N.
TEST(ViewerWindow, OpensDrawsAndClosesCleanly) {
  const fs::path dir = workdir("window");
  const CommandResult r = penumbra_cmd(dir, "view '" + kCornell + "' --size 320x240 --frames 30 --max-edge 0.05");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("30 frames drawn"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
}

// 4. The lit mesh cache: reused when it matches (loaded, not recomputed; same image),
// recomputed when the scene file changes.
TEST(ViewerCache, SecondRunLoadsTheCacheAndIsIdenticalAndAChangedSceneRecomputes) {
  const fs::path dir = workdir("cache");
  fs::copy_file(kCornell, dir / "scene.gltf");
  const std::string args = "view scene.gltf --size 128x128 --cache lit.cache --screenshot ";
  const CommandResult first = penumbra_cmd(dir, args + "first.png");
  ASSERT_EQ(first.code, 0) << first.err;
  ASSERT_TRUE(fs::exists(dir / "lit.cache"));
  EXPECT_NE(first.err.find("wrote cache"), std::string::npos) << first.err;
  const auto cache_written = fs::last_write_time(dir / "lit.cache");
  const CommandResult second = penumbra_cmd(dir, args + "second.png");
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_NE(second.err.find("from cache"), std::string::npos) << second.err;
  // What makes the second run cheap: the lit mesh is read, not computed (no "lit mesh:"
  // report of a computation) and the cache is not rewritten.
  EXPECT_NE(first.err.find("penumbra: view: lit mesh: "), std::string::npos) << first.err;
  EXPECT_EQ(second.err.find("penumbra: view: lit mesh: "), std::string::npos) << second.err;
  EXPECT_EQ(second.err.find("wrote cache"), std::string::npos) << second.err;
  EXPECT_EQ(fs::last_write_time(dir / "lit.cache"), cache_written);
  const Png p1 = read_png(dir / "first.png"), p2 = read_png(dir / "second.png");
  EXPECT_EQ(p1.rgb, p2.rgb) << "the cached lit mesh draws another image";

  // Another modification time: stale, recomputed, rewritten, and the same image again.
  fs::last_write_time(dir / "scene.gltf", fs::last_write_time(dir / "scene.gltf") + std::chrono::seconds(10));
  const CommandResult third = penumbra_cmd(dir, args + "third.png");
  ASSERT_EQ(third.code, 0) << third.err;
  EXPECT_NE(third.err.find("stale"), std::string::npos) << third.err;
  EXPECT_NE(third.err.find("wrote cache"), std::string::npos) << third.err;
  EXPECT_EQ(read_png(dir / "third.png").rgb, p1.rgb);
  // Other options: stale as well.
  const CommandResult other = penumbra_cmd(dir, args + "other.png --max-edge 0.05");
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_NE(other.err.find("stale"), std::string::npos) << other.err;
}

// ctest runs one test per process through --gtest_filter; a filter that matches nothing
// must fail rather than pass vacuously.
int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  if (testing::UnitTest::GetInstance()->test_to_run_count() == 0) {
    std::fprintf(stderr, "test_viewer_screenshots: no test matched the filter\n");
    return 1;
  }
  return rc;
}
