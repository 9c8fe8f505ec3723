#pragma once
// §4 of the paper: splitting a surface component along a primal cycle C into two closed
// sub-components that share a quad mesh of the disc bounded by C ("internal two-manifold").
//
// §4.1 (find_separator). Dual graph: one node per quad, one arc pair per primal edge with the
// integer capacity round(scale · length · weight), weight 1 for an edge whose face normals differ
// by less than sharp_angle_deg, concave_weight for a sharper reflex edge and convex_weight for a
// sharper convex edge (the paper's zero cost for flat and concave edges would make the cut
// arbitrary; the length term makes it the shortest such cycle). Candidate chords are picked by
// farthest-point sampling (mean dual BFS distance of their quads); pairs D1, D2 of candidates
// with no common quad are tried farthest first. The source is D1 with its side away from D2 (so
// side 0 holds D1 completely, condition iii), the sink likewise; both are grown by BFS to
// min_side_fraction of the faces (balance, iv) and contracted, and the minimum cut of the band
// between them is taken (flow::PlanarSeparator: the shortest separating cycles); a second cut with tight_side_fraction (a band of 10% of the faces)
// gives the score a nearly balanced candidate too. Components of the sink side that do not hold
// the sink are moved to the source side, which makes the cut a bond, so C is a simple cycle (i,
// Fact 6). Both sides hold ≥ min_side_fraction of the faces. The cheapest candidate by
// cost · (1 + balance_weight · |F0 − F1| / F) wins.
//
// §4.2 (split_along, Algorithm 1). Edge e_i of C = (c_i, c_{i+1}) has label L_i, its chord. The
// disc is an outer ring of |C| quads (c_i, c_{i+1}, a_{i+1}, a_i) (the paper's outer cycle) around
// the dual of an arrangement of paths inside the inner cycle a_0 … a_{2k-1}: Algorithm 1 pairs each
// first unprocessed end with the next unprocessed end of the same label; a path laid later hugs
// the boundary more closely and crosses each earlier path with exactly one end inside its
// interval once, near that end. Crossings become quads, regions become vertices. Same-label paths
// never cross (the pairing is non-crossing per label), so every chord of each part is simple.
//
// Neighbouring equal labels (L_i == L_{i+1}, cyclically; the paper's "parallel edges"): the path
// between those two ends would be crossed by nothing (ring quads i and i+1 would share their
// inner edge around a degree-2 vertex), and no closed curve inside the inner cycle can help (it
// crosses that path an even number of times and leaves the region across it joined). The fix is
// the paper's additional cycle, built here by breaking the outer cycle: a corner quad
// (c_{i+1}, k2, x, k1) between ring quads i and i+1 turns the ring chord into the interior, so
// the outer cycle becomes arcs A_0 … A_{r-1} between consecutive corner quads (r ≥ 2: with a
// single U-turn a second corner quad goes opposite it, else the one arc would pass its corner
// quad twice). The inner labels then read L_i, A_j, A_{j-1}, L_{i+1}; the A paths end at other
// corner quads, so they cross the L_i path and no two neighbours are equal. Without equal
// neighbours every path is crossed at least once (an uncrossed path encloses a smaller uncrossed
// path, down to two neighbouring ends), which Lemma 9's proof needs; split_along checks Lemma 9
// on its output anyway. find_separator still prefers cycles without equal neighbours (they keep
// the plain ring): it multiplies the capacity of the offending edges by 8 and re-cuts, at most
// max_recuts times per pair, and then accepts the cycle.
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/chords.h"
#include "core/surface_mesh.h"

