#pragma once
// Internals shared by the collapses (surface/collapse.h) and the chord collapses
// (surface/coarsen.h): a quad soup over stable vertex ids that is rebuilt into a SurfaceMesh
// after each change, corner sines about the input's normal, and smoothing on the input.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/surface_mesh.h"
#include "surface/project.h"

namespace hexcycle::surface::detail {

using Quad = std::array<std::uint32_t, 4>;

// Quads over stable vertex ids (a merged vertex keeps one of its ids), with each quad's group
// and region. Vertices no quad uses are dropped when a SurfaceMesh is built.
struct QuadSoup {
  std::vector<Vec3> pos;
  std::vector<Quad> quads;
  std::vector<int> group;
  std::vector<std::uint32_t> region;
};

struct BuiltSoup {
  SurfaceMesh mesh;                   // faces in soup order
  std::vector<std::uint32_t> stable;  // mesh vertex -> stable id
  std::vector<std::uint32_t> local;   // stable id -> mesh vertex (UINT32_MAX when unused)
};

// The SurfaceMesh of a soup, vertices numbered by first use. Throws FormatError as
// SurfaceMesh::from_poly does. O(n).
BuiltSoup build_soup(const QuadSoup& s);

// Smallest corner sine of quad f of m about the normal of the input triangle nearest its
// centre in `region` (a corner that does not turn positively has a negative sine). O(1)
// projections.
double quad_corner_sine(const SurfaceMesh& m, FaceId f, const Projector& input, std::uint32_t region);

// `seeds` and the vertices within `steps` quads of them, seeds first. O(size of the rings).
std::vector<VertexId> quad_rings(const SurfaceMesh& m, const std::vector<VertexId>& seeds, int steps);

// The quads at any of `vs`, ascending. O(size).
std::vector<FaceId> faces_at(const SurfaceMesh& m, const std::vector<VertexId>& vs);

// `sweeps` sweeps over `vs` (in order; those with movable(v) false are skipped) moving each
// half way to the mean, over its quads (v, a, b, c), of a + c - b (where v completes the
// parallelogram) and onto the input in region(f) of its first quad; a move is kept when its
// quads' smallest corner sine stays at least the smaller of what it was and 0.5. Returns the
// moves kept. O(sweeps · size).
std::size_t smooth_on_input(SurfaceMesh& m, const std::vector<VertexId>& vs, const std::function<bool(VertexId)>& movable,
                            const std::function<std::uint32_t(FaceId)>& region, const Projector& input, int sweeps);

}  // namespace hexcycle::surface::detail
