#include "core/assembly.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/edge_pairs.h"
#include "core/errors.h"
#include "core/union_find.h"

namespace hexcycle {

namespace {

std::size_t line_of(const PolyMesh& m, std::size_t f) { return f < m.face_line.size() ? m.face_line[f] : 0; }

std::string group_label(const PolyMesh& poly, int tag) {
  for (const auto& [t, name] : poly.group_names) {
    if (t == tag && !name.empty()) return "group " + std::to_string(tag) + " ('" + name + "')";
  }
  return "group " + std::to_string(tag);
}

// Whether `b` runs through the vertices of `a` in the same cyclic order (0), in the reverse one
// (1), or neither (-1). O(size²) for tiny faces.
int cyclic_relation(std::span<const std::uint32_t> a, std::span<const std::uint32_t> b) {
  const std::size_t n = a.size();
  if (b.size() != n) return -1;
  std::size_t k = 0;
  while (k < n && b[k] != a[0]) ++k;
  if (k == n) return -1;
  bool same = true, reverse = true;
  for (std::size_t i = 0; i < n; ++i) {
    same = same && b[(k + i) % n] == a[i];
    reverse = reverse && b[(k + n - i) % n] == a[i];
  }
  return same ? 0 : reverse ? 1 : -1;
}

// The faces of region `r` as a soup, reversed where the region uses them reversed; points
// renumbered by first use (point_of[k]: the assembly point of point k).
PolyMesh region_soup(const Assembly& a, const AssemblyRegion& r, std::vector<std::uint32_t>& point_of) {
  PolyMesh sub;
  std::vector<std::uint32_t> local(a.mesh.points.size(), UINT32_MAX);
  point_of.clear();
  std::vector<std::uint32_t> verts;
  for (std::size_t k = 0; k < r.faces.size(); ++k) {
    const std::uint32_t f = r.faces[k];
    verts.clear();
    for (std::uint32_t v : a.mesh.face(f)) {
      if (local[v] == UINT32_MAX) {
        local[v] = static_cast<std::uint32_t>(point_of.size());
        point_of.push_back(v);
        sub.points.push_back(a.mesh.points[v]);
      }
      verts.push_back(local[v]);
    }
    if (r.reversed[k]) std::reverse(verts.begin() + 1, verts.end());
    sub.add_face(verts, a.mesh.face_group[f], static_cast<std::uint32_t>(line_of(a.mesh, f)));
  }
  return sub;
}

// Global point ids (part k's points after those of parts 0..k-1) united when two points of
// different parts lie within tol (max norm per coordinate, then Euclidean), found in a grid
// of cells of size tol. O(n log n).
UnionFind match_points(const std::vector<const PolyMesh*>& parts, double tol, std::vector<std::uint32_t>& part_of) {
  std::vector<Vec3> pts;
  part_of.clear();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    pts.insert(pts.end(), parts[k]->points.begin(), parts[k]->points.end());
    part_of.insert(part_of.end(), parts[k]->points.size(), static_cast<std::uint32_t>(k));
  }
  UnionFind uf(pts.size());
  if (!(tol > 0)) return uf;
  using Cell = std::array<long long, 3>;
  const auto cell_of = [&](const Vec3& p) {
    return Cell{static_cast<long long>(std::floor(p.x / tol)), static_cast<long long>(std::floor(p.y / tol)),
                static_cast<long long>(std::floor(p.z / tol))};
  };
  std::vector<std::pair<Cell, std::uint32_t>> cells(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) cells[i] = {cell_of(pts[i]), static_cast<std::uint32_t>(i)};
  std::sort(cells.begin(), cells.end());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Cell c = cell_of(pts[i]);
    for (long long dx = -1; dx <= 1; ++dx) {
      for (long long dy = -1; dy <= 1; ++dy) {
        for (long long dz = -1; dz <= 1; ++dz) {
          const Cell n{c[0] + dx, c[1] + dy, c[2] + dz};
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(n, std::uint32_t{0}));
          for (; it != cells.end() && it->first == n; ++it) {
            const std::uint32_t j = it->second;
            if (j <= i || part_of[j] == part_of[i]) continue;
            if (norm(pts[j] - pts[i]) <= tol) uf.unite(static_cast<std::uint32_t>(i), j);
          }
        }
      }
    }
  }
  return uf;
}

}  // namespace

