#pragma once
// Minimum cut separating two sets of faces of a graph embedded on the sphere: the planar dual
// of a minimum s-t cut between the two sets contracted, whose edges form the shortest
// separating cycles of the primal. Generic: a rotation system, not a mesh.
#include <cstdint>
#include <vector>

#include "flow/maxflow.h"

namespace hexcycle::flow {

// A connected graph embedded on the sphere by its darts: darts 2e and 2e+1 are edge e's two
// directions, tail[d] is dart d's first vertex, next[d] the dart after d around the face on d's
// left and face[d] that face (faces are the orbits of next, numbered 0 .. num_faces-1).
struct PlanarGraph {
  std::uint32_t num_vertices = 0, num_faces = 0;
  std::vector<std::uint32_t> tail, next, face;  // per dart
  std::vector<std::int64_t> length;             // per edge, ≥ 0
};

struct PlanarCutStats {
  std::size_t nodes = 0, arcs = 0;  // of the contracted dual's flow problem
  FlowStats flow;                   // min_cut's counters
  double seconds = 0;
};

struct PlanarCut {
  std::int64_t cost = 0;                // Σ length over edges, = the certificate's flow value
  std::vector<std::uint32_t> edges;     // the cut: edges with their two faces on different sides, ascending
  std::vector<std::uint8_t> face_side;  // per face: 0 with region 1 (S), 1 with region 2 (T)
  PlanarCutStats stats;
};

// Minimum separating cuts of one graph for many pairs of face sets: the graph is checked and
// its dual built once. Method: the dual with S contracted into the source and T into the sink,
// one arc pair per edge of capacity length (edges inside S or inside T drop out), cut by
// flow::min_cut (push-relabel's first phase). side 0 is the smallest minimum cut's source
// side: S and the free faces the source reaches in the residual graph, so faces that only S
// encloses stay with S and the cut's edges form the separating cycles of least total length.
// The cut's cost equals the flow's value; with certify, the preflow is checked too
// (flow::verify_cut: a flow of that value exists, so no cut is cheaper). Deterministic.
class PlanarSeparator {
 public:
  // Throws std::invalid_argument: sizes, next not a permutation or face not constant on its
  // orbits, a negative length, lengths summing past 2^62. O(V + E).
  explicit PlanarSeparator(PlanarGraph g);

  // The minimum cut separating the faces with region[f] == 1 (S) from those with
  // region[f] == 2 (T); other faces (0) go to either side. Throws std::invalid_argument: size,
  // a value above 2, S or T empty; std::logic_error if the certificate fails. O(min_cut on
  // the free faces) (O(F² √E) worst case, near linear on meshes).
  PlanarCut cut(const std::vector<std::uint8_t>& region, bool certify = false) const;

  // The same with other edge lengths (checked as in the constructor, O(E)).
  PlanarCut cut(const std::vector<std::uint8_t>& region, const std::vector<std::int64_t>& length, bool certify = false) const;

  const PlanarGraph& graph() const { return g_; }

 private:
  PlanarGraph g_;
};

// PlanarSeparator(g).cut(region, true).
PlanarCut planar_separating_cut(const PlanarGraph& g, const std::vector<std::uint8_t>& region);

}  // namespace hexcycle::flow
