#pragma once
// §3.4, last paragraph: sparsification. When the surface may change (a refinement replaces it
// anyway), the faces lying in one plane are assembled into large macro elements before step 1,
// so the coarse mesh M2 is small and free of self-intersecting chords.
//
// Method. Every face is triangulated (a quad along a diagonal whose two triangles face the
// quad's way, the shorter one when both do; an n-gon as a fan around its centroid). Then
// vertices that carry no geometry are removed, those with the shortest edge first:
//  - a flat vertex: no feature edge at u (an edge is a feature when its two triangles lie in
//    different face groups or their normals differ by more than plane_angle_deg);
//  - a crease vertex: exactly two feature edges u-a, u-b on a straight line; a-b becomes an edge.
// Corners (one or more than two feature edges, or a bent crease) are never removed. The hole
// (for a crease, each side of a-b) is filled, in its plane, with the triangulation of largest
// smallest angle (dynamic programming over the hole polygon); the removal is taken only when
// that angle is at least min(min_angle_deg, the smallest angle around u) and no new edge
// already exists. Every survivor keeps its position. Between rounds, Delaunay flips inside
// planes (never across a feature edge) improve the triangles. When the rounds stall, they run
// once more (a detour), removing only where the surface stays, with half the angle bound and
// then with the bound; while a triangle is below the bound and one of the detour's removed
// vertices lies in its plane inside its circumcircle, the one nearest the circumcentre (of the
// thinnest such triangle) is put back. The detour is kept when it ends with fewer vertices and
// no angle below 0.9 × min_angle_deg except at a corner where the stalled result had one as
// small, so planar faces can come down to their corners.
//
// Approximation (when `target_size` is set). Vertices on curved regions and on curved feature
// lines may go too. Feature edges are then fixed once on the input (its dihedral angle above
// sharp_angle_deg, or a group boundary) and carried along: a removed crease vertex's two
// feature edges become a-b. Such a removal is taken only when every removed input vertex stays
// within tolerance × target size of the output (each is kept under its nearest triangle and
// measured again when that triangle is replaced; a crease vertex also from its feature edge),
// every new edge is at most max_edge × the target size at its midpoint, no new edge bends
// by more than max_bend_deg against its neighbour across it (unless a feature edge), and the
// angle bound holds. Removals inside planes stay exact and unbounded. The surface then changes
// by up to the tolerance: refine's new points are put back on the input (surface/project.h).
//
// The output is a triangle mesh: the quadrangulation of step 1 turns it into quads whose chords
// run around the triangle mesh's vertices, all simple. Without approximation the surface is
// unchanged up to plane_angle_deg: planes stay planes, feature lines stay where they were, and
// curved regions keep every input vertex (their dihedral angles exceed it).
#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/angles.h"
#include "core/poly_mesh.h"
#include "core/surface_mesh.h"

namespace hexcycle::surface {

struct SparsifyOptions {
  std::string name = "surface";             // names the component in errors
  double plane_angle_deg = kPlaneAngleDeg;  // faces whose normals differ by at most this lie in one plane
  double min_angle_deg = 20;                // removals make no triangle angle below this (unless one was there)
  int max_rounds = 100;                     // rounds of removals and flips
  // Approximation (see above); off while target_size is empty.
  std::function<double(const Vec3& p, int group)> target_size;
  double tolerance = 0.5;                   // × target size: farthest a removed input vertex may lie from the output
  double max_edge = 3;                      // × target size at its midpoint: longest edge an approximating removal makes
  double sharp_angle_deg = kSharpAngleDeg;  // input edges with a larger dihedral angle (or between groups) are feature lines
  double max_bend_deg = 60;                 // largest angle between the normals across a new non-feature edge
};

struct SparsifyStats {
  std::size_t input_vertices = 0, input_faces = 0;
  std::size_t triangles_before = 0;                // after triangulating the input faces
  std::size_t vertices = 0, triangles = 0;         // output
  std::size_t removed = 0, flips = 0, rounds = 0;  // vertices removed
  std::size_t detour_removed = 0;                  // vertices fewer than where the greedy rounds stalled (0: no detour kept)
  std::size_t put_back = 0;                        // vertices the kept detour removed and put back
  double min_angle_deg = 0;                        // smallest triangle angle of the output
  double area_change = 0;                          // |area(out) - area(in)| / area(in)
  double volume_change = 0;                        // |volume(out) - volume(in)| / |volume(in)|
  std::size_t approximated = 0;                    // removals that moved the surface (approximation only)
  double max_deviation = 0;                        // largest distance of a removed input vertex from the output, as tracked
  double seconds = 0;
};

struct SparsifyResult {
  SurfaceMesh mesh;  // triangles; every vertex is an input vertex (or an n-gon's centroid), same position
  SparsifyStats stats;
  // With approximation: per edge of `mesh`, whether it lies on a feature line (1) or not; the
  // input's triangulation (before any removal) and its feature edges, for putting points back.
  // Regions are the parts between feature lines (face_patch per face of `mesh`, input_patch per
  // face of input_triangles).
  std::vector<char> feature_edge;
  std::vector<std::uint32_t> face_patch;
  PolyMesh input_triangles;
  std::vector<std::uint32_t> input_patch;
  std::vector<std::array<Vec3, 2>> input_features;
};

// Sparsifies one closed, oriented, genus-0 polygon surface (see above). Groups are kept (a group
// boundary is a feature line). Throws MeshingError (stage "sparsify") when the surface is not
// connected or not of genus 0; std::logic_error naming the check when the output is not a
// closed simple genus-0 triangle mesh. O(rounds · n · d²) for maximum degree d.
SparsifyResult sparsify(const SurfaceMesh& input, const SparsifyOptions& options = {});

}  // namespace hexcycle::surface
