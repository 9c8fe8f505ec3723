#include "io/vtk_legacy.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "io/atomic_file.h"
#include "io/byte_reader.h"
#include "io/text_format.h"
#include "io/text_scanner.h"

namespace hexcycle::io {

std::string vtk_cell_type_name(int type) {
  const char* name = nullptr;
  switch (type) {
    case 1: name = "vertex"; break;
    case 2: name = "poly-vertex"; break;
    case 3: name = "line"; break;
    case 4: name = "poly-line"; break;
    case 5: name = "triangle"; break;
    case 6: name = "triangle strip"; break;
    case 7: name = "polygon"; break;
    case 8: name = "pixel"; break;
    case 9: name = "quad"; break;
    case 10: name = "tetrahedron"; break;
    case 11: name = "voxel"; break;
    case 12: name = "hexahedron"; break;
    case 13: name = "wedge"; break;
    case 14: name = "pyramid"; break;
    case 15: name = "pentagonal prism"; break;
    case 16: name = "hexagonal prism"; break;
    case 21: name = "quadratic edge"; break;
    case 22: name = "quadratic triangle"; break;
    case 23: name = "quadratic quad"; break;
    case 24: name = "quadratic tetrahedron"; break;
    case 25: name = "quadratic hexahedron"; break;
    case 26: name = "quadratic wedge"; break;
    case 27: name = "quadratic pyramid"; break;
    case 28: name = "biquadratic quad"; break;
    case 29: name = "triquadratic hexahedron"; break;
    case 42: name = "polyhedron"; break;
    default: break;
  }
  return name ? std::string(name) + " (" + std::to_string(type) + ")" : "cell type " + std::to_string(type);
}

bool vtk_is_group_array(std::string_view name) {
  return name == "region" || name == "group" || name == "CellEntityIds" || name == "gmsh:physical" || name == "medit:ref";
}

bool vtk_cell_is_volume(int type) {
  return (type >= 10 && type <= 16) || (type >= 24 && type <= 27) || type == 29 || (type >= 31 && type <= 33) || type == 42 ||
         (type >= 71 && type <= 74) || (type >= 78 && type <= 81);
}

namespace {

struct Cells {
  std::vector<std::uint32_t> start{0};
  std::vector<std::uint32_t> verts;
  std::vector<std::uint32_t> line;
  std::size_t size() const { return start.size() - 1; }
};

long long count(TextScanner& in, std::string_view what) { return in.integer_in(what, 0, kMaxCount, true); }

std::optional<BinType> vtk_bin_type(std::string_view s) {
  if (s == "long") return BinType::i64;  // VTK's long on 64-bit Linux
  if (s == "unsigned_long") return BinType::u64;
  return bin_type_named(s, {"char", "unsigned_char", "short", "unsigned_short", "int", "unsigned_int", "vtktypeint64",
                            "vtktypeuint64", "float", "double"});
}

// The values of a section: tokens of an ASCII file, or big-endian numbers of a binary one (each
// block starting right after its keyword line, of the type the line names). Errors in binary
// data name the byte offset; their lines are 0.
class Numbers {
 public:
  Numbers(TextScanner& in, bool binary) : in_(in), bin_(in.path(), in.text(), true), binary_(binary) {}
  bool binary() const { return binary_; }
  // Starts a block of values of the VTK type `type` (binary files).
  void begin(std::string_view type) {
    if (!binary_) return;
    const auto t = vtk_bin_type(type);
    if (!t) in_.fail("binary data of type '" + quote_token(type) + "' is not supported");
    type_ = *t;
    bin_.seek(in_.offset());
  }
  // Ends the block: the text scanner goes on after it.
  void end() {
    if (binary_) in_.advance_to(bin_.offset());
  }
  double real(std::string_view what) { return binary_ ? bin_.real(type_, what) : in_.real(what); }
  long long integer(std::string_view what) { return binary_ ? bin_.integer(type_, what) : in_.integer(what); }
  void skip(long long n, std::string_view what) {
    if (!binary_) {
      for (long long i = 0; i < n; ++i) (void)in_.token(what);
      return;
    }
    const std::size_t bytes = static_cast<std::size_t>(n) * bin_size(type_);
    bin_.need(bytes, what);
    bin_.seek(bin_.offset() + bytes);
  }
  // True when an ASCII file has no more tokens (a binary block's end is checked byte by byte).
  bool ascii_at_end() { return !binary_ && in_.at_end(); }
  std::uint32_t line() const { return binary_ ? 0 : static_cast<std::uint32_t>(in_.line()); }
  [[noreturn]] void fail(const std::string& what) const {
    if (binary_) bin_.fail(what);
    in_.fail(what);
  }

