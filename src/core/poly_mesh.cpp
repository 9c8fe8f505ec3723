#include "core/poly_mesh.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/edge_pairs.h"
#include "core/errors.h"

namespace hexcycle {

void PolyMesh::add_face(std::span<const std::uint32_t> verts, int group, std::uint32_t line) {
  face_verts.insert(face_verts.end(), verts.begin(), verts.end());
  face_start.push_back(static_cast<std::uint32_t>(face_verts.size()));
  face_group.push_back(group);
  face_line.push_back(line);
}

void PolyMesh::append(const PolyMesh& other, int group) {
  const auto base = static_cast<std::uint32_t>(points.size());
  // Point lines only while both meshes have theirs (lines of two files do not mix anyway).
  if (point_line.size() == points.size() && other.point_line.size() == other.points.size()) {
    point_line.insert(point_line.end(), other.point_line.begin(), other.point_line.end());
  } else {
    point_line.clear();
  }
  points.insert(points.end(), other.points.begin(), other.points.end());
  std::vector<std::uint32_t> buf;
  for (std::size_t f = 0; f < other.num_faces(); ++f) {
    buf.clear();
    for (std::uint32_t v : other.face(f)) buf.push_back(base + v);
    add_face(buf, group >= 0 ? group : other.face_group[f], other.face_line[f]);
  }
}

void PolyMesh::flip_face(std::size_t f) {
  std::reverse(face_verts.begin() + face_start[f] + 1, face_verts.begin() + face_start[f + 1]);
}

std::string PolyMesh::face_label(std::size_t f) const {
  std::string s = "face " + std::to_string(f);
  if (f < face_line.size() && face_line[f] != 0) s += " (line " + std::to_string(face_line[f]) + ")";
  return s;
}

static std::size_t face_line_of(const PolyMesh& m, std::size_t f) { return f < m.face_line.size() ? m.face_line[f] : 0; }
static std::size_t point_line_of(const PolyMesh& m, std::size_t v) { return v < m.point_line.size() ? m.point_line[v] : 0; }

void check_poly_mesh(const PolyMesh& mesh) {
  const std::size_t n = mesh.points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = mesh.points[i];
    if (!is_finite(p)) {
      throw FormatError("vertex " + std::to_string(i) + " has a coordinate that is NaN or infinite", point_line_of(mesh, i));
    }
    if (std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > kMaxCoordinate) {
      throw FormatError("vertex " + std::to_string(i) + " has a coordinate above 1e100 in magnitude", point_line_of(mesh, i));
    }
  }
  std::vector<char> used(n, 0);
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    auto fv = mesh.face(f);
    if (fv.size() < 3) {
      throw FormatError(mesh.face_label(f) + " has " + std::to_string(fv.size()) + " vertices; a face needs at least 3",
                        face_line_of(mesh, f));
    }
    for (std::size_t i = 0; i < fv.size(); ++i) {
      if (fv[i] >= n) {
        throw FormatError(mesh.face_label(f) + " refers to vertex " + std::to_string(fv[i]) + " but there are only " +
                              std::to_string(n) + " vertices",
                          face_line_of(mesh, f));
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (fv[j] == fv[i]) {
          throw FormatError(mesh.face_label(f) + " uses vertex " + std::to_string(fv[i]) + " twice (degenerate face)",
                            face_line_of(mesh, f));
        }
      }
      used[fv[i]] = 1;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!used[i])
      throw FormatError("vertex " + std::to_string(i) + " is not used by any face (unused vertex)", point_line_of(mesh, i));
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3& p = mesh.points[a];
    const Vec3& q = mesh.points[b];
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    if (p.z != q.z) return p.z < q.z;
    return a < b;
  };
  std::sort(order.begin(), order.end(), key);
  for (std::size_t i = 1; i < n; ++i) {
    if (mesh.points[order[i]] == mesh.points[order[i - 1]]) {
      // Equal positions sort by index: order[i - 1] is the first of the two (named by its line).
      const std::uint32_t a = order[i - 1], b = order[i];
      throw FormatError("vertices " + std::to_string(a) + " and " + std::to_string(b) +
                            " have the same position (duplicated vertex)" +
                            (point_line_of(mesh, a) ? "; the first is on line " + std::to_string(point_line_of(mesh, a)) : ""),
                        point_line_of(mesh, b));
    }
  }
}

std::vector<std::uint32_t> face_components(const PolyMesh& mesh, std::uint32_t* num_components) {
  const EdgePairs pairs = pair_sides(mesh);
  const std::size_t nf = mesh.num_faces();
  std::vector<std::uint32_t> comp(nf, UINT32_MAX);
  std::vector<std::uint32_t> stack;
  std::uint32_t c = 0;
  for (std::size_t f0 = 0; f0 < nf; ++f0) {
    if (comp[f0] != UINT32_MAX) continue;
    comp[f0] = c;
    stack.push_back(static_cast<std::uint32_t>(f0));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (std::uint32_t s = mesh.face_start[f]; s < mesh.face_start[f + 1]; ++s) {
        for (std::uint32_t k = pairs.group_start[pairs.side_group[s]]; k < pairs.group_start[pairs.side_group[s] + 1]; ++k) {
          const std::uint32_t g = pairs.side_face[pairs.group_sides[k]];
          if (comp[g] == UINT32_MAX) {
            comp[g] = c;
            stack.push_back(g);
          }
        }
      }
    }
    ++c;
  }
  if (num_components) *num_components = c;
  return comp;
}

