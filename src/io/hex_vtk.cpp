// Hex meshes as legacy VTK UNSTRUCTURED_GRID (cell type 12).
#include <algorithm>

#include "core/errors.h"
#include "hex/quality.h"
#include "io/atomic_file.h"
#include "io/hex_io.h"
#include "io/text_format.h"
#include "io/vtk_legacy.h"

namespace hexcycle::io {

void write_hex_vtk(const std::string& path, const hex::HexMesh& mesh) {
  const std::size_t m = mesh.hexes.size();
  const bool groups = std::any_of(mesh.hex_group.begin(), mesh.hex_group.end(), [](int g) { return g != 0; });
  AtomicFile file(path);
  {
    TextOut out(file.stream());
    // Version 3.0, one point and one cell per line: the layout the strictest readers (HexaLab) expect.
    out << "# vtk DataFile Version 3.0\nhexcycle hex mesh\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    out << "POINTS " << mesh.points.size() << " double\n";
    for (const Vec3& p : mesh.points) out.point(p) << '\n';
    out << "CELLS " << m << ' ' << 9 * m << '\n';
    for (const auto& h : mesh.hexes) {
      out << '8';
      for (std::uint32_t v : h) out << ' ' << v;
      out << '\n';
    }
    out << "CELL_TYPES " << m << '\n';
    for (std::size_t i = 0; i < m; ++i) out << "12\n";
    // Per-hex quality to colour by (hex/quality.h: the paper's scaled Jacobian and condition number).
    const std::vector<hex::HexQuality> q = hex::hex_qualities(mesh);
    out << "CELL_DATA " << m << '\n';
    if (groups) {
      out << "SCALARS region int 1\nLOOKUP_TABLE default\n";
      for (int g : mesh.hex_group) out << g << '\n';
    }
    // As FIELD arrays: VTK's legacy reader keeps only the first SCALARS unless told otherwise.
    out << "FIELD quality 2\nscaled_jacobian 1 " << m << " double\n";
    for (const hex::HexQuality& h : q) out << h.scaled_jacobian << '\n';
    out << "condition 1 " << m << " double\n";
    for (const hex::HexQuality& h : q) out << h.condition << '\n';
  }
  file.commit();
}

hex::HexMesh read_hex_vtk(const std::string& path) { return hex_mesh_from_vtk(parse_vtk_legacy(path), path); }

hex::HexMesh hex_mesh_from_vtk(VtkData d, const std::string& path) {
  if (d.dataset != "UNSTRUCTURED_GRID")
    throw InputError(path, 4, "a " + d.dataset + " dataset holds no hexahedra (expected UNSTRUCTURED_GRID)");
  hex::HexMesh m;
  m.points = std::move(d.points);
  std::vector<int> groups;
  for (std::size_t c = 0; c < d.cell_type.size(); ++c) {
    const int type = d.cell_type[c];
    const std::uint32_t* v = d.cell_verts.data() + d.cell_start[c];
    if (type == kVtkHexahedron) {
      m.hexes.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
    } else if (type == kVtkVoxel) {
      m.hexes.push_back({v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6]});  // voxel: lexicographic corners
    } else if (!vtk_cell_is_volume(type) && type <= kVtkQuad) {
      continue;  // boundary markers
    } else {
      throw InputError(
          path, d.cell_line[c],
          "cell " + std::to_string(c) + " is a " + vtk_cell_type_name(type) + "; a hex mesh may only hold hexahedra (12)");
    }
    if (!d.cell_group.empty()) groups.push_back(d.cell_group[c]);
  }
  if (m.hexes.empty()) throw InputError(path, 0, "no hexahedra in the file");
  if (std::any_of(groups.begin(), groups.end(), [](int g) { return g != 0; })) m.hex_group = std::move(groups);
  return m;
}

}  // namespace hexcycle::io