 private:
  TextScanner& in_;
  ByteReader bin_;
  bool binary_;
  BinType type_ = BinType::i32;
};

std::uint32_t point_index(Numbers& num, std::size_t npoints) {
  const long long v = num.integer("a point index");
  if (v < 0 || static_cast<unsigned long long>(v) >= npoints) {
    num.fail("point index " + std::to_string(v) + " is out of range: there are " + std::to_string(npoints) + " points");
  }
  return static_cast<std::uint32_t>(v);
}

// Cells after a "POLYGONS n size" / "CELLS n size" line, in either layout.
void read_cells(TextScanner& in, Numbers& num, std::string_view kw, Cells& out, std::size_t npoints, bool have_points) {
  const std::size_t header_line = in.line();
  const long long n = count(in, "the cell count");
  const long long size = count(in, "the cell list size");
  in.end_line("the line is '" + std::string(kw) + " count size'");
  if (!have_points) in.fail_at(header_line, std::string(kw) + " comes before POINTS");
  if (in.peek() == "OFFSETS") {
    // Version 5.1: n is the number of offsets (cells + 1), size the connectivity length.
    in.token("OFFSETS");
    const std::string_view otype = in.rest_of_line();
    num.begin(otype);
    if (n == 0) in.fail_at(header_line, std::string(kw) + " with 0 offsets (there must be cells + 1)");
    // Grown as read, never sized by the count: a count far beyond the file's size must fail at its
    // end, not allocate (a value takes at least a byte).
    std::vector<std::uint32_t> offsets;
    offsets.reserve(std::min<std::size_t>(static_cast<std::size_t>(n), in.text().size() + 1));
    for (long long i = 0; i < n; ++i) {
      const long long o = num.integer("an offset");
      if (o < 0 || o > size || (i == 0 && o != 0) || (i > 0 && o < offsets[static_cast<std::size_t>(i - 1)])) {
        num.fail("offset " + std::to_string(o) +
                 " is invalid (offsets start at 0, never decrease and end at the "
                 "connectivity size " +
                 std::to_string(size) + ")");
      }
      offsets.push_back(static_cast<std::uint32_t>(o));
    }
    num.end();
    if (offsets.back() != size) {
      in.fail("the last offset is " + std::to_string(offsets.back()) + " but the connectivity size is " + std::to_string(size));
    }
    const std::string_view conn = in.token("CONNECTIVITY");
    if (conn != "CONNECTIVITY")
      in.fail("expected CONNECTIVITY after the offsets, found '" + quote_token(conn) + "' (wrong count?)");
    num.begin(in.rest_of_line());
    const std::size_t base = out.verts.size();
    std::size_t c = 0;
    for (long long i = 0; i < size; ++i) {
      if (c + 1 < offsets.size() && offsets[c] == i) {
        if (!num.binary()) in.peek();  // moves to the cell's first index, so that line() is its line
        while (c + 1 < offsets.size() && offsets[c] == i) {
          out.line.push_back(num.line());
          ++c;
        }
      }
      out.verts.push_back(point_index(num, npoints));
    }
    num.end();
    for (; c + 1 < offsets.size(); ++c) out.line.push_back(num.line());  // empty trailing cells
    for (std::size_t i = 1; i < offsets.size(); ++i) out.start.push_back(static_cast<std::uint32_t>(base + offsets[i]));
    return;
  }
  long long used = 0;
  num.begin("int");
  for (long long i = 0; i < n; ++i) {
    if (num.ascii_at_end())
      in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " cells " + std::string(kw) +
              " announced");
    long long k = 0;
    if (num.binary()) {
      k = num.integer("a cell point count");
    } else {
      const std::string_view t = in.token("a cell point count");
      if (!parse_integer(t, k)) in.fail("expected a cell point count, found '" + quote_token(t) + "' (wrong cell count?)");
    }
    if (k < 0 || used + k + 1 > size) {
      num.fail("cell " + std::to_string(i) + " with " + std::to_string(k) + " points overflows the list size " +
               std::to_string(size) + " of " + std::string(kw) + " (wrong counts?)");
    }
    out.line.push_back(num.line());
    for (long long j = 0; j < k; ++j) out.verts.push_back(point_index(num, npoints));
    out.start.push_back(static_cast<std::uint32_t>(out.verts.size()));
    used += k + 1;
  }
  num.end();
  if (used != size) {
    in.fail(std::string(kw) + " announced a list size of " + std::to_string(size) + " but its cells hold " +
            std::to_string(used) + " numbers");
  }
}

// n values; kept as integer groups when `keep` is given.
void read_values(Numbers& num, std::string_view type, long long n, std::vector<int>* keep) {
  num.begin(type);
  if (!keep) {
    num.skip(n, "a data value");
    num.end();
    return;
  }
  keep->reserve(static_cast<std::size_t>(std::min<long long>(n, 1 << 24)));
  for (long long i = 0; i < n; ++i) {
    const double v = num.real("a group value");
    if (!(std::abs(v) < 2e9) || v != std::floor(v)) num.fail("group value " + std::to_string(v) + " is not an integer");
    keep->push_back(static_cast<int>(v));
  }
  num.end();
}

void skip_metadata(TextScanner& in) {
  in.rest_of_line();  // the rest of the METADATA line; the block ends at a blank line
  while (in.offset() < in.text().size()) {
    if (in.rest_of_line().empty()) break;
  }
}

void skip_optional_metadata(TextScanner& in) {
  if (in.peek() == "METADATA") {
    in.token("METADATA");
    skip_metadata(in);
  }
}

}  // namespace

