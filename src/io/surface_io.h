#pragma once
// Surface mesh files: readers and writers chosen by file extension.
#include <string>

#include "core/poly_mesh.h"

namespace hexcycle::io {

// Reads a surface: .obj, .off, .stl (ASCII, binary), .ply (ASCII, binary), .msh (Gmsh 2.2 / 4.1,
// ASCII or binary), .vtk (legacy POLYDATA or UNSTRUCTURED_GRID, ASCII or binary), .vtu (VTK XML). Runs check_poly_mesh. Throws
// InputError naming the file, the line and the problem. O(file size).
PolyMesh read_surface(const std::string& path);

// The extensions read_surface reads, listed for messages (".obj .off ..."), and whether `ext`
// (with its dot, lower case) is one of them. O(1).
inline constexpr const char* kSurfaceExtensions = ".obj .off .stl .ply .msh .vtk .vtu";
bool reads_surface_extension(const std::string& ext);

// Writes a surface: .obj, .vtk (legacy UNSTRUCTURED_GRID), .off or .msh (4.1), through a temporary file renamed into place.
// Throws InputError on an unknown extension or a failed write. O(n).
void write_surface(const std::string& path, const PolyMesh& mesh);

// Lower-case extension with the dot (".obj"), or "" if none.
std::string extension(const std::string& path);

}  // namespace hexcycle::io
