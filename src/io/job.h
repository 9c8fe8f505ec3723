#pragma once
// The JSON job: what to mesh, at which density, with which stage options, written where.
// The schema is documented in docs/jobs.md; unknown keys and wrong types are errors naming their
// JSON path.
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/shapes.h"
#include "pipeline/options.h"

namespace hexcycle::io {

struct ComponentSpec {
  std::string name;
  std::string file;                  // resolved against the job file's folder; empty for a shape
  std::optional<ShapeParams> shape;  // a built-in shape instead of a file
  std::vector<int> groups;           // face groups to take from the file (empty: all)
};

struct LoadStageOptions {
  bool fix_orientation = true;  // false: inconsistent orientation is an error
};

struct OutputSpec {
  std::string directory = "out";                    // resolved against the working directory
  std::vector<std::string> surface_formats{"obj"};  // "obj", "vtk"
  std::vector<std::string> hex_formats{"vtk"};      // "vtk", "vtu", "msh", "mesh"
  std::string hex_file;                             // every component's hexes in one file (format by extension), when none failed
  std::string surface_file;  // every final surface in one file (face group k + 1 for component k), when none failed
  bool report = true;        // write report.json
  bool timings = false;      // put seconds per stage in report.json (not byte-stable)
  bool pictures = true;      // PNG pictures per component and report.html
};

struct Job {
  std::string path;  // the job file ("" when built in code)
  std::string name = "job";
  std::vector<ComponentSpec> components;
  pipeline::Options options;  // "density" and "stages" (but "load")
  LoadStageOptions load;
  OutputSpec output;
};

// Parses and checks a job document; `path` names it in errors and anchors relative file
// paths. Throws JobError(JSON path, problem). O(size).
Job parse_job(const std::string& text, const std::string& path);

// Applies `--set KEY=VALUE` settings to the job: KEY is any job key as a dotted path
// (density.size, output.hex, components.0.file, stages.hex.pillow; a stage's key may leave out
// "stages."), VALUE is read as JSON (a number, true, false, [..], "text") and as a string when it
// is not JSON. The job is then checked as a job file is (a density.size needs density.type
// uniform); later settings of the same key win. Throws JobError naming the setting or the key.
// O(job size + total length).
void apply_settings(Job& job, const std::vector<std::string>& settings);
// The former name of apply_settings (it took stage keys only).
inline void apply_stage_settings(Job& job, const std::vector<std::string>& settings) { apply_settings(job, settings); }

// The job as a complete document: every key parse_job reads, each at its value (the defaults
// included), components' files as resolved; parse_job of it gives the same job. O(job size).
nlohmann::json job_to_json(const Job& job);

// The objects of a job document and the keys each may hold, as parse_job checks them: paths
// like "/stages/hex", "*" for every element of an array ("/components/*"). O(1).
struct JobObject {
  const char* path;
  std::vector<const char*> keys;
};
const std::vector<JobObject>& job_objects();

// Reads the file and parses it. Throws InputError if unreadable, JobError if invalid.
Job load_job(const std::string& path);

}  // namespace hexcycle::io
