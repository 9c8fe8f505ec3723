#pragma once
// §3.1: removing self-intersecting dual cycles by splitting every quad into four and replacing
// the four children of every self-crossing quad by twelve quads.
//
// The twelve-quad template (the paper's Fig. 3, derived from the text and Lemma 1). Splitting
// doubles each chord C into two parallel lanes; a quad that C passed twice becomes a 2×2 block
// whose boundary has 8 vertices o_0..o_7 (corners at even k, side midpoints at odd k, ccw) and 8
// sides o_k o_{k+1}. The block is replaced by a ring of 8 quads (o_k, o_{k+1}, i_{k+2}, i_{k+1})
// around an inner 2×2 block with boundary i_0..i_7 (corners at even k): the inner block is
// turned by one boundary step against the outer one, so a lane entering through side k
// leaves through side σ(k+1)−1 instead of σ(k), σ being the opposite side in a 2×2 block.
// The lanes through the block are re-paired 0–3, 1–6, 2–5, 4–7 (four-fold symmetric, so no
// orientation is needed): at each crossing each lane is smoothed with itself along the
// orientation of C (Seifert smoothing) and the two remaining ends join the lanes against it;
// no lane crosses a lane it is joined to, and the ring is a new simple chord. Counting
// vertices (8 + 9), edges (8 + 20) and faces (12) gives Euler characteristic 1 for the block, so
// the rest of the mesh is unchanged.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/surface_mesh.h"

namespace hexcycle::surface {

struct CancelOptions {
  std::string name = "surface";    // names the component in errors
  bool always_split = false;       // false: a mesh whose chords are all simple is returned unchanged
  bool require_3connected = true;  // false: accept (and only check chords on) a non-3-connected input
  // true: double only the chords that self-intersect (each of their quads split in two across
  // them, in four where two such lanes cross, the template at their self-crossings) and keep the
  // others: the template re-pairs only the lanes of the chord crossing itself, so the argument
  // above holds chord by chord. false: every quad in four, as §3.1 says.
  bool only_self_intersecting = false;
};

struct CancelStats {
  std::size_t quads_before = 0, quads_after = 0;
  std::size_t chords_before = 0, chords_after = 0;
  std::size_t self_intersecting_before = 0, self_intersecting_after = 0;
  std::size_t crossings_cancelled = 0;  // self-crossing quads replaced by the template
  bool split = false;
  double seconds = 0;
};

// Where an output face comes from: the input face it lies in and which piece of it it is —
// 0..3 the split children (child k has corner k of the input face), 4..11 the template's ring
// quads (ring quad k on block side k), 12..15 its inner block; with only_self_intersecting also
// 0 for a face kept whole and 16, 17 for the halves of a face split once (16 has corner 0).
struct FaceOrigin {
  FaceId face;
  std::uint8_t piece = 0;
};

struct CancelResult {
  SurfaceMesh mesh;
  std::vector<FaceOrigin> origin;  // per output face
  CancelStats stats;
};

// The lanes through a block, for code that follows chords through blocks without building them
// (assembly_cancel.h): ports 0..7 are the block sides o_k o_{k+1}; a lane entering through port k
// leaves through kSplitLane[k] in the four split children, through kTemplateLane[k] in the
// template (σ(k+1)−1 above). Two lanes cross in split child k: those through ports 2k and 2k+7
// (mod 8); in template inner piece 12+j: those through ports 2j+7 and 2j+6; each ring piece is
// a crossing of the block's ring chord (a chord of its own) with one lane.
inline constexpr std::array<std::uint8_t, 8> kSplitLane = {5, 4, 7, 6, 1, 0, 3, 2};
inline constexpr std::array<std::uint8_t, 8> kTemplateLane = {3, 6, 5, 0, 7, 2, 1, 4};
inline constexpr std::array<std::array<std::uint8_t, 2>, 4> kSplitCrossing = {{{0, 7}, {2, 1}, {4, 3}, {6, 5}}};
inline constexpr std::array<std::array<std::uint8_t, 2>, 4> kTemplateCrossing = {{{7, 6}, {1, 0}, {3, 2}, {5, 4}}};

// Appends one quad's block to `p`: `o` its boundary o_0..o_7 (points of `p`: corner k of the quad
// at o_{2k}, the midpoint of its side k at o_{2k+1}), `corners` the quad's corner positions. Adds
// the centre and the four split children (pieces 0..3, child k at corner k), or with `templated`
// the points i_0..i_7 and the centre and the template's twelve quads (pieces 4..15), in piece
// order, each with `group` and `line`, oriented as o. O(1).
void append_block(PolyMesh& p, const std::array<std::uint32_t, 8>& o, const std::array<Vec3, 4>& corners, bool templated,
                  int group, std::uint32_t line = 0);

// Splits every quad into four (Catmull–Clark connectivity, bilinear positions): input vertices
// keep their ids, then one midpoint per edge (by edge id), then one centre per face; face f's
// children are 4f..4f+3, child k at corner k (from(halfedge(f)) is corner 0).
// Precondition: all quads. O(n).
SurfaceMesh split_quads(const SurfaceMesh& mesh);

// §3.1 for one component. Precondition: closed all-quad mesh. Throws MeshingError (stage
// "cancel") if the input is not simple and 3-connected or not genus 0; std::logic_error naming
// the check if the output breaks a guarantee of Lemma 1 (chords simple, mesh simple and
// 3-connected). O(n) for bounded degree.
CancelResult cancel_self_intersections(const SurfaceMesh& mesh, const CancelOptions& options = {});

}  // namespace hexcycle::surface
