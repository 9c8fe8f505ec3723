#pragma once
// Minimum cut separating two regions of faces of a graph embedded on the sphere, computed in
// the primal as a shortest separating cycle (the planar dual of a minimum s-t cut between the
// two contracted regions). Generic: a rotation system, not a mesh.
#include <cstdint>
#include <vector>

namespace hexcycle::flow {

// A connected graph embedded on the sphere by its darts: darts 2e and 2e+1 are edge e's two
// directions, tail[d] is dart d's first vertex, next[d] the dart after d around the face on d's
// left and face[d] that face (faces are the orbits of next, numbered 0 .. num_faces-1).
struct PlanarGraph {
  std::uint32_t num_vertices = 0, num_faces = 0;
  std::vector<std::uint32_t> tail, next, face;  // per dart
  std::vector<double> length;                   // per edge, ≥ 0 and finite
};

struct PlanarCutStats {
  std::size_t crossings = 0;  // edges crossed by the dual path from S to T (one search each)
  std::size_t searches = 0;   // shortest-path searches run (the others were pruned at once)
  std::size_t settled = 0;    // vertices settled over all searches
  double seconds = 0;
};

struct PlanarCut {
  double cost = 0;                      // Σ length over edges
  std::vector<std::uint32_t> edges;     // the cut: edges with their two faces on different sides, ascending
  std::vector<std::uint8_t> face_side;  // per face: 0 with region 1 (S), 1 with region 2 (T)
  PlanarCutStats stats;
};

// Minimum-length set of edges whose removal from the dual separates every face with
// region[f] == 1 (S) from every face with region[f] == 2 (T); other faces (0) go to either side.
// Method: a dual breadth-first path γ from S to T crosses edges X; in the graph without the
// edges inside S or inside T a cycle separates S from T iff it uses an odd number of X edges, so
// the cut is the shortest such cycle: for every e = (u, w) in X, length(e) plus the shortest
// u-w path of even X-parity (Dijkstra on the parity double cover, pruned at the best cycle so
// far). Exact; O(|X| · V log V) worst case, |X| the dual distance between S and T. The cut's
// face_side is the side of the faces reached from S without crossing it, so its edges form one
// or more cycles of total length cost. Throws std::invalid_argument: sizes, next not a
// permutation or face not constant on its orbits, a negative or non-finite length, S or T empty
// or not connected through edges inside it.
PlanarCut planar_separating_cut(const PlanarGraph& g, const std::vector<std::uint8_t>& region);

}  // namespace hexcycle::flow
