#pragma once
// The canonical dual cycles ("chords") of a closed quad mesh (§2 of the paper): dual edges
// are chained through each quad across opposite sides.
#include <array>
#include <cstdint>
#include <vector>

#include "core/surface_mesh.h"

namespace hexcycle {

struct Chord {
  // The halfedges the chord crosses, in order of travel: it enters quads[i] through
  // crossed[i] (a halfedge of quads[i]) and leaves through next(next(crossed[i])), whose twin
  // is crossed[i+1]; crossed[0] is halfedge 0 of the chord's smallest edge.
  std::vector<HalfedgeId> crossed;
  std::vector<FaceId> quads;                // quads[i] == face(crossed[i]); a quad passed twice appears twice
  std::uint32_t self_crossings = 0;         // number of quads passed twice
  std::vector<FaceId> self_crossing_quads;  // those quads, ascending
  bool simple() const { return self_crossings == 0; }
  std::size_t length() const { return quads.size(); }
};

struct ChordCrossing {
  std::uint32_t a = 0, b = 0;  // chord indices, a < b
  std::uint32_t count = 0;     // quads where they cross
};

struct ChordSet {
  std::vector<Chord> chords;                              // ordered by their smallest edge id
  std::vector<std::uint32_t> edge_chord;                  // chord through each edge
  std::vector<std::array<std::uint32_t, 2>> face_chords;  // chords through each quad: [through halfedge(f)'s pair, the other]
  std::vector<ChordCrossing> crossings;                   // distinct chord pairs that cross, sorted by (a, b)
  std::size_t self_intersecting() const;
};

// Computes every chord of a closed all-quad mesh. Precondition: mesh.is_quad_mesh() (throws
// std::invalid_argument naming a non-quad face otherwise). O(n log n) for the pair list,
// O(n) for the chords themselves.
ChordSet compute_chords(const SurfaceMesh& mesh);

}  // namespace hexcycle