VtkData parse_vtk_legacy(const std::string& path) {
  TextScanner in(path);
  VtkData d;
  if (in.text().empty()) in.fail("empty file (expected '# vtk DataFile Version')");
  const std::string_view head = in.rest_of_line();
  if (head.substr(0, 5) != "# vtk")
    in.fail_at(1, "not a legacy VTK file: the first line must start with '# vtk DataFile Version'");
  in.rest_of_line();  // title
  if (in.at_end()) in.fail("file ends before the ASCII/BINARY line");
  const std::size_t fmt_line = in.line();
  const std::string_view fmt = in.rest_of_line();
  if (fmt != "ASCII" && fmt != "BINARY") in.fail_at(fmt_line, "expected ASCII or BINARY, found '" + quote_token(fmt) + "'");
  Numbers num(in, fmt == "BINARY");
  const std::string_view ds = in.token("DATASET");
  if (ds != "DATASET") in.fail("expected DATASET, found '" + quote_token(ds) + "'");
  d.dataset = std::string(in.token_in_line("the dataset type"));
  in.end_line("the line is 'DATASET type'");
  const bool poly = d.dataset == "POLYDATA";
  if (!poly && d.dataset != "UNSTRUCTURED_GRID") {
    in.fail("VTK dataset " + quote_token(d.dataset) + " is not supported (only POLYDATA and UNSTRUCTURED_GRID)");
  }
  bool have_points = false;
  Cells category[4];  // POLYDATA: vertices, lines, polygons, strips; UNSTRUCTURED_GRID: [0]
  const std::uint8_t category_type[4] = {kVtkPolyVertex, kVtkPolyLine, kVtkPolygon, kVtkTriangleStrip};
  bool have_types = false;
  int attributes = 0;  // 0 none yet, 1 point data, 2 cell data
  long long attr_n = 0;
  std::size_t total_cells = 0;
  while (!in.at_end()) {
    const std::string_view kw = in.token("a section keyword");
    if (kw == "POINTS") {
      if (have_points) in.fail("a second POINTS section");
      const long long n = count(in, "the point count");
      const std::string_view ptype = in.token_in_line("the point data type");
      in.end_line("the line is 'POINTS count type'");
      num.begin(ptype);
      d.points.reserve(static_cast<std::size_t>(std::min<long long>(n, static_cast<long long>(in.text().size() / 6 + 1))));
      for (long long i = 0; i < n; ++i) {
        if (num.ascii_at_end())
          in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " points POINTS announced");
        Vec3 p;
        p.x = num.real("a point coordinate");
        d.point_line.push_back(num.line());
        p.y = num.real("a point coordinate");
        p.z = num.real("a point coordinate");
        if (!is_finite(p)) num.fail("point " + std::to_string(i) + " has a coordinate that is NaN or infinite");
        d.points.push_back(p);
      }
      num.end();
      have_points = true;
      skip_optional_metadata(in);
    } else if (poly && (kw == "VERTICES" || kw == "LINES" || kw == "POLYGONS" || kw == "TRIANGLE_STRIPS")) {
      const int c = kw == "VERTICES" ? 0 : kw == "LINES" ? 1 : kw == "POLYGONS" ? 2 : 3;
      if (category[c].size() > 0) in.fail("a second " + std::string(kw) + " section");
      read_cells(in, num, kw, category[c], d.points.size(), have_points);
      skip_optional_metadata(in);
    } else if (!poly && kw == "CELLS") {
      if (category[0].size() > 0) in.fail("a second CELLS section");
      read_cells(in, num, kw, category[0], d.points.size(), have_points);
      skip_optional_metadata(in);
    } else if (!poly && kw == "CELL_TYPES") {
      if (have_types) in.fail("a second CELL_TYPES section");
      const long long n = count(in, "the cell count");
      const std::size_t kw_line = in.line();
      in.end_line("the line is 'CELL_TYPES count'");
      if (static_cast<std::size_t>(n) != category[0].size()) {
        in.fail_at(kw_line,
                   "CELL_TYPES announces " + std::to_string(n) + " cells but CELLS has " + std::to_string(category[0].size()));
      }
      d.cell_type.reserve(static_cast<std::size_t>(n));
      num.begin("int");
      for (long long i = 0; i < n; ++i) {
        const long long t = num.integer("a cell type");
        if (t < 1 || t > 255) num.fail("a cell type " + std::to_string(t) + " is out of range [1, 255]");
        d.cell_type.push_back(static_cast<std::uint8_t>(t));
      }
      num.end();
      have_types = true;
      skip_optional_metadata(in);
    } else if (kw == "CELL_DATA" || kw == "POINT_DATA") {
      attr_n = count(in, "the value count");
      const std::size_t kw_line = in.line();
      in.end_line("the line is '" + std::string(kw) + " count'");
      attributes = kw == "CELL_DATA" ? 2 : 1;
      total_cells = poly ? category[0].size() + category[1].size() + category[2].size() + category[3].size() : category[0].size();
      if (attributes == 2 && static_cast<std::size_t>(attr_n) != total_cells) {
        in.fail_at(kw_line, "CELL_DATA announces " + std::to_string(attr_n) + " values but there are " +
                                std::to_string(total_cells) + " cells");
      }
      if (attributes == 1 && static_cast<std::size_t>(attr_n) != d.points.size()) {
        in.fail_at(kw_line, "POINT_DATA announces " + std::to_string(attr_n) + " values but there are " +
                                std::to_string(d.points.size()) + " points");
      }
    } else if (kw == "FIELD") {
      in.token_in_line("the field name");
      const long long arrays = count(in, "the array count");
      in.end_line("the line is 'FIELD name arrays'");
      for (long long a = 0; a < arrays; ++a) {
        const std::string_view name = in.token("an array name");
        const long long comps = in.integer_in("the component count", 1, 1 << 20, true);
        const long long tuples = count(in, "the tuple count");
        const std::string_view type = in.token_in_line("the array data type");
        in.end_line("the line is 'name components tuples type'");
        if (type == "string") in.fail("string arrays in FIELD data are not supported");
        const bool keep = attributes == 2 && comps == 1 && d.group_field.empty() && vtk_is_group_array(name) &&
                          static_cast<std::size_t>(tuples) == total_cells;
        if (keep) d.group_field = std::string(name);
        read_values(num, type, comps * tuples, keep ? &d.cell_group : nullptr);
        skip_optional_metadata(in);
      }
    } else if (kw == "SCALARS" || kw == "COLOR_SCALARS" || kw == "LOOKUP_TABLE" || kw == "VECTORS" || kw == "NORMALS" ||
               kw == "TEXTURE_COORDINATES" || kw == "TENSORS" || kw == "TENSORS6" || kw == "GLOBAL_IDS" || kw == "PEDIGREE_IDS") {
      const std::string_view name = in.token_in_line("the attribute name");
      if (kw == "LOOKUP_TABLE") {
        const long long size = count(in, "the table size");
        in.end_line("the line is 'LOOKUP_TABLE name size'");
        read_values(num, num.binary() ? "unsigned_char" : "float", 4 * size, nullptr);
        continue;
      }
      if (attributes == 0) in.fail(std::string(kw) + " outside POINT_DATA or CELL_DATA");
      long long per = 1;
      std::string_view type = "unsigned_char";  // COLOR_SCALARS in binary files
      if (kw == "SCALARS") {
        type = in.token_in_line("the data type");
        if (!in.line_done()) per = in.integer_in("the component count", 1, 4, true);
        in.end_line("the line is 'SCALARS name type [components]'");
        if (in.peek() == "LOOKUP_TABLE") {
          in.token("LOOKUP_TABLE");
          in.rest_of_line();
        }
      } else if (kw == "COLOR_SCALARS") {
        per = in.integer_in("the value count", 1, 1 << 20, true);
        in.end_line("the line is 'COLOR_SCALARS name values'");
      } else if (kw == "TEXTURE_COORDINATES") {
        per = in.integer_in("the dimension", 1, 3, true);
        type = in.rest_of_line();
      } else {
        per = kw == "VECTORS" || kw == "NORMALS" ? 3 : kw == "TENSORS" ? 9 : kw == "TENSORS6" ? 6 : 1;
        type = in.rest_of_line();
      }
      const bool keep = kw == "SCALARS" && attributes == 2 && per == 1 && d.group_field.empty() && vtk_is_group_array(name);
      if (keep) d.group_field = std::string(name);
      read_values(num, type, per * attr_n, keep ? &d.cell_group : nullptr);
      skip_optional_metadata(in);
    } else if (kw == "METADATA") {
      skip_metadata(in);
    } else {
      in.fail("unknown or unsupported VTK keyword '" + quote_token(kw) + "'");
    }
  }
  if (!have_points) in.fail("no POINTS section in the file");
  if (poly) {
    for (int c = 0; c < 4; ++c) {
      const Cells& src = category[c];
      const std::uint32_t base = static_cast<std::uint32_t>(d.cell_verts.size());
      d.cell_verts.insert(d.cell_verts.end(), src.verts.begin(), src.verts.end());
      for (std::size_t i = 1; i < src.start.size(); ++i) d.cell_start.push_back(base + src.start[i]);
      d.cell_line.insert(d.cell_line.end(), src.line.begin(), src.line.end());
      d.cell_type.insert(d.cell_type.end(), src.size(), category_type[c]);
    }
  } else {
    if (category[0].size() > 0 && !have_types) in.fail("CELLS without CELL_TYPES");
    if (d.cell_type.size() != category[0].size()) {
      in.fail("CELL_TYPES gives " + std::to_string(d.cell_type.size()) + " types for the " + std::to_string(category[0].size()) +
              " cells of CELLS (CELL_TYPES must follow CELLS)");
    }
    d.cell_start = std::move(category[0].start);
    d.cell_verts = std::move(category[0].verts);
    d.cell_line = std::move(category[0].line);
  }
  vtk_check_cell_sizes(d, path);
  return d;
}

