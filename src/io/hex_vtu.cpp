// Hex meshes as VTK XML UnstructuredGrid (.vtu), ASCII data arrays. The reader understands
// the subset of XML such files use (declarations, comments, elements with quoted attributes)
// and refuses binary and appended data.
#include <algorithm>
#include <charconv>
#include <cstring>

#include "core/errors.h"
#include "io/atomic_file.h"
#include "io/hex_io.h"
#include "io/text_format.h"
#include "io/text_scanner.h"
#include "io/vtk_legacy.h"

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
    if (groups) {
      out << "      <CellData Scalars=\"region\">\n        <DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n";
      for (int g : mesh.hex_group) out << g << '\n';
      out << "        </DataArray>\n      </CellData>\n";
    }
    out << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  }
  file.commit();
}

namespace {

struct XmlTag {
  std::string_view name;
  bool closing = false;
  bool self_closing = false;
  std::vector<std::pair<std::string_view, std::string_view>> attrs;
  std::size_t begin = 0, end = 0;  // offsets of '<' and one past '>'
  std::string_view attr(std::string_view key) const {
    for (const auto& [k, v] : attrs) {
      if (k == key) return v;
    }
    return {};
  }
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// The next element tag at or after `pos`, skipping declarations and comments; false at the end.
bool next_tag(TextScanner& in, std::size_t& pos, XmlTag& tag) {
  const std::string_view t = in.text();
  while (true) {
    const std::size_t lt = t.find('<', pos);
    if (lt == std::string_view::npos) return false;
    auto fail_here = [&](const std::string& what) {
      in.advance_to(lt);
      in.fail(what);
    };
    if (t.compare(lt, 4, "<!--") == 0) {
      const std::size_t e = t.find("-->", lt + 4);
      if (e == std::string_view::npos) fail_here("unterminated XML comment");
      pos = e + 3;
      continue;
    }
    if (t.compare(lt, 2, "<?") == 0 || t.compare(lt, 2, "<!") == 0) {
      const std::size_t e = t.find('>', lt);
      if (e == std::string_view::npos) fail_here("unterminated XML declaration");
      pos = e + 1;
      continue;
    }
    tag = XmlTag{};
    tag.begin = lt;
    std::size_t i = lt + 1;
    if (i < t.size() && t[i] == '/') {
      tag.closing = true;
      ++i;
    }
    const std::size_t nb = i;
    while (i < t.size() && !is_space(t[i]) && t[i] != '>' && t[i] != '/') ++i;
    tag.name = t.substr(nb, i - nb);
    if (tag.name.empty()) fail_here("malformed XML tag");
    while (true) {
      while (i < t.size() && is_space(t[i])) ++i;
      if (i >= t.size()) fail_here("unterminated XML tag <" + quote_token(tag.name) + ">");
      if (t[i] == '>') {
        ++i;
        break;
      }
      if (t[i] == '/' && i + 1 < t.size() && t[i + 1] == '>') {
        tag.self_closing = true;
        i += 2;
        break;
      }
      const std::size_t kb = i;
      while (i < t.size() && !is_space(t[i]) && t[i] != '=' && t[i] != '>') ++i;
      const std::string_view key = t.substr(kb, i - kb);
      while (i < t.size() && is_space(t[i])) ++i;
      if (i >= t.size() || t[i] != '=')
        fail_here("malformed attribute '" + quote_token(key) + "' in <" + quote_token(tag.name) + ">");
      ++i;
      while (i < t.size() && is_space(t[i])) ++i;
      if (i >= t.size() || (t[i] != '"' && t[i] != '\''))
        fail_here("attribute value must be quoted in <" + quote_token(tag.name) + ">");
      const char q = t[i++];
      const std::size_t vb = i;
      while (i < t.size() && t[i] != q) ++i;
      if (i >= t.size()) fail_here("unterminated attribute value in <" + quote_token(tag.name) + ">");
      tag.attrs.emplace_back(key, t.substr(vb, i - vb));
      ++i;
    }
    tag.end = i;
    pos = i;
    return true;
  }
}

long long count_attr(TextScanner& in, const XmlTag& tag, std::string_view key) {
  long long v = 0;
  if (!parse_integer(tag.attr(key), v) || v < 0 || v > static_cast<long long>(UINT32_MAX) - 1) {
    in.advance_to(tag.begin);
    in.fail("<" + std::string(tag.name) + "> needs a valid " + std::string(key) + " attribute");
  }
  return v;
}

// Numbers of a DataArray's text, from `pos` to the next '<'; `pos` ends at that '<'.
template <class T>
void read_numbers(TextScanner& in, std::size_t& pos, std::vector<T>& out, std::string_view array) {
  const std::string_view t = in.text();
  const std::size_t end = t.find('<', pos);
  if (end == std::string_view::npos) {
    in.advance_to(pos);
    in.fail("file ends inside DataArray " + std::string(array) + " (truncated file?)");
  }
  std::size_t i = pos;
  while (true) {
    while (i < end && is_space(t[i])) ++i;
    if (i >= end) break;
    std::size_t j = i;
    while (j < end && !is_space(t[j])) ++j;
    const std::string_view tok = t.substr(i, j - i);
    bool ok = false;
    if constexpr (std::is_same_v<T, double>) {
      double v = 0;
      ok = parse_real(tok, v);
      if (ok) out.push_back(v);
    } else {
      long long v = 0;
      ok = parse_integer(tok, v);
      if (ok) out.push_back(v);
    }
    if (!ok) {
      in.advance_to(i);
      in.fail("DataArray " + std::string(array) + ": expected a number, found '" + quote_token(tok) + "'");
    }
    i = j;
  }
  pos = end;
}

}  // namespace

hex::HexMesh read_hex_vtu(const std::string& path) {
  TextScanner in(path);
  std::size_t pos = 0;
  XmlTag tag;
  if (!next_tag(in, pos, tag) || tag.name != "VTKFile") in.fail("not a VTK XML file: no <VTKFile> element");
  if (tag.attr("type") != "UnstructuredGrid") {
    in.advance_to(tag.begin);
    in.fail("VTK XML type '" + quote_token(tag.attr("type")) + "' is not supported (expected UnstructuredGrid)");
  }
  if (!tag.attr("compressor").empty()) {
    in.advance_to(tag.begin);
    in.fail("compressed VTU files are not supported; save with ASCII data arrays");
  }
  std::vector<std::string_view> stack;
  if (!tag.self_closing) stack.push_back(tag.name);
  long long npoints = -1, ncells = -1;
  std::vector<double> coords;
  std::vector<long long> conn, offsets, types, group;
  bool have_conn = false, have_offsets = false, have_types = false;
  std::size_t types_pos = 0;
  int pieces = 0;
  std::size_t piece_pos = 0;
  while (next_tag(in, pos, tag)) {
    if (tag.closing) {
      if (stack.empty() || stack.back() != tag.name) {
        in.advance_to(tag.begin);
        in.fail("closing tag </" + quote_token(tag.name) + "> does not match" +
                (stack.empty() ? std::string() : " <" + std::string(stack.back()) + ">"));
      }
      stack.pop_back();
      continue;
    }
    if (tag.name == "AppendedData") {
      in.advance_to(tag.begin);
      in.fail("appended (binary) VTU data is not supported; save with ASCII data arrays");
    }
    if (tag.name == "Piece") {
      if (++pieces > 1) {
        in.advance_to(tag.begin);
        in.fail("VTU files with several pieces are not supported");
      }
      piece_pos = tag.begin;
      npoints = count_attr(in, tag, "NumberOfPoints");
      ncells = count_attr(in, tag, "NumberOfCells");
    }
    if (tag.name == "DataArray") {
      const std::string_view parent = stack.empty() ? std::string_view() : stack.back();
      const std::string_view name = tag.attr("Name");
      const bool want = parent == "Points" ||
                        (parent == "Cells" && (name == "connectivity" || name == "offsets" || name == "types")) ||
                        (parent == "CellData" && group.empty() && vtk_is_group_array(name));
      if (want && !tag.self_closing) {
        const std::string_view format = tag.attr("format");
        if (format != "ascii") {
          in.advance_to(tag.begin);
          in.fail("DataArray " + quote_token(name) + " has format '" + quote_token(format) +
                  "'; only ASCII VTU data arrays are supported");
        }
        const std::size_t start = pos;
        if (parent == "Points") {
          if (tag.attr("NumberOfComponents") != "3") {
            in.advance_to(tag.begin);
            in.fail("the Points DataArray must have NumberOfComponents=\"3\"");
          }
          read_numbers(in, pos, coords, "Points");
        } else if (name == "connectivity") {
          read_numbers(in, pos, conn, name);
          have_conn = true;
        } else if (name == "offsets") {
          read_numbers(in, pos, offsets, name);
          have_offsets = true;
        } else if (name == "types") {
          types_pos = start;
          read_numbers(in, pos, types, name);
          have_types = true;
        } else {
          read_numbers(in, pos, group, name);
        }
      }
    }
    if (!tag.self_closing) stack.push_back(tag.name);
  }
  if (!stack.empty()) {
    in.advance_to(in.text().size());
    in.fail("file ends inside <" + std::string(stack.back()) + ">");
  }
  if (pieces == 0) in.fail("no <Piece> in the file");
  in.advance_to(piece_pos);  // messages about counts point at the <Piece> element
  if (!have_conn || !have_offsets || !have_types) in.fail("the <Cells> element needs connectivity, offsets and types arrays");
  if (static_cast<long long>(coords.size()) != 3 * npoints) {
    in.fail("the Points array holds " + std::to_string(coords.size()) + " numbers but NumberOfPoints=" + std::to_string(npoints) +
            " needs " + std::to_string(3 * npoints));
  }
  if (static_cast<long long>(offsets.size()) != ncells || static_cast<long long>(types.size()) != ncells) {
    in.fail("NumberOfCells=" + std::to_string(ncells) + " but there are " + std::to_string(offsets.size()) + " offsets and " +
            std::to_string(types.size()) + " types");
  }
  if (!group.empty() && static_cast<long long>(group.size()) != ncells) {
    in.fail("the cell group array has " + std::to_string(group.size()) + " values for " + std::to_string(ncells) + " cells");
  }
  hex::HexMesh m;
  m.points.resize(static_cast<std::size_t>(npoints));
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    m.points[i] = {coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]};
    if (!is_finite(m.points[i])) in.fail("point " + std::to_string(i) + " has a coordinate that is NaN or infinite");
  }
  in.advance_to(types_pos);  // messages about cells point at the types array
  std::vector<int> groups;
  long long prev = 0;
  for (std::size_t c = 0; c < types.size(); ++c) {
    const long long off = offsets[c];
    if (off < prev || off > static_cast<long long>(conn.size())) {
      in.fail("offset " + std::to_string(off) + " of cell " + std::to_string(c) +
              " is invalid (offsets never decrease and end at " + std::to_string(conn.size()) + ")");
    }
    const long long k = off - prev;
    const long long type = types[c];
    for (long long j = prev; j < off; ++j) {
      if (conn[static_cast<std::size_t>(j)] < 0 || conn[static_cast<std::size_t>(j)] >= npoints) {
        in.fail("cell " + std::to_string(c) + " refers to point " + std::to_string(conn[static_cast<std::size_t>(j)]) +
                " but there are " + std::to_string(npoints) + " points");
      }
    }
    const long long* v = conn.data() + prev;
    prev = off;
    if (type == kVtkHexahedron || type == kVtkVoxel) {
      if (k != 8) in.fail("cell " + std::to_string(c) + " has " + std::to_string(k) + " points but a hexahedron has 8");
      auto u = [&](int i) { return static_cast<std::uint32_t>(v[i]); };
      if (type == kVtkHexahedron) {
        m.hexes.push_back({u(0), u(1), u(2), u(3), u(4), u(5), u(6), u(7)});
      } else {
        m.hexes.push_back({u(0), u(1), u(3), u(2), u(4), u(5), u(7), u(6)});
      }
      if (!group.empty()) groups.push_back(static_cast<int>(group[c]));
    } else if (type >= 1 && type <= kVtkQuad) {
      continue;  // boundary markers
    } else {
      in.fail("cell " + std::to_string(c) + " is a " + vtk_cell_type_name(static_cast<int>(type)) +
              "; a hex mesh may only hold hexahedra (12)");
    }
  }
  if (prev != static_cast<long long>(conn.size())) {
    in.fail("the last offset is " + std::to_string(prev) + " but the connectivity has " + std::to_string(conn.size()) +
            " entries");
  }
  if (m.hexes.empty()) in.fail("no hexahedra in the file");
  if (std::any_of(groups.begin(), groups.end(), [](int g) { return g != 0; })) m.hex_group = std::move(groups);
  return m;
}

}  // namespace hexcycle::io
