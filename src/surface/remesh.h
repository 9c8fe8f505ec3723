#pragma once
// Remeshing the sparse triangles at a length made for the target size (ours, not in the paper).
//
// Why. The sparsification (sparsify.h) only removes input vertices. Where the input is about as
// fine as the target size (a Gmsh triangle surface of size 0.35 meshed at 0.3), it keeps most of
// them: those on a coarsely drawn circle are corners (each turns by more than the sharp angle),
// and the triangles next to them stay small. The split of such triangles (§3.4 step 1) halves
// their edges, and a refinement only adds points, so the edges come out about half the size.
//
// Method (isotropic remeshing in the manner of Botsch and Kobbelt, 2004, restricted to the
// input): every round splits the edges longer than 4/3 L at their midpoints, collapses those
// shorter than 4/5 L, flips edges towards degree 6 (4 on a feature line), then flips those whose
// opposite angles sum to more than pi (Delaunay), and moves every vertex half way to the mean of
// its neighbours in its tangent plane; every vertex then goes back onto the input: a vertex on a
// feature line onto the input's feature lines, any other onto the input's triangles of its
// region. L is `length` × the target size at the edge's midpoint. At the end, the vertices of
// triangles with an angle below repair_angle_deg are moved (a full, half or quarter step towards
// their neighbours' mean) when that raises the smallest angle around them, with the same checks.
//  - Vertices are corners (one or more than two feature edges, or two turning by more than
//    corner_angle_deg), on a feature line (two feature edges), or free. Corners never move. A
//    vertex on a line moves along it and collapses only along a feature edge; a free vertex
//    collapses onto any neighbour. So feature lines stay between the same corners, and regions
//    between feature lines stay regions.
//  - A collapse is taken only when the mesh stays simple (the two ends share exactly the two
//    opposite vertices, every vertex keeps degree 3 or more), no new edge is longer than 4/3 L,
//    and no triangle around it turns against its input normal or gets an angle below the
//    smaller of min_angle_deg and the smallest one there before, and the new triangles' centres
//    and sides' midpoints stay within tolerance × the target size of the input (a new feature
//    edge's midpoint of the input's feature lines). Flips and moves are checked the same way.
//    Without that bound a coarsely drawn circle would shrink to a triangle.
// The result replaces sparse.mesh, sparse.face_patch and sparse.feature_edge; the input data
// (input_triangles, input_patch, input_features) stay, so refine's points are put back as for a
// sparsification (project.h). Every output vertex lies on the input (to rounding).
#include <cstddef>
#include <functional>
#include <string>

#include "core/vec3.h"
#include "surface/sparsify.h"

namespace hexcycle::surface {

struct RemeshOptions {
  std::string name = "surface";  // names the component in errors
  double length = 2;             // × target size: the edge length aimed at
  int rounds = 8;
  double tolerance = 0.25;       // × target size: farthest a collapse, flip or move may take the surface from the input
  double min_angle_deg = 15;     // no operation makes a triangle angle below this (unless one was there)
  double corner_angle_deg = 60;  // a vertex on two feature edges turning by more is a corner
  double repair_angle_deg = 20;  // at the end, the vertices of triangles with a smaller angle are moved
                                 // when that raises the smallest angle around them (0: not)
};

struct RemeshStats {
  std::size_t vertices_before = 0, triangles_before = 0;
  std::size_t vertices = 0, triangles = 0;
  std::size_t corners = 0;  // vertices that never move
  std::size_t splits = 0, collapses = 0, flips = 0, moves = 0;
  std::size_t repairs = 0;   // moves that raised a small angle (repair_angle_deg)
  double min_angle_deg = 0;  // smallest triangle angle of the output
  double max_off_input = 0;  // largest distance of an output vertex from the input
  double seconds = 0;
};

// Remeshes sparse.mesh (a sparsification with approximation: its input data set) at
// options.length × target_size (see above). Throws MeshingError (stage "remesh") when `sparse`
// has no input data; std::logic_error naming the check when the output is not a closed simple
// genus-0 triangle mesh, a vertex is off the input, or a feature edge is not on a feature line.
// O(rounds · n · d²) plus the projections.
RemeshStats remesh_sparse(SparsifyResult& sparse, const std::function<double(const Vec3& p, int group)>& target_size,
                          const RemeshOptions& options = {});

}  // namespace hexcycle::surface
