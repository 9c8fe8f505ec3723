#pragma once
// Feature edges and the regions between them, as the collapses (surface/collapse.h) and the
// pairing of triangles (surface/pair.h) see a surface.
#include <cstdint>
#include <vector>

#include "core/surface_mesh.h"

namespace hexcycle::surface {

// Per edge: its two faces lie in different face groups or their normals (Newell's, of any
// polygon) differ by more than sharp_angle_deg: a feature edge. O(n).
std::vector<char> sharp_edges(const SurfaceMesh& m, double sharp_angle_deg);

// The region of each face: faces joined across edges that are not `sharp` (per edge), numbered
// from 0 in the order of their first face. O(n).
std::vector<std::uint32_t> face_regions(const SurfaceMesh& m, const std::vector<char>& sharp);

}  // namespace hexcycle::surface
