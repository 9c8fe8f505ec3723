#pragma once
// PLY surfaces (Stanford polygon files): `format ascii 1.0`, `binary_little_endian 1.0` or
// `binary_big_endian 1.0`; the `vertex` element's x, y, z and the `face` element's list
// `vertex_indices` (or `vertex_index`) are read, every other element and property is skipped.
#include <string>

#include "core/poly_mesh.h"

namespace hexcycle::io {

// Throws InputError (file and line for the header and ASCII data, byte offset for binary data,
// problem). O(file size).
PolyMesh read_ply(const std::string& path);

}  // namespace hexcycle::io
