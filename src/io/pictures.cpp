#include "io/pictures.h"

#include <spdlog/spdlog.h>

#include "core/handles.h"
#include "core/topology.h"
#include "hex/split.h"

namespace hexcycle::io {

std::vector<Polyline> chord_polylines(const SurfaceMesh& mesh, const ChordSet& chords) {
  // Lift by a small fraction of the mean edge length along the face normal.
  double mean_edge = 0;
  for (EdgeId e : mesh.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    mean_edge += norm(mesh.position(mesh.to(h)) - mesh.position(mesh.from(h)));
  }
  mean_edge /= std::max<std::size_t>(1, mesh.num_edges());
  auto centre = [&](FaceId f) {
    Vec3 c{}, n{};
    const auto vs = mesh.face_vertices(f);
    for (std::size_t i = 0; i < vs.size(); ++i) {
      c += mesh.position(vs[i]);
      n += cross(mesh.position(vs[i]), mesh.position(vs[(i + 1) % vs.size()]));
    }
    return c / static_cast<double>(vs.size()) + normalized(n) * (0.05 * mean_edge);
  };
  auto midpoint = [&](HalfedgeId h) {
    const Vec3 m = (mesh.position(mesh.from(h)) + mesh.position(mesh.to(h))) * 0.5;
    Vec3 n{};
    for (HalfedgeId k : {h, SurfaceMesh::twin(h)}) {
      const auto vs = mesh.face_vertices(mesh.face(k));
      for (std::size_t i = 0; i < vs.size(); ++i) n += cross(mesh.position(vs[i]), mesh.position(vs[(i + 1) % vs.size()]));
    }
    return m + normalized(n) * (0.05 * mean_edge);
  };
  std::vector<Polyline> out;
  for (std::size_t c = 0; c < chords.chords.size(); ++c) {
    const Chord& ch = chords.chords[c];
    Polyline l;
    l.color = ch.simple() ? palette(c) : Rgb{220, 20, 20};
    l.width = ch.simple() ? 2 : 4;
    for (std::size_t i = 0; i < ch.length(); ++i) {
      l.points.push_back(midpoint(ch.crossed[i]));
      l.points.push_back(centre(ch.quads[i]));
    }
    out.push_back(std::move(l));
  }
  return out;
}

std::vector<Polyline> cutting_cycle_polylines(const SurfaceMesh& mesh) {
  std::vector<Polyline> out;
  if (!is_connected(mesh) || genus(mesh) <= 0) return out;
  try {
    for (const CuttingCycle& c : cutting_cycles(mesh, hex::separator_edge_costs(mesh, hex::SplitOptions{}))) {
      Polyline l;
      for (VertexId v : c.vertices) l.points.push_back(mesh.position(v));
      l.color = {20, 60, 200};
      l.width = 4;
      out.push_back(std::move(l));
    }
  } catch (const std::exception& e) {
    spdlog::debug("no cutting cycles drawn: {}", e.what());
  }
  return out;
}

void write_surface_picture(const std::string& path, const SurfaceMesh& mesh, const PictureOptions& options) {
  std::vector<Polyline> lines;
  if (options.chords) lines = chord_polylines(mesh, compute_chords(mesh));
  lines.insert(lines.end(), options.extra_lines.begin(), options.extra_lines.end());
  write_png(path, render(mesh.to_poly(), {}, lines, options.render));
}

}  // namespace hexcycle::io
