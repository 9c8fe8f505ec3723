#include "io/surface_io.h"

#include <algorithm>
#include <filesystem>

#include "core/errors.h"
#include "io/msh.h"
#include "io/obj.h"
#include "io/off.h"
#include "io/ply.h"
#include "io/stl.h"
#include "io/vtk_legacy.h"

namespace hexcycle::io {

std::string extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool reads_surface_extension(const std::string& ext) {
  return !ext.empty() && std::string(" ").append(kSurfaceExtensions).append(" ").find(" " + ext + " ") != std::string::npos;
}

PolyMesh read_surface(const std::string& path) {
  const std::string ext = extension(path);
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "file does not exist");
  PolyMesh mesh;
  if (ext == ".obj") {
    mesh = read_obj(path);
  } else if (ext == ".off") {
    mesh = read_off(path);
  } else if (ext == ".msh") {
    mesh = read_msh_surface(path);
  } else if (ext == ".vtk") {
    mesh = read_vtk_surface(path);
  } else if (ext == ".stl") {
    mesh = read_stl(path);
  } else if (ext == ".ply") {
    mesh = read_ply(path);
  } else if (ext == ".vtu") {
    mesh = read_vtu_surface(path);
  } else {
    throw InputError(path, 0, "unknown surface format '" + ext + "' (known: " + kSurfaceExtensions + ")");
  }
  try {
    check_poly_mesh(mesh);
  } catch (const FormatError& e) {
    throw InputError(path, e.line(), e.what());
  }
  return mesh;
}

void write_surface(const std::string& path, const PolyMesh& mesh) {
  const std::string ext = extension(path);
  if (ext == ".obj") {
    write_obj(path, mesh);
  } else if (ext == ".vtk") {
    write_vtk_surface(path, mesh);
  } else if (ext == ".off") {
    write_off(path, mesh);
  } else if (ext == ".msh") {
    write_msh_surface(path, mesh);
  } else {
    throw InputError(path, 0, "unknown surface output format '" + ext + "' (known: .obj .vtk .off .msh)");
  }
}

}  // namespace hexcycle::io
