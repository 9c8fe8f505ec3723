#pragma once
// §3.1 for an assembly: removing self-intersecting chords from every region at once, with the
// same faces on both sides of every interface (the paper's "several components", Fig. 4 and
// Lemma 1).
//
// Every face of the assembly is split into four, once for all regions (one midpoint per
// assembly edge, also on branching edges, one centre per face), so every chord of every region
// becomes two parallel lanes and each input quad a 2×2 block with eight ports (cancel.h). A
// block gets the twelve-quad template of cancel.h or stays four children; the template is a
// property of the face, so it is there for every region the face bounds. In a region where the
// block's two chords are one chord C (a self-crossing), the template cancels it (cancel.h). In a
// region where they are two chords A ≠ B, it re-pairs each lane of A with a lane of B: the four
// lanes become one chord that crosses itself in the template's inner block and in every other
// block where A and B cross — the new self-intersection the paper warns of.
//
// The closure. S, the set of templated blocks, starts as the self-crossing quads of every
// region. A round follows, in every region touched by S since the last round, the lanes through
// the blocks as S makes them (kSplitLane / kTemplateLane of cancel.h: ports joined inside each
// block and across each edge, union-find) and marks each block in which two lanes of one chord
// cross (kSplitCrossing / kTemplateCrossing). Marked blocks outside S join S and the next round
// begins; the closure ends when no region has a marked block. For the pair A, B above (no other
// template on them) the first round after the template marks every other crossing of A and B
// (their four lanes are one chord), so they all get the template — the paper's rule ("apply the
// same local transformation at all four-tuples of quadrilaterals corresponding to crossings of
// these cycles"), found from the lanes rather than from the pairs, so that the transitive steps
// (a template added for one region re-pairs the lanes of two other chords in a third) come out of
// the same rule.
//
// Why it ends and what it gives. S only grows and has at most one entry per face, so there are
// at most F rounds (F input faces). When no region has a marked block, every lane chord of
// every region is simple, and so are the templates' ring chords (cancel.h): every region is
// simple. The closure can also stop with marked blocks inside S only: two lanes of one chord
// cross inside a template, and no block outside S is passed twice by a chord, so the rule adds
// nothing. Lemma 1 excludes that for the paper's case on a sphere (two simple chords A, B
// cross an even number of times; once all their crossings have the template, the four lanes
// are parted again, Figs. 4-5); it happens when two chords cross an odd number of times, as a
// meridian and a longitude of a region of genus > 0 cross once (tests: a grid torus). Then
// cancel_assembly throws MeshingError naming the region and the quad, rather than return a mesh
// with a self-intersecting chord, or, with complete_stalled, templates the whole stalled region.
// That always works: in a block, each of the four lanes cuts off three consecutive points of
// the boundary o_0..o_7 — starting at a corner in the four children, at a midpoint in the
// template (kTemplateLane: port 2j, the half of side j away from corner j+1, to port 2j+3, the
// half of side j+1 away from it). With the template on every face of a region, a lane that
// turns around vertex v in one block enters the next block across an edge at v through the half
// away from v, and turns around v there too: every chord is a loop once around one vertex (4
// quads per face at v) or a ring, all simple, on any genus. For the transitive closure on
// genus 0 (templates for one region joining chords of another that already carry templates) no
// proof is given here beyond Lemma 1; the tests find no stall there: every pattern of diagonals
// on two (2^11) and three (2^16, by hand) unit cubes, thousands of random box partitions, and
// closures from arbitrary template sets on sixteen spheres.
//
// Cost. The regions' chords O(n log n) once; a round O(n α(n)) over the regions S touched since
// the last one (a region the round does not touch keeps its marks), and all blocks a round marks
// join S at once, so the lanes are not followed again per block; rounds are few in practice (the
// transitive steps: up to about 20 on the tests' boxes), at most F. Building the output and
// checking it O(n log n).
#include <cstdint>
#include <string>
#include <vector>

#include "core/assembly.h"
#include "surface/cancel.h"

