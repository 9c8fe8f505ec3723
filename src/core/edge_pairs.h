#pragma once
// Groups the sides of a polygon soup's faces by undirected edge, in O(n) for bounded degree.
// Side s is the s-th entry of face_verts: the directed edge from face_verts[s] to the next
// vertex of the same face.
#include <cstdint>
#include <vector>

#include "core/poly_mesh.h"

namespace hexcycle {

struct EdgePairs {
  std::vector<std::uint32_t> side_face;   // face of each side
  std::vector<std::uint32_t> side_from;   // source vertex of each side
  std::vector<std::uint32_t> side_to;     // target vertex of each side
  std::vector<std::uint32_t> side_group;  // undirected edge (group) of each side
  // Sides of group g: group_sides[group_start[g] .. group_start[g+1]). Groups are numbered by
  // their first side, sides within a group in ascending order.
  std::vector<std::uint32_t> group_start;
  std::vector<std::uint32_t> group_sides;
};

// Precondition: vertex indices in range. O(n) for bounded vertex degree.
EdgePairs pair_sides(const PolyMesh& mesh);

}  // namespace hexcycle
