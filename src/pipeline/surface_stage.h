#pragma once
// The surface stage of one component (§3.4 step 1, §3.1, §3.2): the input made an all-quad
// surface without self-intersecting chords at the density asked for. One pass is: sparsify
// (coplanar and, within a tolerance, curved regions merged into triangles; optionally remeshed)
// → quadrangulate → collapse self-crossings (kept density) → cancel (§3.1) → refine (§3.2) → put
// back on the input → the coarse candidates (merged, paired, coarsened: coarse_candidates.h) →
// the Lemma 5 order. Its ladders, in order:
//   * within a pass: the approximate sparsification, then the exact one when putting the
//     refinement back on the input folds a quad;
//   * after the first pass, when a sparsified surface's edges came out short (median length /
//     target below 0.8), passes with other options (alternative_ladder in surface_stage.cpp): the
//     second tolerance, the second smallest angle, then remeshing at each remesh_alt length with
//     the sharp angle and remesh_sharp_angle. Each is used when its edges fit the density better
//     than what it would replace and its smallest corner sine stays at least kSineKept × that one's.
#include <optional>
#include <string>

#include "core/surface_mesh.h"
#include "hex/scheme.h"
#include "pipeline/failure.h"
#include "pipeline/options.h"
#include "pipeline/surface_report.h"
#include "surface/density.h"

namespace hexcycle::pipeline {

// What the stage needs of the hex stage: whether an elimination order is wanted (Lemma 5), and
// the scheme search's budget (also the candidates' coarse scheme test).
struct SchemeNeeds {
  bool lemma5 = true;
  hex::SearchOptions search;
};

struct SurfaceStageResult {
  SurfaceMesh mesh;                   // the final quad surface; on failure, as far as the stage got
  std::optional<hex::Scheme> lemma5;  // the refinement's Lemma 5 order (SchemeNeeds::lemma5)
  SurfaceReport report;               // of the kept pass, with the alternatives tried
  std::optional<Failure> failure;     // a MeshingError of the first pass (the alternatives' are in the report)
};

// Runs the stage on `input` (closed, simple, oriented outward, genus 0) for `name`. A failure of
// a stage it runs is returned in `failure`; std::logic_error for a broken invariant.
// O(passes · (sparsify + refine + candidates)).
SurfaceStageResult run_surface_stage(const SurfaceMesh& input, const surface::DensityField& field, const SurfaceOptions& options,
                                     const SchemeNeeds& needs, const std::string& name);

}  // namespace hexcycle::pipeline
