#pragma once
// Gmsh MSH files, ASCII, versions 2.2 (2.x) and 4.1.
//
// Reading: $MeshFormat, $PhysicalNames, $Entities (4.1), $Nodes, $Elements; every other
// section is skipped. Node tags may be any positive numbers (sparse or unordered); they are
// mapped to 0-based indices in file order. Binary files (either byte order) are read the same way, their
// elements with line 0 and their errors naming the byte offset. MSH 4.0 and 1.0 are refused.
// Groups of elements: in 4.1 the physical tags of the element's entity (from $Entities),
// or, when no entity of that dimension has a physical tag, the entity tag; in 2.2 the first
// tag of the element (its physical group) or, when it is 0, the second (its elementary entity).
// An element in several physical groups: MSH 2.2 writes it once per group, MSH 4.1 once with
// all the groups on its entity. The surface reader makes one face per group from either (an
// assembly's shared faces); a hex mesh's elements take the first group.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/poly_mesh.h"

namespace hexcycle::io {

struct MshPhysicalName {
  int dim = 0;
  int tag = 0;
  std::string name;
};

// The elements of one dimension of an MSH file, with everything needed for messages.
struct MshData {
  int major_version = 0;                 // 2 or 4
  int binary_size = 0;                   // 0: ASCII; else a binary file's data size (bytes of a size_t: 4 or 8)
  bool big_endian = false;               // a binary file's byte order (from the integer 1 after the format line)
  std::vector<Vec3> nodes;               // in file order
  std::vector<long long> node_tag;       // the file's tag of each node
  std::vector<std::uint32_t> node_line;  // line of each node's coordinates
  // Kept elements (those of the requested dimensions), in file order.
  std::vector<int> elem_type;
  std::vector<int> elem_dim;       // Gmsh element type (2 triangle, 3 quad, 5 hexahedron, ...)
  std::vector<int> elem_entity;    // elementary entity tag (0 when unknown)
  std::vector<int> elem_physical;  // first physical tag (0 when none)
  std::vector<std::uint32_t> elem_line;
  std::vector<std::uint32_t> elem_start{0};  // element e has nodes elem_nodes[elem_start[e] .. elem_start[e+1])
  std::vector<std::uint32_t> elem_nodes;     // 0-based node indices
  bool physical_from_entities[4] = {false, false, false, false};  // 4.1: some entity of that dimension has a physical tag
  std::map<int, std::vector<int>> entity_physicals[4];            // 4.1, per dimension: entity tag -> its physical tags
  std::vector<MshPhysicalName> physical_names;
  std::size_t skipped[4] = {0, 0, 0, 0};  // elements not kept, by dimension
  std::size_t first_skipped_line[4] = {0, 0, 0, 0};
};

// Gmsh element type facts: dimension and node count, or dim -1 for an unknown type.
struct MshElementType {
  int dim = -1;
  int nodes = 0;
  const char* name = "unknown";
};
MshElementType msh_element_type(int type);

// Parses the file; keeps the elements of the dimensions d with bit d set in `dims`, counts the others. Throws InputError
// (file, line, problem) on syntax errors, wrong counts, unknown node tags, NaN or infinite
// coordinates, binary or unsupported versions. O(file size + n log n if node tags are sparse).
MshData parse_msh(const std::string& path, unsigned dims);
// The group of kept element e by the rule in this header's comment.
int msh_group(const MshData& d, std::size_t e);

// Reads a surface: triangles and quads (first-order), line and point elements skipped,
// volume elements refused. An element in k physical groups gives k faces, one per group, in
// the order of the file, so that 2.2 and 4.1 files of the same mesh give the same PolyMesh:
// in 2.2 the element's copies (each on its own line), in 4.1 one face per physical tag of its
// entity (all on the element's line); a negative tag -g in 4.1 gives group g with the face
// reversed (keeping its first vertex), which is how Gmsh writes that group's copy in 2.2.
// Throws InputError. O(file size).
PolyMesh read_msh_surface(const std::string& path);

// Writes MSH 4.1 ASCII: one surface entity per face group (tags 1..k in increasing group
// order), physical tag = group when group > 0, physical names from mesh.group_names.
// Faces keep their order (one element block per run of faces with the same group and type).
// Throws InputError for faces with more than 4 sides (MSH has no general polygon) or on write
// failure. O(n).
void write_msh_surface(const std::string& path, const PolyMesh& mesh);

// One block of elements to write: all of one type in one entity.
struct MshWriteBlock {
  int dim = 0;
  int entity = 0;                    // > 0
  int physical = 0;                  // 0: the entity has no physical tag
  int type = 0;                      // Gmsh element type
  std::vector<std::uint32_t> nodes;  // 0-based, msh_element_type(type).nodes per element
};

// Writes MSH 4.1 ASCII with $Entities (bounding boxes from the nodes), all nodes in one block
// on the first entity of the highest dimension, element tags 1..N in block order. Blocks of
// the same (dim, entity) must agree on `physical`. Throws InputError on write failure. O(n).
void write_msh41(const std::string& path, const std::vector<Vec3>& points, const std::vector<MshWriteBlock>& blocks,
                 const std::vector<MshPhysicalName>& names);

}  // namespace hexcycle::io
