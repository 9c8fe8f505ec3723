#pragma once
// §3.2: refinement of a coarse quad mesh without self-intersecting chords to a density field,
// keeping every chord simple: b-matching model (§3.2.1), decomposition into cycles and paths
// (§3.2.2), layout as a cycle arrangement and its dual (§3.2.3), the guarantees of Lemmas 3–4
// checked on the output, and the elimination order of Lemma 5.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/surface_mesh.h"
#include "surface/density.h"

namespace hexcycle::surface {

struct RefineOptions {
  std::string name = "surface";           // names the component in errors
  std::int64_t cost_weight = 1000;        // cost of one segment of deviation on an edge with target 1 segment
  bool freeze = true;                     // a chord that deviates less from the field unrefined is not refined (refine_model.cpp)
  double upper_factor = 3;                // upper bound: max(lower + 2, ceil(upper_factor * target segments))
  std::size_t max_straight_retries = 64;  // solves with more chords copied twice, against straight corners (refine.cpp)
  bool fallback = true;                   // if the general layout fails a check, lay out a chord-uniform refinement
  // On a uniform field, also lay out the chord-uniform refinement and keep it when it fits the
  // field better (see refine below).
  bool uniform_candidate = true;
  bool check = true;  // run the Lemma 3–4 checks on the output (throws std::logic_error if broken)
};

// Lemma 5: an elimination order of the refined mesh's chords, each named by one of its edges as
// the two refined-mesh vertex ids. The first `inserted` chords are the cycles and paths of the
// layout in reverse insertion order; the rest are the coarse mesh's chords (by coarse chord id —
// not yet a searched perfect scheme of the coarse mesh).
struct EliminationOrder {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> chords;
  std::size_t inserted = 0;
};

struct RefineStats {
  double seconds_model = 0, seconds_matching = 0, seconds_decomposition = 0, seconds_layout = 0, seconds_checks = 0;
  std::size_t coarse_quads = 0, quads = 0;
  std::size_t chords_frozen = 0;  // coarse chords with every edge fixed to 0
  std::int64_t matching_cost = 0;
  std::size_t canonical_cycles = 0;  // first-rule cycles (copies of coarse chords), with multiplicity
  std::size_t turning_cycles = 0;    // other cycles, with multiplicity
  std::size_t paths = 0;             // paths of multiplicity two (each one closed curve), with multiplicity
  std::size_t turns = 0;             // turns in the inserted cycles (paths are split at theirs)
  std::size_t path_splits = 0;       // cuts of turning paths at their turns (§3.2.3)
  std::size_t straight_retries = 0;  // chords given two copies against a straight corner, each a new solve
  bool fallback_used = false;        // the chord-uniform layout replaced the general one
  std::string fallback_reason;       // the check the general layout failed
  // The chord-uniform candidate (RefineOptions::uniform_candidate): whether it was kept, and both
  // fits (mean |log(length / target)| over the refined edges; 0 when not laid out).
  bool uniform_used = false;
  double general_fit = 0, uniform_fit = 0;
  std::string uniform_unused;  // why the candidate was not kept or not tried ("" when kept)
};

struct RefineResult {
  SurfaceMesh mesh;                        // vertices 0..V-1 are the coarse vertices; then x_e points per coarse edge e
  std::vector<std::int64_t> subdivisions;  // x_e: points added on each coarse edge
  std::vector<FaceId> coarse_face;         // coarse quad of each refined quad
  EliminationOrder order;
  RefineStats stats;
};

// Refines `coarse` (closed, all quads, genus 0, simple, 3-connected, every chord simple) to
// `field`; field.keep returns the mesh unchanged. With uniform_candidate and a uniform field, the
// general layout is compared with the chord-uniform refinement (one segment count n per coarse
// chord, the n nearest the median of its edges' wanted segments in log scale; a grid in every
// coarse quad, only first-rule cycles), and the one with the smaller mean |log(length / target)|
// over its edges is returned. (Not on graded fields: a chord-uniform count cannot grade, and the
// mean over edges undercounts a region left too coarse, where the edges are few.) New vertices lie on the coarse quads (bilinear)
// and edges (linear), so coarse vertices and edges stay exactly. Throws MeshingError (stage
// "refine") on a bad input or an infeasible model, std::logic_error naming the broken guarantee.
// O(n log n) plus the b-matching solver.
RefineResult refine(const SurfaceMesh& coarse, const DensityField& field, const RefineOptions& options = {});

// The checks of Lemmas 3–4 on a refinement: refined simple, 3-connected, every chord simple,
// coarse vertices kept and every coarse edge e split into subdivisions[e] + 1 refined edges.
// Returns the first broken check, or "" . O(n) for bounded degree.
std::string check_refinement(const SurfaceMesh& coarse, const SurfaceMesh& refined,
                             const std::vector<std::int64_t>& subdivisions);

// The first refined quad corner at an added point (not a coarse vertex) whose two sides run on in a
// straight line, as "quad Q at vertex V", or "". No hexahedron with the surface's points fixed can
// have such a corner, so refine does not use a general layout that has one (the chord-uniform
// refinement, a grid in every coarse quad, has none unless a coarse quad is degenerate). O(n).
std::string find_straight_corner(const SurfaceMesh& coarse, const SurfaceMesh& refined);

}  // namespace hexcycle::surface