void vtk_check_cell_sizes(const VtkData& d, const std::string& path) {
  for (std::size_t c = 0; c + 1 < d.cell_start.size(); ++c) {
    const std::uint32_t k = d.cell_start[c + 1] - d.cell_start[c];
    int need = 0;
    switch (d.cell_type[c]) {
      case kVtkVertex: need = 1; break;
      case kVtkLine: need = 2; break;
      case kVtkTriangle: need = 3; break;
      case kVtkPixel:
      case kVtkQuad:
      case kVtkTetra: need = 4; break;
      case kVtkVoxel:
      case kVtkHexahedron: need = 8; break;
      case kVtkWedge: need = 6; break;
      case kVtkPyramid: need = 5; break;
      default: break;
    }
    if (need != 0 && k != static_cast<std::uint32_t>(need)) {
      throw InputError(path, d.cell_line[c],
                       "cell " + std::to_string(c) + " has " + std::to_string(k) + " points but a " +
                           vtk_cell_type_name(d.cell_type[c]) + " has " + std::to_string(need));
    }
  }
}

PolyMesh read_vtk_surface(const std::string& path) { return vtk_surface(parse_vtk_legacy(path), path); }

PolyMesh vtk_surface(VtkData d, const std::string& path) {
  PolyMesh m;
  m.points = std::move(d.points);
  m.point_line = std::move(d.point_line);
  const std::size_t nc = d.cell_type.size();
  std::uint32_t buf[4];
  for (std::size_t c = 0; c < nc; ++c) {
    const int type = d.cell_type[c];
    const std::span<const std::uint32_t> cv(d.cell_verts.data() + d.cell_start[c], d.cell_start[c + 1] - d.cell_start[c]);
    const int g = d.cell_group.empty() ? 0 : d.cell_group[c];
    const std::uint32_t line = d.cell_line[c];
    switch (type) {
      case kVtkVertex:
      case kVtkPolyVertex:
      case kVtkLine:
      case kVtkPolyLine: break;
      case kVtkTriangle:
      case kVtkPolygon:
      case kVtkQuad: m.add_face(cv, g, line); break;
      case kVtkPixel:
        buf[0] = cv[0], buf[1] = cv[1], buf[2] = cv[3], buf[3] = cv[2];
        m.add_face(std::span<const std::uint32_t>(buf, 4), g, line);
        break;
      case kVtkTriangleStrip:
        if (cv.size() < 3) throw InputError(path, line, "triangle strip " + std::to_string(c) + " has fewer than 3 points");
        for (std::size_t j = 0; j + 2 < cv.size(); ++j) {
          // Every second triangle of a strip is reversed to keep one orientation.
          buf[0] = cv[j + (j & 1)], buf[1] = cv[j + 1 - (j & 1)], buf[2] = cv[j + 2];
          m.add_face(std::span<const std::uint32_t>(buf, 3), g, line);
        }
        break;
      default:
        if (vtk_cell_is_volume(type)) {
          throw InputError(path, line,
                           "cell " + std::to_string(c) + " is a " + vtk_cell_type_name(type) +
                               ", a volume cell; a surface file may only hold triangles, quads and polygons");
        }
        throw InputError(path, line,
                         "cell " + std::to_string(c) + " is a " + vtk_cell_type_name(type) +
                             ", which is not supported in a surface (only triangles, quads, polygons, pixels "
                             "and triangle strips; first-order cells)");
    }
  }
  if (m.num_faces() == 0) throw InputError(path, 0, "no surface cells (triangles, quads or polygons) in the file");
  return m;
}

