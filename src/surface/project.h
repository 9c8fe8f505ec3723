#pragma once
// Closest points on a surface and on its feature lines, for the points of a refinement whose
// coarse mesh only approximates the input (sparsify with a tolerance): each new point is put
// back on the input surface, or on the input's feature line when it lies on a coarse feature edge.
#include <array>
#include <cstdint>
#include <vector>

#include "core/poly_mesh.h"
#include "core/surface_mesh.h"
#include "core/vec3.h"
#include "surface/sparsify.h"

namespace hexcycle::surface {

// The point of triangle (a, b, c) nearest to p (by regions of the triangle's Voronoi diagram).
// A degenerate triangle gives the nearest point of its sides. O(1).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// The point of segment a-b nearest to p. O(1).
Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b);

// A set of triangles and segments with a uniform grid of buckets over their bounding boxes.
class Projector {
 public:
  // The faces of `surface` (an n-gon as a fan from its first corner), each in region
  // face_region[f] (all 0 when empty), and the segments (feature lines). O(n) buckets for n
  // primitives.
  Projector(const PolyMesh& surface, const std::vector<std::uint32_t>& face_region,
            const std::vector<std::array<Vec3, 2>>& segments);

  // The nearest point to p of the triangles (`on_segments` false; of region `region` unless it
  // is kAnyRegion) or of the segments (true), and the normal of the triangle it lies on (the zero
  // vector for a segment). Precondition: at least one such primitive. O(primitives in the buckets
  // searched): rings of buckets around p until the nearest one found is nearer than the ring.
  static constexpr std::uint32_t kAnyRegion = UINT32_MAX;
  std::pair<Vec3, Vec3> nearest(const Vec3& p, bool on_segments, std::uint32_t region = kAnyRegion) const;

 private:
  struct Grid {
    Vec3 lo;
    double cell = 1;
    std::array<int, 3> n{1, 1, 1};
    std::vector<std::uint32_t> start, items;  // bucket b holds items[start[b] .. start[b+1])
  };
  void build(Grid& g, const std::vector<std::array<Vec3, 3>>& prims, int corners);
  std::pair<Vec3, std::uint32_t> search(const Grid& g, const std::vector<std::array<Vec3, 3>>& prims, bool segments,
                                        const Vec3& p, std::uint32_t region) const;

  std::vector<std::array<Vec3, 3>> tris_, segs_;  // a segment uses corners 0 and 1
  std::vector<std::uint32_t> tri_region_;
  Grid tri_grid_, seg_grid_;
};

struct ProjectStats {
  std::size_t moved = 0;            // points put back on the input
  std::size_t on_features = 0;      // of them, onto a feature line
  double max_move = 0;              // largest distance a point moved
  std::size_t folded_before = 0;    // quads with a corner not convex against the surface normal, before
  std::size_t folded_quads = 0;     // and afterwards
  std::size_t smoothing_moves = 0;  // accepted moves of the smoothing
  double min_corner_before = 0;     // smallest corner sine (turn about the surface normal) before the smoothing
  double min_corner_after = 0;      // and after it
};

// Where a coarse mesh over sparse.mesh lies on the input: the input region (sparse.input_patch
// id) of each coarse quad, whether each coarse edge lies on a feature line, and which coarse
// vertices are already on the input (a vertex of sparse.mesh at its position).
struct CoarseOnInput {
  std::vector<std::uint32_t> face_region;
  std::vector<char> feature_edge;
  std::vector<char> fixed;
};

// The CoarseOnInput of quadrangulate(polygons) (ids: the polygons' vertices, a midpoint per
// edge by edge id, then a centre per polygon; valence(f) quads per polygon f in face order): a
// quad lies in its polygon's region patch[f], the two halves of a feature edge (feature[e]) are
// feature edges, and the polygons' vertices are fixed. Throws std::logic_error when the id
// layout does not match. O(n).
CoarseOnInput quadrangulation_on_input(const SurfaceMesh& coarse, const SurfaceMesh& polygons,
                                       const std::vector<std::uint32_t>& patch, const std::vector<char>& feature);

// quadrangulation_on_input for the sparse triangles themselves (sparse.mesh, sparse.face_patch,
// sparse.feature_edge). O(n).
CoarseOnInput split_on_input(const SurfaceMesh& coarse, const SparsifyResult& sparse);

// A quad mesh that is its own input (for coarsen_chords or project_refinement on a surface that
// was not sparsified): its quads cut in two along v0-v2 are the input triangles, region[f] the
// region of face f, the edges between regions the feature lines, every vertex fixed. Throws
// std::logic_error when region has another size or a face is not a quad. O(n).
struct SelfInput {
  SparsifyResult sparse;  // input_triangles, input_patch and input_features set
  CoarseOnInput where;
};
SelfInput self_input(const SurfaceMesh& m, const std::vector<std::uint32_t>& region);

// Puts the points of `refined` that are not fixed coarse vertices back on the input (sparse's
// input triangles, regions and feature lines: a sparsification with approximation). `refined`
// is refine's output over `coarse` (ids: coarse vertices, subdivisions[e] points per coarse edge
// e by edge id, then the inner points; refined face f lies in coarse quad coarse_face[f], so in
// that quad's region). A point on a coarse feature edge, or a coarse vertex at one, goes onto
// the nearest feature line; every other point onto the nearest face of its region. Then
// `smooth_sweeps` sweeps of smoothing on the input move every such point that is not on a
// feature line half way to the mean, over its quads (v, a, b, c), of a + c - b (where v
// completes the parallelogram; a Laplacian mean would pull points towards high-valence
// vertices and shorten edges), and back onto the input. A move is kept when the smallest corner
// sine of its quads (the turn about the surface normal at each quad's centre) stays at least
// the smaller of what it was and 0.5. Counts the quads with a corner whose turn is not positive
// before (the layout's) and after. Throws std::logic_error when the sizes do not match.
// O((1 + smooth_sweeps) · n × primitives per bucket ring).
ProjectStats project_refinement(SurfaceMesh& refined, const std::vector<FaceId>& coarse_face, const SurfaceMesh& coarse,
                                const std::vector<std::int64_t>& subdivisions, const CoarseOnInput& where,
                                const SparsifyResult& sparse, int smooth_sweeps = 0);

}  // namespace hexcycle::surface
