#pragma once
// run_job(): the one library entry that `hexcycle run`, `hexcycle mesh` and the tests use.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hex/mesh_component.h"
#include "hex/quality.h"
#include "io/job.h"
#include "io/model.h"

namespace hexcycle::io {

// One component after the pipeline (pipeline/component.h), with its report entry.
struct ComponentOutcome {
  SurfaceMesh surface;                                   // the final quad surface (the hex mesh's boundary)
  std::optional<hex::MeshComponentResult> hex;           // when the hex stage ran and succeeded
  nlohmann::json json;                                   // the component's report entry
  bool failed = false;                                   // a stage failed (the stage and reason are in json)
  std::vector<std::pair<int, std::string>> group_names;  // the input's face group names, by tag
};

// pipeline::run_component on one loaded component and its report entry (seconds with
// `timings`); `group` tags its hexes. Throws InputError naming `source` for input no stage can
// (or, with stages.surface.modify false, may) repair. O(the stages).
ComponentOutcome process_component(const SurfaceComponent& component, const std::string& source, const pipeline::Options& options,
                                   int group, bool timings);

struct RunResult {
  nlohmann::json report;                       // what report.json holds
  std::size_t components = 0;                  // closed surface components processed
  std::size_t failed = 0;                      // components that failed to mesh (exit code 1)
  std::size_t quads = 0, hexes = 0;            // over all components
  std::optional<hex::QualitySummary> quality;  // of all hexes together, when every component meshed
  double load_seconds = 0, stages_seconds = 0, write_seconds = 0;
  double search_seconds = 0, build_seconds = 0, check_seconds = 0, smooth_seconds = 0;  // the hex stages'
  std::vector<std::string> written;                                                     // files written, in order
};

// Loads every component and checks it (closed, manifold, oriented outward, genus 0, simple),
// runs the pipeline on each (a component that fails is reported and the others go on), then
// writes what the job's output asks for: per component into output.directory, all components
// into output.hex_file / surface_file (only when none failed), report.json and report.html.
// Bad input throws InputError / JobError before the first file is written. O(n) per component
// plus the stages' costs.
RunResult run_job(const Job& job);

// `hexcycle mesh --json`'s summary of a run: quads, hexes, quality of all hexes, the components'
// entries, the assemblies' entries (when there are any), seconds per stage. O(components).
nlohmann::json mesh_summary(const RunResult& r, const std::string& file);

}  // namespace hexcycle::io
