#include "surface/project.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hexcycle::surface {

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double dd = dot(d, d);
  if (dd <= 0) return a;
  const double t = std::clamp(dot(p - a, d) / dd, 0.0, 1.0);
  return a + d * t;
}

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 n = cross(ab, ac);
  const double nn = dot(n, n);
  if (nn <= 1e-300 || nn <= 1e-24 * dot(ab, ab) * dot(ac, ac)) {  // degenerate: the nearest side
    const Vec3 q[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c), closest_point_on_segment(p, c, a)};
    int best = 0;
    for (int k = 1; k < 3; ++k) {
      if (norm(q[k] - p) < norm(q[best] - p)) best = k;
    }
    return q[best];
  }
  // Barycentric coordinates of p's projection into the plane; outside, the nearest side.
  const double u = dot(cross(b - p, c - p), n) / nn;  // weight of a
  const double v = dot(cross(c - p, a - p), n) / nn;  // weight of b
  const double w = 1 - u - v;                         // weight of c
  if (u >= 0 && v >= 0 && w >= 0) return a * u + b * v + c * w;
  const Vec3 q[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c), closest_point_on_segment(p, c, a)};
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if (norm(q[k] - p) < norm(q[best] - p)) best = k;
  }
  return q[best];
}

Projector::Projector(const PolyMesh& surface, const std::vector<std::uint32_t>& face_region,
                     const std::vector<std::array<Vec3, 2>>& segments) {
  for (std::size_t f = 0; f < surface.num_faces(); ++f) {
    const auto vs = surface.face(f);
    for (std::size_t k = 1; k + 1 < vs.size(); ++k) {
      tris_.push_back({surface.points[vs[0]], surface.points[vs[k]], surface.points[vs[k + 1]]});
      tri_region_.push_back(face_region.empty() ? 0 : face_region[f]);
    }
  }
  for (const auto& sg : segments) segs_.push_back({sg[0], sg[1], sg[1]});
  build(tri_grid_, tris_, 3);
  build(seg_grid_, segs_, 2);
}

void Projector::build(Grid& g, const std::vector<std::array<Vec3, 3>>& prims, int corners) {
  if (prims.empty()) return;
  BoundingBox box;
  for (const auto& t : prims)
    for (int k = 0; k < corners; ++k) box.add(t[k]);
  const Vec3 lo = box.lo, hi = box.hi;
  const Vec3 ext = hi - lo;
  const double diag = std::max(norm(ext), 1e-300);
  const double ex = std::max(ext.x, 1e-3 * diag), ey = std::max(ext.y, 1e-3 * diag), ez = std::max(ext.z, 1e-3 * diag);
  g.cell = std::cbrt(ex * ey * ez / static_cast<double>(prims.size()));
  const double e[3] = {ext.x, ext.y, ext.z};
  for (int d = 0; d < 3; ++d) g.n[d] = std::clamp(static_cast<int>(std::ceil(e[d] / g.cell)), 1, 256);
  g.cell = std::max({g.cell, e[0] / g.n[0], e[1] / g.n[1], e[2] / g.n[2]});
  g.lo = lo;
  const std::size_t buckets = static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2];
  auto range = [&](const std::array<Vec3, 3>& t, int d) {
    double a = 1e300, b = -1e300;
    for (int k = 0; k < corners; ++k) {
      const double c = d == 0 ? t[k].x - lo.x : d == 1 ? t[k].y - lo.y : t[k].z - lo.z;
      a = std::min(a, c);
      b = std::max(b, c);
    }
    return std::pair{std::clamp(static_cast<int>(a / g.cell), 0, g.n[d] - 1),
                     std::clamp(static_cast<int>(b / g.cell), 0, g.n[d] - 1)};
  };
  std::vector<std::uint32_t> count(buckets + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (std::uint32_t i = 0; i < prims.size(); ++i) {
      const auto [x0, x1] = range(prims[i], 0);
      const auto [y0, y1] = range(prims[i], 1);
      const auto [z0, z1] = range(prims[i], 2);
      for (int z = z0; z <= z1; ++z) {
        for (int y = y0; y <= y1; ++y) {
          for (int x = x0; x <= x1; ++x) {
            const std::size_t b = (static_cast<std::size_t>(z) * g.n[1] + y) * g.n[0] + x;
            if (pass == 0) ++count[b + 1];
            else g.items[g.start[b] + count[b]++] = i;
          }
        }
      }
    }
    if (pass == 0) {
      for (std::size_t b = 0; b < buckets; ++b) count[b + 1] += count[b];
      g.start = count;
      g.items.assign(count[buckets], 0);
      std::fill(count.begin(), count.end(), 0);
    }
  }
}