std::vector<std::vector<std::uint32_t>> touching_parts(const std::vector<const PolyMesh*>& parts, double tol) {
  std::vector<std::uint32_t> part_of;
  UnionFind points = match_points(parts, tol, part_of);
  // Parts are linked by a shared face (the same merged points), not by a point alone.
  UnionFind linked(parts.size());
  std::map<std::vector<std::uint32_t>, std::uint32_t> face_part;
  std::uint32_t first = 0;
  for (std::uint32_t k = 0; k < parts.size(); ++k) {
    for (std::size_t f = 0; f < parts[k]->num_faces(); ++f) {
      std::vector<std::uint32_t> key;
      for (std::uint32_t v : parts[k]->face(f)) key.push_back(points.find(first + v));
      std::sort(key.begin(), key.end());
      const auto [it, fresh] = face_part.emplace(std::move(key), k);
      if (!fresh) linked.unite(it->second, k);
    }
    first += static_cast<std::uint32_t>(parts[k]->points.size());
  }
  std::map<std::uint32_t, std::vector<std::uint32_t>> by_root;
  for (std::uint32_t k = 0; k < parts.size(); ++k) by_root[linked.find(k)].push_back(k);
  std::vector<std::vector<std::uint32_t>> out;
  for (auto& [root, list] : by_root) {
    if (list.size() >= 2) out.push_back(std::move(list));
  }
  return out;
}

PolyMesh merge_parts(const std::vector<const PolyMesh*>& parts, const std::vector<std::string>& names, double tol) {
  std::vector<std::uint32_t> part_of;
  UnionFind points = match_points(parts, tol, part_of);
  PolyMesh out;
  std::vector<std::uint32_t> id(part_of.size(), UINT32_MAX), first_of_part(parts.size() + 1, 0);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    first_of_part[k + 1] = first_of_part[k] + static_cast<std::uint32_t>(parts[k]->points.size());
  }
  std::vector<Vec3> all;
  for (const PolyMesh* p : parts) all.insert(all.end(), p->points.begin(), p->points.end());
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> member;  // (class, part) -> its point
  for (std::uint32_t i = 0; i < part_of.size(); ++i) {
    const std::uint32_t root = points.find(i);
    const auto [it, fresh] = member.emplace(std::make_pair(root, part_of[i]), i);
    if (!fresh) {
      throw FormatError("points " + std::to_string(it->second - first_of_part[part_of[i]]) + " and " +
                        std::to_string(i - first_of_part[part_of[i]]) + " of '" + names[part_of[i]] +
                        "' fall together with a point of another part (closer than the matching tolerance)");
    }
    if (id[root] == UINT32_MAX) {
      id[root] = static_cast<std::uint32_t>(out.points.size());
      out.points.push_back(all[root]);
    }
    id[i] = id[root];
  }
  std::vector<std::uint32_t> verts;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const PolyMesh& p = *parts[k];
    for (std::size_t f = 0; f < p.num_faces(); ++f) {
      verts.clear();
      for (std::uint32_t v : p.face(f)) verts.push_back(id[first_of_part[k] + v]);
      out.add_face(verts, static_cast<int>(k) + 1, static_cast<std::uint32_t>(line_of(p, f)));
    }
    out.group_names.emplace_back(static_cast<int>(k) + 1, names[k]);
  }
  return out;
}

std::size_t Assembly::interface_faces() const {
  return static_cast<std::size_t>(std::count_if(face_side.begin(), face_side.end(), [](const auto& s) { return s[1] >= 0; }));
}

std::string Assembly::group_name(std::size_t r) const {
  for (const auto& [tag, name] : mesh.group_names) {
    if (tag == regions[r].tag && !name.empty()) return name;
  }
  return regions[r].name;
}

