#pragma once
// An assembly (DESIGN.md, Data): one polygon mesh whose faces bound one or more regions. A
// region is a set of faces, each used as stored or reversed, that closes into a connected
// 2-manifold oriented outward; an interface face bounds two regions and is reversed in exactly
// one of them. Edges in more than two faces are the paper's branchings (§2).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/poly_mesh.h"
#include "core/surface_mesh.h"

namespace hexcycle {

struct AssemblyRegion {
  std::string name;                   // the group's name, else "<model>#<tag>"
  int tag = 0;                        // the input group (MSH physical tag, OBJ group index)
  std::vector<std::uint32_t> faces;   // faces of Assembly::mesh, ascending
  std::vector<char> reversed;         // per faces[k]: 1 when the region uses it reversed
  std::vector<std::uint32_t> source;  // per faces[k]: the face of the input soup it was read as
};

struct Assembly {
  PolyMesh mesh;                                       // every face once; points shared by the regions
  std::vector<AssemblyRegion> regions;                 // by increasing tag
  std::vector<std::array<std::int32_t, 2>> face_side;  // per face: its region(s), [1] = -1 for an outer face

  std::size_t interface_faces() const;
  // The name a region's group gets in files: its input group's name, else the region's name.
  std::string group_name(std::size_t r) const;
  // Per face, for its regions face_side[f][0] and [1]: 1 where that region uses it reversed. O(n).
  std::vector<std::array<char, 2>> side_reversed() const;
};

// One region as a closed half-edge surface: its vertex k is assembly point point[k], its face
// k is assembly face face[k] (faces in the region's order, oriented outward).
struct RegionSurface {
  SurfaceMesh mesh;
  std::vector<std::uint32_t> point, face;
  std::vector<std::uint32_t> face_line;  // the input line of each face (0: unknown)
};

// Region r of `a` as a half-edge surface. Throws FormatError when it is not a closed
// manifold (validate_assembly() checks it first). O(region size).
RegionSurface region_surface(const Assembly& a, std::size_t r);

// The assembly of a soup whose face groups are regions (MSH physical groups, OBJ groups): at
// least two groups, each closing by itself (every edge in exactly two of its faces) and some
// two of them sharing a point. A face in two groups (same vertex set, either order) is one
// interface face. A group named "A|B" (A and B the names of two other groups; our own
// assemblies' surfaces write interfaces so) holds interface faces of A (as stored) and B
// (reversed). `model` names regions without a group name. Returns nullopt when the soup
// is no such assembly (it is then read as components). Throws FormatError (naming the face
// and its line) for a face in three groups, a face twice in one group, or, once some face
// is shared, a group that does not close. O(n log n).
std::optional<Assembly> assembly_from_groups(const PolyMesh& poly, const std::string& model);

// Orients every region outward (consistently, then by positive enclosed volume) and checks
// the assembly: each region closed, manifold, connected and enclosing a positive volume, each
// interface face reversed in exactly one of its regions. Without fix_orientation a face whose
// stored orientation is not outward for its first region is an error. Throws FormatError naming the
// region, the face and its line. O(n log n).
void orient_assembly(Assembly& a, bool fix_orientation);

// Parts read apart (job components from different files) that share faces: two points of
// different parts are one when they lie within `tol` of each other, two faces one when their
// points are. Returns the groups of parts linked by shared faces that have at least two parts,
// each ascending, by first part. O(n log n).
std::vector<std::vector<std::uint32_t>> touching_parts(const std::vector<const PolyMesh*>& parts, double tol);

// The parts as one soup for assembly_from_groups: shared points (as above) merged into the
// first one, the faces of parts[k] in group k + 1 named names[k]. Throws FormatError when two
// points of one part fall together. O(n log n).
PolyMesh merge_parts(const std::vector<const PolyMesh*>& parts, const std::vector<std::string>& names, double tol);

// Edges in more than two faces, as (smaller, larger) point pairs in increasing order. O(n log n).
std::vector<std::array<std::uint32_t, 2>> branching_edges(const Assembly& a);

}  // namespace hexcycle
