// Hex meshes as MEDIT .mesh (ASCII, MeshVersionFormatted 2 = double precision, Dimension 3):
// Vertices "x y z ref", Quadrilaterals "a b c d ref", Hexahedra "a..h ref", 1-based indices.
// Hexahedra are in VTK/Gmsh order (see hex_io.h for the evidence).
#include <algorithm>

#include "core/errors.h"
#include "io/atomic_file.h"
#include "io/hex_io.h"
#include "io/text_format.h"
#include "io/text_scanner.h"

namespace hexcycle::io {

void write_hex_medit(const std::string& path, const hex::HexMesh& mesh, const HexBoundary* boundary) {
  AtomicFile file(path);
  {
    TextOut out(file.stream());
    out << "MeshVersionFormatted 2\n\nDimension 3\n\nVertices\n" << mesh.points.size() << '\n';
    for (const Vec3& p : mesh.points) out.point(p) << " 0\n";
    if (boundary && !boundary->quads.empty()) {
      out << "\nQuadrilaterals\n" << boundary->quads.size() << '\n';
      for (std::size_t q = 0; q < boundary->quads.size(); ++q) {
        for (std::uint32_t v : boundary->quads[q]) out << v + 1 << ' ';
        out << (boundary->quad_group.empty() ? 0 : boundary->quad_group[q]) << '\n';
      }
    }
    out << "\nHexahedra\n" << mesh.hexes.size() << '\n';
    for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
      for (std::uint32_t v : mesh.hexes[h]) out << v + 1 << ' ';
      out << (mesh.hex_group.empty() ? 0 : mesh.hex_group[h]) << '\n';
    }
    out << "\nEnd\n";
  }
  file.commit();
}

namespace {

// k 1-based vertex indices then a reference; returns the reference.
int read_element(TextScanner& in, std::uint32_t* out, int k, std::size_t nv, const char* what) {
  for (int i = 0; i < k; ++i) {
    const long long v = in.integer(what);
    if (v < 1 || static_cast<std::size_t>(v) > nv) {
      in.fail("vertex index " + std::to_string(v) + " is out of range: the vertices are numbered 1.." + std::to_string(nv));
    }
    out[i] = static_cast<std::uint32_t>(v - 1);
  }
  return static_cast<int>(in.integer_in("a reference", INT32_MIN, INT32_MAX));
}

}  // namespace

hex::HexMesh read_hex_medit(const std::string& path, HexBoundary* boundary) {
  TextScanner in(path);
  in.set_comment('#');
  hex::HexMesh m;
  std::vector<int> refs;
  bool have_version = false, have_vertices = false, have_hexes = false;
  long long dim = 0;
  while (!in.at_end()) {
    const std::string_view kw = in.token("a keyword");
    const std::size_t line = in.line();
    if (kw == "MeshVersionFormatted") {
      const long long v = in.integer("the version");
      if (v < 1 || v > 4) in.fail("MeshVersionFormatted " + std::to_string(v) + " is not supported (1 to 4)");
      have_version = true;
      continue;
    }
    if (!have_version) in.fail_at(line, "not a MEDIT .mesh file: expected MeshVersionFormatted, found '" + quote_token(kw) + "'");
    if (kw == "End") break;
    if (kw == "Dimension") {
      dim = in.integer("the dimension");
      if (dim != 3) in.fail("Dimension " + std::to_string(dim) + ": a hex mesh needs Dimension 3");
      continue;
    }
    const long long n = in.integer_in(std::string(kw) + " count", 0, kMaxCount);
    const std::size_t nv = m.points.size();
    if (kw == "Vertices") {
      if (dim != 3) in.fail_at(line, "Vertices before 'Dimension 3'");
      if (have_vertices) in.fail_at(line, "a second Vertices section");
      m.points.reserve(static_cast<std::size_t>(std::min<long long>(n, static_cast<long long>(in.text().size() / 8 + 1))));
      for (long long i = 0; i < n; ++i) {
        if (in.at_end()) in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " vertices");
        Vec3 p;
        p.x = in.real("a vertex coordinate");
        p.y = in.real("a vertex coordinate");
        p.z = in.real("a vertex coordinate");
        if (!is_finite(p)) in.fail("vertex " + std::to_string(i + 1) + " has a coordinate that is NaN or infinite");
        (void)in.integer("a vertex reference");
        m.points.push_back(p);
      }
      have_vertices = true;
    } else if (kw == "Hexahedra" || kw == "Quadrilaterals" || kw == "Quads") {
      if (!have_vertices) in.fail_at(line, std::string(kw) + " before Vertices");
      const bool hexes = kw == "Hexahedra";
      if (hexes && have_hexes) in.fail_at(line, "a second Hexahedra section");
      have_hexes = have_hexes || hexes;
      for (long long i = 0; i < n; ++i) {
        if (in.at_end()) in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " " + std::string(kw));
        std::array<std::uint32_t, 8> v{};
        if (hexes) {
          refs.push_back(read_element(in, v.data(), 8, nv, "a hexahedron vertex index"));
          m.hexes.push_back(v);
        } else {
          const int ref = read_element(in, v.data(), 4, nv, "a quadrilateral vertex index");
          if (boundary) {
            boundary->quads.push_back({v[0], v[1], v[2], v[3]});
            boundary->quad_group.push_back(ref);
          }
        }
      }
    } else if (kw == "Tetrahedra" || kw == "Prisms" || kw == "Pyramids") {
      if (n > 0) in.fail_at(line, std::to_string(n) + " " + std::string(kw) + ": a hex mesh may only hold Hexahedra");
    } else {
      // Lower-dimensional and auxiliary sections: skip their numbers.
      int per = -1;
      if (kw == "Triangles") per = 4;
      if (kw == "Edges" || kw == "NormalAtVertices" || kw == "TangentAtVertices") per = kw == "Edges" ? 3 : 2;
      if (kw == "Corners" || kw == "RequiredVertices" || kw == "Ridges" || kw == "RequiredEdges") per = 1;
      if (kw == "Normals" || kw == "Tangents") per = 3;
      if (per < 0) in.fail_at(line, "unknown or unsupported MEDIT keyword '" + quote_token(kw) + "'");
      for (long long i = 0; i < n * per; ++i) {
        if (in.at_end()) in.fail("file ends inside " + std::string(kw));
        (void)in.token("a number");
      }
    }
  }
  if (!have_version) in.fail("empty file (expected MeshVersionFormatted)");
  if (m.hexes.empty()) in.fail("no hexahedra in the file");
  if (std::any_of(refs.begin(), refs.end(), [](int g) { return g != 0; })) m.hex_group = std::move(refs);
  if (boundary && std::all_of(boundary->quad_group.begin(), boundary->quad_group.end(), [](int g) { return g == 0; })) {
    boundary->quad_group.clear();
  }
  return m;
}

}  // namespace hexcycle::io
