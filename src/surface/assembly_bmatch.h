#pragma once
// §3.3 for an assembly of quads: subdivision numbers from one b-matching over the whole assembly
// (every face one node, a shared face one node for both regions) at half the wanted density,
// then doubled; and a layout that refines every assembly face once, so both regions of an
// interface get the same quads and every new point is made once per assembly edge or face.
//
// Numbers. Branching edges (in three or more faces) are no dual edges, so the matching cannot
// set them: each gets its own best half count first (the minimum of its convex cost: its density
// is its own, and after doubling any value keeps every face even), then the GF(2) phase flips
// the parity of as few of them as the system needs so that every patch (faces joined across
// non-branching edges) can be matched with an even b per face (the paper's b(v) even). The
// b-matching then gives y_e on the other edges (lower 0, not the paper's 1: the layout below needs
// no straight copy of a chord; a convex piecewise-linear cost around half the wanted points);
// x_e = 2 y_e + p_c, p_c ∈ {0, 1} one parity per chord class c (assembly_refine.h's classes;
// class_parity = false: p_c = 0, the paper's pure doubling).
//
// Layout ("levels"). What a refinement needs from x for our layout is that the two opposite
// sides of every quad have the same parity, i.e. one parity along each chord class, which
// doubling gives. Side s of a quad carries x_s + 1 crossings at levels k − x_s / 2 (k = 0..x_s), a
// signed offset from the side's middle. In a quad whose opposite sides carry x and x' <= x
// crossings, the lanes at levels |l| <= x' / 2 run straight through; the lanes at levels
// x' / 2 < |l| <= x / 2 of the larger side are capped in pairs, +l with −l, nested by l, the
// k-th cap just past k of the perpendicular lanes counted from that side (caps_near_side; or
// past the quad's centre lanes of its own direction), crossing the through lanes between. So a
// quad's refinement depends on its own four numbers only, and along a chord C of any region the
// lanes at level ±l form closed curves, one per maximal run of edges with x_e >= 2|l| (two
// parallel copies of C if the run is all of C): §3.2.2's cycles and paths of even multiplicity,
// the full runs innermost and the paths outside them (§3.3 puts the straight cycles on the
// outermost tracks instead, so that what one region preassigns cannot conflict with another;
// here nothing is preassigned: a quad's curves are a function of its four numbers).
// A curve stays in the strip of one coarse chord and crosses curves of its own strip only at
// its caps, each time a curve of a lower level; a coarse chord passes a quad once (it is simple),
// so the other direction of every quad belongs to another chord. Hence every refined chord of
// every region is simple, whatever x. The rest (3-connected, simple, the coarse edges split as
// asked) is checked on the output (check_assembly_refinement), not assumed.
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/assembly.h"
#include "surface/density.h"

namespace hexcycle::surface {

struct AssemblyRefineOptions {
  std::int64_t cost_weight = 1000;  // cost of one segment of relative deviation on an edge
  double upper_factor = 3;          // half-count upper bound: max(1, ceil(upper_factor * (half target + 1)))
  bool class_parity = true;         // one parity per chord class (false: every x_e even)
  bool branching_parity = true;     // the GF(2) phase for the branching edges (false: for the tests)
  bool caps_near_side = true;       // caps just past the larger side's first crossing lane (false: past the centre)
  bool check = true;                // run check_assembly_refinement on the output
  double max_quads = INFINITY;      // no layout when Σ (max(x0, x2) + 1)(max(x1, x3) + 1) over the faces exceeds it
};

struct AssemblyRefineStats {
  std::size_t coarse_quads = 0, quads = 0, edges = 0, branching_edges = 0;
  std::size_t patches = 0;                   // faces joined across non-branching edges
  std::size_t branching_flipped = 0;         // branching half counts moved by one by the GF(2) phase
  std::size_t classes = 0, odd_classes = 0;  // chord classes; those with p_c = 1
  std::int64_t matching_cost = 0;
  std::int64_t min_points = 0, max_points = 0;  // x_e over the edges
  std::size_t caps = 0;                         // capped lane pairs over all quads (0: a grid per quad)
  std::size_t relaxed_faces = 0;                // faces whose inner points were relaxed (they have caps)
  double seconds_model = 0, seconds_matching = 0, seconds_layout = 0, seconds_checks = 0;
};

struct AssemblyRefineResult {
  bool ok = false;
  std::string reason;                                          // when !ok: the model, layout or check that failed
  Assembly assembly;                                           // the refined assembly (when ok)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;  // the coarse edges as sorted point pairs, ascending
  std::vector<std::int64_t> points;                            // x_e per coarse edge: points added on it
  AssemblyRefineStats stats;
};

// Subdivision numbers and layout as above for an all-quad assembly whose regions' chords are
// all simple, to `field` (not keep). ok = false with the reason when the model is infeasible,
// the layout fails or (options.check) a check fails. Throws std::invalid_argument when a face
// is no quad. O(n log n) plus the b-matching solver and the output.
AssemblyRefineResult refine_assembly(const Assembly& a, const DensityField& field, const AssemblyRefineOptions& options = {});

// The level layout alone for given numbers (x[e] for edges[e], the sorted point pairs of `a`'s
// edges, ascending): every face into the quads of its four numbers. ok = false with the reason
// when two opposite sides of a quad differ in parity or a face folds. Points: `a`'s, then
// x_e per edge (in order of first use), then each face's inner points. O(output).
struct AssemblyLayout {
  bool ok = false;
  std::string reason;
  Assembly assembly;
  std::size_t caps = 0, relaxed_faces = 0;
};
AssemblyLayout layout_assembly(const Assembly& a, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges,
                               const std::vector<std::int64_t>& x, bool near_side = true);

// The checks of a refinement of `coarse` into `refined` with x[e] points on edges[e]: every
// region of `refined` a closed manifold of its coarse region's genus, connected, all quads, an
// even number of them, simple, 3-connected (genus 0), every chord simple; every coarse edge the
// path through its x_e points; every refined face in exactly the regions of its coarse face.
// Returns the first failed check, naming it and the region, or "". O(n) for bounded degree.
std::string check_assembly_refinement(const Assembly& coarse, const Assembly& refined,
                                      const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges,
                                      const std::vector<std::int64_t>& x);

// Mean |log(length / target)| over the edges of `a` (each once, the target at its midpoint in
// the group of its first face). Precondition: !field.keep. O(n log n).
double assembly_fit(const Assembly& a, const DensityField& field);

}  // namespace hexcycle::surface
