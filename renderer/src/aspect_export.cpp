#include "penumbra/renderer/aspect_export.hpp"

#include <cstdio>
#include <string>

namespace penumbra {
namespace {

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string point(Vec3 p) { return "[" + num(p.x) + "," + num(p.y) + "," + num(p.z) + "]"; }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void write_aspect_json(std::ostream& out, const Scene& scene, const std::vector<const AspectGraph*>& graphs,
                       const std::vector<int>& lights) {
  const Polyhedra& mesh = scene.mesh;
  out << "{\n  \"scene\": " << quoted(scene.path) << ",\n  \"lights\": [\n";
  for (size_t k = 0; k < graphs.size(); ++k) {
    const AspectGraph& g = *graphs[k];
    const AspectStats& st = g.stats();
    out << "    {\n      \"light\": " << lights[k] << ", \"face\": " << g.light().face << ",\n";
    out << "      \"stats\": {\"lit_faces\": " << st.lit_faces << ", \"curves\": " << st.curves
        << ", \"regions\": " << st.regions << ", \"arrangement_vertices\": " << st.arrangement_vertices
        << ", \"arrangement_edges\": " << st.arrangement_edges << "},\n";
    out << "      \"faces\": [\n";
    bool first_face = true;
    for (int f = 0; f < int(mesh.faces.size()); ++f) {
      if (!g.lit(f)) continue;
      out << (first_face ? "" : ",\n") << "        {\"id\": " << f << ", \"polygon\": [";
      first_face = false;
      const Face& face = mesh.faces[f];
      for (size_t l = 0; l < face.loops.size(); ++l) {
        out << (l ? ", " : "") << "[";
        for (size_t i = 0; i < face.loops[l].size(); ++i) out << (i ? ", " : "") << point(mesh.vertices[face.loops[l][i]]);
        out << "]";
      }
      out << "],\n          \"curves\": [";
      bool first = true;
      for (const Curve& c : g.curves()) {
        if (c.face != f) continue;
        out << (first ? "\n" : ",\n") << "            {\"kind\": " << quoted(to_string(c.kind))
            << ", \"order\": " << quoted(to_string(c.order)) << ", \"generators\": [";
        for (int i = 0; i < c.generator_count; ++i) out << (i ? ", " : "") << quoted(to_string(c.generators[i]));
        out << "], \"points\": [" << point(c.a) << ", " << point(c.b) << "]}";
        first = false;
      }
      out << "],\n          \"regions\": [";
      first = true;
      for (const Region& r : g.regions()) {
        if (r.face != f) continue;
        out << (first ? "\n" : ",\n") << "            {\"id\": " << r.id << ", \"sample\": " << point(r.sample)
            << ", \"structure\": " << quoted(to_string(r.structure)) << "}";
        first = false;
      }
      out << "]}";
    }
    out << "\n      ]\n    }" << (k + 1 < graphs.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
}

void write_curves_obj(std::ostream& out, const std::vector<const AspectGraph*>& graphs, const std::vector<int>& lights) {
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
