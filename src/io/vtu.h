#pragma once
// VTK XML UnstructuredGrid files (.vtu), one piece: Points, Cells (connectivity, offsets,
// types) and one integer CellData array taken as groups (vtk_is_group_array). Data arrays may
// be ASCII, inline binary (base64) or appended (raw or base64), of any VTK number type, with
// header_type UInt32 or UInt64, either byte order, and zlib compression
// (vtkZLibDataCompressor; other compressors are refused).
#include <string>

#include "core/poly_mesh.h"
#include "io/vtk_legacy.h"

namespace hexcycle::io {

// Parses the file into VtkData (cell_line: the line of the types array's tag). Throws
// InputError (file and line, plus the byte offset inside binary data, problem). O(file size).
VtkData parse_vtu(const std::string& path);

// Reads a surface (cells as read_vtk_surface takes them). Throws InputError. O(file size).
PolyMesh read_vtu_surface(const std::string& path);

}  // namespace hexcycle::io
