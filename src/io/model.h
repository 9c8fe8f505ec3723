#pragma once
// Loading a surface into closed half-edge components, with every check of DESIGN.md's
// bad-input list that applies before meshing.
#include <string>
#include <vector>

#include <optional>

#include "core/assembly.h"
#include "core/poly_mesh.h"
#include "core/surface_mesh.h"

namespace hexcycle::io {

struct SurfaceComponent {
  std::string name;                                      // "<model>" or "<model>#k" when the source has several closed components
  SurfaceMesh mesh;                                      // oriented outward, validated
  std::size_t source_first_face = 0;                     // smallest face index of the component in the source
  std::vector<std::uint32_t> face_line;                  // source line of each face (0 when unknown), for messages
  std::vector<std::pair<int, std::string>> group_names;  // names of the face groups it uses, by tag (from the source)
};

struct LoadStats {
  std::size_t vertices = 0, faces = 0, components = 0;
  std::size_t faces_flipped_for_consistency = 0;
  std::size_t components_flipped_outward = 0;
};

struct LoadedModel {
  std::string name;
  std::string source;                        // file path or "shape:<name>"
  std::vector<SurfaceComponent> components;  // an assembly's: its regions, in order
  std::optional<Assembly> assembly;          // when the faces' groups are regions sharing faces (core/assembly.h)
  LoadStats stats;
};

struct LoadOptions {
  bool fix_orientation = true;  // false: inconsistent orientation is an error
  std::vector<int> groups;      // keep only faces of these groups (empty: all)
};

// An assembly (assembly_from_groups) becomes `assembly`, oriented, with one component per
// region. Otherwise splits a checked soup into edge-connected components, orients each outward and builds its
// half-edge mesh. `source` names the file in errors. Throws InputError (file, line, problem)
// for open boundaries, non-manifold edges or vertices, non-orientable or (strict) inconsistently
// oriented components. O(n) for bounded degree.
LoadedModel build_model(const std::string& name, const std::string& source, PolyMesh poly, const LoadOptions& options);

// The regions of an assembly as components (name, half-edge surface, face lines), in order.
// Throws FormatError for a region that is no closed manifold. O(n).
std::vector<SurfaceComponent> region_components(const Assembly& a);

// read_surface + build_model. Throws InputError. O(file size).
LoadedModel load_model_file(const std::string& name, const std::string& path, const LoadOptions& options);

}  // namespace hexcycle::io