double signed_volume(const PolyMesh& mesh) {
  double v6 = 0;
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    auto fv = mesh.face(f);
    const Vec3& a = mesh.points[fv[0]];
    for (std::size_t i = 1; i + 1 < fv.size(); ++i) {
      v6 += dot(a, cross(mesh.points[fv[i]], mesh.points[fv[i + 1]]));
    }
  }
  return v6 / 6.0;
}

OrientStats orient_outward(PolyMesh& mesh) {
  OrientStats stats;
  const EdgePairs pairs = pair_sides(mesh);
  const std::size_t nf = mesh.num_faces();
  for (std::size_t g = 0; g + 1 < pairs.group_start.size(); ++g) {
    if (pairs.group_start[g + 1] - pairs.group_start[g] > 2) {
      const std::uint32_t s = pairs.group_sides[pairs.group_start[g]];
      throw FormatError("edge " + std::to_string(pairs.side_from[s]) + "-" + std::to_string(pairs.side_to[s]) + " is in " +
                            std::to_string(pairs.group_start[g + 1] - pairs.group_start[g]) +
                            " faces (non-manifold edge), first " + mesh.face_label(pairs.side_face[s]),
                        face_line_of(mesh, pairs.side_face[s]));
    }
  }
  // flipped[f]: whether face f must be reversed relative to the input.
  std::vector<signed char> state(nf, -1);
  std::vector<std::uint32_t> stack;
  std::vector<std::uint32_t> comp_faces;
  for (std::size_t f0 = 0; f0 < nf; ++f0) {
    if (state[f0] != -1) continue;
    comp_faces.clear();
    state[f0] = 0;
    stack.push_back(static_cast<std::uint32_t>(f0));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      comp_faces.push_back(f);
      for (std::uint32_t s = mesh.face_start[f]; s < mesh.face_start[f + 1]; ++s) {
        const std::uint32_t grp = pairs.side_group[s];
        for (std::uint32_t k = pairs.group_start[grp]; k < pairs.group_start[grp + 1]; ++k) {
          const std::uint32_t t = pairs.group_sides[k];
          if (t == s) continue;
          const std::uint32_t g = pairs.side_face[t];
          const bool same_dir = pairs.side_from[t] == pairs.side_from[s];
          // Consistent neighbours traverse the shared edge in opposite directions.
          const signed char want = static_cast<signed char>(state[f] ^ (same_dir ? 1 : 0));
          if (state[g] == -1) {
            state[g] = want;
            stack.push_back(g);
          } else if (state[g] != want) {
            throw FormatError("the surface containing " + mesh.face_label(f0) +
                                  " is not orientable (orientation conflict at edge " + std::to_string(pairs.side_from[s]) + "-" +
                                  std::to_string(pairs.side_to[s]) + ")",
                              face_line_of(mesh, g));
          }
        }
      }
    }
    double v6 = 0;
    for (std::uint32_t f : comp_faces) {
      auto fv = mesh.face(f);
      const Vec3& a = mesh.points[fv[0]];
      double vf = 0;
      for (std::size_t i = 1; i + 1 < fv.size(); ++i) vf += dot(a, cross(mesh.points[fv[i]], mesh.points[fv[i + 1]]));
      v6 += state[f] ? -vf : vf;
    }
    const bool outward_flip = v6 < 0;
    if (outward_flip) ++stats.components_flipped_outward;
    for (std::uint32_t f : comp_faces) {
      const bool flip = (state[f] != 0) != outward_flip;
      if (state[f]) ++stats.faces_flipped_for_consistency;
      if (flip) mesh.flip_face(f);
    }
  }
  return stats;
}

PolyMesh extract_faces(const PolyMesh& mesh, const std::vector<std::uint32_t>& comp, std::uint32_t c) {
  PolyMesh out;
  std::vector<std::uint32_t> remap(mesh.points.size(), UINT32_MAX);
  std::vector<std::uint32_t> buf;
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    if (comp[f] != c) continue;
    buf.clear();
    for (std::uint32_t v : mesh.face(f)) {
      if (remap[v] == UINT32_MAX) {
        remap[v] = static_cast<std::uint32_t>(out.points.size());
        out.points.push_back(mesh.points[v]);
        if (v < mesh.point_line.size()) out.point_line.push_back(mesh.point_line[v]);
      }
      buf.push_back(remap[v]);
    }
    out.add_face(buf, mesh.face_group[f], f < mesh.face_line.size() ? mesh.face_line[f] : 0);
  }
  out.group_names = mesh.group_names;
  return out;
}

}  // namespace hexcycle
