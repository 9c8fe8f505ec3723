#pragma once
// The coarse meshes a sparsified surface may also be refined over, besides §3.4's split of its
// triangles (ours, not in the paper): the triangles merged into convex coplanar polygons
// (surface/merge.h), paired into quads (surface/pair.h), or the split coarsened by chord collapses
// (surface/coarsen.h). Each is refined and put back on the input; the surface stage uses one only
// when its edges fit the density better and a coarse scheme search, capped because the split is
// there to fall back on, finds a scheme, so that Lemma 5 still gives the hex stage an order.
#include <optional>
#include <string>

#include "core/surface_mesh.h"
#include "hex/scheme.h"
#include "pipeline/options.h"
#include "pipeline/surface_report.h"
#include "surface/density.h"
#include "surface/merge.h"
#include "surface/refine.h"
#include "surface/sparsify.h"

namespace hexcycle::pipeline {

// A coarse mesh other than the split of the sparse triangles, refined (and put back on the input).
struct CoarseCandidate {
  SurfaceMesh coarse;
  surface::RefineResult rr;
  hex::Scheme lemma5;
  LengthFit fit;
};

// What every candidate needs: the field, the stage's options, the scheme search of the hex stage
// (capped for the candidates) and the component's name.
struct CandidateContext {
  const surface::DensityField& field;
  const SurfaceOptions& options;
  const hex::SearchOptions& search;
  const std::string& name;
};

// A second way to the refined surface (the merged polygons, the second sparsification tolerance)
// is used when its mean |log(length / target)| is below this times the one it would replace.
inline constexpr double kClearGain = 0.95;

// The coarsened split and the passes of the surface stage with other sparsification options are
// used only when the smallest quad corner sine stays at least this times that of what they
// replace (fewer, larger coarse quads, looser approximations and thinner sparse triangles can
// turn sharper).
inline constexpr double kSineKept = 0.8;

// The refinement options of the stage (SurfaceOptions::uniform) for `name`. O(1).
surface::RefineOptions refine_options(const SurfaceOptions& options, const std::string& name);

// Lemma 5: an elimination order of the refined mesh rr.mesh — the refinement's curves in
// reverse insertion order (Scheme::inserted of them), completed by a perfect scheme of `coarse`
// found by the combinatorial search (cheap on a coarse mesh). If that search fails (logged, and
// in *report), the coarse chords follow in id order; the order also carries `coarse` and the
// coarse quad of every refined quad, so that the hex stage can peel the curves and glue any
// complex of the coarse mesh (hex::lemma5_complex). O(search on coarse + size of coarse).
// `warn`: log a missing coarse scheme as a warning (false: at debug level).
hex::Scheme lemma5_scheme(const SurfaceMesh& coarse, const surface::RefineResult& rr, const hex::SearchOptions& search,
                          const std::string& name, CoarseSchemeReport* report, bool warn = true);

// The sparse triangles merged into convex coplanar polygons (surface/merge.h), split into quads
// (§3.4 step 1) and refined: used when its edges fit the density better than `fit_to_beat` and
// its coarse mesh has a scheme. `triangles` is the sparse mesh, `sparse` its approximation data
// (null for an exact sparsification). The reason for no result is in report.unused. Throws
// MeshingError from the stages it runs.
std::optional<CoarseCandidate> refine_merged(const surface::MergeResult& merged, const SurfaceMesh& triangles,
                                             const surface::SparsifyResult* sparse, const CandidateContext& ctx,
                                             double fit_to_beat, CandidateReport& report);

// A refinement over the sparse triangles paired into quads (surface/pair.h) instead of split
// into three each: the pairs, the collapses of their self-crossings and §3.1 on the chords left
// (as for a quad surface kept at its density), then refine, put back on the input and a scheme
// of the coarse mesh. No result (the reason in report.candidate.unused) when the pairing fails,
// the refinement folds a quad when put back, its mean |log(edge length / target)| is not below
// fit_to_beat, or the coarse mesh has no scheme: without one, Lemma 5 gives no order for free.
// `sharp_angle` is the one of the pairs' feature edges and collapses (the pass's own).
std::optional<CoarseCandidate> refine_paired(const SurfaceMesh& triangles, const surface::SparsifyResult* sparse,
                                             const CandidateContext& ctx, double sharp_angle, double fit_to_beat,
                                             PairReport& report);

// A refinement over the split of the sparse triangles (`split`, quadrangulate's output over
// sparse.mesh) coarsened by chord collapses first (surface/coarsen.h), put back on the input:
// used when its edges fit the density better than fit_to_beat and its coarse mesh has a scheme.
// No result (the reason in report.candidate.unused) when no collapse is taken, the refinement
// folds a quad when put back, it fits no better or there is no scheme. Throws MeshingError from
// the stages it runs.
std::optional<CoarseCandidate> refine_coarsened(const SurfaceMesh& split, const surface::SparsifyResult& sparse,
                                                const CandidateContext& ctx, double fit_to_beat, CoarsenReport& report);

}  // namespace hexcycle::pipeline
