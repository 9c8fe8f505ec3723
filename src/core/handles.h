#pragma once
// Cutting cycles of a solid with handles (issue 27, step 1): for the closed surface S of a
// solid M of genus g > 0, g simple, pairwise vertex-disjoint primal cycles that bound discs in
// M and whose classes are independent in H1(S), so that cutting M along g discs spanning them
// leaves a ball.
//
// Criterion (Alexander duality). Let N be the closure of R³ \ M. Mayer–Vietoris for
// S³ = M ∪ N gives H1(S) ≅ H1(M) ⊕ H1(N), so every class of H1(N) is a surface cycle pushed
// outward, and linking is a perfect pairing H1(M) × H1(N) → Z. Hence a surface cycle a is zero
// in H1(M) iff lk(a⁻, c⁺) = 0 for every surface cycle c, where a⁻ is a pushed slightly into M
// and c⁺ slightly out of it. With a tree-cotree basis c_1..c_2g of H1(S) and the 2g × 2g
// matrix L[i][j] = lk(c_i⁻, c_j⁺), the classes x (coordinates in that basis) that bound in M
// are the integer kernel {x : xᵀL = 0}, of rank g (checked; any other rank means the geometry
// is not an embedded surface at the push distance).
// Why that gives discs: g disjoint simple cycles whose classes are independent mod 2 cut S
// into a connected surface (a disconnected piece would make a subset of them sum to zero),
// which has χ = 2 − 2g and 2g boundary loops, hence is a sphere with 2g holes. If M is a solid
// torus (knotted or not), a simple cycle that is zero in H1(M) = π1(M) = Z bounds a disc
// (Dehn's lemma). For a handlebody of genus g ≥ 2 the test is necessary, not sufficient (π1(M)
// is free, not abelian): a cycle homologous to a meridian but winding around two handles in a
// commutator pattern passes it; short cycles (the ones chosen below) are plain meridians in
// practice. If M is no handlebody (a block with a knotted tunnel: its boundary torus bounds the
// knot's exterior, which has no cutting disc at all) the cycle returned is the knot's longitude,
// which bounds a Seifert surface, not a disc. So the disc step (issue 27, step 2) must confirm
// each disc geometrically and fail the component otherwise.
//
// Candidates (after Erickson–Whittlesey's greedy homology basis): round k = 1..g works on the
// graph without the vertices of the cycles already chosen (so the result is vertex-disjoint).
// From each root of a farthest-point sample (max_roots), a shortest-path tree by edge cost; each
// non-tree edge closes a loop through the root with class Φ(u) + φ(uv) − Φ(v); the cheapest
// loop whose class bounds in M and is independent mod 2 of the chosen ones, shortcut at the
// lowest common ancestor of its ends (a simple cycle, same class), is the root's candidate. Then
// the same from every vertex of the best candidate (at most max_roots), and the cheapest is
// taken. This is a heuristic: not guaranteed the cheapest meridian system.
#include <cstdint>
#include <span>
#include <vector>

#include "core/surface_mesh.h"
#include "core/vec3.h"

namespace hexcycle {

// A closed edge path: halfedges[i] runs from vertices[i] to vertices[(i + 1) % size]. Simple
// (no vertex twice) wherever this header returns one.
struct CuttingCycle {
  std::vector<VertexId> vertices;
  std::vector<HalfedgeId> halfedges;
  double cost = 0;  // the sum of the edge costs along it
};

// A tree-cotree basis of H1(S; Z): cycles[i] (2g simple cycles) and, per edge, the class of
// halfedge(e, 0) in that basis (the class of a cycle is the sum over its halfedges, twin(h)
// counting −class(h)).
struct HomologyBasis {
  std::size_t rank = 0;                  // 2g
  std::vector<CuttingCycle> cycles;      // cost: the number of edges
  std::vector<std::int64_t> edge_class;  // num_edges × rank, row-major

  // The class of a closed halfedge path in the basis (rank integers). O(|path| · rank).
  std::vector<std::int64_t> class_of(std::span<const HalfedgeId> path) const;
};

// Tree-cotree decomposition: breadth-first spanning tree from vertex 0, breadth-first dual
// spanning tree of the other edges from face 0; the 2g edges in neither close the basis
// cycles (shortcut at the tree's lowest common ancestor). Precondition: m connected
// (std::invalid_argument otherwise). O(n · g).
HomologyBasis homology_basis(const SurfaceMesh& m);

// Linking number of two disjoint closed polygons (each point once, the last joined to the
// first): the Gauss integral summed exactly over segment pairs as signed solid angles
// (Klenin–Langowski), rounded. Throws std::domain_error if the sum is farther than 0.1 from an
// integer, which means the polygons meet or nearly meet (polygons that meet may also happen
// to sum to an integer: disjointness is the caller's precondition). O(|a| · |b|).
long linking_number(std::span<const Vec3> a, std::span<const Vec3> b);

// The points of a vertex cycle pushed along the area-weighted vertex normals by `side` times
// the shortest edge at each vertex (side > 0: out of the solid, < 0: into it). Throws
// std::domain_error for a vertex with a zero normal. O(Σ degree).
std::vector<Vec3> push_off(const SurfaceMesh& m, std::span<const VertexId> cycle, double side);

// The basis and its linking matrix: what decides whether a cycle bounds in the solid.
struct SolidHomology {
  HomologyBasis basis;
  std::vector<long> linking;    // rank × rank, row-major: lk(c_i pushed in, c_j pushed out)
  std::size_t kernel_rank = 0;  // g for an embedded surface

  // Whether the closed halfedge path is zero in H1(solid) (its class x has xᵀL = 0). O(|path| · rank + rank²).
  bool bounds_in_solid(std::span<const HalfedgeId> path) const;
};

// homology_basis(m) and its linking matrix at push distance `push` (fraction of the local edge
// length). Throws std::runtime_error if the kernel rank is not g (a self-intersecting surface,
// or features thinner than the push). O(n · g + g² ℓ²) for basis cycles of ℓ edges.
SolidHomology solid_homology(const SurfaceMesh& m, double push = 0.1);

// The winding number of the closed oriented surface m around p (each face a fan of triangles
// about its first vertex; the signed solid angles summed, over 4π, rounded): 1 inside a solid
// bounded outward by m, 0 outside. Precondition: p is not on m. O(faces).
long winding_number(const SurfaceMesh& m, const Vec3& p);

struct CuttingOptions {
  std::size_t max_roots = 64;  // shortest-path trees per round (and again for the re-rooting); ≥ 1
  double push = 0.1;           // push distance of the linking test, fraction of the local edge length
};

// g cutting cycles of the solid bounded by m (none for genus 0), in the order chosen (cheapest
// first per round): simple, pairwise vertex-disjoint, zero in H1(solid), independent in H1(S).
// edge_cost: per edge, ≥ 0 and finite (empty: edge length; the hook for the §4.1 costs).
// Preconditions: m connected, closed, embedded. Throws std::invalid_argument for a cost vector
// of the wrong size or with a negative or non-finite entry, or max_roots == 0; std::runtime_error
// if no cycle of some round is found within the budget (the surface is too coarse for disjoint
// cycles: refine it) or the kernel rank is wrong. Deterministic.
// O(g · max_roots · (n log n + n · g)) after solid_homology.
std::vector<CuttingCycle> cutting_cycles(const SurfaceMesh& m, std::span<const double> edge_cost = {},
                                         const CuttingOptions& options = {});

}  // namespace hexcycle
