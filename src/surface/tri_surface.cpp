#include "surface/tri_surface.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/topology.h"

namespace hexcycle::surface::detail {

double angle_at(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, w = c - a;
  const double n = norm(u) * norm(w);
  if (n <= 0) return 0;
  return std::acos(std::clamp(dot(u, w) / n, -1.0, 1.0));
}

TriSurface triangulate(const SurfaceMesh& m) {
  TriSurface s;
  for (VertexId v : m.vertices()) s.p.push_back(m.position(v));
  std::size_t extra = 0;
  for (FaceId f : m.faces()) extra += m.valence(f) > 4 ? 1 : 0;
  s.at.resize(s.p.size() + extra);
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> vs = m.face_vertices(f);
    const int g = m.group(f);
    if (vs.size() == 3) {
      s.add({vs[0].idx(), vs[1].idx(), vs[2].idx()}, g);
    } else if (vs.size() == 4) {
      const std::uint32_t a = vs[0].idx(), b = vs[1].idx(), c = vs[2].idx(), d = vs[3].idx();
      const Vec3 n = cross(s.p[c] - s.p[a], s.p[d] - s.p[b]);
      const auto faces_along = [&](Tri t1, Tri t2) { return dot(s.area_vector(t1), n) > 0 && dot(s.area_vector(t2), n) > 0; };
      const bool ac_ok = faces_along({a, b, c}, {a, c, d}), bd_ok = faces_along({a, b, d}, {b, c, d});
      const bool ac_shorter = norm(s.p[c] - s.p[a]) <= norm(s.p[d] - s.p[b]);
      if (ac_ok == bd_ok ? ac_shorter : ac_ok) {
        s.add({a, b, c}, g);
        s.add({a, c, d}, g);
      } else {
        s.add({a, b, d}, g);
        s.add({b, c, d}, g);
      }
    } else {
      Vec3 centre;
      for (VertexId v : vs) centre += s.p[v.idx()];
      const auto id = static_cast<std::uint32_t>(s.p.size());
      s.p.push_back(centre / static_cast<double>(vs.size()));
      for (std::size_t k = 0; k < vs.size(); ++k) s.add({vs[k].idx(), vs[(k + 1) % vs.size()].idx(), id}, g);
    }
  }
  s.vertex_alive.assign(s.p.size(), 1);
  s.vertices_alive = s.p.size();
  return s;
}

double area(const TriSurface& s) {
  double a = 0;
  for (std::size_t t = 0; t < s.tris.size(); ++t) {
    if (s.alive[t]) a += 0.5 * norm(s.area_vector(s.tris[t]));
  }
  return a;
}

CheckedMesh checked_mesh(const TriSurface& s, const std::string& who,
                         const std::function<bool(std::uint32_t, std::uint32_t)>& feature, long euler) {
  CheckedMesh r;
  r.poly = to_poly(s);
  try {
    r.mesh = SurfaceMesh::from_poly(r.poly);
  } catch (const std::exception& e) {
    throw std::logic_error(who + ": the output is not a closed manifold surface: " + e.what());
  }
  r.mesh.validate();
  if (r.mesh.euler_characteristic() != euler) throw std::logic_error(who + ": the output does not keep the input's genus");
  if (auto bad = find_non_simple(r.mesh)) throw std::logic_error(who + ": the output is not simple: " + *bad);
  r.min_angle = std::numbers::pi;
  for (std::size_t t = 0; t < s.tris.size(); ++t) {
    if (s.alive[t]) r.min_angle = std::min(r.min_angle, s.min_angle(s.tris[t]));
  }
  if (r.min_angle <= 0) throw std::logic_error(who + ": the output has a degenerate triangle");
  if (!feature) return r;
  std::vector<std::uint32_t> orig;  // output vertex id -> id in s
  for (std::uint32_t v = 0; v < s.p.size(); ++v) {
    if (s.vertex_alive[v]) orig.push_back(v);
  }
  for (std::size_t t = 0; t < s.tris.size(); ++t) {
    if (s.alive[t]) r.face_patch.push_back(s.patch[t]);
  }
  r.feature_edge.assign(r.mesh.num_edges(), 0);
  for (EdgeId e : r.mesh.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    r.feature_edge[e.idx()] = feature(orig[r.mesh.from(h).idx()], orig[r.mesh.to(h).idx()]) ? 1 : 0;
  }
  return r;
}

PolyMesh to_poly(const TriSurface& s) {
  PolyMesh out;
  std::vector<std::uint32_t> id(s.p.size(), UINT32_MAX);
  for (std::uint32_t v = 0; v < s.p.size(); ++v) {
    if (!s.vertex_alive[v]) continue;
    id[v] = static_cast<std::uint32_t>(out.points.size());
    out.points.push_back(s.p[v]);
  }
  for (std::size_t t = 0; t < s.tris.size(); ++t) {
    if (s.alive[t]) out.add_face({id[s.tris[t][0]], id[s.tris[t][1]], id[s.tris[t][2]]}, s.group[t]);
  }
  return out;
}

}  // namespace hexcycle::surface::detail
