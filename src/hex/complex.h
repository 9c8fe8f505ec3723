#pragma once
// Combinatorial checks of a hex complex built by cycle elimination (§2: the sheets form a
// shelling of a ball whose boundary is the input surface).
#include <array>
#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/surface_mesh.h"
#include "hex/hex_mesh.h"

namespace hexcycle::hex {

// Outward faces of a VTK hexahedron, as corner indices (right-hand normal points out of the hex).
inline constexpr std::array<std::array<int, 4>, 6> kHexFaces = {
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};
inline constexpr std::array<std::array<int, 2>, 12> kHexEdges = {
    {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

struct HexComplexStats {
  std::size_t vertices = 0, edges = 0, faces = 0, cells = 0;
  std::size_t boundary_faces = 0, interior_faces = 0;
  long euler = 0;  // V - E + F - C; 1 for a ball
};

// Checks, in this order, and throws std::logic_error naming the first that fails ("hex complex
// check '<name>' failed: ..."): every hex has 8 distinct point indices in range; every point is
// used; every quad face lies in one hex (boundary) or two (interior); two hexes sharing a face
// traverse it in opposite directions (consistent orientation); no two hexes have the same 8
// points; the boundary faces are the surface's quads one to one, each traversed as the surface
// traverses it (so every hex is positively oriented relative to the outward surface); the
// Euler characteristic V - E + F - C is `euler` (1 for a ball, 1 − g for a solid with g handles).
// Surface vertex i is hex-mesh point i. O(C log C).
HexComplexStats validate_hex_complex(const HexMesh& mesh, const SurfaceMesh& boundary, long euler = 1);

// One (edge, hex) incidence: the edge's two points, smaller first.
struct EdgeHex {
  std::uint32_t u = 0, v = 0, hex = 0;
  auto operator<=>(const EdgeHex&) const = default;
};
// Every (edge, hex) incidence of `mesh` (12 per hex), sorted, so that the hexes of one edge
// form one run. O(C log C).
std::vector<EdgeHex> edge_hexes(const HexMesh& mesh);

// A necessary condition for an embedding with every hex corner positive: an interior edge (an
// edge of some hex that is not an edge of `boundary`) lies in at least three hexes. With two,
// their dihedral angles at the edge sum to 360°, so one corner at each end is flat or inverted
// whatever the points (two hexes sharing two faces make such an edge). Returns the first such
// edge and its hexes, or nullopt. Surface vertex i is hex-mesh point i. O(C log C).
std::optional<std::string> find_thin_interior_edge(const HexMesh& mesh, const SurfaceMesh& boundary);

// The single hexahedron bounded by a cube surface (6 quads, 8 vertices of degree 3), in VTK
// order, as surface vertex ids, with face 0 as its bottom; nullopt if the surface is not a cube.
// O(1).
std::optional<std::array<std::uint32_t, 8>> cube_hex(const SurfaceMesh& cube);

}  // namespace hexcycle::hex
