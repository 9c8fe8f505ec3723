#include "surface/quad_soup.h"

#include <algorithm>
#include <set>

namespace hexcycle::surface::detail {

BuiltSoup build_soup(const QuadSoup& s) {
  BuiltSoup b;
  b.local.assign(s.pos.size(), UINT32_MAX);
  PolyMesh p;
  for (std::size_t f = 0; f < s.quads.size(); ++f) {
    Quad q = s.quads[f];
    for (std::uint32_t& v : q) {
      if (b.local[v] == UINT32_MAX) {
        b.local[v] = static_cast<std::uint32_t>(p.points.size());
        p.points.push_back(s.pos[v]);
        b.stable.push_back(v);
      }
      v = b.local[v];
    }
    p.add_face({q[0], q[1], q[2], q[3]}, s.group[f]);
  }
  b.mesh = SurfaceMesh::from_poly(p);
  return b;
}

double quad_corner_sine(const SurfaceMesh& m, FaceId f, const Projector& input, std::uint32_t region) {
  const std::vector<VertexId> c = m.face_vertices(f);
  Vec3 centre;
  for (VertexId v : c) centre += m.position(v);
  const Vec3 n = input.nearest(centre * 0.25, false, region).second;
  double worst = 1;
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec3 p = m.position(c[k]);
    const Vec3 a = m.position(c[(k + 1) % 4]) - p, b = m.position(c[(k + 3) % 4]) - p;
    const double len = norm(a) * norm(b);
    worst = std::min(worst, len > 0 ? dot(cross(a, b), n) / len : -1.0);
  }
  return worst;
}

std::vector<VertexId> quad_rings(const SurfaceMesh& m, const std::vector<VertexId>& seeds, int steps) {
  std::vector<VertexId> ring;
  std::set<std::uint32_t> in_ring;
  for (VertexId v : seeds) {
    if (in_ring.insert(v.idx()).second) ring.push_back(v);
  }
  for (int step = 0; step < steps; ++step) {
    const std::vector<VertexId> frontier = ring;
    for (VertexId v : frontier) {
      for (HalfedgeId h = m.halfedge(v), h0 = h;;) {
        for (VertexId x : m.face_vertices(m.face(h))) {
          if (in_ring.insert(x.idx()).second) ring.push_back(x);
        }
        h = m.rotate(h);
        if (h == h0) break;
      }
    }
  }
  return ring;
}

std::vector<FaceId> faces_at(const SurfaceMesh& m, const std::vector<VertexId>& vs) {
  std::vector<FaceId> fs;
  for (VertexId v : vs) {
    for (HalfedgeId h = m.halfedge(v), h0 = h;;) {
      fs.push_back(m.face(h));
      h = m.rotate(h);
      if (h == h0) break;
    }
  }
  std::sort(fs.begin(), fs.end());
  fs.erase(std::unique(fs.begin(), fs.end()), fs.end());
  return fs;
}

std::size_t smooth_on_input(SurfaceMesh& m, const std::vector<VertexId>& vs, const std::function<bool(VertexId)>& movable,
                            const std::function<std::uint32_t(FaceId)>& region, const Projector& input, int sweeps) {
  const auto sine_of = [&](FaceId f) { return quad_corner_sine(m, f, input, region(f)); };
  std::size_t moves = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    for (VertexId v : vs) {
      if (!movable(v)) continue;
      std::vector<FaceId> fs;
      Vec3 mean;
      for (HalfedgeId h = m.halfedge(v), h0 = h;;) {
        const FaceId f = m.face(h);
        fs.push_back(f);
        const HalfedgeId a = m.next(h), opp = m.next(a), last = m.next(opp);
        mean += m.position(m.to(h)) + m.position(m.from(last)) - m.position(m.to(a));
        h = m.rotate(h);
        if (h == h0) break;
      }
      mean = mean / static_cast<double>(fs.size());
      const Vec3 p = m.position(v);
      const Vec3 target = input.nearest(p + (mean - p) * 0.5, false, region(fs[0])).first;
      double before = 1, after = 1;
      for (FaceId f : fs) before = std::min(before, sine_of(f));
      m.set_position(v, target);
      for (FaceId f : fs) after = std::min(after, sine_of(f));
      if (after < std::min(before, 0.5)) {
        m.set_position(v, p);
      } else {
        ++moves;
      }
    }
  }
  return moves;
}

}  // namespace hexcycle::surface::detail
