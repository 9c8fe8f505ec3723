#pragma once
// The pieces of the attempt ladders: a typed failure, and one alternative with its typed result
// and the reason it was taken or dropped. Each stage's ladder (surface_stage.h, hex_stage.h,
// component.h) lists its rungs in order in one place.
#include <optional>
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

// One alternative of a ladder: its name, its result (or failure) and why it was taken or not.
template <class Result>
struct Attempt {
  std::string name;
  std::optional<Result> result;
  std::optional<Failure> failure;
  bool taken = false;
  std::string reason;
};

}  // namespace hexcycle::pipeline
