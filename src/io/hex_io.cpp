#include "io/hex_io.h"

#include <filesystem>
#include <stdexcept>

#include "core/errors.h"
#include "io/surface_io.h"

namespace hexcycle::io {

void check_hex_mesh_for_writing(const hex::HexMesh& mesh, const HexBoundary* boundary) {
  const std::size_t n = mesh.points.size();
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    for (std::uint32_t v : mesh.hexes[h]) {
      if (v >= n) {
        throw std::logic_error("hex mesh to write: hex " + std::to_string(h) + " refers to point " + std::to_string(v) + " of " +
                               std::to_string(n));
      }
    }
  }
  if (!mesh.hex_group.empty() && mesh.hex_group.size() != mesh.hexes.size()) {
    throw std::logic_error("hex mesh to write: " + std::to_string(mesh.hex_group.size()) + " groups for " +
                           std::to_string(mesh.hexes.size()) + " hexes");
  }
  if (!boundary) return;
  for (std::size_t q = 0; q < boundary->quads.size(); ++q) {
    for (std::uint32_t v : boundary->quads[q]) {
      if (v >= n) {
        throw std::logic_error("hex mesh to write: boundary quad " + std::to_string(q) + " refers to point " + std::to_string(v) +
                               " of " + std::to_string(n));
      }
    }
  }
  if (!boundary->quad_group.empty() && boundary->quad_group.size() != boundary->quads.size()) {
    throw std::logic_error("hex mesh to write: " + std::to_string(boundary->quad_group.size()) + " groups for " +
                           std::to_string(boundary->quads.size()) + " boundary quads");
  }
}

hex::HexMesh read_hex_mesh(const std::string& path, HexBoundary* boundary) {
  if (boundary) *boundary = {};
  const std::string ext = extension(path);
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "file does not exist");
  if (ext == ".vtk") return read_hex_vtk(path);
  if (ext == ".vtu") return read_hex_vtu(path);
  if (ext == ".msh") return read_hex_msh(path, boundary);
  if (ext == ".mesh") return read_hex_medit(path, boundary);
  if (ext == ".meshb") throw InputError(path, 0, "binary MEDIT files (.meshb) are not supported; save as .mesh (ASCII)");
  throw InputError(path, 0, "unknown hex mesh format '" + ext + "' (known: .vtk .vtu .msh .mesh)");
}

void write_hex_mesh(const std::string& path, const hex::HexMesh& mesh, const HexBoundary* boundary) {
  const std::string ext = extension(path);
  check_hex_mesh_for_writing(mesh, boundary);
  if (ext == ".vtk") {
    write_hex_vtk(path, mesh);
  } else if (ext == ".vtu") {
    write_hex_vtu(path, mesh);
  } else if (ext == ".msh") {
    write_hex_msh(path, mesh, boundary);
  } else if (ext == ".mesh") {
    write_hex_medit(path, mesh, boundary);
  } else {
    throw InputError(path, 0, "unknown hex mesh output format '" + ext + "' (known: .vtk .vtu .msh .mesh)");
  }
}

}  // namespace hexcycle::io
