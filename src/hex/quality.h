#pragma once
// Hex quality metrics of §5 / Table 1 of the paper, and the Verdict-compatible variants the
// literature and HexaLab quote, labelled as such.
//
// Paper (primary): at each of the 8 corners, A = [e1, e2, e3] with e_i the edge vectors to the
// corner's three neighbours in right-handed order (kHexCornerNeighbours). Scaled Jacobian =
// det(A) with unit columns, in [-1, 1]; a hex's value is the minimum over its corners; a hex is
// inverted iff that value is <= 0. Condition number κ(A) = ‖A‖_F ‖A⁻¹‖_F (>= 3, a cube is 3);
// a hex's value is the maximum over its corners.
// Verdict (v_hex_scaled_jacobian / v_hex_condition): scaled Jacobian minimum over the 8
// corners and the centre, where the centre matrix has the principal axes as columns;
// condition number divided by 3 (a cube is 1).
// A degenerate corner (a zero-length edge, non-finite coordinates, or |scaled det| below
// kDegenerateScaledDet) counts as scaled Jacobian -1, never as a good value. A corner with
// scaled det <= kDegenerateScaledDet (degenerate or inverted) has condition number
// kInfiniteCondition: a finite sentinel meaning "infinite", safe to write to JSON.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.h"
#include "hex/hex_mesh.h"

namespace hexcycle::hex {

// For corner c of a VTK hexahedron, its three neighbours (e1, e2, e3) in right-handed order:
// on a unit cube with VTK numbering, det[e1, e2, e3] = +1 at every corner.
inline constexpr std::array<std::array<int, 3>, 8> kHexCornerNeighbours = {
    {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}}};

// Below this |det| of the unit-column corner matrix a corner counts as degenerate (-1).
inline constexpr double kDegenerateScaledDet = 1e-12;
// Condition number reported for a degenerate or inverted corner ("infinite").
inline constexpr double kInfiniteCondition = 1e30;

// Scaled Jacobian and condition number of one corner matrix [e1, e2, e3]. O(1), no throw.
struct CornerQuality {
  double scaled_jacobian = -1;            // det of unit columns, clamped to [-1, 1]; -1 if degenerate
  double condition = kInfiniteCondition;  // ‖A‖_F ‖A⁻¹‖_F, or kInfiniteCondition if det <= tiny
  bool degenerate = true;
};
CornerQuality corner_quality(const Vec3& e1, const Vec3& e2, const Vec3& e3);

// Quality of one hex given its 8 corner positions in VTK order. O(1), no throw.
struct HexQuality {
  double scaled_jacobian = -1;                    // paper: min over the 8 corners
  double condition = kInfiniteCondition;          // paper: max over the 8 corners (cube = 3)
  double verdict_scaled_jacobian = -1;            // Verdict: min over the 8 corners and the centre
  double verdict_condition = kInfiniteCondition;  // Verdict: max corner κ / 3 (cube = 1)
  int worst_corner = 0;                           // corner with the smallest scaled Jacobian (lowest index on ties)
  bool degenerate = true;                         // some corner is degenerate (a degenerate centre only sets verdict_*)
};
HexQuality hex_quality(const std::array<Vec3, 8>& p);

// Per-hex quality of a whole mesh, indexed by hex id. O(hexes).
// Throws std::invalid_argument if a hex references a point index out of range.
std::vector<HexQuality> hex_qualities(const HexMesh& mesh);

// Fixed-bin histogram: counts[b] holds the values in (edges[b], edges[b+1]] (the first bin also
// includes edges[0]); values beyond the last edge go to the last bin.
struct Histogram {
  std::vector<double> edges;
  std::vector<std::size_t> counts;
};

// Summary over all hexes. Means are over hexes; the mean condition numbers are over hexes with
// a finite condition number (infinite_condition counts the others).
struct QualitySummary {
  std::size_t hexes = 0;
  std::size_t inverted = 0;    // paper scaled Jacobian <= 0 (degenerate hexes included)
  std::size_t degenerate = 0;  // some corner degenerate (scaled Jacobian counted as -1)
  double min_scaled_jacobian = 1;
  double mean_scaled_jacobian = 1;
  double mean_condition = 3;
  double max_condition = 3;
  std::size_t infinite_condition = 0;      // hexes with an inverted or degenerate corner
  Histogram scaled_jacobian_histogram;     // 20 bins of width 0.1 over [-1, 1]
  Histogram condition_histogram;           // paper κ: bins from 3 to kInfiniteCondition
  std::vector<std::uint32_t> worst_hexes;  // lowest paper scaled Jacobian first, ties by id

  // Verdict-compatible values (labelled separately in every report).
  double verdict_min_scaled_jacobian = 1;
  double verdict_mean_scaled_jacobian = 1;
  double verdict_mean_condition = 1;
  double verdict_max_condition = 1;
  std::size_t verdict_inverted = 0;  // Verdict scaled Jacobian <= 0
};

// Summarises per-hex values (hex_qualities); worst_count bounds worst_hexes. O(hexes log k).
QualitySummary summarize_quality(std::span<const HexQuality> per_hex, std::size_t worst_count = 10);

// hex_qualities + summarize_quality. O(hexes log k). Throws std::invalid_argument as above.
QualitySummary mesh_quality(const HexMesh& mesh, std::size_t worst_count = 10);

}  // namespace hexcycle::hex
