#pragma once
// The typed options of the pipeline's stages: what a job's "density" and "stages" objects say,
// every default written once, here or in the option struct of the library stage it is passed to
// (hex::HexOptions and its parts). io/job.cpp fills them; docs/jobs.md lists the keys.
#include <cstdint>
#include <map>
#include <vector>

#include "core/angles.h"
#include "core/surface_mesh.h"
#include "hex/mesh_component.h"
#include "pipeline/limits.h"
#include "surface/density.h"
#include "surface/sparsify.h"

namespace hexcycle::pipeline {

enum class DensityType : std::uint8_t {
  keep,     // the input density: only self-intersections removed
  uniform,  // DensitySpec::size (per group, attractors)
  input,    // the input's own local edge length × DensitySpec::scale
};

struct DensitySpec {
  DensityType type = DensityType::keep;
  double size = 0;                   // uniform: background target edge length
  double scale = 1;                  // input: factor on the input's mean edge length at each vertex
  std::map<int, double> group_size;  // per face group, overriding the background
  std::vector<surface::Attractor> attractors;
};

// Before refining, coplanar faces merged into sparse triangles (surface/sparsify.h).
enum class SparsifyMode : std::uint8_t {
  automatic,  // a quad input with self-intersecting chords, or an input with other faces, when that
              // gives fewer coarse quads
  always,
  never,
};

// A quad surface kept at its density loses its self-crossings by (surface/collapse.h, §3.1):
enum class CancelMode : std::uint8_t {
  collapse,        // diagonal collapses, then §3.1's template doubles the chords left crossing themselves
  collapse_split,  // collapses, then §3.1 on all chords
  split,           // §3.1 only
};

// The coarse quads of a sparsified surface.
enum class CoarseMode : std::uint8_t {
  automatic,  // the split and the pairs refined, the better fit used
  split,      // three per triangle (§3.4 step 1)
  pair,       // triangles paired (surface/pair.h) whenever that refines with a coarse scheme
};

struct SurfaceOptions {
  bool modify = true;  // false: the surface must already be all quads with simple chords (kept exactly)
  SparsifyMode sparsify = SparsifyMode::automatic;
  double plane_angle = kPlaneAngleDeg;                                   // degrees (sparsify, merge, pairs)
  double sparsify_min_angle = surface::SparsifyOptions{}.min_angle_deg;  // degrees
  double sparsify_tolerance = 0.25;           // × target size: how far sparsify may move the surface (0: exactly)
  double sparsify_tolerance_alt = 0.4;        // tried when curved regions were coarsened and the edges came out short (0: none)
  double sparsify_min_angle_alt = 15;         // degrees: tried when the edges still came out short (0: none)
  double remesh = 0;                          // × target size: the sparse triangles remeshed at this length (0: not)
  std::vector<double> remesh_alt = {2.5, 3};  // lengths tried when the edges still came out short (empty: none)
  double remesh_sharp_angle = 55;             // degrees: the second sharp angle of those passes
  double sparsify_max_edge = surface::SparsifyOptions{}.max_edge;  // × target size
  double sharp_angle = kSharpAngleDeg;                             // degrees: feature lines when sparsify moves the surface
  CancelMode cancel = CancelMode::collapse;                        // a failed hex stage tries the next mode
  int smooth_sweeps = 10;  // smoothing sweeps on the input of a refinement of a sparsified surface
  CoarseMode coarse = CoarseMode::automatic;
  bool merge = true;    // the split's sparse triangles also merged into convex coplanar polygons (surface/merge.h)
  bool uniform = true;  // each refinement also lays out the chord-uniform one (surface/refine.h)
  bool coarsen = true;  // short edges: the split also coarsened by chord collapses (surface/coarsen.h)
};

struct HexStageOptions {
  bool enabled = true;            // false: surface analysis only
  hex::HexOptions mesh;           // one attempt (hex::mesh_attempt); component and group are set per component
  double valence_retry = 5;       // the valence weight of the retries (0: none)
  double valence_retry_sj = 0.1;  // a mesh whose smallest scaled Jacobian is below this is made again at
                                  // valence_retry, the better kept (0: never)
};

struct Options {
  DensitySpec density;
  SurfaceOptions surface;
  HexStageOptions hex;
  Limits limits;
};

const char* to_string(DensityType t);
const char* to_string(SparsifyMode m);
const char* to_string(CancelMode m);
const char* to_string(CoarseMode m);

// The density as the surface stage's field for one component: `input` (the component as loaded)
// is sampled for DensityType::input. O(#attractors), O(n) for input.
surface::DensityField density_field(const DensitySpec& spec, const SurfaceMesh& input);

}  // namespace hexcycle::pipeline
