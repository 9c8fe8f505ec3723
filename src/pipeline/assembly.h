#pragma once
// The driver of an assembly (several regions sharing faces, §3.3): the surface steps run once
// on the whole assembly, so both sides of every interface stay the same faces, then every
// region goes through the component driver with its surface kept, and the regions' hex meshes
// are glued into one conforming mesh. The steps, in order:
//   1. polygons: when a face is no quad or a region has an odd number of quads, every face is
//      split into quads at its edge midpoints (surface/assembly_refine.h);
//   2. cancel: when a region has a self-intersecting chord, first the component path's diagonal
//      collapses on the faces no other region touches (interfaces frozen), then §3.1 across the
//      regions for what is left (surface/assembly_cancel.h: every face split in four, the
//      template where a chord of some region crosses itself, closed over the regions it joins
//      chords of);
//   3. refine: a density other than keep or input, as a ladder of two rungs: "bmatching" (§3.3,
//      surface/assembly_bmatch.h: one b-matching over the whole assembly at half the density,
//      doubled, one parity per chord class, every face laid out once by its four numbers and
//      every region checked), else "chord_classes" (each chord class, chords joined across the
//      regions, one segment count near the median of its edges' length / target, every quad the
//      grid of its two classes' counts). On a uniform density both are made and the b-matching
//      is kept only when it fits the size better (mean |log(length / size)| over the edges), so
//      a uniform size never does worse than the chord classes; on a graded one it is kept
//      whenever it passes its checks. The rung and the reason for a fallback are reported;
//   4. per region: run_component with stages.surface.modify false and the density kept;
//   5. glue: the regions' points on their surfaces are the assembly's points; the glued mesh is
//      checked (check_glued) before it is returned.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/assembly.h"
#include "hex/hex_mesh.h"
#include "hex/quality.h"
#include "pipeline/component.h"
#include "pipeline/options.h"
#include "surface/assembly_bmatch.h"
#include "surface/assembly_refine.h"

namespace hexcycle::pipeline {

struct AssemblyStepsReport {
  std::size_t faces_in = 0, interface_faces_in = 0, branching_edges_in = 0;
  bool polygons_split = false;  // step 1 ran
  // Step 1's way: "parity" (§3.3's GF(2) phase, surface/assembly_refine.h) or "all" (every face
  // into its n quads), and why the parity split was not used ("" when it was).
  std::string polygon_split = "", parity_unused = "";
  surface::ParitySplitStats parity;
  std::size_t parity_patches = 0, parity_branching_unknowns = 0;
  std::size_t self_intersecting = 0;                  // chords over all regions before step 2
  std::size_t collapses = 0;                          // step 2's diagonal collapses away from the interfaces
  std::size_t self_intersecting_after_collapses = 0;  // chords over all regions after them
  std::size_t cancel_templates = 0;                   // step 2's templates
  std::size_t cancel_templates_initial = 0;           // of those, at self-crossings of the input
  std::size_t cancel_rounds = 0;                      // the closure's rounds that added templates
  std::size_t chord_classes = 0;                      // step 3's classes (chords joined across the regions)
  int min_count = 1, max_count = 1;                   // step 3's segment counts per class
  // Step 3's rung: "bmatching", "chord_classes" or "none" (density keep or input), and why the
  // b-matching rung was not used ("" when it was or none ran).
  std::string refine_rung = "none", refine_fallback = "";
  surface::AssemblyRefineStats bmatching;           // the b-matching rung's figures (when it ran)
  double fit_bmatching = 0, fit_chord_classes = 0;  // mean |log(length / size)| of each rung's edges (0: not made)
  std::size_t regions_with_handles = 0;             // regions of genus > 0
  std::size_t handle_parity_doubled = 0;            // step 3b's chord classes doubled
  bool handle_parity_all_doubled = false;           // step 3b doubled every class
  std::size_t quads = 0, interface_quads = 0, branching_edges = 0;  // of the final assembly
};

struct AssemblyResult {
  Assembly final;  // the final quads (each region's surface, interfaces once)
  AssemblyStepsReport steps;
  std::vector<ComponentResult> regions;        // per region, in Assembly::regions order
  std::optional<hex::HexMesh> mesh;            // the glued mesh, when every region meshed
  std::optional<hex::QualitySummary> quality;  // of the glued mesh
  std::size_t failed = 0;                      // regions that failed (all of them when a step failed)
  std::optional<Failure> failure;              // a step of the whole assembly that failed (§3.1's closure)
};

// Runs the steps above on `a` (oriented: orient_assembly) read from `source`. Throws
// InputError naming `source` and the region for what no step can repair (a region not a ball,
// not 3-connected, an output above the limits) and std::logic_error when the glued mesh fails a
// check. A region that fails to mesh is reported (failed) and the others go on.
// O(steps + Σ regions' component costs).
AssemblyResult mesh_assembly(const Assembly& a, const std::string& source, const Options& options);

// The checks of a glued mesh: every hex face in one or two hexes; the faces in one hex are
// exactly the assembly's outer faces (as point sets); each interface face is a face of one hex
// of each of its two regions; no point unused. Throws std::logic_error naming the failed check.
// O(n log n).
void check_glued(const Assembly& a, const hex::HexMesh& mesh, const std::vector<std::int32_t>& hex_region);

}  // namespace hexcycle::pipeline