void write_vtk_surface(const std::string& path, const PolyMesh& mesh) {
  const std::size_t nf = mesh.num_faces();
  bool groups = false;
  for (std::size_t f = 0; f < nf && f < mesh.face_group.size(); ++f) groups = groups || mesh.face_group[f] != 0;
  AtomicFile file(path);
  {
    TextOut out(file.stream());
    out << "# vtk DataFile Version 3.0\nhexcycle surface\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    out << "POINTS " << mesh.points.size() << " double\n";
    for (const Vec3& p : mesh.points) out.point(p) << '\n';
    out << "CELLS " << nf << ' ' << mesh.face_verts.size() + nf << '\n';
    for (std::size_t f = 0; f < nf; ++f) {
      const auto fv = mesh.face(f);
      out << fv.size();
      for (std::uint32_t v : fv) out << ' ' << v;
      out << '\n';
    }
    out << "CELL_TYPES " << nf << '\n';
    for (std::size_t f = 0; f < nf; ++f) {
      const std::size_t k = mesh.face(f).size();
      out << (k == 3 ? "5\n" : k == 4 ? "9\n" : "7\n");
    }
    if (groups) {
      out << "CELL_DATA " << nf << "\nSCALARS group int 1\nLOOKUP_TABLE default\n";
      for (std::size_t f = 0; f < nf; ++f) out << mesh.face_group[f] << '\n';
    }
  }
  file.commit();
}

}  // namespace hexcycle::io
