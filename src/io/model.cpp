#include "io/model.h"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "io/surface_io.h"

namespace hexcycle::io {

LoadedModel build_model(const std::string& name, const std::string& source, PolyMesh poly, const LoadOptions& options) {
  LoadedModel model;
  model.name = name;
  model.source = source;
  if (!options.groups.empty()) {
    // selected[f] == 0 for the faces to keep (extract_faces takes one class).
    std::vector<std::uint32_t> keep(poly.num_faces(), 1);
    std::size_t kept = 0;
    for (std::size_t f = 0; f < poly.num_faces(); ++f) {
      for (int g : options.groups) {
        if (poly.face_group[f] == g) keep[f] = 0;
      }
      kept += keep[f] == 0;
    }
    if (kept == 0) throw InputError(source, 0, "no face belongs to the requested groups");
    poly = extract_faces(poly, keep, 0);
  }
  try {
    check_poly_mesh(poly);
  } catch (const FormatError& e) {
    throw InputError(source, e.line(), e.what());
  }
  model.stats.vertices = poly.points.size();
  model.stats.faces = poly.num_faces();
  try {
    if (std::optional<Assembly> a = assembly_from_groups(poly, name)) {
      orient_assembly(*a, options.fix_orientation);
      model.stats.components = a->regions.size();
      model.components = region_components(*a);
      spdlog::info("{}: an assembly of {} regions, {} interface faces, {} branching edges", source, a->regions.size(),
                   a->interface_faces(), branching_edges(*a).size());
      model.assembly = std::move(a);
      return model;
    }
  } catch (const FormatError& e) {
    throw InputError(source, e.line(), e.what());
  }
  std::uint32_t ncomp = 0;
  const std::vector<std::uint32_t> comp = face_components(poly, &ncomp);
  model.stats.components = ncomp;
  for (std::uint32_t c = 0; c < ncomp; ++c) {
    PolyMesh part = extract_faces(poly, comp, c);
    std::size_t first = 0;
    while (comp[first] != c) ++first;
    try {
      if (!options.fix_orientation) {
        // Strict: from_poly reports the first inconsistently oriented edge.
        SurfaceMesh probe = SurfaceMesh::from_poly(part);
        (void)probe;
      }
      const OrientStats os = orient_outward(part);
      model.stats.faces_flipped_for_consistency += os.faces_flipped_for_consistency;
      model.stats.components_flipped_outward += os.components_flipped_outward;
      SurfaceComponent sc;
      sc.name = ncomp == 1 ? name : name + "#" + std::to_string(c);
      sc.mesh = SurfaceMesh::from_poly(part);
      sc.mesh.validate();
      sc.source_first_face = first;
      sc.face_line = part.face_line;
      for (const auto& [tag, group] : poly.group_names) {
        if (std::find(part.face_group.begin(), part.face_group.end(), tag) != part.face_group.end()) {
          sc.group_names.emplace_back(tag, group);
        }
      }
      if (os.faces_flipped_for_consistency > 0 || os.components_flipped_outward > 0) {
        spdlog::warn("{}: component {}: flipped {} faces to a consistent orientation{}", source, sc.name,
                     os.faces_flipped_for_consistency, os.components_flipped_outward ? ", then all of it to face outward" : "");
      }
      model.components.push_back(std::move(sc));
    } catch (const FormatError& e) {
      throw InputError(source, e.line(), e.what());
    }
  }
  return model;
}

std::vector<SurfaceComponent> region_components(const Assembly& a) {
  std::vector<SurfaceComponent> out;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    RegionSurface s = region_surface(a, r);
    SurfaceComponent sc;
    sc.name = a.regions[r].name;
    sc.mesh = std::move(s.mesh);
    sc.mesh.validate();
    sc.source_first_face = a.regions[r].source.front();
    sc.face_line = std::move(s.face_line);
    out.push_back(std::move(sc));
  }
  return out;
}

LoadedModel load_model_file(const std::string& name, const std::string& path, const LoadOptions& options) {
  return build_model(name, path, read_surface(path), options);
}

}  // namespace hexcycle::io
