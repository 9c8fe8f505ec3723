#pragma once
// What the surface stage did, typed: one record per step that ran (a step that did not run is
// nullopt), the alternatives it tried and why each was used or not. io/report_json.cpp writes it
// as report.json's "surface" entry; nothing here is read back to decide.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/surface_mesh.h"
#include "surface/cancel.h"
#include "surface/coarsen.h"
#include "surface/collapse.h"
#include "surface/density.h"
#include "surface/merge.h"
#include "surface/pair.h"
#include "surface/project.h"
#include "surface/quadrangulate.h"
#include "surface/refine.h"
#include "surface/remesh.h"
#include "surface/sparsify.h"

namespace hexcycle::pipeline {

// Counts of a surface's chords. O(n).
struct ChordCounts {
  std::size_t count = 0, self_intersecting = 0, crossing_pairs = 0, min_length = 0, max_length = 0;
};
ChordCounts chord_counts(const SurfaceMesh& mesh);

// Edge length divided by the local target size: quantiles, mean |log| and the fraction within
// 0.8–1.25. O(n log n).
struct LengthFit {
  double min = 0, p10 = 0, median = 0, p90 = 0, max = 0, mean_abs_log = 0, in_band = 0;
};
LengthFit length_fit(const SurfaceMesh& mesh, const surface::DensityField& field);

// The smallest sine of a quad corner angle, negative where a corner turns against its quad's
// (Newell) normal. O(n).
double min_corner_sine(const SurfaceMesh& mesh);

// The combinatorial search for a scheme of a refinement's coarse mesh (Lemma 5).
struct CoarseSchemeReport {
  bool found = false;
  std::size_t states = 0;
  std::string reason;  // why none was found
};

// A refinement with the option that decides its "uniform" entry.
struct RefineReport {
  surface::RefineStats stats;
  bool uniform_option = true;  // SurfaceOptions::uniform
};

// The refinement of a coarse mesh other than the split (merged, paired, coarsened): the steps
// that ran and why it is not used.
struct CandidateReport {
  std::optional<RefineReport> refine;
  std::optional<surface::ProjectStats> project;
  std::optional<LengthFit> fit;
  std::optional<CoarseSchemeReport> coarse_scheme;
  std::string unused;  // why not used ("" when used or not decided)
};

struct SparsifyReport {
  bool used = false;
  surface::SparsifyStats stats;          // triangles, vertices and smallest angle after the remeshing when it ran
  std::size_t coarse_quads = 0;          // 3 per sparse triangle
  std::size_t coarse_quads_without = 0;  // without sparsifying (0: not counted)
  std::string approximation_refused;     // why the approximate sparsification was not used
};

struct RemeshReport {
  double length = 0;
  surface::RemeshStats stats;
};

struct CancelReport {
  surface::CancelStats stats;
  bool only_self_intersecting = false;
};

struct MergeReport {
  surface::MergeStats stats;
  bool used = false;
  std::optional<double> unmerged_fit;  // mean |log| of the split it replaced
  CandidateReport candidate;           // unused: also "no merge keeps every chord simple", or what replaced it
};

struct PairReport {
  std::optional<surface::PairStats> stats;
  std::optional<surface::CollapseStats> collapse;
  std::optional<surface::CancelStats> cancel;
  std::optional<surface::CoarsenStats> coarsen;
  CandidateReport candidate;
};

// Which coarse mesh the refinement is over.
enum class CoarseChoice : std::uint8_t { split, merged, pair, coarsened };
const char* to_string(CoarseChoice c);

struct CoarseChoiceReport {
  double split_fit = 0;
  std::optional<double> merged_fit, pair_fit;
  CoarseChoice used = CoarseChoice::split;
};

struct CoarsenReport {
  std::optional<surface::CoarsenStats> stats;
  CandidateReport candidate;
  std::optional<double> refined_min_corner_sine, replaced_min_corner_sine;
  bool used = false;
  std::optional<double> replaced_fit;
};

// A pass of the surface stage with other sparsification options (pipeline/surface_stage.h).
struct AlternativeReport {
  std::string key;                                                  // "tolerance_alt", "min_angle_alt", "remesh_alt_<k>"
  std::optional<double> tolerance, min_angle, length, sharp_angle;  // the options it changed
  bool used = false;
  double first_fit = 0, first_min_corner_sine = 0;  // of what it would replace
  std::optional<double> fit, min_corner_sine;
  std::string unused;
};

// One pass of the surface stage: every step that ran, in order.
struct SurfaceReport {
  std::optional<RemeshReport> remesh;
  std::optional<SparsifyReport> sparsify;
  std::optional<surface::QuadrangulateStats> quadrangulate;
  std::optional<ChordCounts> chords_before;  // of a quadrangulated input (a quad input's are the input's)
  std::optional<surface::CollapseStats> collapse;
  std::optional<CancelReport> cancel;
  std::optional<RefineReport> refine;
  std::optional<surface::ProjectStats> project;
  std::optional<CoarseSchemeReport> coarse_scheme;
  std::optional<LengthFit> fit;
  std::optional<MergeReport> merge;
  std::optional<CoarseChoiceReport> coarse;
  std::optional<PairReport> pair;
  std::optional<CoarsenReport> coarsen;
  std::vector<AlternativeReport> alternatives;  // the passes with other options, in the order tried
};

}  // namespace hexcycle::pipeline
