#pragma once
// The coarse meshes a sparsified surface may also be refined over, besides §3.4's split of its
// triangles (ours, not in the paper): the triangles merged into convex coplanar polygons
// (surface/merge.h) or paired into quads (surface/pair.h). Each is refined and put back on the
// input; the pipeline uses one only when its edges fit the density better and a coarse scheme
// search, capped because the split is there to fall back on, finds a scheme, so that Lemma 5
// still gives the hex stage an elimination order.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/surface_mesh.h"
#include "hex/scheme.h"
#include "io/job.h"
#include "surface/coarsen.h"
#include "surface/density.h"
#include "surface/merge.h"
#include "surface/refine.h"
#include "surface/sparsify.h"

namespace hexcycle::io {

// A coarse mesh other than the split of the sparse triangles, refined (and put back on the input).
struct CoarseCandidate {
  SurfaceMesh coarse;
  surface::RefineResult rr;
  hex::Scheme lemma5;
  nlohmann::json length;  // edge length / target
};

// A second way to the refined surface (the merged polygons, the second sparsification tolerance)
// is used when its mean |log(length / target)| is below this times the one it would replace.
inline constexpr double kClearGain = 0.95;

// The coarsened split and the passes of the surface stage with other sparsification options are
// used only when the smallest quad corner sine stays at least this times that of what they
// replace (fewer, larger coarse quads, looser approximations and thinner sparse triangles can
// turn sharper).
inline constexpr double kSineKept = 0.8;

// The refinement options of a job (stages.surface.uniform), and report.json's "uniform" entry of
// a refinement: whether the chord-uniform candidate was kept, both fits, and why not.
surface::RefineOptions refine_options(const Job& job, const std::string& name);
nlohmann::json uniform_summary(const surface::RefineStats& stats, const Job& job);

// Quantiles of edge length / local target size, the mean |log| of it and the fraction within
// 0.8–1.25, for the report. O(n log n).
nlohmann::json length_ratio_summary(const SurfaceMesh& m, const surface::DensityField& field);

// The sparse triangles merged into convex coplanar polygons (surface/merge.h), split into quads
// (§3.4 step 1) and refined: used when its edges fit the density better than `fit_to_beat` and
// its coarse mesh has a scheme (a search capped as for the pairs: the split is there).
// `triangles` is the sparse mesh, `sparse` its approximation data (null for an exact
// sparsification). The reason for no result is in report["unused"]. Throws MeshingError from
// the stages it runs.
std::optional<CoarseCandidate> refine_merged(const surface::MergeResult& merged, const SurfaceMesh& triangles,
                                             const surface::SparsifyResult* sparse, const surface::DensityField& field,
                                             const Job& job, const std::string& name, int group, double fit_to_beat,
                                             nlohmann::json& report);

// A refinement over the sparse triangles paired into quads (surface/pair.h) instead of split
// into three each: the pairs, the collapses of their self-crossings and §3.1 on the chords left
// (as for a quad surface kept at its density), then refine, put back on the input and a scheme
// of the coarse mesh. No result (the reason in report["unused"]) when the pairing fails, the
// refinement folds a quad when put back, its mean |log(edge length / target)| is not below
// fit_to_beat, or the coarse mesh has no scheme: without one, Lemma 5 gives no order for free.
std::optional<CoarseCandidate> refine_paired(const SurfaceMesh& triangles, const surface::SparsifyResult* sparse,
                                             const surface::DensityField& field, const Job& job, const std::string& name,
                                             int group, double fit_to_beat, nlohmann::json& report);

// A refinement over the split of the sparse triangles (`split`, quadrangulate's output over
// sparse.mesh) coarsened by chord collapses first (surface/coarsen.h), put back on the input:
// used when its edges fit the density better than fit_to_beat and its coarse mesh has a scheme
// (a capped search, as for the pairs). No result (the reason in report["unused"]) when no
// collapse is taken, the refinement folds a quad when put back, it fits no better or there is
// no scheme. Throws MeshingError from the stages it runs.
std::optional<CoarseCandidate> refine_coarsened(const SurfaceMesh& split, const surface::SparsifyResult& sparse,
                                                const surface::DensityField& field, const Job& job, const std::string& name,
                                                int group, double fit_to_beat, nlohmann::json& report);

}  // namespace hexcycle::io