namespace hexcycle::hex {

// How find_separator balances the two sides (§4.1 iv). grow: both seeds grow by breadth-first
// search to the side fraction before the minimum cut of the band between them. exchange: the
// minimum cut between the seeds themselves, then local exchange steps (one face at a time across
// C, cheapest first, C kept simple) until the smaller side holds the fraction, the minimum cut
// of a band of exchange_band faces either side of C, and exchange steps again. both: the
// candidates of both, the best score wins.
enum class SplitBalance { grow, exchange, both };

struct SplitOptions {
  double sharp_angle_deg = kSharpAngleDeg;  // an edge whose face normals differ by more is sharp
  double convex_weight = 20;                // cost multiplier of convex sharp edges (cutting them makes bad wedges)
  double concave_weight = 0.5;              // cost multiplier of reflex sharp edges: the best place to cut
  std::size_t max_pairs = 16;               // chord pairs tried
  double min_side_fraction = 0.3;           // each side holds at least this fraction of the faces
  double tight_side_fraction = 0.45;        // a second cut per pair with this fraction (nearly halves); ≤ min: none
  double balance_weight = 1;                // score = cost · (1 + balance_weight · |F0 − F1| / F)
  std::size_t max_recuts = 6;               // re-cuts per pair to avoid neighbouring equal labels (then accepted)
  SplitBalance balance = SplitBalance::grow;  // see SplitBalance
  std::uint32_t exchange_band = 3;            // exchange: faces either side of C re-cut after balancing (0: none)
};

struct Separator {
  std::vector<HalfedgeId> cycle;        // C: consecutive halfedges, face(h) on side 0, face(twin(h)) on side 1
  std::vector<std::uint8_t> face_side;  // 0 or 1 per face of the surface
  double cost = 0;                      // Σ length · weight over C (real-valued, not the integer capacity)
  std::size_t faces[2] = {0, 0};        // faces per side
  std::uint32_t chord[2] = {0, 0};      // the chord held completely by each side (D1, D2)
};

struct SplitStats {
  std::size_t pairs_tried = 0, flows = 0, recuts = 0, rejected_pairs = 0, exchanges = 0;
  double seconds = 0, flow_seconds = 0;  // all of find_separator, the planar cuts (min cuts) in it
};

// Edge cost of §4.1 for every edge (length · weight, see the file comment). O(n).
std::vector<double> separator_edge_costs(const SurfaceMesh& surface, const SplitOptions& options);

// §4.1: the cheapest balanced simple separating cycle over up to max_pairs chord pairs, or
// nullopt when no pair gives one (no two chords without a common quad, or balance impossible). Precondition: closed quad mesh
// with `chords` its chords, all simple (std::invalid_argument if the sizes disagree or a chord self-intersects). O(max_pairs · (n
// + the planar separating cut of the band)).
std::optional<Separator> find_separator(const SurfaceMesh& surface, const ChordSet& chords, const SplitOptions& options,
                                        SplitStats& stats);

// The up to `max_count` cheapest distinct separators of the same search (different sides of the
// faces), cheapest first: the first is find_separator's. O(find_separator).
std::vector<Separator> find_separators(const SurfaceMesh& surface, const ChordSet& chords, const SplitOptions& options,
                                       SplitStats& stats, std::size_t max_count);

// Why `sep` is not a valid input of split_along (not simple, not the whole boundary of side 0,
// odd label count, sizes, a self-intersecting chord), or "" if it is. O(n).
std::string check_separator(const SurfaceMesh& surface, const ChordSet& chords, const Separator& sep);

struct SplitParts {
  // Part k: the faces of side k in input order, then the disc quads (disc quad j is face
  // faces[k] + j in both parts, reversed in part 0), oriented outward; disc faces get group 0.
  SurfaceMesh part[2];
  std::vector<std::uint32_t> global[2];      // per part vertex: 0..n-1 input vertices, n.. disc vertices
  std::size_t disc_points = 0;               // new vertices: ids n .. n+disc_points-1
  std::vector<std::uint32_t> input_face[2];  // per part face: the input face, or UINT32_MAX for a disc face
  std::vector<Vec3> disc_positions;          // position of disc vertex n+i (harmonic interpolation of C)
  std::size_t disc_quads = 0;                // quads of the disc (ring + corner quads + crossings)
  std::size_t corner_quads = 0;              // corner quads for neighbouring equal labels (0 or ≥ 2)
  std::size_t harmonic_iterations = 0;       // conjugate-gradient iterations
};

// Thrown by split_along when the disc has a vertex with fewer than three neighbours (two arcs
// leaving a corner quad that cross at once): the separator cannot be used.
struct DegenerateDisc : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Algorithm 1's quad mesh of a disc (file comment) whose boundary edge i, from boundary vertex
// i to i + 1 (cyclically), carries label[i]; the disc lies on the left of the boundary walked
// 0, 1, 2, … (each quad lists its corners counter-clockwise seen from there). Vertex ids below
// label.size() are boundary vertices, the others interior vertex id − label.size(), placed at
// the uniform-Laplacian harmonic interpolation of `boundary` (one position per boundary vertex).
// Same-label paths never cross, so a chord through the disc that keeps one label is simple there.
// Throws std::invalid_argument if a label occurs an odd number of times or the sizes disagree,
// DegenerateDisc for an interior vertex with fewer than three neighbours. O(|label|² + quads ·
// CG iterations).
struct DiscMesh {
  std::vector<std::array<std::uint32_t, 4>> quads;  // ring quads (and corner quads) first, then the crossings
  std::size_t interior = 0;                         // interior vertices
  std::size_t corner_quads = 0;                     // corner quads for neighbouring equal labels (0 or ≥ 2)
  std::vector<Vec3> interior_positions;
  std::size_t harmonic_iterations = 0;
};
DiscMesh algorithm1_disc(const std::vector<std::uint32_t>& label, const std::vector<Vec3>& boundary);

// §4.2: meshes the disc bounded by sep.cycle by Algorithm 1 (file comment) and builds the two
// parts (side-k faces first in input order, then the disc; disc faces get group 0). Throws
// std::invalid_argument with check_separator's reason; DegenerateDisc (above); std::logic_error "split check '<name>'
// failed: ..." if a part breaks Lemma 9 (manifold quads, genus 0, simple, 3-connected, chords
// simple, C in both parts, shared disc, faces partitioned). O(n + |C|² + disc quads · CG iterations).
SplitParts split_along(const SurfaceMesh& surface, const ChordSet& chords, const Separator& sep);

// A part of a split renumbered by ascending parent id (SplitParts::global), so that the
// parent's vertices come first and keep their order (the fixed input vertices, then earlier
// splits' disc vertices, then this split's); parent[i] is the parent id of vertex i. O(n log n).
struct Renumbered {
  SurfaceMesh mesh;
  std::vector<std::uint32_t> parent;
};
Renumbered renumber_part(const SurfaceMesh& part, const std::vector<std::uint32_t>& global);

}  // namespace hexcycle::hex
