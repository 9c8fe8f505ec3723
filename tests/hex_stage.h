#pragma once
// The hex stage as the pipeline runs it, for tests that mesh a surface directly.
#include <optional>

#include "core/errors.h"
#include "hex/mesh_component.h"
#include "pipeline/hex_stage.h"

namespace hexcycle::test {

// pipeline::run_hex_stage with one attempt's options `o` and the default retries (valence_retry
// as given); its failure thrown as the MeshingError it names.
inline hex::MeshComponentResult mesh_component(const SurfaceMesh& s, const hex::HexOptions& o,
                                               const std::optional<hex::Scheme>& external,
                                               double valence_retry = pipeline::HexStageOptions{}.valence_retry) {
  pipeline::HexStageOptions options;
  options.mesh = o;
  options.valence_retry = valence_retry;
  pipeline::HexStageResult r = pipeline::run_hex_stage(s, options, external);
  if (r.failure) throw MeshingError(o.component, r.failure->stage, r.failure->why);
  return std::move(*r.mesh);
}

}  // namespace hexcycle::test
