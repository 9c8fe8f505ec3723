#pragma once
// Coplanar triangles merged into convex polygons before §3.4's quadrangulation (ours, not in
// the paper). Step 1 splits an n-gon into n quads around its centre: a triangle's quads have
// two spokes of about 0.29 × its side, a larger convex polygon's spokes reach from its centre
// to its sides' midpoints. On a sparsified surface (surface/sparsify.h) a planar face is a fan
// of long triangles, so merging them gives the refinement coarse quads with longer sides; the
// chords of the quadrangulation still run around the polygon mesh's vertices, all simple.
//
// Method. A greedy over the edges between two triangles-or-polygons that lie in one plane
// (normals within plane_angle_deg, same face group, not a feature edge), best split first:
// the edge is removed when the merged polygon is convex with corners below max_corner_deg,
// repeats no vertex, shares at most one edge with each neighbour (so no vertex is left with
// degree 2, which would make two quads share two sides), and the smallest corner sine of its
// split quads at the points the split adds (side midpoints, centre) is at least the smaller of
// min_split_sine and that of the two polygons merged.
//
// Chords. quadrangulate() halves each side of a polygon, and the chord through the corner quads
// at the two ends of side h runs from the previous side to the next one and on along the side
// that follows at that vertex in the next polygon: the chords are the orbits of
// h -> next(twin(next(h))) on the polygons' halfedges, and one crosses itself exactly where it
// runs along two consecutive sides of one polygon. Around a triangle mesh's vertex these are the
// loops of §3.4, all simple. A single merge of two triangles joins the loops around the ends of
// the removed diagonal into one that crosses itself, so merges are taken first (above) and then,
// in rounds while a chord crosses itself, for each such chord the merged polygon with the most
// corners where it does is split back into its faces (past a work bound, every merged polygon
// with such a corner, or on such a chord when it has none; past a second bound, all of them).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/angles.h"
#include "core/surface_mesh.h"

namespace hexcycle::surface {

struct MergeOptions {
  double plane_angle_deg = kPlaneAngleDeg;  // faces whose normals differ by at most this lie in one plane
  double max_corner_deg = 170;              // every corner of a merged polygon stays below this
  double min_split_sine = 0.5;              // a merge may lower its split's smallest corner sine down to this
  std::size_t max_sides = 16;               // largest polygon made
  std::size_t gentle_work = 50'000'000;     // halfedges visited in rounds of splitting back one polygon per chord;
                                            // then each round splits back every polygon where a chord crosses itself
  std::size_t max_work = 200'000'000;       // past this, every merged polygon is split back (the input returned)
};

struct MergeStats {
  std::size_t faces_before = 0, polygons = 0, merges = 0;  // merges: kept
  std::size_t merges_first = 0;                            // taken before splitting back
  std::size_t split_back = 0;    // merged polygons split back into their faces because a chord crossed itself
  std::size_t split_rounds = 0;  // rounds of splitting back
  bool gave_up = false;          // max_work reached: every merge undone
  std::size_t max_sides = 0;
  double min_split_sine = 0;  // smallest corner sine of the output's split quads at added points
  double seconds = 0;
};

struct MergeResult {
  SurfaceMesh mesh;                    // same vertices (ids and positions); polygons in order of their first input face
  std::vector<std::uint32_t> polygon;  // per input face, the output face holding it
  std::vector<char> feature_edge;      // per output edge, the input's flag (empty when the input gave none)
  MergeStats stats;
};

// split_sine (surface/quadrangulate.h) of the convex polygon p with normal n around the mean of
// its vertices, as quadrangulate() splits it for more than three sides. O(|p|).
double polygon_split_sine(const std::vector<Vec3>& p, const Vec3& n);

// The number of quads of quadrangulate(polygons)'s split (with split_quads) through which one
// chord runs twice, counted without building the split: the corners (h, next(h)) of the
// polygons whose sides h and next(h) lie in one orbit of h -> next(twin(next(h))). 0 exactly
// when every chord of the split is simple. O(n).
std::size_t split_self_crossings(const SurfaceMesh& polygons);

// Merges coplanar faces of the closed, simple polygon surface `m` (see above); feature_edge
// (per edge of m, or empty) marks edges never removed. Deterministic: ties go to the smaller
// edge id. Throws std::logic_error naming the check when the output is not a valid mesh with
// the same vertices and Euler characteristic, or its split has a chord crossing itself. O(n log n) for bounded polygon size, plus
// O(n log n) per round of splitting back.
MergeResult merge_coplanar(const SurfaceMesh& m, const std::vector<char>& feature_edge, const MergeOptions& options = {});

}  // namespace hexcycle::surface
