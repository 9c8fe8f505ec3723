#pragma once
// Assemblies of unit cubes for tests: cube k (at integer lattice position cubes[k]) is face
// group k + 1; each cube side is an n × n grid of quads oriented outward of its cube, points
// shared on the lattice; a side shared by two cubes is written once per cube (as MSH 2.2 writes
// a surface in two physical groups), so each group closes by itself.
#include <array>
#include <map>
#include <stdexcept>
#include <vector>

#include "core/assembly.h"
#include "core/poly_mesh.h"

namespace hexcycle::test {

inline PolyMesh cube_assembly(const std::vector<std::array<int, 3>>& cubes, int n) {
  PolyMesh m;
  std::map<std::array<int, 3>, std::uint32_t> id;
  const auto point = [&](std::array<int, 3> p) {
    const auto [it, fresh] = id.emplace(p, static_cast<std::uint32_t>(m.points.size()));
    if (fresh) m.points.push_back({double(p[0]) / n, double(p[1]) / n, double(p[2]) / n});
    return it->second;
  };
  for (std::size_t c = 0; c < cubes.size(); ++c) {
    const std::array<int, 3> o{cubes[c][0] * n, cubes[c][1] * n, cubes[c][2] * n};
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // (u, v, axis) right-handed
      for (int side = 0; side < 2; ++side) {
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) {
            const auto at = [&](int a, int b) {
              std::array<int, 3> p = o;
              p[axis] += side * n;
              p[u] += a;
              p[v] += b;
              return point(p);
            };
            // Counter-clockwise in (u, v) faces +axis: outward on side 1, reversed on side 0.
            if (side == 1) {
              m.add_face({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, static_cast<int>(c) + 1);
            } else {
              m.add_face({at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)}, static_cast<int>(c) + 1);
            }
          }
        }
      }
    }
  }
  return m;
}

// The assembly of a soup whose groups are regions, oriented strictly (each region outward).
// Throws std::invalid_argument when the soup is no assembly.
inline Assembly oriented(const PolyMesh& poly) {
  std::optional<Assembly> a = assembly_from_groups(poly, "m");
  if (!a) throw std::invalid_argument("test::oriented: the soup is no assembly");
  orient_assembly(*a, true);
  return std::move(*a);
}

}  // namespace hexcycle::test
