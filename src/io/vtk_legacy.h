#pragma once
// Legacy VTK files, ASCII and BINARY (big-endian numbers of the type each section names, as VTK,
// meshio and Gmsh write them; errors inside binary data name the byte offset): POLYDATA and
// UNSTRUCTURED_GRID, in both the classic cell layout
// ("POLYGONS n size" + "k i0 .. ik-1" per cell, versions up to 4.2) and the 5.1 layout
// (OFFSETS + CONNECTIVITY). Point and cell attributes are skipped, except one integer cell
// field taken as groups: the first SCALARS or FIELD array with a name vtk_is_group_array()
// accepts. Other datasets are refused.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/poly_mesh.h"

namespace hexcycle::io {

// VTK cell types used here.
enum VtkCellType : std::uint8_t {
  kVtkVertex = 1,
  kVtkPolyVertex = 2,
  kVtkLine = 3,
  kVtkPolyLine = 4,
  kVtkTriangle = 5,
  kVtkTriangleStrip = 6,
  kVtkPolygon = 7,
  kVtkPixel = 8,
  kVtkQuad = 9,
  kVtkTetra = 10,
  kVtkVoxel = 11,
  kVtkHexahedron = 12,
  kVtkWedge = 13,
  kVtkPyramid = 14,
};
// "hexahedron (12)"; "cell type 99" for types without a name here.
std::string vtk_cell_type_name(int type);
// True for the 3D cell types of VTK (linear, quadratic, Lagrange, polyhedron).
bool vtk_cell_is_volume(int type);
// True for the names of cell arrays read as groups (legacy VTK and VTU): "region" (ours for
// hex meshes), "group" (ours for surfaces and older files), "CellEntityIds" (VTK's and
// ParaView's), "gmsh:physical" and "medit:ref" (meshio's). O(1).
bool vtk_is_group_array(std::string_view name);

struct VtkData {
  std::string dataset;  // "POLYDATA" or "UNSTRUCTURED_GRID"
  std::vector<Vec3> points;
  std::vector<std::uint32_t> point_line;     // line of each point in the file
  std::vector<std::uint32_t> cell_start{0};  // cell c has points cell_verts[cell_start[c] .. cell_start[c+1])
  std::vector<std::uint32_t> cell_verts;
  std::vector<std::uint8_t> cell_type;   // POLYDATA: poly-vertex, poly-line, polygon, triangle strip
  std::vector<std::uint32_t> cell_line;  // line of each cell in the file
  std::vector<int> cell_group;           // empty when the file has no group field
  std::string group_field;               // its name
};

// Parses the file; cells in VTK's order (for POLYDATA: vertices, lines, polygons, strips).
// Throws InputError (file, line, problem) on syntax errors, wrong counts, indices out of range,
// NaN or infinite coordinates, wrong point counts of fixed-size cells. O(file size).
VtkData parse_vtk_legacy(const std::string& path);

// Throws InputError (at the cell's line) for a fixed-size cell type with another number of points. O(n).
void vtk_check_cell_sizes(const VtkData& d, const std::string& path);

// The surface of parsed cells (as read_vtk_surface takes them); `path` names the file in errors.
PolyMesh vtk_surface(VtkData d, const std::string& path);

// Reads a surface: triangles, quads, polygons, pixels and triangle strips (split into
// triangles); vertex and line cells skipped; volume cells refused. Throws InputError. O(file size).
PolyMesh read_vtk_surface(const std::string& path);

// Writes "# vtk DataFile Version 3.0" ASCII UNSTRUCTURED_GRID with triangle (5), quad (9) and
// polygon (7) cells, and the face groups as the integer cell scalar "group" unless all are 0.
// UNSTRUCTURED_GRID rather than POLYDATA because meshio reads only the former; ParaView and
// VTK read both. Through a temporary file renamed into place. Throws InputError on write
// failure. O(n).
void write_vtk_surface(const std::string& path, const PolyMesh& mesh);

}  // namespace hexcycle::io