std::vector<std::array<char, 2>> Assembly::side_reversed() const {
  std::vector<std::array<char, 2>> rev(mesh.num_faces(), {0, 0});
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const AssemblyRegion& reg = regions[r];
    for (std::size_t k = 0; k < reg.faces.size(); ++k) {
      rev[reg.faces[k]][face_side[reg.faces[k]][0] == static_cast<std::int32_t>(r) ? 0 : 1] = reg.reversed[k];
    }
  }
  return rev;
}

RegionSurface region_surface(const Assembly& a, std::size_t r) {
  RegionSurface out;
  const PolyMesh sub = region_soup(a, a.regions[r], out.point);
  out.mesh = SurfaceMesh::from_poly(sub);
  out.face = a.regions[r].faces;
  out.face_line = sub.face_line;
  return out;
}

namespace {

std::optional<Assembly> assembly_from_region_groups(const PolyMesh& poly, const std::string& model) {
  std::vector<int> tags(poly.face_group.begin(), poly.face_group.end());
  std::sort(tags.begin(), tags.end());
  tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  if (tags.size() < 2) return std::nullopt;
  const auto region_of = [&](int tag) {
    return static_cast<std::int32_t>(std::lower_bound(tags.begin(), tags.end(), tag) - tags.begin());
  };

  // Faces by vertex set: the first occurrence is the assembly's face.
  struct Occurrence {
    std::uint32_t input;
    std::int32_t region;
    char reversed;
  };
  std::map<std::vector<std::uint32_t>, std::uint32_t> by_set;
  std::vector<std::vector<Occurrence>> uses;  // per assembly face
  std::vector<std::uint32_t> first;           // per assembly face: its input face
  bool shared = false;
  for (std::size_t f = 0; f < poly.num_faces(); ++f) {
    std::vector<std::uint32_t> key(poly.face(f).begin(), poly.face(f).end());
    std::sort(key.begin(), key.end());
    const auto [it, fresh] = by_set.emplace(std::move(key), static_cast<std::uint32_t>(first.size()));
    const std::int32_t region = region_of(poly.face_group[f]);
    if (fresh) {
      first.push_back(static_cast<std::uint32_t>(f));
      uses.push_back({{static_cast<std::uint32_t>(f), region, 0}});
      continue;
    }
    const std::uint32_t a = it->second;
    const std::uint32_t g = first[a];
    for (const Occurrence& o : uses[a]) {
      if (o.region == region) {
        throw FormatError(poly.face_label(f) + " repeats " + poly.face_label(o.input) + " in " +
                              group_label(poly, poly.face_group[f]) + " (a duplicated face)",
                          line_of(poly, f));
      }
    }
    if (uses[a].size() == 2) {
      throw FormatError(poly.face_label(f) + " is in three groups (" + std::to_string(poly.face_group[uses[a][0].input]) + ", " +
                            std::to_string(poly.face_group[uses[a][1].input]) + ", " + std::to_string(poly.face_group[f]) +
                            "): a face bounds at most two regions",
                        line_of(poly, f));
    }
    const int rel = cyclic_relation(poly.face(g), poly.face(f));
    if (rel < 0) {
      throw FormatError(poly.face_label(f) + " has the vertices of " + poly.face_label(g) + " in another order",
                        line_of(poly, f));
    }
    uses[a].push_back({static_cast<std::uint32_t>(f), region, static_cast<char>(rel)});
    shared = true;
  }

  // Each group must close by itself (every edge in exactly two of its faces).
  std::vector<std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t>> edges(tags.size());
  for (std::size_t f = 0; f < poly.num_faces(); ++f) {
    auto& count = edges[static_cast<std::size_t>(region_of(poly.face_group[f]))];
    const auto fv = poly.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const std::uint32_t u = fv[i], v = fv[(i + 1) % fv.size()];
      ++count[{std::min(u, v), std::max(u, v)}];
    }
  }
  for (std::size_t r = 0; r < tags.size(); ++r) {
    for (const auto& [e, n] : edges[r]) {
      if (n == 2) continue;
      if (!shared) return std::nullopt;  // groups that are patches of one surface
      std::size_t face = 0;
      for (std::size_t f = 0; f < poly.num_faces(); ++f) {
        const auto fv = poly.face(f);
        if (region_of(poly.face_group[f]) != static_cast<std::int32_t>(r)) continue;
        if (std::find(fv.begin(), fv.end(), e.first) != fv.end() && std::find(fv.begin(), fv.end(), e.second) != fv.end()) {
          face = f;
          break;
        }
      }
      throw FormatError(group_label(poly, tags[r]) + " does not close: edge " + std::to_string(e.first) + "-" +
                            std::to_string(e.second) + " is in " + std::to_string(n) + " of its faces (first " +
                            poly.face_label(face) + "); each region's faces must form a closed surface",
                        line_of(poly, face));
    }
  }
  if (!shared) {
    // Closed groups that touch (at a point or an edge) are an assembly; apart, they are components.
    std::vector<std::int32_t> owner(poly.points.size(), -1);
    bool touch = false;
    for (std::size_t f = 0; f < poly.num_faces() && !touch; ++f) {
      const std::int32_t region = region_of(poly.face_group[f]);
      for (std::uint32_t v : poly.face(f)) {
        if (owner[v] >= 0 && owner[v] != region) touch = true;
        owner[v] = region;
      }
    }
    if (!touch) return std::nullopt;
  }