std::pair<Vec3, std::uint32_t> Projector::search(const Grid& g, const std::vector<std::array<Vec3, 3>>& prims, bool segments,
                                                 const Vec3& p, std::uint32_t region) const {
  const Vec3 hi = g.lo + Vec3{g.cell * g.n[0], g.cell * g.n[1], g.cell * g.n[2]};
  const Vec3 pc{std::clamp(p.x, g.lo.x, hi.x), std::clamp(p.y, g.lo.y, hi.y), std::clamp(p.z, g.lo.z, hi.z)};
  const double outside = norm(p - pc);
  const int c[3] = {std::clamp(static_cast<int>((pc.x - g.lo.x) / g.cell), 0, g.n[0] - 1),
                    std::clamp(static_cast<int>((pc.y - g.lo.y) / g.cell), 0, g.n[1] - 1),
                    std::clamp(static_cast<int>((pc.z - g.lo.z) / g.cell), 0, g.n[2] - 1)};
  double best = std::numeric_limits<double>::infinity();
  Vec3 best_point = p;
  std::uint32_t best_id = 0;
  const int max_ring = std::max({g.n[0], g.n[1], g.n[2]});
  for (int r = 0; r <= max_ring; ++r) {
    for (int z = c[2] - r; z <= c[2] + r; ++z) {
      for (int y = c[1] - r; y <= c[1] + r; ++y) {
        for (int x = c[0] - r; x <= c[0] + r; ++x) {
          if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r) continue;  // the ring only
          if (x < 0 || y < 0 || z < 0 || x >= g.n[0] || y >= g.n[1] || z >= g.n[2]) continue;
          const std::size_t b = (static_cast<std::size_t>(z) * g.n[1] + y) * g.n[0] + x;
          for (std::uint32_t k = g.start[b]; k < g.start[b + 1]; ++k) {
            const std::uint32_t i = g.items[k];
            if (!segments && region != kAnyRegion && tri_region_[i] != region) continue;
            const auto& t = prims[i];
            const Vec3 q = segments ? closest_point_on_segment(p, t[0], t[1]) : closest_point_on_triangle(p, t[0], t[1], t[2]);
            const double d = norm(q - p);
            if (d < best || (d == best && i < best_id)) best = d, best_point = q, best_id = i;
          }
        }
      }
    }
    // Everything outside the searched block of buckets (c ± r) is at least as far from p as the
    // nearest block face that has buckets beyond it.
    double beyond = std::numeric_limits<double>::infinity();
    const double pd[3] = {pc.x - g.lo.x, pc.y - g.lo.y, pc.z - g.lo.z};
    for (int d = 0; d < 3; ++d) {
      if (c[d] - r > 0) beyond = std::min(beyond, pd[d] - static_cast<double>(c[d] - r) * g.cell);
      if (c[d] + r < g.n[d] - 1) beyond = std::min(beyond, static_cast<double>(c[d] + r + 1) * g.cell - pd[d]);
    }
    if (best <= beyond - outside) break;
  }
  return {best_point, best_id};
}

std::pair<Vec3, Vec3> Projector::nearest(const Vec3& p, bool on_segments, std::uint32_t region) const {
  if (on_segments) return {search(seg_grid_, segs_, true, p, kAnyRegion).first, Vec3{}};
  const auto [q, id] = search(tri_grid_, tris_, false, p, region);
  const auto& t = tris_[id];
  return {q, normalized(cross(t[1] - t[0], t[2] - t[0]))};
}