namespace hexcycle::surface {

struct AssemblyCancelOptions {
  bool always_split = false;       // false: an assembly whose regions' chords are all simple is returned unchanged
  bool require_3connected = true;  // false: accept (and check only chords on) regions that are not simple and 3-connected
  // true: a region where the closure stalls gets the template on all its faces (its chords then
  // run around its vertices, see above) and the closure goes on, instead of the MeshingError.
  bool complete_stalled = false;
};

struct RegionCancelStats {
  std::size_t quads_before = 0, quads_after = 0;
  std::size_t chords_before = 0, chords_after = 0;
  std::size_t self_intersecting_before = 0, self_intersecting_after = 0;  // chords
  std::size_t self_crossings_before = 0;                                  // quads one chord of the region passes twice
  std::size_t templates = 0;                                              // of its faces, those with the template
};

struct AssemblyCancelStats {
  std::size_t quads_before = 0, quads_after = 0;  // faces of the assembly (interface faces once)
  std::size_t templates = 0;                      // blocks with the template
  std::size_t templates_initial = 0;              // of those, quads some region's chord passes twice in the input
  std::size_t rounds = 0;                         // closure rounds that added templates (0: the initial set sufficed)
  std::vector<std::size_t> added;                 // per such round: the templates it added
  std::size_t completed_regions = 0;              // regions templated whole after a stall (complete_stalled)
  std::vector<RegionCancelStats> regions;         // per region, in Assembly::regions order
  bool split = false;
  double seconds = 0;
};

struct AssemblyCancelResult {
  Assembly assembly;                     // same regions, names, tags and sides; faces and points new
  std::vector<FaceOrigin> origin;        // per output face: the input face it lies in and its piece (cancel.h)
  std::vector<std::uint32_t> templated;  // input faces with the template, ascending
  AssemblyCancelStats stats;
};

// Splits every face of `a` into four and replaces the children of each face f with
// templated[f] != 0 by the twelve-quad template (cancel.h), once for all regions. Points: the
// input's, then one midpoint per assembly edge (in order of first use), then per face its new
// points as append_block makes them; faces in input order, each block's pieces in piece order,
// oriented as their input face, with its group, line and sides; each region gets the pieces of
// its faces (reversed and source as theirs). Precondition: all faces quads,
// templated.size() == a.mesh.num_faces(). No check of the result. O(n).
AssemblyCancelResult apply_templates(const Assembly& a, const std::vector<char>& templated);

struct TemplateClosure {
  std::vector<char> templated;        // per input face: 1 with the template
  std::vector<std::size_t> added;     // per round: the templates it added
  std::size_t completed_regions = 0;  // regions templated whole after a stall
  std::int32_t stalled_region = -1;   // without complete_stalled: the first region left with a self-crossing
  std::uint32_t stalled_face = 0;     // and the input face in whose template two lanes of one of its chords cross
};

// The closure above, from the templates at `templated` (per input face): rounds until no region
// has a block that one of its chords passes twice, or a stall (stalled_region; with
// complete_stalled the stalled region gets the template on every face and the closure goes on,
// so it never stalls). Precondition: all quads, every region a closed manifold; templated.size()
// == a.mesh.num_faces(). Throws MeshingError for a region that is not a closed manifold.
// O(rounds · n α(n)).
TemplateClosure close_templates(const Assembly& a, std::vector<char> templated, bool complete_stalled = false);

// §3.1 for an assembly (the closure above). Precondition: all faces quads, every region a closed
// manifold oriented outward (orient_assembly). Throws MeshingError (stage cancel, naming the
// region) for a face that is not a quad, a region that is not a connected closed manifold, or
// (with require_3connected) not simple or, of genus 0, not 3-connected, and when the closure
// ends with a self-crossing inside a template (naming the quad); std::logic_error naming the
// check if the output breaks a guarantee (every region a closed manifold of the input's Euler
// characteristic, its chords simple, simple and 3-connected as its input, every interface face's
// pieces in both its regions). O(n log n + rounds · n α(n)).
AssemblyCancelResult cancel_assembly(const Assembly& a, const AssemblyCancelOptions& options = {});

}  // namespace hexcycle::surface
