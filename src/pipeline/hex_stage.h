#pragma once
// The hex stage of one component: hex::mesh_attempt on a ladder of alternatives, in this order
// (kFailureLadder in hex_stage.cpp; each rung only when every rung before it failed):
//   1. first         the job's options;
//   2. valence       when 1 failed in smoothing: the ladder again (without this rung) at the valence
//                    weight valence_retry, if larger — sheets that settle edge valences closer to
//                    their targets give a complex of their own;
//   3. lemma5_first  with a refinement's inserted curves, when the Lemma 5 complex was not the one
//                    that failed and the coarse mesh has a complex: that complex first;
//   4. no_split      when 1 made §4 splits: the whole component without them.
// Then, for quality: a mesh whose smallest scaled Jacobian is below valence_retry_sj (not itself
// from rung 2) is made again by the ladder at valence_retry, and the larger smallest kept (the
// first on a tie or when the retry fails). Last, hex::raise_smallest lifts the kept mesh's worst
// corners (not an alternative: the mesh's positions only).
#include <optional>
#include <string>

#include "core/surface_mesh.h"
#include "hex/mesh_component.h"
#include "pipeline/failure.h"
#include "pipeline/options.h"

namespace hexcycle::pipeline {

struct HexStageResult {
  std::optional<hex::MeshComponentResult> mesh;  // the kept attempt's
  std::optional<Failure> failure;                // when no rung meshed: the last failure, with those before
  // What the ladder did, for the report (empty: that rung did not mesh the kept result).
  std::string valence_retry;          // why the first attempt failed, when rung 2 meshed
  std::string lemma5_retry;           // why the attempts before failed, when rung 3 meshed
  std::string split_failure;          // why the attempts before failed, when rung 4 meshed
  std::string valence_quality;        // the retry for quality: what it gave, and whether kept
  double valence_quality_min_sj = 0;  // the first mesh's smallest scaled Jacobian, when the retry was made
  bool valence_quality_kept = false;
};

// Meshes `surface` (a closed all-quad genus-0 surface, simple and 3-connected) by the ladder
// above; `external` is the surface stage's Lemma 5 order, if any. options.mesh.component names the
// component in failures. Throws std::invalid_argument for a bad external scheme and
// std::logic_error for a broken combinatorial check (a bug). O(attempts · hex::mesh_attempt).
HexStageResult run_hex_stage(const SurfaceMesh& surface, const HexStageOptions& options,
                             const std::optional<hex::Scheme>& external);

}  // namespace hexcycle::pipeline