  Assembly a;
  a.mesh.points = poly.points;
  a.mesh.point_line = poly.point_line;
  a.mesh.group_names = poly.group_names;
  a.regions.resize(tags.size());
  for (std::size_t r = 0; r < tags.size(); ++r) {
    AssemblyRegion& reg = a.regions[r];
    reg.tag = tags[r];
    reg.name = model + "#" + std::to_string(tags[r]);
    for (const auto& [t, name] : poly.group_names) {
      if (t == tags[r] && !name.empty()) reg.name = model + "#" + name;
    }
  }
  for (std::size_t k = 0; k < first.size(); ++k) {
    const std::uint32_t g = first[k];
    a.mesh.add_face(poly.face(g), poly.face_group[g], static_cast<std::uint32_t>(line_of(poly, g)));
    std::array<std::int32_t, 2> side{-1, -1};
    for (std::size_t u = 0; u < uses[k].size(); ++u) {
      const Occurrence& o = uses[k][u];
      side[u] = o.region;
      AssemblyRegion& reg = a.regions[static_cast<std::size_t>(o.region)];
      reg.faces.push_back(static_cast<std::uint32_t>(k));
      reg.reversed.push_back(o.reversed);
      reg.source.push_back(o.input);
    }
    a.face_side.push_back(side);
  }
  return a;
}

// An interface group of our own surfaces ("A|B", A and B the names of two other groups): its
// faces as A's (as stored) and B's (reversed). Returns the expanded soup, or nullopt when there is
// no such group; input_of[f]: the face of `poly` that face f of the soup is.
std::optional<PolyMesh> expand_interface_groups(const PolyMesh& poly, std::vector<std::uint32_t>& input_of) {
  std::map<std::string, int> tag_of;
  for (const auto& [tag, name] : poly.group_names) {
    if (!name.empty()) tag_of.emplace(name, tag);
  }
  std::map<int, std::pair<int, int>> sides;  // interface tag -> (A, B)
  for (const auto& [tag, name] : poly.group_names) {
    const std::size_t bar = name.find('|');
    if (bar == std::string::npos || name.find('|', bar + 1) != std::string::npos) continue;
    const auto a = tag_of.find(name.substr(0, bar)), b = tag_of.find(name.substr(bar + 1));
    if (a != tag_of.end() && b != tag_of.end() && a->second != b->second && a->second != tag && b->second != tag) {
      sides.emplace(tag, std::make_pair(a->second, b->second));
    }
  }
  if (sides.empty()) return std::nullopt;
  PolyMesh out;
  out.points = poly.points;
  out.point_line = poly.point_line;
  out.group_names = poly.group_names;
  input_of.clear();
  std::vector<std::uint32_t> verts;
  for (std::size_t f = 0; f < poly.num_faces(); ++f) {
    const auto it = sides.find(poly.face_group[f]);
    const auto line = static_cast<std::uint32_t>(line_of(poly, f));
    if (it == sides.end()) {
      out.add_face(poly.face(f), poly.face_group[f], line);
      input_of.push_back(static_cast<std::uint32_t>(f));
      continue;
    }
    out.add_face(poly.face(f), it->second.first, line);
    verts.assign(poly.face(f).begin(), poly.face(f).end());
    std::reverse(verts.begin() + 1, verts.end());
    out.add_face(verts, it->second.second, line);
    input_of.insert(input_of.end(), 2, static_cast<std::uint32_t>(f));
  }
  return out;
}

}  // namespace

