#pragma once
// The JSON job: what to mesh, at which density, with which stage options, written where.
// The schema is documented in README.md ("Job files"); unknown keys and wrong types are
// errors naming their JSON path.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/shapes.h"

namespace hexcycle::io {

struct ComponentSpec {
  std::string name;
  std::string file;                   // resolved against the job file's folder; empty for a shape
  std::optional<ShapeParams> shape;   // a built-in shape instead of a file
  std::vector<int> groups;            // face groups to take from the file (empty: all)
};

struct AttractorSpec {
  std::string type = "point";  // "point" (centre, radius) or "box" (min, max)
  Vec3 a, b;                   // point: a = centre; box: a = min corner, b = max corner
  double radius = 0;
  double size = 1;             // target edge length inside
  double growth = 1.2;         // growth rate of the edge length outside (>= 1)
};

struct DensitySpec {
  std::string type = "keep";         // "keep" (input density, only self-intersections removed), "uniform",
                                     // or "input" (refined to the input's local edge length × scale)
  double size = 0;                   // background target edge length for "uniform"
  double scale = 1;                  // "input": factor on the input's mean edge length at each vertex
  std::map<int, double> group_size;  // per face group, overriding size
  std::vector<AttractorSpec> attractors;
};

struct SurfaceStageOptions {
  bool modify = true;  // false: the surface must already be all quads with simple chords (kept exactly)
  std::string sparsify = "auto";  // "auto", "always", "never": merge coplanar faces before refining
                                  // (surface/sparsify.h); auto: quad inputs with self-intersecting chords
  double plane_angle = 0.01;      // degrees: faces lie in one plane for sparsify when their normals differ less
  double sparsify_min_angle = 20; // degrees: sparsify makes no triangle angle below this
  double sparsify_tolerance = 0.25; // × target size: sparsify may move the surface this far (0: exactly)
  double sparsify_tolerance_alt = 0.4; // a second tolerance tried when curved regions were coarsened and the
                                       // median edge length came out below 0.8 × the target (0: none)
  double sparsify_min_angle_alt = 15;  // degrees: a second smallest angle tried when the edges still came out short
                                       // (median length / target below 0.8); 0: off
  double remesh = 0;              // × target size: the sparse triangles remeshed at this edge length (surface/remesh.h); 0: not
  std::vector<double> remesh_alt = {2.5, 3};  // such lengths tried when the edges still came out short (median length /
                                              // target below 0.8), each with sharp_angle and remesh_sharp_angle; empty: off
  double remesh_sharp_angle = 55; // degrees: the second sharp angle of those passes (a coarsely drawn circle's facets
                                  // meet at up to 51 degrees for seven segments)
  double sparsify_max_edge = 3;   // × target size: longest edge a removal that moves the surface makes
  double sharp_angle = 30;        // degrees: input edges bending more are feature lines when sparsify moves the surface
  std::string cancel = "collapse"; // kept density: "collapse" self-crossings first (surface/collapse.h) and double the
                                  // chords left (§3.1's template); "collapse_split": then §3.1 on all; "split": §3.1 only.
                                  // A failed hex stage tries the next of these.
  int smooth_sweeps = 10;         // sweeps of smoothing on the input of a refinement over a sparsified surface (0: none)
  std::string coarse = "auto";    // a sparsified surface's coarse quads: "split" (three per triangle, §3.4 step 1),
                                  // "pair" (triangles paired, surface/pair.h, when that refines with a coarse scheme),
                                  // "auto": both refined, the one whose edges fit the density better is used
  bool merge = true;              // the split's sparse triangles merged into convex coplanar polygons first (surface/merge.h)
  bool uniform = true;            // each refinement also lays out the chord-uniform one and keeps it when it fits
                                  // the density better (surface/refine.h)
  bool coarsen = true;            // when a sparsified surface's edges come out short, the split also coarsened by
                                  // chord collapses and refined (surface/coarsen.h), kept when it fits better
};

struct LoadStageOptions {
  bool fix_orientation = true;  // false: inconsistent orientation is an error
};

struct HexStageOptions {
  bool enabled = true;      // build hex meshes (false: surface analysis only)
  double sharp_angle = 30;  // degrees: an edge is sharp when its face normals differ by more
  int max_backtracks = 200; // scheme search budget
  int max_depth = 16;       // eliminations a backtrack can undo
  int sweeps = 40;          // Jacobi sweeps of each sheet's initial embedding
  int search_checks = 1000000;  // feasibility checks of the combinatorial scheme search (0: off)
  int lookahead_checks = 1000000;  // feasibility checks of the lookahead retry (hex/scheme.h; 0: no retry)
  bool smooth = true;       // untangle and smooth the interior points, boundary fixed
  int untangle_rounds = 60; // ε rounds of the untangling phase (hex/smooth.h; each up to 400 L-BFGS iterations)
  std::string pillow = "auto";  // "auto", "always", "never": a pillow layer under the surface (hex/mesh_component.h)
  double pillow_retry_sj = 0.1; // auto: a mesh whose smallest scaled Jacobian is below this is tried with a pillow
                                // layer too, the better kept (0: never)
  double valence_weight = 1;    // weight of the edge-valence term of the scheme score (0: geometry only)
  double valence_retry = 5;     // after a smoothing failure, the component again with this valence weight (0: none)
  double valence_retry_sj = 0.1;  // a mesh whose smallest scaled Jacobian is below this is made again with the
                                  // valence weight valence_retry, the better kept (0: never)
  std::string split = "auto";   // "auto", "never": §4 splits where no chord is attractive (hex/mesh_component.h)
};

struct OutputSpec {
  std::string directory = "out";               // resolved against the working directory
  std::vector<std::string> surface_formats{"obj"};  // "obj", "vtk"
  std::vector<std::string> hex_formats{"vtk"};      // "vtk", "vtu", "msh", "mesh"
  bool report = true;                          // write report.json
  bool timings = false;                        // put seconds per stage in report.json (not byte-stable)
  bool pictures = true;                        // PNG pictures per component and report.html
};

struct Job {
  std::string path;  // the job file ("" when built in code)
  std::string name = "job";
  std::vector<ComponentSpec> components;
  DensitySpec density;
  LoadStageOptions load;
  SurfaceStageOptions surface;
  HexStageOptions hex;
  OutputSpec output;
};

// Parses and checks a job document; `path` names it in errors and anchors relative file
// paths. Throws JobError(JSON path, problem). O(size).
Job parse_job(const std::string& text, const std::string& path);

// Applies `hexcycle mesh --set` settings "STAGE.KEY=VALUE" (an optional "stages." first) to
// job's stage options, checked as the job file's "stages" object is; VALUE is read as JSON
// (a number, true, false, "text"), and as a string when it is not JSON. Later settings of the
// same key win. Throws JobError naming the setting. O(total length).
void apply_stage_settings(Job& job, const std::vector<std::string>& settings);

// Reads the file and parses it. Throws InputError if unreadable, JobError if invalid.
Job load_job(const std::string& path);

}  // namespace hexcycle::io
