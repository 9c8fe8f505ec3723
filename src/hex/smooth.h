#pragma once
// Untangling and quality smoothing of a hex mesh with some points fixed (the boundary).
//
// Energy (Garanzha, Kaporin, Kudryavtseva, Protais, Ray, Sokolov, "Foldover-free maps in 50
// lines of code", SIGGRAPH 2021), summed over the 8 corners of every hex: J = A / s_h, A the
// corner matrix of quality.h and s_h the edge length of the hex's ideal cube, so J = I for a
// cube corner of the reference size;
//   f_ε(J) = (1 - θ) tr(JᵀJ) / χ(det J, ε)^{2/3} + θ (det²J + 1) / χ(det J, ε),
//   χ(D, ε) = (D + sqrt(ε² + D²)) / 2.
// Phase 1 (untangling) minimises f_ε with L-BFGS over the free points and lowers ε between
// rounds by the paper's rule, until no corner is inverted; phase 2 (quality) minimises the limit
// ε = 0 (a barrier: any corner with det J <= 0 makes the energy infinite), so no corner ever
// inverts again; phase 3 adds sj_weight · Σ 1/s_c over the corners (s_c the corner's scaled
// Jacobian, a barrier too) to phase 2's energy, which lifts the worst corners that the shape
// energy alone leaves low, while the shape energy keeps edges from collapsing (1/s alone is
// scale-free); phase 4 (floor_rounds rounds) shifts that barrier to 1/(s_c - t), t =
// floor_fraction times the smallest s_c at the round's start, which lifts the worst corners
// while none falls below t. An inverted corner whose 4 points are all fixed cannot be repaired: the
// smoother then reports the hexes concerned and leaves the points as they are.
// Deterministic: one thread, fixed summation order.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hex/hex_mesh.h"

namespace hexcycle::hex {

struct SmoothOptions {
  double theta = 0.5;            // weight of the volume term while untangling, in [0, 1)
  double quality_theta = 0.2;    // weight of the volume term in the quality phase, in [0, 1)
  int max_untangle_rounds = 60;  // outer ε rounds of phase 1
  // Phase 1 gives up (SmoothResult::stalled) after this many rounds in a row without fewer
  // inverted corners than the fewest so far (0: never): untanglings that succeed set new lows
  // every few rounds, failing ones sit at a handful of inverted corners for most of their rounds
  // (measured in docs/benchmarks.md).
  int stall_rounds = 20;
  int untangle_iterations = 400;  // L-BFGS iterations per round
  int quality_iterations = 300;   // L-BFGS iterations of phase 2 (0 = no quality phase)
  int sj_iterations = 300;        // L-BFGS iterations of phase 3 (0 = none)
  double sj_weight = 3.0;         // phase 3: weight of Σ 1/(corner scaled Jacobian) added to phase 2's energy
  int floor_rounds = 0;           // phase 4 rounds (0 = none), each up to floor_iterations L-BFGS iterations
  int floor_iterations = 100;
  double floor_fraction = 0.9;  // phase 4: the floor t over the smallest corner scaled Jacobian, in [0, 1)
  int lbfgs_memory = 7;
  double gradient_tolerance = 1e-6;  // on max |∂E/∂x| in units of the mean edge length
  double relative_decrease = 1e-9;   // L-BFGS stop on relative energy decrease
  double round_tolerance = 1e-5;     // with stop_when_untangled off: phase 1 stops when valid and |ΔE|/E below this
  bool stop_when_untangled = true;   // phase 1 ends at the first round without inverted corner
  bool anisotropic_quality = true;   // quality phase: reference boxes with the hexes' aspect
  int size_smoothing_passes = 5;     // smoothing of the per-hex reference size field
  bool never_worsen = true;          // keep the input when it had no inverted hex and a higher min SJ
  // Giving up early: phase 1 stops after round abandon_round (> 0) when more than abandon_above
  // corners are still inverted, and the result says `abandoned` (smooth_interior uses it to drop a
  // second start that is far behind the first). 0: never.
  int abandon_round = 0;
  std::size_t abandon_above = 0;
};

struct SmoothResult {
  bool untangled = false;  // every hex has paper scaled Jacobian > 0 at the end
  std::size_t free_points = 0;
  std::size_t active_hexes = 0;     // hexes with at least one free point
  std::size_t inverted_before = 0;  // hexes with scaled Jacobian <= 0
  std::size_t inverted_after = 0;
  std::size_t fixed_inverted_corners = 0;       // inverted corners whose 4 points are all fixed
  std::vector<std::uint32_t> infeasible_hexes;  // hexes with such a corner (ascending; up to 10)
  double min_sj_before = 1, min_sj_after = 1;   // paper scaled Jacobian (min over corners)
  double mean_sj_before = 1, mean_sj_after = 1;
  double energy_before = 0;  // mean corner energy at the start: ε = 0 if valid, else ε = 1
  double energy_after = 0;   // mean corner energy at the end: ε = 0 if valid, else final ε
  double final_epsilon = 0;
  std::vector<std::size_t> inverted_corners;  // after each phase-1 round: active corners with det J <= 0
  int untangle_rounds() const { return static_cast<int>(inverted_corners.size()); }
  bool abandoned = false;       // phase 1 stopped at options.abandon_round
  bool stalled = false;         // phase 1 stopped after options.stall_rounds rounds without a new low
  int untangle_iterations = 0;  // L-BFGS iterations, all rounds
  int quality_iterations = 0;
  int sj_iterations = 0;     // phase 3
  int floor_iterations = 0;  // phase 4, all rounds
  int evaluations = 0;       // energy + gradient evaluations
  bool kept_input = false;   // never_worsen restored the input positions
  double untangle_seconds = 0, quality_seconds = 0, seconds = 0;
  std::vector<std::uint32_t> worst_hexes;  // lowest scaled Jacobian first (up to 10)
};

// f_ε of one corner: j[col] is column col of J (the edge to neighbour col over s_h). Writes
// ∂f/∂J (same layout) and det J; with barrier (ε = 0) returns +inf when det J <= 0. O(1).
double corner_energy(const double (&j)[3][3], double eps, double theta, bool barrier, double (&dfdj)[3][3], double& det);

// Moves the points with fixed[v] == 0 that belong to some hex; all other points keep their
// exact bits. With an inverted corner whose 4 points are all fixed, nothing moves (no valid
// mesh exists) and untangled is false. O(rounds · iterations · hexes) time, O(points · lbfgs_memory) memory.
// Throws std::invalid_argument if fixed.size() != points.size(), a hex references a missing
// point, a coordinate is not finite, or theta, quality_theta or floor_fraction is outside [0, 1).
SmoothResult smooth_hex_mesh(HexMesh& mesh, const std::vector<char>& fixed, const SmoothOptions& options = {});

}  // namespace hexcycle::hex
