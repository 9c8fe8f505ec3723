#include "surface/assembly_refine.h"

#include <map>
#include <stdexcept>

namespace hexcycle::surface {

namespace {

// The output's regions: each input face's children (first_child[f] .. first_child[f + 1]) in
// its place, with its orientation and source.
void copy_regions(const Assembly& in, const std::vector<std::uint32_t>& first_child, Assembly& out) {
  out.regions.clear();
  for (const AssemblyRegion& reg : in.regions) {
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
}

std::uint32_t line_of(const PolyMesh& m, std::size_t f) { return f < m.face_line.size() ? m.face_line[f] : 0; }

}  // namespace

Assembly split_polygons(const Assembly& a) {
  Assembly out;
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
    }
    first_child[f + 1] = first_child[f] + static_cast<std::uint32_t>(n);
  }
  copy_regions(a, first_child, out);
  return out;
}

ChordClasses chord_classes(const Assembly& a) {
  ChordClasses c;
  std::vector<std::uint32_t> parent;
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const auto id = [&](std::uint32_t u, std::uint32_t v) {
    const auto [it, fresh] =
        c.edge_class.emplace(std::make_pair(std::min(u, v), std::max(u, v)), static_cast<std::uint32_t>(parent.size()));
    if (fresh) parent.push_back(it->second);
    return it->second;
  };
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    if (fv.size() != 4) throw std::invalid_argument("chord_classes: face " + std::to_string(f) + " is not a quad");
    for (int side = 0; side < 2; ++side) {
      const std::uint32_t x = find(id(fv[side], fv[side + 1])), y = find(id(fv[side + 2], fv[(side + 3) % 4]));
      if (x != y) parent[std::max(x, y)] = std::min(x, y);
    }
  }
  // Classes numbered by their smallest edge id (first use).
  std::vector<std::uint32_t> number(parent.size(), UINT32_MAX);
  std::vector<std::uint32_t> root(parent.size());
  for (std::uint32_t e = 0; e < parent.size(); ++e) root[e] = find(e);
  for (std::uint32_t e = 0; e < parent.size(); ++e) {
    if (number[root[e]] == UINT32_MAX) number[root[e]] = c.count++;
  }
  for (auto& [edge, e] : c.edge_class) e = number[root[e]];
  return c;
}

Assembly subdivide_classes(const Assembly& a, const ChordClasses& classes, const std::vector<int>& counts) {
  for (int k : counts) {
    if (k < 1) throw std::invalid_argument("subdivide_classes: counts must be at least 1");
  }
  Assembly out;
  out.mesh.points = a.mesh.points;
  out.mesh.group_names = a.mesh.group_names;
  // The k - 1 inner points of each edge, from its smaller end to its larger one.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_first;
  const auto edge_point = [&](std::uint32_t u, std::uint32_t v, std::uint32_t i, std::uint32_t k) {  // i-th of k from u
    const auto key = std::make_pair(std::min(u, v), std::max(u, v));
    const auto [it, fresh] = edge_first.emplace(key, static_cast<std::uint32_t>(out.mesh.points.size()));
    if (fresh) {
      const Vec3 p = a.mesh.points[key.first], q = a.mesh.points[key.second];
      for (std::uint32_t j = 1; j < k; ++j) {
        const double t = static_cast<double>(j) / k;
        out.mesh.points.push_back((1 - t) * p + t * q);
      }
    }
    return it->second + (u == key.first ? i : k - i) - 1;
  };
  std::vector<std::uint32_t> grid;
  std::vector<std::uint32_t> first_child(a.mesh.num_faces() + 1, 0);
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    const std::uint32_t c0 = fv[0], c1 = fv[1], c2 = fv[2], c3 = fv[3];
    const auto ks = static_cast<std::uint32_t>(counts.at(classes.of(c0, c1)));  // along c0 c1 and c3 c2
    const auto kt = static_cast<std::uint32_t>(counts.at(classes.of(c1, c2)));  // along c1 c2 and c0 c3
    grid.assign((ks + 1) * (kt + 1), 0);
    const auto at = [&](std::uint32_t i, std::uint32_t j) -> std::uint32_t& { return grid[j * (ks + 1) + i]; };
    at(0, 0) = c0, at(ks, 0) = c1, at(ks, kt) = c2, at(0, kt) = c3;
    for (std::uint32_t i = 1; i < ks; ++i) {
      at(i, 0) = edge_point(c0, c1, i, ks);
      at(i, kt) = edge_point(c3, c2, i, ks);
    }
    for (std::uint32_t j = 1; j < kt; ++j) {
      at(ks, j) = edge_point(c1, c2, j, kt);
      at(0, j) = edge_point(c0, c3, j, kt);
    }
    const Vec3 p0 = a.mesh.points[c0], p1 = a.mesh.points[c1], p2 = a.mesh.points[c2], p3 = a.mesh.points[c3];
    for (std::uint32_t j = 1; j < kt; ++j) {
      for (std::uint32_t i = 1; i < ks; ++i) {
        const double s = static_cast<double>(i) / ks, t = static_cast<double>(j) / kt;
        at(i, j) = static_cast<std::uint32_t>(out.mesh.points.size());
        out.mesh.points.push_back((1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3);
      }
    }
    for (std::uint32_t j = 0; j < kt; ++j) {
      for (std::uint32_t i = 0; i < ks; ++i) {
        out.mesh.add_face({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, a.mesh.face_group[f], line_of(a.mesh, f));
        out.face_side.push_back(a.face_side[f]);
      }
    }
    first_child[f + 1] = first_child[f] + ks * kt;
  }
  copy_regions(a, first_child, out);
  return out;
}

}  // namespace hexcycle::surface
