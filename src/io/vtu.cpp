#include "io/vtu.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/errors.h"
#include "io/byte_reader.h"
#include "io/text_scanner.h"

namespace hexcycle::io {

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
  if (!parse_integer(tag.attr(key), v) || v < 0 || v > kMaxCount) {
    in.advance_to(tag.begin);
    in.fail("<" + std::string(tag.name) + "> needs a valid " + std::string(key) + " attribute");
  }
  return v;
}

std::optional<BinType> vtu_type(std::string_view s) {
  return bin_type_named(s, {"Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Float32", "Float64"});
}

// Bytes of a binary data array: base64 text (padding may end a chunk and a new one start, as
// writers encode the header and the data apart) or raw bytes. Errors name the array and the
// byte offset in the file.
class ArrayBytes {
 public:
  ArrayBytes(const std::string& path, std::string_view file, std::size_t from, std::size_t end, bool base64, std::string array)
      : path_(path), file_(file), pos_(from), end_(end), base64_(base64), array_(std::move(array)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_, 0, "at byte " + std::to_string(pos_) + ": DataArray " + array_ + ": " + what);
  }
  // The next n bytes. Throws when the data ends first.
  std::string take(std::size_t n) {
    if (!base64_) {
      if (end_ - pos_ < n) fail("the data ends after " + std::to_string(end_ - pos_) + " of " + std::to_string(n) + " bytes");
      std::string out(file_.substr(pos_, n));
      pos_ += n;
      return out;
    }
    std::string out = std::move(pending_);
    pending_.clear();
    while (out.size() < n) {
      unsigned v[4];
      int k = 0, pad = 0;
      while (k < 4) {
        if (pos_ >= end_)
          fail("the base64 data ends early (" + std::to_string(out.size()) + " of " + std::to_string(n) + " bytes)");
        const char c = file_[pos_++];
        if (is_space(c)) continue;
        int d = -1;
        if (c >= 'A' && c <= 'Z') d = c - 'A';
        else if (c >= 'a' && c <= 'z') d = c - 'a' + 26;
        else if (c >= '0' && c <= '9') d = c - '0' + 52;
        else if (c == '+') d = 62;
        else if (c == '/') d = 63;
        else if (c == '=' && k >= 2) d = 0, ++pad;
        if (d < 0 || (pad > 0 && c != '=')) fail("'" + quote_token(std::string_view(&c, 1)) + "' is not base64");
        v[k++] = static_cast<unsigned>(d);
      }
      const unsigned w = v[0] << 18 | v[1] << 12 | v[2] << 6 | v[3];
      out.push_back(static_cast<char>(w >> 16));
      if (pad < 2) out.push_back(static_cast<char>((w >> 8) & 0xff));
      if (pad < 1) out.push_back(static_cast<char>(w & 0xff));
    }
    pending_ = out.substr(n);
    out.resize(n);
    return out;
  }
  std::size_t offset() const { return pos_; }

 private:
  std::string path_;
  std::string_view file_;
  std::size_t pos_, end_;
  bool base64_;
  std::string array_;
  std::string pending_;
};

struct Layout {
  bool big_endian = false;
  BinType header = BinType::u32;
  bool zlib = false;
};

// The decoded bytes of a binary array (header, then the data or zlib blocks).
std::string binary_payload(ArrayBytes& src, const Layout& lay, const std::string& path) {
  const std::size_t hs = bin_size(lay.header);
  auto header_value = [&](std::string_view what) {
    const std::string b = src.take(hs);
    ByteReader r(path, b, lay.big_endian);
    const long long v = r.integer(lay.header, what);
    if (v < 0 || static_cast<std::uintmax_t>(v) > kMaxInputBytes)
      src.fail(std::string(what) + " " + std::to_string(v) + " is out of range");
    return static_cast<std::size_t>(v);
  };
  if (!lay.zlib) return src.take(header_value("the byte count"));
  const std::size_t blocks = header_value("the block count");
  const std::size_t block_size = header_value("the block size");
  const std::size_t last_size = header_value("the last block size");
  if (blocks > kMaxInputBytes / 8) src.fail("block count " + std::to_string(blocks) + " is out of range");
  std::vector<std::size_t> sizes;
  std::size_t total_in = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    sizes.push_back(header_value("a compressed block size"));
    total_in += sizes.back();
  }
  std::string out;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t want = b + 1 == blocks && last_size != 0 ? last_size : block_size;
    const std::string in = src.take(sizes[b]);
    // zlib expands at most about 1032 times: a larger claim is a corrupt header, not a reason to allocate.
    if (want > 1100 * (in.size() + 16) || out.size() + want > kMaxInputBytes)
      src.fail("block " + std::to_string(b) + " claims " + std::to_string(want) + " bytes from " + std::to_string(in.size()));
    const std::size_t at = out.size();
    out.resize(at + want);
    uLongf got = static_cast<uLongf>(want);
    const int rc = uncompress(reinterpret_cast<Bytef*>(out.data() + at), &got, reinterpret_cast<const Bytef*>(in.data()),
                              static_cast<uLong>(in.size()));
    if (rc != Z_OK || got != want)
      src.fail("zlib block " + std::to_string(b) + " does not decompress to " + std::to_string(want) + " bytes");
  }
  (void)total_in;
  return out;
}