std::optional<Assembly> assembly_from_groups(const PolyMesh& poly, const std::string& model) {
  std::vector<std::uint32_t> input_of;
  const std::optional<PolyMesh> expanded = expand_interface_groups(poly, input_of);
  if (!expanded) return assembly_from_region_groups(poly, model);
  std::optional<Assembly> a = assembly_from_region_groups(*expanded, model);
  if (a) {
    for (AssemblyRegion& r : a->regions) {
      for (std::uint32_t& f : r.source) f = input_of[f];
    }
  }
  return a;
}

void orient_assembly(Assembly& a, bool fix_orientation) {
  for (AssemblyRegion& reg : a.regions) {
    const std::string who = "region '" + reg.name + "'";
    std::vector<std::uint32_t> point_of;
    PolyMesh sub = region_soup(a, reg, point_of);
    try {
      std::uint32_t parts = 0;
      (void)face_components(sub, &parts);
      if (parts != 1) {
        throw FormatError("has " + std::to_string(parts) + " separate surfaces; a region must be one closed surface");
      }
      std::vector<std::uint32_t> second(sub.num_faces());
      for (std::size_t k = 0; k < sub.num_faces(); ++k) second[k] = sub.face(k)[1];
      (void)orient_outward(sub);  // throws for an edge in three faces of the region or a non-orientable one
      for (std::size_t k = 0; k < sub.num_faces(); ++k) {
        if (sub.face(k)[1] == second[k]) continue;
        if (!fix_orientation) {
          throw FormatError(sub.face_label(k) + " is not oriented outward (stages.load.fix_orientation is false)",
                            line_of(sub, k));
        }
        reg.reversed[k] ^= 1;
      }
      if (!(signed_volume(sub) > 0)) throw FormatError("encloses no volume");
      (void)SurfaceMesh::from_poly(sub);  // a non-manifold vertex
    } catch (const FormatError& e) {
      throw FormatError(who + ": " + e.what(), e.line());
    }
  }
  // An interface face is outward for one region and inward for the other.
  const std::vector<std::array<char, 2>> rev = a.side_reversed();
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto [r0, r1] = a.face_side[f];
    if (r1 < 0 || rev[f][0] != rev[f][1]) continue;
    throw FormatError(a.mesh.face_label(f) + " bounds regions '" + a.regions[static_cast<std::size_t>(r0)].name + "' and '" +
                          a.regions[static_cast<std::size_t>(r1)].name +
                          "' from the same side (outward for both): do the regions overlap or lie one inside the other?",
                      line_of(a.mesh, f));
  }
}

std::vector<std::array<std::uint32_t, 2>> branching_edges(const Assembly& a) {
  std::map<std::array<std::uint32_t, 2>, std::uint32_t> count;
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const std::uint32_t u = fv[i], v = fv[(i + 1) % fv.size()];
      ++count[{std::min(u, v), std::max(u, v)}];
    }
  }
  std::vector<std::array<std::uint32_t, 2>> out;
  for (const auto& [e, n] : count) {
    if (n > 2) out.push_back(e);
  }
  return out;
}

}  // namespace hexcycle