CoarseOnInput quadrangulation_on_input(const SurfaceMesh& coarse, const SurfaceMesh& polygons,
                                       const std::vector<std::uint32_t>& patch, const std::vector<char>& feature) {
  const std::size_t vs = polygons.num_vertices(), es = polygons.num_edges(), vc = coarse.num_vertices();
  std::size_t quads = 0;
  for (FaceId f : polygons.faces()) quads += polygons.valence(f);
  if (feature.size() != es || patch.size() != polygons.num_faces() || coarse.num_faces() != quads ||
      vc != vs + es + polygons.num_faces()) {
    throw std::logic_error("quadrangulation_on_input: the coarse mesh is not the quadrangulation of the polygon mesh");
  }
  CoarseOnInput w;
  for (FaceId f : polygons.faces()) w.face_region.insert(w.face_region.end(), polygons.valence(f), patch[f.idx()]);
  const auto feature_midpoint = [&](std::uint32_t v) { return v >= vs && v < vs + es && feature[v - vs]; };
  for (EdgeId e : coarse.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const std::uint32_t a = coarse.from(h).idx(), b = coarse.to(h).idx();
    w.feature_edge.push_back((a < vs && feature_midpoint(b)) || (b < vs && feature_midpoint(a)) ? 1 : 0);
  }
  for (VertexId v : coarse.vertices()) w.fixed.push_back(v.idx() < vs ? 1 : 0);
  return w;
}

CoarseOnInput split_on_input(const SurfaceMesh& coarse, const SparsifyResult& sparse) {
  return quadrangulation_on_input(coarse, sparse.mesh, sparse.face_patch, sparse.feature_edge);
}

SelfInput self_input(const SurfaceMesh& m, const std::vector<std::uint32_t>& region) {
  if (region.size() != m.num_faces()) throw std::logic_error("self_input: one region per face expected");
  SelfInput o;
  for (VertexId v : m.vertices()) o.sparse.input_triangles.points.push_back(m.position(v));
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> v = m.face_vertices(f);
    if (v.size() != 4) throw std::logic_error("self_input: the surface is not all quads");
    o.sparse.input_triangles.add_face({v[0].idx(), v[1].idx(), v[2].idx()}, m.group(f));
    o.sparse.input_triangles.add_face({v[0].idx(), v[2].idx(), v[3].idx()}, m.group(f));
    o.sparse.input_patch.insert(o.sparse.input_patch.end(), 2, region[f.idx()]);
  }
  o.where.face_region = region;
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const bool feature = region[m.face(h).idx()] != region[m.face(SurfaceMesh::twin(h)).idx()];
    o.where.feature_edge.push_back(feature ? 1 : 0);
    if (feature) o.sparse.input_features.push_back({m.position(m.from(h)), m.position(m.to(h))});
  }
  o.where.fixed.assign(m.num_vertices(), 1);
  return o;
}

