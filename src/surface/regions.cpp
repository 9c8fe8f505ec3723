#include "surface/regions.h"

#include <cmath>

namespace hexcycle::surface {

std::vector<char> sharp_edges(const SurfaceMesh& m, double sharp_angle_deg) {
  const double cos_sharp = std::cos(sharp_angle_deg * 3.14159265358979323846 / 180);
  std::vector<Vec3> normal;
  for (FaceId f : m.faces()) normal.push_back(face_normal(m, f));
  std::vector<char> sharp(m.num_edges(), 0);
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const FaceId f = m.face(h), g = m.face(SurfaceMesh::twin(h));
    sharp[e.idx()] = m.group(f) != m.group(g) || dot(normal[f.idx()], normal[g.idx()]) < cos_sharp;
  }
  return sharp;
}

std::vector<std::uint32_t> face_regions(const SurfaceMesh& m, const std::vector<char>& sharp) {
  std::vector<std::uint32_t> reg(m.num_faces(), UINT32_MAX);
  std::uint32_t next = 0;
  for (FaceId f : m.faces()) {
    if (reg[f.idx()] != UINT32_MAX) continue;
    std::vector<FaceId> stack{f};
    reg[f.idx()] = next;
    while (!stack.empty()) {
      const FaceId g = stack.back();
      stack.pop_back();
      HalfedgeId h = m.halfedge(g);
      for (std::uint32_t k = 0; k < m.valence(g); ++k, h = m.next(h)) {
        const FaceId o = m.face(SurfaceMesh::twin(h));
        if (reg[o.idx()] != UINT32_MAX || sharp[SurfaceMesh::edge(h).idx()]) continue;
        reg[o.idx()] = next;
        stack.push_back(o);
      }
    }
    ++next;
  }
  return reg;
}

}  // namespace hexcycle::surface
