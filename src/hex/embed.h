#pragma once
// Positions of the interior vertices: the initial embedding as sheets are peeled (harmonic
// extension of the contracted-edge displacements over the side that gets the sheet), then the
// global untangling and smoothing of smooth.h with every boundary point fixed.
#include <cstdint>
#include <vector>

#include "core/vec3.h"
#include "hex/hex_mesh.h"
#include "hex/quality.h"
#include "hex/smooth.h"

namespace hexcycle::hex {

// Harmonic extension on a graph given in CSR form (neighbours of i are
// adj[start[i] .. start[i+1])): vertices with fixed[i] keep values[i]; the others start from the
// mean of the fixed values and get `sweeps` Jacobi sweeps of uniform-weight averaging (a free
// vertex without neighbours keeps the mean). O(sweeps · (vertices + adj.size())).
// Throws std::invalid_argument if the array sizes disagree.
std::vector<Vec3> harmonic_extension(const std::vector<std::uint32_t>& start, const std::vector<std::uint32_t>& adj,
                                     const std::vector<char>& fixed, std::vector<Vec3> values, int sweeps);

struct HarmonicStats {
  int iterations = 0;   // conjugate-gradient iterations (the three coordinates together)
  double residual = 0;  // final relative residual (max over coordinates)
};

// Positions of the points with fixed[v] == 0 that minimise Σ over hex edges |x_u - x_v|² (the
// uniform graph Laplacian of the hex edges, solved by conjugate gradients, from the current
// positions); fixed and unused points keep their bits. A free point of a component without
// fixed point stays put. O(iterations · hexes), memory O(points + edges).
// Throws std::invalid_argument if fixed.size() != points.size() or a hex index is out of range.
HarmonicStats harmonic_positions(HexMesh& mesh, const std::vector<char>& fixed, int max_iterations = 2000,
                                 double tolerance = 1e-9);

enum class EmbedStart : std::uint8_t {
  peel,      // the positions the sheets were built with
  harmonic,  // harmonic_positions of the interior
};
const char* to_string(EmbedStart s);

struct EmbedOptions {
  bool smooth = true;          // run smooth_hex_mesh (false: keep the peeling positions)
  bool harmonic_start = true;  // a tangled peel embedding: also try the harmonic one (see below)
  SmoothOptions smoothing;
  // When the first start fails, the second is dropped after this many untangling rounds if it
  // then has more than twice as many inverted corners as the first had after as many (0: never).
  int second_start_probe = 8;
  // raise_smallest: rounds of smooth_hex_mesh's phase 4 on the mesh a stage keeps (0: none); a
  // round is kept while the mean scaled Jacobian stays within floor_mean_slack of the start's, the
  // mean condition number within floor_condition_growth times the start's and the largest within
  // floor_max_condition_growth times the start's.
  int floor_rounds = 5;
  double floor_mean_slack = 0;
  double floor_condition_growth = 1.1;
  double floor_max_condition_growth = 2.0;
};

struct EmbedResult {
  SmoothResult smoothing;               // of the start that was kept; default-constructed when smoothing was off
  QualitySummary quality;               // of the final positions
  EmbedStart start = EmbedStart::peel;  // the start the kept positions were smoothed from
  std::size_t peel_inverted = 0;        // inverted hexes of the peel embedding
  std::size_t harmonic_inverted = 0;    // of the harmonic one (0 when not computed)
  int attempts = 0;                     // smoother runs (1, or 2 when the first start failed)
  bool second_abandoned = false;        // the second start was dropped at EmbedOptions::second_start_probe
  double seconds = 0;
};

// Smooths the points with index >= boundary_points (the first boundary_points are the input
// surface and keep their exact bits), then measures the mesh. When the peel embedding has an
// inverted hex (peeling deep sheets off a folded surface can throw points far outside the
// solid), the harmonic embedding is computed too; the smoother starts from the one with fewer
// inverted hexes (ties: peel) and, if that fails, from the other, unless the other is far behind
// after second_start_probe rounds (a failing run then costs one smoothing, not two); the better
// result is kept (untangled first, then fewer inverted hexes). O(smoother) + O(hexes log k).
// Throws std::invalid_argument as smooth_hex_mesh does.
EmbedResult smooth_interior(HexMesh& mesh, std::size_t boundary_points, const EmbedOptions& options);

// Phase 4 of smooth_hex_mesh alone (up to options.floor_rounds rounds, no untangling, phases 2
// and 3 off) on the points with index >= boundary_points of a mesh without inverted hex, each
// round kept only when it raises the smallest scaled Jacobian within the bounds of EmbedOptions
// on the mean scaled Jacobian and the condition numbers (else the round is undone and the rounds
// stop). Run once on the mesh the hex stage keeps rather than in every smoothing, so that the
// attempts are compared as smoothed alike. Nothing moves when smoothing is off, floor_rounds is 0
// or a hex is inverted. Returns the rounds' iterations and the figures before and after.
// O(floor_rounds · floor_iterations · hexes). Throws as smooth_hex_mesh.
SmoothResult raise_smallest(HexMesh& mesh, std::size_t boundary_points, const EmbedOptions& options);

}  // namespace hexcycle::hex