ProjectStats project_refinement(SurfaceMesh& refined, const std::vector<FaceId>& coarse_face, const SurfaceMesh& coarse,
                                const std::vector<std::int64_t>& subdivisions, const CoarseOnInput& where,
                                const SparsifyResult& sparse, int smooth_sweeps) {
  ProjectStats st;
  const std::size_t vc = coarse.num_vertices();
  if (where.face_region.size() != coarse.num_faces() || where.feature_edge.size() != coarse.num_edges() ||
      where.fixed.size() != vc || subdivisions.size() != coarse.num_edges() || refined.num_vertices() < vc ||
      coarse_face.size() != refined.num_faces()) {
    throw std::logic_error("project_refinement: the meshes are not a coarse mesh and its refinement");
  }
  const Projector projector(sparse.input_triangles, sparse.input_patch, sparse.input_features);
  if (sparse.input_features.empty() &&
      std::find(where.feature_edge.begin(), where.feature_edge.end(), 1) != where.feature_edge.end()) {
    throw std::logic_error("project_refinement: a coarse edge lies on a feature line, but the input has none");
  }
  std::vector<std::uint32_t> face_region(refined.num_faces());
  for (FaceId f : refined.faces()) face_region[f.idx()] = where.face_region[coarse_face[f.idx()].idx()];
  std::vector<char> on_feature(refined.num_vertices(), 0), fixed(refined.num_vertices(), 0);
  for (std::uint32_t v = 0; v < vc; ++v) fixed[v] = where.fixed[v];
  std::uint32_t next = static_cast<std::uint32_t>(vc);
  for (EdgeId e : coarse.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    if (where.feature_edge[e.idx()]) on_feature[coarse.from(h).idx()] = on_feature[coarse.to(h).idx()] = 1;
    for (std::int64_t i = 0; i < subdivisions[e.idx()]; ++i) on_feature[next++] = where.feature_edge[e.idx()];
  }
  // A point not on a feature line lies inside one region: that of any of its faces.
  std::vector<std::uint32_t> region(refined.num_vertices(), Projector::kAnyRegion);
  for (FaceId f : refined.faces()) {
    for (VertexId v : refined.face_vertices(f)) {
      if (region[v.idx()] == Projector::kAnyRegion) region[v.idx()] = face_region[f.idx()];
    }
  }
  // The corners of each quad, and the surface normal at its centre (the nearest input
  // triangle's, in the quad's region).
  std::vector<std::array<VertexId, 4>> corners(refined.num_faces());
  for (FaceId f : refined.faces()) {
    const std::vector<VertexId> c = refined.face_vertices(f);
    if (c.size() != 4) throw std::logic_error("project_refinement: the refinement is not all quads");
    std::copy(c.begin(), c.end(), corners[f.idx()].begin());
  }
  std::vector<Vec3> normal(refined.num_faces());
  const auto update_normals = [&] {
    for (FaceId f : refined.faces()) {
      Vec3 centre;
      for (VertexId v : corners[f.idx()]) centre += refined.position(v);
      normal[f.idx()] = projector.nearest(centre * 0.25, false, face_region[f.idx()]).second;
    }
  };
  // The smallest corner sine of quad f: the turn at each corner about its normal.
  const auto corner_sine = [&](FaceId f) {
    const std::array<VertexId, 4>& c = corners[f.idx()];
    double worst = 1;
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3 p = refined.position(c[k]);
      const Vec3 a = refined.position(c[(k + 1) % 4]) - p, b = refined.position(c[(k + 3) % 4]) - p;
      const double n = norm(a) * norm(b);
      worst = std::min(worst, n > 0 ? dot(cross(a, b), normal[f.idx()]) / n : -1.0);
    }
    return worst;
  };
  const auto min_corner = [&] {
    double worst = 1;
    for (FaceId f : refined.faces()) worst = std::min(worst, corner_sine(f));
    return worst;
  };
  const auto folded = [&] {
    std::size_t n = 0;
    for (FaceId f : refined.faces()) n += corner_sine(f) <= 0 ? 1 : 0;
    return n;
  };
  update_normals();
  st.folded_before = folded();  // on the coarse surface: what the layout made
  for (std::uint32_t v = 0; v < refined.num_vertices(); ++v) {
    if (fixed[v]) continue;
    const Vec3 p = refined.position(VertexId(v));
    const Vec3 q = projector.nearest(p, on_feature[v] != 0, region[v]).first;
    refined.set_position(VertexId(v), q);
    ++st.moved;
    st.on_features += on_feature[v] ? 1 : 0;
    st.max_move = std::max(st.max_move, norm(q - p));
  }
  update_normals();
  st.min_corner_before = min_corner();
  if (smooth_sweeps > 0) {
    std::vector<std::vector<FaceId>> faces(refined.num_vertices());  // the quads at each vertex
    for (HalfedgeId h : refined.halfedges()) faces[refined.from(h).idx()].push_back(refined.face(h));
    for (int sweep = 0; sweep < smooth_sweeps; ++sweep) {
      std::size_t moves = 0;
      for (std::uint32_t v = 0; v < refined.num_vertices(); ++v) {
        if (fixed[v] || on_feature[v]) continue;
        const Vec3 p = refined.position(VertexId(v));
        // The mean over v's quads (v, a, b, c) of a + c - b, where v would complete the
        // parallelogram: a uniform grid of parallelograms stays as it is.
        if (faces[v].empty()) continue;
        Vec3 mean;
        for (FaceId f : faces[v]) {
          const std::array<VertexId, 4>& c = corners[f.idx()];
          const std::size_t k = static_cast<std::size_t>(std::find(c.begin(), c.end(), VertexId(v)) - c.begin());
          mean += refined.position(c[(k + 1) % 4]) + refined.position(c[(k + 3) % 4]) - refined.position(c[(k + 2) % 4]);
        }
        mean = mean / static_cast<double>(faces[v].size());
        const Vec3 q = projector.nearest(p + (mean - p) * 0.5, false, region[v]).first;
        double before = 1, after = 1;
        for (FaceId f : faces[v]) before = std::min(before, corner_sine(f));
        refined.set_position(VertexId(v), q);
        for (FaceId f : faces[v]) after = std::min(after, corner_sine(f));
        if (after < std::min(before, 0.5)) {
          refined.set_position(VertexId(v), p);
        } else {
          ++moves;
        }
      }
      st.smoothing_moves += moves;
      update_normals();
      if (moves == 0) break;
    }
  }
  st.min_corner_after = min_corner();
  st.folded_quads = folded();
  return st;
}

}  // namespace hexcycle::surface
