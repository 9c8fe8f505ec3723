#pragma once
// The largest output a job may ask for, checked on an estimate before the stages allocate for it
// (a size of 1e-9, or a vertex at 1e9 with a size of 0.3, grew the process until it was killed).
#include "core/surface_mesh.h"
#include "surface/density.h"

namespace hexcycle::pipeline {

struct Limits {
  double max_quads = 1e7;  // quads of a component's final surface (job "limits.max_quads", --max-quads)
  double max_hexes = 2e7;  // hexes of its mesh (job "limits.max_hexes", --max-hexes)
};

// What the stages will make of a component, estimated from the input alone.
struct SizeEstimate {
  double quads = 0;          // the final surface's quads
  double hexes = 0;          // its hex mesh's hexes
  double smallest_size = 0;  // the smallest target edge length at a face (0 at kept density)
};

// Kept density: the input's quads, times 4 when §3.1 will split them (`self_intersecting`), or
// the quads of its quadrangulation. A density field: Σ over faces of area / (target size at the
// face's centroid)². The hexes: quads^1.5 · volume / area^1.5, which is volume / size³ for a
// uniform size. O(faces · attractors).
SizeEstimate estimate_size(const SurfaceMesh& mesh, const surface::DensityField& field, bool self_intersecting);

}  // namespace hexcycle::pipeline
