#pragma once
// Hexahedral mesh files, chosen by extension: .vtk (legacy UNSTRUCTURED_GRID, cell type 12),
// .vtu (VTK XML; binary, appended and zlib-compressed are read too), .msh (Gmsh 4.1 ASCII; 2.2
// and binary are read too), .mesh (MEDIT).
//
// Node order: HexMesh uses VTK_HEXAHEDRON order. Gmsh's 8-node hexahedron (type 5) has the
// same order, and so has MEDIT's Hexahedra: Gmsh's MEDIT reader, meshio's medit module and
// HexaLab's loader all map MEDIT hexahedra to VTK/Gmsh ones without permutation, so every
// format is written and read in the same order, with no reordering.
//
// Groups: hex_group is written when some group is not 0 (VTK/VTU: integer cell array
// "region"; MSH: one volume entity per group with physical tag = group when group > 0; MEDIT:
// the reference of each hexahedron, always written). Readers leave hex_group empty when the
// file has no group data or all groups are 0; VTK/VTU readers take the first integer cell
// array named "region", "group", "CellEntityIds", "gmsh:physical" or "medit:ref".
//
// Quality: VTK and VTU carry per-hex cell arrays scaled_jacobian and condition (hex_qualities:
// min over the corners, max over the corners with 1e30 for an inverted or degenerate one), to
// colour by in ParaView; readers ignore them.
//
// Group names: only MSH has room for them. The writer puts a $PhysicalNames entry for each
// hex group (dimension 3) and each boundary quad group (dimension 2) that is > 0, is used and
// has a non-empty name in group_names (the first name given for a tag); the reader fills
// group_names from the $PhysicalNames entries of the groups it read. VTK and VTU have no
// standard place for names (the cell array holds the tags only), and MEDIT's references are
// bare integers, so those writers drop the names and their readers give none.
//
// Readers skip cells of lower dimension (points, lines, triangles, quads: boundary markers)
// and refuse any other volume cell. They throw InputError (file, line, problem) on syntax
// errors, wrong counts, indices out of range, NaN or infinite coordinates (binary VTK, VTU and MSH
// are read; binary MEDIT .meshb is refused).
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hex/hex_mesh.h"
#include "io/vtk_legacy.h"

namespace hexcycle::io {

// Optional boundary quads to store beside the hexes (MEDIT Quadrilaterals, MSH surface
// elements), each with a group (reference / physical tag).
struct HexBoundary {
  std::vector<std::array<std::uint32_t, 4>> quads;
  std::vector<int> quad_group;                           // same size as quads, or empty (all 0)
  std::vector<std::pair<int, std::string>> group_names;  // optional names of quad_group tags, by tag
};

// Reads a hex mesh by extension; `boundary` (when given) receives the quads the file stores
// (.mesh and .msh; empty for the others). Throws InputError. O(file size).
hex::HexMesh read_hex_mesh(const std::string& path, HexBoundary* boundary = nullptr);
// Writes a hex mesh by extension through a temporary file renamed into place; `boundary`
// is stored where the format has room for it (.mesh, .msh). Throws InputError on an unknown
// extension or a failed write; std::logic_error on indices out of range (a caller's bug). O(n).
void write_hex_mesh(const std::string& path, const hex::HexMesh& mesh, const HexBoundary* boundary = nullptr);

hex::HexMesh read_hex_vtk(const std::string& path);
void write_hex_vtk(const std::string& path, const hex::HexMesh& mesh);
hex::HexMesh read_hex_vtu(const std::string& path);
// The hexahedra (and voxels) of parsed VTK cells; lower-dimensional cells skipped. Throws InputError. O(n).
hex::HexMesh hex_mesh_from_vtk(VtkData d, const std::string& path);
void write_hex_vtu(const std::string& path, const hex::HexMesh& mesh);
hex::HexMesh read_hex_msh(const std::string& path, HexBoundary* boundary);
void write_hex_msh(const std::string& path, const hex::HexMesh& mesh, const HexBoundary* boundary);
hex::HexMesh read_hex_medit(const std::string& path, HexBoundary* boundary);
void write_hex_medit(const std::string& path, const hex::HexMesh& mesh, const HexBoundary* boundary);

// Checks what a writer needs: indices in range, hex_group and quad_group sizes. Throws
// std::logic_error naming the first problem (a caller's bug, not bad user input). O(n).
void check_hex_mesh_for_writing(const hex::HexMesh& mesh, const HexBoundary* boundary);

}  // namespace hexcycle::io
