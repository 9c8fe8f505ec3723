#pragma once
// A stage's failure as data, for the attempt ladders (surface_stage.h, hex_stage.h, component.h):
// each ladder lists its rungs in order in one place and records, per rung tried, its typed figures
// and why it was taken or dropped (AlternativeReport, CandidateReport, CancelAttempt, the hex
// stage's notes).
#include <string>

#include "core/errors.h"

namespace hexcycle::pipeline {

// A MeshingError as data: the stage, the whole message and its last part.
struct Failure {
  Stage stage = Stage::hex_scheme;
  std::string what;  // "component 'c', stage s: why"
  std::string why;

  static Failure of(const MeshingError& e) { return {e.stage(), e.what(), e.why()}; }
};

}  // namespace hexcycle::pipeline
