#pragma once
// A coarse quad mesh from a triangle mesh by pairing triangles (not in the paper; the
// alternative to §3.4 step 1's split of each triangle into three quads for a refinement's coarse
// mesh). The split halves every side and adds spokes of about 0.29 × the side to the centre, so
// a chord left whole has edges of 0.29 and 0.5 × the triangle's side and a refined one at most
// 0.15 ×: a triangle mesh whose triangles are bounded by a part's small features refines to
// edges much shorter than asked. Pairing keeps the triangles' sides: two triangles across a
// common side become one quad.
//
// Method. Regions are the triangles joined across edges that are not feature edges (given, or
// bending more than sharp_angle_deg, or between face groups); a quad never spans a feature edge,
// so feature lines stay edges. A region can be paired only if it has an even number of
// triangles; the number of odd regions is even (the surface has an even number of triangles),
// and along a spanning tree of the regions' adjacency the odd ones are joined in pairs (a
// T-join): on each tree edge that joins an odd number of odd regions below it, the longest
// feature edge between the two regions gets a point at its midpoint, which adds one triangle to
// each side. Then a minimum-cost perfect matching (our b-matching solver, b = 1) pairs the
// triangles across non-feature edges. A pair's cost is the sum over its quad's four corners of
// 1 - sine of the corner angle; a pair whose corner at the common side reaches max_corner_deg
// (a quad nearly not convex) is not allowed, nor one whose triangles' normals differ by more
// than max_bend_deg (set it small for planar quads only), nor removing an edge at a vertex of
// degree 3. Two removed edges opposite at a vertex of degree 4 would leave it of degree 2:
// the more costly pair is forbidden and the matching solved again.
//
// The result is simple and 3-connected, or no result: a region without a perfect matching, or
// a quad mesh that is not simple and 3-connected, gives std::nullopt with the reason. Its chords
// may cross themselves (they are not the triangle vertices' rings of the split).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/surface_mesh.h"

namespace hexcycle::surface {

struct PairOptions {
  double sharp_angle_deg = kSharpAngleDeg;  // edges bending more than this (or between groups) are feature edges
  double max_corner_deg = 170;              // a pair's corners at the common side's ends stay below this
  double max_bend_deg = 180;                // a pair's triangles' normals differ at most this (small: planar quads only)
  int max_rounds = 50;                      // matchings solved for the degree-4 rule, per pairing
  std::size_t max_flip_trials = 2000;       // flips tried to leave fewer triangles alone (each solves a pairing),
  std::size_t max_flip_work = 4000000;      // and at most this many triangles over all those pairings
  double flip_angle_deg = 1;                // a flip only between triangles whose normals differ at most this
  double flip_min_angle_deg = 10;           // and only when no new triangle angle is smaller
};

struct PairStats {
  std::size_t triangles = 0;  // input
  std::size_t regions = 0, odd_regions = 0;
  std::size_t midpoints = 0;               // feature edges split for parity
  std::size_t alone = 0;                   // triangles left unpaired (the matching is maximum, not perfect)
  std::size_t lane_edges = 0;              // edges halved by the lanes between lone triangles
  std::size_t quads = 0;                   // output
  std::size_t rounds = 0;                  // matchings solved
  std::size_t flips = 0, flip_trials = 0;  // flips kept, flips tried
  double min_corner_sine = 1;              // over the output quads' corners
  double seconds = 0;
};

struct PairResult {
  SurfaceMesh mesh;                            // quads; vertices: the input's, then the midpoints
  std::vector<std::uint32_t> face_region;      // region of each quad
  std::vector<std::uint32_t> triangle_region;  // region of each input triangle (same numbering)
  std::vector<char> feature_edge;              // per edge of mesh: on a feature line (between regions or a feature edge)
  PairStats stats;
};

struct PairOutcome {
  std::optional<PairResult> result;
  std::string failure;  // why there is no result
  PairStats stats;
};

// Pairs the triangles of a closed all-triangle surface. `feature_edge` (per edge of `tri`, may be
// empty) marks feature edges in addition to the sharp and group edges. Face groups are kept.
// O(n) plus the matching solver per pairing: one, a few more for the degree-4 rule, and up to
// max_flip_trials (at most max_flip_work / n) for the flips.
PairOutcome pair_triangles(const SurfaceMesh& tri, const std::vector<char>& feature_edge, const PairOptions& options = {});

}  // namespace hexcycle::surface
