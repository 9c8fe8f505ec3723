#pragma once
// §3.4 step 1: a closed polygon surface (triangles, quads, n-gons) to a coarse all-quad mesh M2.
#include <cstddef>
#include <string>
#include <vector>

#include "core/surface_mesh.h"

namespace hexcycle::surface {

struct QuadrangulateOptions {
  std::string name = "surface";   // names the component in errors
  bool split_quads = false;       // true: split even an all-quad input (each quad into four)
  bool shaped_triangles = false;  // true: a triangle's inner point is triangle_centre(), not its centroid
};

struct QuadrangulateStats {
  std::size_t input_faces = 0, input_triangles = 0, input_quads = 0, input_polygons = 0;  // polygons: > 4 sides
  std::size_t output_quads = 0;
  bool split = false;  // false: the input was all quads and is returned as it is
  double seconds = 0;
};

struct QuadrangulateResult {
  SurfaceMesh mesh;  // all quads; vertices 0..V-1 are the input vertices (same positions)
  QuadrangulateStats stats;
};

// The smallest sine of the corner angles, at the points the split adds (side midpoints and c),
// of the quads (p[k], midpoint of p[k]p[k+1], c, midpoint of p[k-1]p[k]) of polygon p; 0 when
// one of them does not turn positively about n. O(|p|).
double split_sine(const std::vector<Vec3>& p, const Vec3& c, const Vec3& n);

// The inner point of a triangle's three quads whose added corners (side midpoints, the point)
// are nearest to right angles (largest smallest sine), among
// the centroid, the incentre and points between them and the circumcentre (whose spokes meet the
// sides at right angles). In the triangle's plane. O(1).
Vec3 triangle_centre(const Vec3& a, const Vec3& b, const Vec3& c);

// An all-quad input is returned unchanged (unless split_quads). Otherwise every face with n
// sides becomes n quads (corner, side midpoint, face centroid, previous side midpoint): input
// vertices first, then one midpoint per input edge (by edge id), then one centroid per face (for a triangle with
// shaped_triangles, triangle_centre()); quads in face order, each face's quads from its first corner; groups are inherited.
// Throws MeshingError (stage "quadrangulate") if the surface is not connected, not of genus 0,
// or the quad mesh is not simple and 3-connected. O(n) for bounded degree.
QuadrangulateResult quadrangulate(const SurfaceMesh& input, const QuadrangulateOptions& options = {});

}  // namespace hexcycle::surface
