#include "surface/assembly_refine.h"

#include <map>
#include <stdexcept>

namespace hexcycle::surface {

namespace {

// The output's regions and face sides: each input face's `per` children follow it, in order.
void copy_regions(const Assembly& in, std::size_t per, Assembly& out, AssemblyRefinement& r) {
  out.regions.clear();
  for (const AssemblyRegion& reg : in.regions) {
    AssemblyRegion o;
    o.name = reg.name;
    o.tag = reg.tag;
    for (std::size_t k = 0; k < reg.faces.size(); ++k) {
      for (std::size_t c = 0; c < per; ++c) {
        o.faces.push_back(static_cast<std::uint32_t>(reg.faces[k] * per + c));
        o.reversed.push_back(reg.reversed[k]);
        o.source.push_back(reg.source[k]);
      }
    }
    out.regions.push_back(std::move(o));
  }
  out.face_side.clear();
  r.origin.clear();
  for (std::size_t f = 0; f < in.mesh.num_faces(); ++f) {
    for (std::size_t c = 0; c < per; ++c) {
      out.face_side.push_back(in.face_side[f]);
      r.origin.push_back(static_cast<std::uint32_t>(f));
    }
  }
}

std::uint32_t line_of(const PolyMesh& m, std::size_t f) { return f < m.face_line.size() ? m.face_line[f] : 0; }

}  // namespace

AssemblyRefinement split_polygons(const Assembly& a) {
  AssemblyRefinement r;
  Assembly& out = r.assembly;
  out.mesh.points = a.mesh.points;
  out.mesh.group_names = a.mesh.group_names;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
  const auto mid = [&](std::uint32_t u, std::uint32_t v) {
    const auto key = std::make_pair(std::min(u, v), std::max(u, v));
    const auto [it, fresh] = midpoint.emplace(key, static_cast<std::uint32_t>(out.mesh.points.size()));
    if (fresh) out.mesh.points.push_back(0.5 * (a.mesh.points[u] + a.mesh.points[v]));
    return it->second;
  };
  // Midpoints first (by face, then side), then centres: a face's quads refer to both.
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) (void)mid(fv[i], fv[(i + 1) % fv.size()]);
  }
  // Every face becomes as many quads as it has sides; the regions' copy needs a fixed count,
  // so faces are grouped by size only through the region lists below.
  std::vector<std::uint32_t> first_child(a.mesh.num_faces() + 1, 0);
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    Vec3 c{0, 0, 0};
    for (std::uint32_t v : fv) c = c + a.mesh.points[v];
    const auto centre = static_cast<std::uint32_t>(out.mesh.points.size());
    out.mesh.points.push_back((1.0 / static_cast<double>(fv.size())) * c);
    const std::size_t n = fv.size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t quad[4] = {fv[i], mid(fv[i], fv[(i + 1) % n]), centre, mid(fv[(i + n - 1) % n], fv[i])};
      out.mesh.add_face(std::span<const std::uint32_t>(quad, 4), a.mesh.face_group[f], line_of(a.mesh, f));
      out.face_side.push_back(a.face_side[f]);
      r.origin.push_back(static_cast<std::uint32_t>(f));
    }
    first_child[f + 1] = first_child[f] + static_cast<std::uint32_t>(n);
  }
  for (const AssemblyRegion& reg : a.regions) {
    AssemblyRegion o;
    o.name = reg.name;
    o.tag = reg.tag;
    for (std::size_t k = 0; k < reg.faces.size(); ++k) {
      for (std::uint32_t c = first_child[reg.faces[k]]; c < first_child[reg.faces[k] + 1]; ++c) {
        o.faces.push_back(c);
        o.reversed.push_back(reg.reversed[k]);
        o.source.push_back(reg.source[k]);
      }
    }
    out.regions.push_back(std::move(o));
  }
  return r;
}

AssemblyRefinement subdivide_quads(const Assembly& a, int k) {
  if (k < 1) throw std::invalid_argument("subdivide_quads: k must be at least 1");
  AssemblyRefinement r;
  Assembly& out = r.assembly;
  out.mesh.points = a.mesh.points;
  out.mesh.group_names = a.mesh.group_names;
  const auto K = static_cast<std::uint32_t>(k);
  // The k - 1 inner points of each edge, from its smaller end to its larger one.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_first;
  const auto edge_point = [&](std::uint32_t u, std::uint32_t v, std::uint32_t i) {  // i-th point from u, 1 <= i < k
    const auto key = std::make_pair(std::min(u, v), std::max(u, v));
    const auto [it, fresh] = edge_first.emplace(key, static_cast<std::uint32_t>(out.mesh.points.size()));
    if (fresh) {
      const Vec3 p = a.mesh.points[key.first], q = a.mesh.points[key.second];
      for (std::uint32_t j = 1; j < K; ++j) {
        const double t = static_cast<double>(j) / k;
        out.mesh.points.push_back((1 - t) * p + t * q);
      }
    }
    return it->second + (u == key.first ? i : K - i) - 1;
  };
  std::vector<std::uint32_t> grid((K + 1) * (K + 1));
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    if (fv.size() != 4) throw std::invalid_argument("subdivide_quads: face " + std::to_string(f) + " is not a quad");
    const std::uint32_t c0 = fv[0], c1 = fv[1], c2 = fv[2], c3 = fv[3];
    const auto at = [&](std::uint32_t i, std::uint32_t j) -> std::uint32_t& { return grid[j * (K + 1) + i]; };
    at(0, 0) = c0, at(K, 0) = c1, at(K, K) = c2, at(0, K) = c3;
    for (std::uint32_t i = 1; i < K; ++i) {
      at(i, 0) = edge_point(c0, c1, i);
      at(K, i) = edge_point(c1, c2, i);
      at(i, K) = edge_point(c3, c2, i);
      at(0, i) = edge_point(c0, c3, i);
    }
    const Vec3 p0 = a.mesh.points[c0], p1 = a.mesh.points[c1], p2 = a.mesh.points[c2], p3 = a.mesh.points[c3];
    for (std::uint32_t j = 1; j < K; ++j) {
      for (std::uint32_t i = 1; i < K; ++i) {
        const double s = static_cast<double>(i) / k, t = static_cast<double>(j) / k;
        at(i, j) = static_cast<std::uint32_t>(out.mesh.points.size());
        out.mesh.points.push_back((1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3);
      }
    }
    for (std::uint32_t j = 0; j < K; ++j) {
      for (std::uint32_t i = 0; i < K; ++i) {
        out.mesh.add_face({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, a.mesh.face_group[f], line_of(a.mesh, f));
      }
    }
  }
  copy_regions(a, static_cast<std::size_t>(K) * K, out, r);
  return r;
}

}  // namespace hexcycle::surface
