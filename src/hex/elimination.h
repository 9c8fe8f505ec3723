#pragma once
// Feasible elimination of a dual cycle (chord) and the sheet of hexahedra it removes (§2).
//
// Notation. A simple chord C crosses the halfedges h_0..h_{n-1} (Chord::crossed) and enters
// quad q_i = (l_i, r_i, r_{i+1}, l_{i+1}) through h_i = l_i -> r_i: travelling along C,
// from(h_i) is on the left and to(h_i) on the right. L = (l_i) and R = (r_i) are the two
// boundary walks of C's strip. Side::left is the set of faces off the strip on L's side.
//
// Eliminating C with the sheet on side A (a = A's walk, b = the other walk) contracts every
// crossed edge a_i b_i into b_i, drops the strip quads, and replaces every vertex v strictly
// inside A by a fresh vertex φ(v) (φ(a_i) = b_i). The removed sheet has one hexahedron per quad
// q of A: outer face q, inner face φ(q); the strip quads are the sheet's side walls.
//
// Feasibility (§2 (i)-(iii)), for the sheet on side A:
//  (i)   C is simple;
//  (ii)  A's dual graph is connected — equivalent, on a simple 3-connected sphere, to A's
//        boundary walk a being a simple cycle (tests check this against a breadth-first search);
//  (iii) the contracted graph is simple and 3-connected.
// No vertex lies on both walks (a ∩ b = ∅) once C is simple: drawn through the edge midpoints,
// C is a simple closed curve, every l_i lies on its left and every r_j on its right (Jordan).
// The construction above relies on it, so the local check still verifies it (Blocker::sides_touch)
// and the tests confirm it never fires.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/poly_mesh.h"
#include "core/surface_mesh.h"
#include "core/vec3.h"

namespace hexcycle::hex {

enum class Side : std::uint8_t { left = 0, right = 1 };
inline Side other(Side s) { return s == Side::left ? Side::right : Side::left; }
const char* side_name(Side s);

// Why an elimination is not feasible.
enum class Blocker : std::uint8_t {
  none,
  self_intersecting,   // (i) C passes some quad twice
  side_not_connected,  // (ii) the side's boundary walk repeats a vertex (or the side is empty)
  sides_touch,         // a vertex lies on both boundary walks (impossible for a simple chord; defensive)
  degenerate_face,     // a face would get a repeated vertex
  not_simple,          // (iii) the contraction creates a loop or parallel edges
  not_3connected,      // (iii) two faces would share two vertices not joined by a common edge
};
const char* blocker_name(Blocker b);

struct Feasibility {
  Blocker blocker = Blocker::none;
  std::string detail;  // what exactly fails, with vertex/face ids of the current surface
  bool feasible() const { return blocker == Blocker::none; }
};

// Area vector of quad f: half the cross product of its diagonals (well defined for a non-planar
// quad), and its direction. O(1).
Vec3 quad_area_normal(const SurfaceMesh& mesh, FaceId f);
Vec3 quad_normal(const SurfaceMesh& mesh, FaceId f);

// The vertex walk of one side of a chord's strip: from(h_i) for the left side, to(h_i) for
// the right one. O(|C|).
std::vector<VertexId> boundary_walk(const SurfaceMesh& mesh, const Chord& chord, Side side);

// Local feasibility of eliminating `chord` with the sheet on `side`: touches only the strip,
// the faces around its vertices and their vertices' faces. O(|C| · d² log(|C| d)) for maximum
// degree d around the strip. No throw.
Feasibility check_elimination(const SurfaceMesh& mesh, const Chord& chord, Side side);

// Reference check for the tests: (i), a breadth-first search of the side's dual graph for
// (ii), and the real contraction (contract_chord + SurfaceMesh::from_poly + check_topology) for
// (iii). It does not require a ∩ b = ∅. O(n) for bounded degree.
Feasibility check_elimination_full(const SurfaceMesh& mesh, const Chord& chord, Side side);

// Faces of one side of a simple chord's strip and the number of edge-connected components they
// form (the strip quads removed). O(n).
struct SideFaces {
  std::vector<FaceId> faces;  // ascending
  std::size_t components = 0;
};
SideFaces side_faces(const SurfaceMesh& mesh, const Chord& chord, Side side);

// side_faces(mesh, chord, side).faces.size() without listing, sorting or allocating per call:
// `mark` (all 0 on entry and on return, resized to the face count) and `queue` are the caller's
// scratch. O(side size + |C|).
std::size_t side_face_count(const SurfaceMesh& mesh, const Chord& chord, Side side, std::vector<char>& mark,
                            std::vector<FaceId>& queue);

// The face list after contracting every edge `chord` crosses (union-find over the crossed
// edges) and dropping the strip quads; points are the surviving vertex classes (position of the
// class's smallest vertex), numbered by smallest member. Faces keep their vertex order and may
// be degenerate (a repeated vertex). O(n α(n)).
PolyMesh contract_chord(const SurfaceMesh& mesh, const Chord& chord);

// The surface being peeled, with what the hex mesh needs to know about it.
struct PeelSurface {
  SurfaceMesh mesh;                        // current surface; positions = current embedding
  std::vector<std::uint32_t> global;       // hex-mesh point of each surface vertex
  std::vector<std::uint32_t> origin_face;  // original quad each face copies, same side order
};

// The chord of `original` that chord c of a peeled surface descends from: every face copies an
// original quad with the same side order (origin_face), so c's first crossed side names it. O(1).
std::uint32_t origin_chord(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& origin_face, const ChordSet& original,
                           const Chord& c);

// contract_chord with the faces' origins carried along: face j of `mesh` copies the original quad
// of the j-th face off the strip. The combinatorial step of an elimination (no fresh points, no
// sheet). O(n α(n)).
struct ContractedSurface {
  SurfaceMesh mesh;
  std::vector<std::uint32_t> origin_face;
};
ContractedSurface contract_with_origins(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& origin_face,
                                        const Chord& chord);

// A PeelSurface of an input surface: global ids = vertex ids, origin_face = face ids; the mesh
// is rebuilt so that halfedge(f) is the side from the face's first vertex. O(n).
PeelSurface make_peel_surface(const SurfaceMesh& mesh);

struct Sheet {
  PeelSurface next;                                 // the contracted surface
  std::vector<std::array<std::uint32_t, 8>> hexes;  // one per quad of side A, VTK order, global ids
  std::vector<Vec3> fresh_points;                   // positions of the new global points first_global, first_global + 1, ...
  std::size_t side_quads = 0;                       // |A|
};

// Eliminates `chord` with the sheet on `side` and builds the contracted surface as a new mesh.
// Fresh vertices are placed by embed's harmonic extension of the contracted-edge displacements
// (b_i - a_i) over side A with `sweeps` Jacobi sweeps. Precondition: check_elimination(...) is
// feasible (throws std::logic_error naming the broken precondition otherwise). O(n + sweeps·|A|).
Sheet eliminate(const PeelSurface& surface, const Chord& chord, Side side, std::uint32_t first_global, int sweeps);

}  // namespace hexcycle::hex
