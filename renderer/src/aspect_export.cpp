#include "penumbra/renderer/aspect_export.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

namespace penumbra {
namespace {

// Keys in the order written (the reader's eye follows light → face → curves → regions).
using Json = nlohmann::ordered_json;

// nlohmann writes the shortest decimal that reads back to the same double, and null for a
// value that is not finite.
Json point(Vec3 p) { return Json::array({p.x, p.y, p.z}); }

// Compact, one value a line (a curve, a region), so that the file reads as the graph does.
std::string compact(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

void write_face(std::ostream& out, const Polyhedra& mesh, const AspectGraph& g, int f) {
  Json polygon = Json::array();
  for (const auto& loop : mesh.faces[f].loops) {
    Json l = Json::array();
    for (int v : loop) l.push_back(point(mesh.vertices[v]));
    polygon.push_back(std::move(l));
  }
  out << "        {\"id\": " << f << ", \"polygon\": " << compact(polygon) << ",\n          \"curves\": [";
  bool first = true;
  for (const Curve& c : g.curves()) {
    if (c.face != f) continue;
    Json generators = Json::array();
    for (int i = 0; i < c.generator_count; ++i) generators.push_back(to_string(c.generators[i]));
    const Json curve = {{"kind", to_string(c.kind)},
                        {"order", to_string(c.order)},
                        {"generators", std::move(generators)},
                        {"points", Json::array({point(c.a), point(c.b)})}};
    out << (first ? "\n" : ",\n") << "            " << compact(curve);
    first = false;
  }
  out << "],\n          \"regions\": [";
  first = true;
  for (const Region& r : g.regions()) {
    if (r.face != f) continue;
    const Json region = {{"id", r.id}, {"sample", point(r.sample)}, {"structure", to_string(r.structure)}};
    out << (first ? "\n" : ",\n") << "            " << compact(region);
    first = false;
  }
  out << "]}";
}

}  // namespace

void write_aspect_json(std::ostream& out, const Scene& scene, const std::vector<const AspectGraph*>& graphs,
                       const std::vector<int>& lights) {
  out << "{\n  \"scene\": " << compact(scene.path) << ",\n  \"lights\": [\n";
  for (size_t k = 0; k < graphs.size(); ++k) {
    const AspectGraph& g = *graphs[k];
    const AspectStats& st = g.stats();
    const Json stats = {{"lit_faces", st.lit_faces},
                        {"curves", st.curves},
                        {"regions", st.regions},
                        {"arrangement_vertices", st.arrangement_vertices},
                        {"arrangement_edges", st.arrangement_edges}};
    out << "    {\n      \"light\": " << lights[k] << ", \"face\": " << g.light().face << ",\n";
    out << "      \"stats\": " << compact(stats) << ",\n      \"faces\": [\n";
    bool first = true;
    for (int f = 0; f < int(scene.mesh.faces.size()); ++f) {
      if (!g.lit(f)) continue;
      if (!first) out << ",\n";
      first = false;
      write_face(out, scene.mesh, g, f);
    }
    out << "\n      ]\n    }" << (k + 1 < graphs.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
}

void write_curves_obj(std::ostream& out, const std::vector<const AspectGraph*>& graphs, const std::vector<int>& lights) {
  auto num = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return std::string(buf);
  };
  out << "# Penumbra: discontinuity curves of the sigma-aspect graph (EV segments)\n";
  size_t v = 0;
  for (size_t k = 0; k < graphs.size(); ++k) {
    out << "g light_" << lights[k] << "\n";
    for (const Order order : {Order::d0, Order::d1, Order::d2}) {
      out << "usemtl " << to_string(order) << "\n";
      for (const Curve& c : graphs[k]->curves()) {
        if (c.order != order) continue;
        out << "v " << num(c.a.x) << " " << num(c.a.y) << " " << num(c.a.z) << "\n";
        out << "v " << num(c.b.x) << " " << num(c.b.y) << " " << num(c.b.z) << "\n";
        out << "l " << v + 1 << " " << v + 2 << "\n";
        v += 2;
      }
    }
  }
}

}  // namespace penumbra
