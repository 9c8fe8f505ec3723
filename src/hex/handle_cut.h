#pragma once
// Solids with handles (issue 27, steps 2–3): the closed quad surface S of a solid of genus g,
// cut along g cutting cycles (core/handles.h) and closed by two copies of a quad disc per
// cycle, is the surface of a ball; a hex mesh of that ball whose two copies of each disc are
// identified is a hex mesh of the solid whose boundary is S.
//
// The discs. Cycle C_k of length ℓ is crossed by the chords of S; a chord X crossing C_k an odd
// number of times (a longitude against a meridian) cannot close through one disc on its own, so
// chords are put in groups whose crossing counts are even on every cycle: a chord even on all
// cycles alone, the others in pairs of equal parity vectors (over k) that share no quad, the
// pair's partner taken as nearly opposite on the first cycle as possible. Each disc is
// Algorithm 1's (split.h, algorithm1_disc) with the group as the label of each boundary edge.
// Every chord of the ball is then simple: its pieces are arcs of the chords of one group (simple,
// and pairwise disjoint by the grouping) and disc paths of one label (which never cross); the
// discs' ring and corner chords stay inside their disc as in §4.2. cut_open checks it anyway.
// A quad disc has an even boundary, so every cycle must have even length: the length of a cycle
// mod 2 depends only on its Z/2 homology class, so an odd cutting cycle means some cycle bounding
// a disc in the solid is odd, and then S bounds no hex mesh at all (Mitchell; Eppstein).
//
// Numbering. Ball vertices 0..n−1 are S's vertices (a cycle vertex stands for the copy on the
// cycle's left, the side of face(h) for the cycle's halfedges h); then the right-hand copies of
// the cycle vertices, cycle by cycle; then each disc's interior vertices, the left copy and then
// the right copy. Ball faces: S's faces in order, then per cycle the left disc and the right one.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/handles.h"
#include "core/surface_mesh.h"
#include "hex/hex_mesh.h"

namespace hexcycle::hex {

// Why S cannot be cut along the cycles given ("handle cut check '<name>' failed: ..." for a ball
// that breaks a check, else the reason: an odd cycle, no grouping, a degenerate disc).
struct HandleCutError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct HandleDisc {
  std::size_t boundary = 0;            // the cycle's length
  std::size_t quads = 0;               // quads of one copy
  std::size_t interior = 0;            // interior vertices of one copy
  std::size_t grid_a = 0, grid_b = 0;  // a structured a × b grid (0: Algorithm 1's disc)
  std::size_t corner_quads = 0;        // Algorithm 1: corner quads for neighbouring equal labels
  std::size_t groups = 0;              // Algorithm 1: distinct labels on the boundary
  std::size_t paired = 0;              // Algorithm 1: chords of those labels that were paired with another
};

struct HandleCut {
  SurfaceMesh solid;                // S
  long euler = 1;                   // the solid's Euler characteristic, 1 − g
  SurfaceMesh ball;                 // closed, genus 0, simple, 3-connected, all chords simple; outward
  std::size_t disc_points = 0;      // interior disc vertices, one copy of each disc
  std::vector<std::uint32_t> glue;  // per ball vertex: its vertex in the solid (< n: S's, n + j: disc point j)
  std::vector<HandleDisc> discs;    // per cycle
};

// The ball of S cut along `cycles` (simple, pairwise vertex-disjoint, zero in the solid's
// homology, independent on S: what cutting_cycles returns) with `chords` S's chords, all simple.
// Throws HandleCutError (above), std::invalid_argument if S is no closed quad mesh or a cycle is
// not a closed path of S. O(n + Σ ℓ_k² + chord pairs).
HandleCut cut_open(const SurfaceMesh& s, const ChordSet& chords, const std::vector<CuttingCycle>& cycles);

// Where a disc has left the solid in `points` (a glued mesh's points: S's vertices, then the
// disc points, as glue_ball_mesh numbers them): "the disc of cutting cycle k leaves the solid: N
// of its M points lie outside the surface" for the first such cycle (winding number 0), or "".
// Names why hexes on a disc stay inverted. O(disc points · faces of S).
std::string disc_outside_solid(const HandleCut& cut, const std::vector<Vec3>& points);

// The hex mesh of the solid from a hex mesh of cut.ball (its points 0..N−1 the ball's vertices,
// exactly): the copies of each cycle vertex and disc point identified, S's vertices first as
// points 0..n−1, then the disc points, then the ball mesh's interior points in their order. Hexes
// keep their order, corners and groups. Throws std::invalid_argument if the ball mesh has fewer
// points than the ball vertices. O(points + hexes).
HexMesh glue_ball_mesh(const HexMesh& ball_mesh, const HandleCut& cut);

}  // namespace hexcycle::hex
