#pragma once
// The driver of one closed surface component: checks → surface stage → hex stage, with the
// cancel ladder around them. A quad surface kept at its density whose hex stage fails after
// diagonal collapses (CancelMode::collapse) is made again with the next mode of kCancelLadder in
// component.cpp: collapse → collapse_split (§3.1 on the collapsed surface; skipped when §3.1
// cancelled nothing there) → split (§3.1 on the input). Each failed attempt is kept in the result.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/surface_mesh.h"
#include "pipeline/failure.h"
#include "pipeline/hex_stage.h"
#include "pipeline/options.h"
#include "pipeline/surface_stage.h"

namespace hexcycle::pipeline {

// Where a component comes from, for messages and tags.
struct ComponentInfo {
  std::string name;                          // names it in logs and failures
  std::string source;                        // the file it was read from (InputError names it)
  std::span<const std::uint32_t> face_line;  // source line of each face (0: unknown), may be empty
  int group = 0;                             // hex_group of its hexes
};

struct InputFacts {
  std::size_t vertices = 0, edges = 0, faces = 0;
  long euler_characteristic = 0, genus = 0;
};

// A failed attempt of the cancel ladder: its mode, its collapses and why its hex stage failed.
struct CancelAttempt {
  CancelMode mode = CancelMode::collapse;
  surface::CollapseStats collapse;
  Failure failure;
  std::string hint;
};

enum class ComponentStatus : std::uint8_t { surface_ok, meshed, failed };
const char* to_string(ComponentStatus s);

// A solid with handles (genus g > 0): the cutting cycles and discs it was meshed with
// (hex/handle_cut.h); the hex stage ran on the ball.
struct HandleReport {
  long genus = 0;
  struct Cycle {
    double cost = 0;       // Σ of the §4.1 edge costs along it
    hex::HandleDisc disc;  // its length is disc.boundary
  };
  std::vector<Cycle> cycles;
  std::size_t ball_quads = 0;             // of the cut-open surface with both copies of every disc
  std::size_t parity_doubled_chords = 0;  // chords doubled to make the cycles and the quad count even
  std::size_t parity_quads_before = 0;    // the surface's quads before that
  double seconds = 0;                     // finding the cycles, the parity fix and cutting
};

struct ComponentResult {
  InputFacts input;
  std::optional<ChordCounts> chords_before;  // of the input (quad input) or of its quadrangulation
  SurfaceStageResult surface;                // of the last attempt
  std::optional<ChordCounts> chords;         // of the final surface (when the surface stage succeeded)
  std::optional<HexStageResult> hex;         // when the hex stage ran (its mesh or its failure)
  std::optional<HandleReport> handles;       // genus > 0: how the solid was cut into a ball
  ComponentStatus status = ComponentStatus::surface_ok;
  std::optional<Failure> failure;              // of the surface or hex stage, when status is failed
  std::string hint;                            // what the user may do about the failure
  std::vector<CancelAttempt> cancel_attempts;  // failed attempts before the last, in order
};

// The checks run_component makes before any stage (below), without running one: a job checks
// every component so before it meshes the first. O(n · attractors).
void check_component(const SurfaceMesh& mesh, const ComponentInfo& info, const Options& options);

// Runs the checks and stages on `mesh` (closed, manifold, oriented outward). Throws InputError
// naming info.source for what the stages cannot (or, with SurfaceOptions::modify false, may not)
// repair: genus > 0 where the surface must change (polygons, or a density other than keep:
// those stages need a ball), a non-simple surface, faces that are not quads, an odd quad count, a
// surface not 3-connected, self-intersecting chords, an estimated output above options.limits
// (limits.h); JobError for a density other than keep with modify false. A stage's failure is
// returned (status failed).
ComponentResult run_component(const SurfaceMesh& mesh, const ComponentInfo& info, const Options& options);

}  // namespace hexcycle::pipeline
