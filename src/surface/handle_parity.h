#pragma once
// Parity of a surface with handles (hex/handle_cut.h): a quad surface bounds a hex mesh of its
// solid only if it has an even number of quads and every cycle bounding a disc inside is even.
// Both are homological mod 2 (a quad's boundary is even; a closed curve's length mod 2 depends
// only on its Z/2 class), so they are decided by the g cutting cycles. Doubling a chord X (each
// of its quads cut in two along it) adds |X| quads and one edge on a cycle per crossing with X,
// so a set of chords to double is a solution over Z/2 of: Σ_X x_X · cross(C_k, X) ≡ |C_k| for
// every k and Σ_X x_X · |X| ≡ 0. Doubling every chord solves it (every edge lies on one chord,
// every quad on two), so a solution always exists; the one taken is built from the shortest
// chords first (Gaussian elimination in order of length).
#include <cstdint>
#include <vector>

#include "core/handles.h"
#include "core/surface_mesh.h"

namespace hexcycle::surface {

struct ParityFix {
  std::vector<std::uint32_t> doubled;  // chords of the input doubled, ascending (empty: nothing to do)
  std::size_t quads_before = 0, quads_after = 0;
};

// The chords to double so that every cycle of `cycles` and the quad count become even (none if
// they are). Precondition: closed quad mesh, cycles of it. O(chords · (g + 1)² + Σ ℓ_k).
std::vector<std::uint32_t> parity_chords(const SurfaceMesh& mesh, const std::vector<CuttingCycle>& cycles);

// `mesh` with the chords `doubled` cut in two along their length (new points at edge midpoints
// and quad centres), groups kept; simple chords stay simple. O(output).
SurfaceMesh double_chords(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& doubled);

}  // namespace hexcycle::surface