// Values of a data array's ASCII text, from `pos` to the next '<'.
void ascii_values(TextScanner& in, std::size_t pos, std::vector<double>& out, std::string_view array) {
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
    double v = 0;
    if (!parse_real(tok, v)) {
      in.advance_to(i);
      in.fail("DataArray " + std::string(array) + ": expected a number, found '" + quote_token(tok) + "'");
    }
    out.push_back(v);
    i = j;
  }
}

// A value as a message shows it: integers without a fraction.
std::string value_text(double v) {
  if (std::abs(v) < 9e15 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

struct PendingArray {
  std::string name;  // "Points", "connectivity", "offsets", "types" or the group array's
  BinType type = BinType::f64;
  std::size_t tag_begin = 0;
  std::size_t appended_offset = 0;
  std::vector<double>* out = nullptr;
};

void decode_binary(const std::string& path, std::string_view payload, BinType type, std::vector<double>& out, const Layout& lay,
                   ArrayBytes& src) {
  const std::size_t s = bin_size(type);
  if (payload.size() % s != 0)
    src.fail("a byte count of " + std::to_string(payload.size()) + " is no multiple of the value size " + std::to_string(s));
  ByteReader r(path, payload, lay.big_endian);
  out.reserve(payload.size() / s);
  for (std::size_t i = 0; i < payload.size() / s; ++i) out.push_back(r.real(type, "a value"));
}

}  // namespace

VtkData parse_vtu(const std::string& path) {
  TextScanner in(path);
  std::size_t pos = 0;
  XmlTag tag;
  if (!next_tag(in, pos, tag) || tag.name != "VTKFile") in.fail("not a VTK XML file: no <VTKFile> element");
  auto fail_at_tag = [&](const XmlTag& t, const std::string& what) {
    in.advance_to(std::max(in.offset(), t.begin));
    in.fail(what);
  };
  if (tag.attr("type") != "UnstructuredGrid")
    fail_at_tag(tag, "VTK XML type '" + quote_token(tag.attr("type")) + "' is not supported (expected UnstructuredGrid)");
  Layout lay;
  const std::string_view order = tag.attr("byte_order");
  if (order == "BigEndian") lay.big_endian = true;
  else if (!order.empty() && order != "LittleEndian") fail_at_tag(tag, "unknown byte_order '" + quote_token(order) + "'");
  const std::string_view ht = tag.attr("header_type");
  if (ht == "UInt64") lay.header = BinType::u64;
  else if (!ht.empty() && ht != "UInt32")
    fail_at_tag(tag, "header_type '" + quote_token(ht) + "' is not supported (UInt32 or UInt64)");
  const std::string_view comp = tag.attr("compressor");
  if (comp == "vtkZLibDataCompressor") lay.zlib = true;
  else if (!comp.empty())
    fail_at_tag(tag, "compressor '" + quote_token(comp) + "' is not supported (vtkZLibDataCompressor, or none)");
  std::vector<std::string_view> stack;
  if (!tag.self_closing) stack.push_back(tag.name);
  long long npoints = -1, ncells = -1;
  std::vector<double> coords, conn, offsets, types, group;
  bool have_conn = false, have_offsets = false, have_types = false, have_points = false;
  std::size_t types_line = 0;
  int pieces = 0;
  std::size_t piece_line = 0;
  std::string group_name;
  std::vector<PendingArray> appended;
  std::size_t appended_data = std::string_view::npos;  // offset of the byte after AppendedData's '_'
  bool appended_base64 = true;
  while (next_tag(in, pos, tag)) {
    if (tag.closing) {
      if (stack.empty() || stack.back() != tag.name) {
        fail_at_tag(tag, "closing tag </" + quote_token(tag.name) + "> does not match" +
                             (stack.empty() ? std::string() : " <" + std::string(stack.back()) + ">"));
      }
      stack.pop_back();
      continue;
    }
    if (tag.name == "AppendedData") {
      const std::string_view enc = tag.attr("encoding");
      if (enc != "raw" && enc != "base64") fail_at_tag(tag, "AppendedData encoding must be raw or base64");
      appended_base64 = enc == "base64";
      const std::size_t us = in.text().find('_', tag.end);
      if (us == std::string_view::npos) fail_at_tag(tag, "AppendedData has no '_' before its data");
      appended_data = us + 1;
      break;  // raw data may hold any byte, '<' too: nothing after it is parsed as XML
    }
    if (tag.name == "Piece") {
      if (++pieces > 1) fail_at_tag(tag, "VTU files with several pieces are not supported");
      in.advance_to(std::max(in.offset(), tag.begin));
      piece_line = in.line();
      npoints = count_attr(in, tag, "NumberOfPoints");
      ncells = count_attr(in, tag, "NumberOfCells");
    }
    if (tag.name == "DataArray") {
      const std::string_view parent = stack.empty() ? std::string_view() : stack.back();
      const std::string_view name = tag.attr("Name");
      std::vector<double>* out = nullptr;
      if (parent == "Points" && !have_points) {
        if (tag.attr("NumberOfComponents") != "3") fail_at_tag(tag, "the Points DataArray must have NumberOfComponents=\"3\"");
        out = &coords, have_points = true;
      } else if (parent == "Cells" && name == "connectivity" && !have_conn) {
        out = &conn, have_conn = true;
      } else if (parent == "Cells" && name == "offsets" && !have_offsets) {
        out = &offsets, have_offsets = true;
      } else if (parent == "Cells" && name == "types" && !have_types) {
        out = &types, have_types = true;
        in.advance_to(std::max(in.offset(), tag.begin));
        types_line = in.line();
      } else if (parent == "CellData" && group_name.empty() && vtk_is_group_array(name)) {
        const std::string_view nc = tag.attr("NumberOfComponents");
        if (nc.empty() || nc == "1") group_name = std::string(name), out = &group;
      }
      if (out) {
        const auto type = vtu_type(tag.attr("type"));
        if (!type)
          fail_at_tag(tag, "DataArray " + quote_token(name) + " has the unknown type '" + quote_token(tag.attr("type")) + "'");
        const std::string_view format = tag.attr("format");
        const std::string aname = parent == "Points" ? "Points" : std::string(name);
        if (format == "ascii" || format.empty()) {
          if (!tag.self_closing) ascii_values(in, pos, *out, aname);
        } else if (format == "binary") {
          const std::size_t end = in.text().find('<', pos);
          if (end == std::string_view::npos) fail_at_tag(tag, "file ends inside DataArray " + aname);
          ArrayBytes src(path, in.text(), pos, end, true, aname);
          const std::string payload = binary_payload(src, lay, path);
          decode_binary(path, payload, *type, *out, lay, src);
        } else if (format == "appended") {
          long long off = 0;
          if (!parse_integer(tag.attr("offset"), off) || off < 0) fail_at_tag(tag, "an appended DataArray needs an offset");
          appended.push_back({aname, *type, tag.begin, static_cast<std::size_t>(off), out});
        } else {
          fail_at_tag(tag, "DataArray " + quote_token(name) + " has the unknown format '" + quote_token(format) + "'");
        }
      }
    }
    if (!tag.self_closing) stack.push_back(tag.name);
  }
  if (appended_data == std::string_view::npos && !stack.empty()) {
    in.advance_to(in.text().size());
    in.fail("file ends inside <" + std::string(stack.back()) + ">");
  }
  for (const PendingArray& a : appended) {
    if (appended_data == std::string_view::npos) {
      in.advance_to(std::max(in.offset(), a.tag_begin));
      in.fail("DataArray " + a.name + " is appended but the file has no AppendedData");
    }
    const std::size_t from = appended_data + a.appended_offset;
    if (from > in.text().size()) {
      in.advance_to(std::max(in.offset(), a.tag_begin));
      in.fail("DataArray " + a.name + ": offset " + std::to_string(a.appended_offset) + " is past the end of the file");
    }
    std::size_t end = in.text().size();
    if (appended_base64) end = std::min(end, in.text().find('<', from));
    ArrayBytes src(path, in.text(), from, end, appended_base64, a.name);
    const std::string payload = binary_payload(src, lay, path);
    decode_binary(path, payload, a.type, *a.out, lay, src);
  }
  if (pieces == 0) in.fail("no <Piece> in the file");
  // Messages about counts point at the <Piece> element.
  if (!have_points) in.fail_at(piece_line, "the <Piece> has no Points array");
  if (!have_conn || !have_offsets || !have_types)
    in.fail_at(piece_line, "the <Cells> element needs connectivity, offsets and types arrays");
  if (static_cast<long long>(coords.size()) != 3 * npoints) {
    in.fail_at(piece_line, "the Points array holds " + std::to_string(coords.size()) + " numbers but NumberOfPoints=" +
                               std::to_string(npoints) + " needs " + std::to_string(3 * npoints));
  }
  if (static_cast<long long>(offsets.size()) != ncells || static_cast<long long>(types.size()) != ncells) {
    in.fail_at(piece_line, "NumberOfCells=" + std::to_string(ncells) + " but there are " + std::to_string(offsets.size()) +
                               " offsets and " + std::to_string(types.size()) + " types");
  }
  if (!group.empty() && static_cast<long long>(group.size()) != ncells) {
    in.fail_at(piece_line,
               "the cell group array has " + std::to_string(group.size()) + " values for " + std::to_string(ncells) + " cells");
  }
  VtkData d;
  d.dataset = "UNSTRUCTURED_GRID";
  d.points.resize(static_cast<std::size_t>(npoints));
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    d.points[i] = {coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]};
    if (!is_finite(d.points[i]))
      in.fail_at(piece_line, "point " + std::to_string(i) + " has a coordinate that is NaN or infinite");
  }
  auto fail_cells = [&](const std::string& what) { in.fail_at(types_line, what); };
  double prev = 0;
  for (std::size_t c = 0; c < types.size(); ++c) {
    const double off = offsets[c];
    if (!(off >= prev && off <= static_cast<double>(conn.size())) || off != static_cast<double>(static_cast<std::size_t>(off))) {
      fail_cells("offset " + value_text(off) + " of cell " + std::to_string(c) +
                 " is invalid (offsets never decrease and end at " + std::to_string(conn.size()) + ")");
    }
    for (auto j = static_cast<std::size_t>(prev); j < static_cast<std::size_t>(off); ++j) {
      const double v = conn[j];
      if (!(v >= 0 && v < static_cast<double>(npoints)) || v != static_cast<double>(static_cast<std::uint32_t>(v))) {
        fail_cells("cell " + std::to_string(c) + " refers to point " + value_text(v) + " but there are " +
                   std::to_string(npoints) + " points");
      }
      d.cell_verts.push_back(static_cast<std::uint32_t>(v));
    }
    const double type = types[c];
    if (!(type >= 1 && type <= 255) || type != static_cast<double>(static_cast<int>(type)))
      fail_cells("cell " + std::to_string(c) + " has the invalid type " + value_text(type));
    d.cell_type.push_back(static_cast<std::uint8_t>(type));
    d.cell_start.push_back(static_cast<std::uint32_t>(d.cell_verts.size()));
    d.cell_line.push_back(static_cast<std::uint32_t>(types_line));
    if (!group.empty()) {
      const double g = group[c];
      if (!(std::abs(g) < 2e9) || g != static_cast<double>(static_cast<int>(g)))
        fail_cells("the group of cell " + std::to_string(c) + " is not an integer");
      d.cell_group.push_back(static_cast<int>(g));
    }
    prev = off;
  }
  if (prev != static_cast<double>(conn.size())) {
    fail_cells("the last offset is " + value_text(prev) + " but the connectivity has " + std::to_string(conn.size()) +
               " entries");
  }
  d.group_field = group_name;
  vtk_check_cell_sizes(d, path);
  return d;
}

PolyMesh read_vtu_surface(const std::string& path) { return vtk_surface(parse_vtu(path), path); }

}  // namespace hexcycle::io
