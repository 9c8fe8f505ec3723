#pragma once
// STL surfaces, ASCII (`solid … facet normal … outer loop vertex x y z … endloop endfacet …
// endsolid`) and binary (80-byte header, a 32-bit triangle count, 50 bytes a triangle, little
// endian). A file is binary when its size is 84 + 50 × the count in bytes 80..83, else ASCII
// when it starts with "solid". Vertices at exactly the same coordinates are one vertex (STL
// stores each triangle's corners apart), numbered by first appearance. Several ASCII solids
// become face groups 1, 2, … named after them; one solid (and a binary file) gives group 0.
#include <string>

#include "core/poly_mesh.h"

namespace hexcycle::io {

// Throws InputError (file and line for ASCII, byte offset for binary, problem). O(n log n).
PolyMesh read_stl(const std::string& path);

}  // namespace hexcycle::io
