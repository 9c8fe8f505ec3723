// Hex meshes as VTK XML UnstructuredGrid (.vtu): written with ASCII data arrays, read by
// parse_vtu (io/vtu.h: ASCII, binary, appended and zlib-compressed arrays).
#include <algorithm>

#include "core/errors.h"
#include "hex/quality.h"
#include "io/atomic_file.h"
#include "io/hex_io.h"
#include "io/text_format.h"
#include "io/text_scanner.h"
#include "io/vtk_legacy.h"
#include "io/vtu.h"

namespace hexcycle::io {

void write_hex_vtu(const std::string& path, const hex::HexMesh& mesh) {
  const std::size_t m = mesh.hexes.size();
  const bool groups = std::any_of(mesh.hex_group.begin(), mesh.hex_group.end(), [](int g) { return g != 0; });
  AtomicFile file(path);
  {
    TextOut out(file.stream());
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" << mesh.points.size() << "\" NumberOfCells=\"" << m << "\">\n"
        << "      <Points>\n        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Vec3& p : mesh.points) out.point(p) << '\n';
    out << "        </DataArray>\n      </Points>\n      <Cells>\n"
        << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (const auto& h : mesh.hexes) {
      for (int k = 0; k < 8; ++k) out << h[k] << (k == 7 ? '\n' : ' ');
    }
    out << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 1; i <= m; ++i) out << 8 * i << '\n';
    out << "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < m; ++i) out << "12\n";
    out << "        </DataArray>\n      </Cells>\n";
    // Per-hex quality to colour by (hex/quality.h: the paper's scaled Jacobian and condition number).
    const std::vector<hex::HexQuality> q = hex::hex_qualities(mesh);
    out << "      <CellData Scalars=\"" << (groups ? "region" : "scaled_jacobian") << "\">\n";
    if (groups) {
      out << "        <DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n";
      for (int g : mesh.hex_group) out << g << '\n';
      out << "        </DataArray>\n";
    }
    out << "        <DataArray type=\"Float64\" Name=\"scaled_jacobian\" format=\"ascii\">\n";
    for (const hex::HexQuality& h : q) out << h.scaled_jacobian << '\n';
    out << "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"condition\" format=\"ascii\">\n";
    for (const hex::HexQuality& h : q) out << h.condition << '\n';
    out << "        </DataArray>\n      </CellData>\n";
    out << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  }
  file.commit();
}

hex::HexMesh read_hex_vtu(const std::string& path) { return hex_mesh_from_vtk(parse_vtu(path), path); }

}  // namespace hexcycle::io
