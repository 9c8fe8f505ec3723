#include "io/msh.h"

#include <algorithm>
#include <array>
#include <map>

#include "io/byte_reader.h"
#include "io/text_scanner.h"

namespace hexcycle::io {

MshElementType msh_element_type(int type) {
  switch (type) {
    case 1: return {1, 2, "2-node line"};
    case 2: return {2, 3, "3-node triangle"};
    case 3: return {2, 4, "4-node quadrangle"};
    case 4: return {3, 4, "4-node tetrahedron"};
    case 5: return {3, 8, "8-node hexahedron"};
    case 6: return {3, 6, "6-node prism"};
    case 7: return {3, 5, "5-node pyramid"};
    case 8: return {1, 3, "3-node line"};
    case 9: return {2, 6, "6-node triangle"};
    case 10: return {2, 9, "9-node quadrangle"};
    case 11: return {3, 10, "10-node tetrahedron"};
    case 12: return {3, 27, "27-node hexahedron"};
    case 13: return {3, 18, "18-node prism"};
    case 14: return {3, 14, "14-node pyramid"};
    case 15: return {0, 1, "1-node point"};
    case 16: return {2, 8, "8-node quadrangle"};
    case 17: return {3, 20, "20-node hexahedron"};
    case 18: return {3, 15, "15-node prism"};
    case 19: return {3, 13, "13-node pyramid"};
    case 20: return {2, 9, "9-node triangle"};
    case 21: return {2, 10, "10-node triangle"};
    case 22: return {2, 12, "12-node triangle"};
    case 23: return {2, 15, "15-node triangle"};
    case 24: return {2, 15, "15-node triangle"};
    case 25: return {2, 21, "21-node triangle"};
    case 26: return {1, 4, "4-node line"};
    case 27: return {1, 5, "5-node line"};
    case 28: return {1, 6, "6-node line"};
    case 29: return {3, 20, "20-node tetrahedron"};
    case 30: return {3, 35, "35-node tetrahedron"};
    case 31: return {3, 56, "56-node tetrahedron"};
    case 92: return {3, 64, "64-node hexahedron"};
    case 93: return {3, 125, "125-node hexahedron"};
    default: return {};
  }
}

namespace {

// Node tag -> 0-based index: identity shift, dense table or sorted pairs, whichever fits.
class NodeMap {
 public:
  void build(const MshData& d, const TextScanner& in) {
    const std::vector<long long>& tags = d.node_tag;
    const std::size_t n = tags.size();
    if (n == 0) return;
    bool shifted = true;
    long long lo = tags[0], hi = tags[0];
    for (std::size_t i = 0; i < n; ++i) {
      shifted = shifted && tags[i] == tags[0] + static_cast<long long>(i);
      lo = std::min(lo, tags[i]);
      hi = std::max(hi, tags[i]);
    }
    first_ = tags[0];
    if (shifted) {
      mode_ = Mode::Shift;
      count_ = n;
      return;
    }
    auto duplicate = [&](std::size_t i) {
      in.fail_at(d.node_line[i], "node tag " + std::to_string(tags[i]) + " is defined twice in $Nodes");
    };
    if (lo >= 0 && static_cast<unsigned long long>(hi) <= 4ull * n + 1024) {
      mode_ = Mode::Dense;
      dense_.assign(static_cast<std::size_t>(hi) + 1, UINT32_MAX);
      for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t& slot = dense_[static_cast<std::size_t>(tags[i])];
        if (slot != UINT32_MAX) duplicate(i);
        slot = static_cast<std::uint32_t>(i);
      }
      return;
    }
    mode_ = Mode::Sorted;
    sorted_.resize(n);
    for (std::size_t i = 0; i < n; ++i) sorted_[i] = {tags[i], static_cast<std::uint32_t>(i)};
    std::sort(sorted_.begin(), sorted_.end());
    for (std::size_t i = 1; i < n; ++i) {
      if (sorted_[i].first == sorted_[i - 1].first) duplicate(std::max(sorted_[i].second, sorted_[i - 1].second));
    }
  }
  std::uint32_t find(long long tag) const {
    switch (mode_) {
      case Mode::Shift: {
        const long long i = tag - first_;
        return (i >= 0 && static_cast<std::size_t>(i) < count_) ? static_cast<std::uint32_t>(i) : UINT32_MAX;
      }
      case Mode::Dense:
        return (tag >= 0 && static_cast<std::size_t>(tag) < dense_.size()) ? dense_[static_cast<std::size_t>(tag)] : UINT32_MAX;
      case Mode::Sorted: {
        auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::pair<long long, std::uint32_t>{tag, 0});
        return (it != sorted_.end() && it->first == tag) ? it->second : UINT32_MAX;
      }
      case Mode::Empty: break;
    }
    return UINT32_MAX;
  }

 private:
  enum class Mode { Empty, Shift, Dense, Sorted };
  Mode mode_ = Mode::Empty;
  long long first_ = 0;
  std::size_t count_ = 0;
  std::vector<std::uint32_t> dense_;
  std::vector<std::pair<long long, std::uint32_t>> sorted_;
};

// Reads the line closing a section; a different line usually means a wrong count.
void expect_end(TextScanner& in, std::string_view end, std::string_view hint) {
  if (in.at_end()) in.fail("file ends before " + std::string(end));
  const std::size_t line = in.line();
  const std::string_view got = in.rest_of_line();
  if (got != end) {
    in.fail_at(line, "expected " + std::string(end) + ", found '" + quote_token(got) + "'" +
                         (hint.empty() ? std::string() : " (" + std::string(hint) + ")"));
  }
}

void skip_section(TextScanner& in, std::string_view head, std::size_t start) {
  const std::string end = "$End" + std::string(head.substr(1));
  while (!in.at_end()) {
    if (in.rest_of_line() == end) return;
  }
  in.fail_at(start, "section " + std::string(head) + " has no " + end);
}

void parse_format(TextScanner& in, MshData& d) {
  const std::string_view ver = in.token_in_line("the MSH version");
  double v = 0;
  if (!parse_real(ver, v)) in.fail("expected the MSH version number, found '" + quote_token(ver) + "'");
  const long long file_type = in.integer_in_line("the file type (0 ASCII, 1 binary)");
  const long long data_size = in.integer_in_line("the data size");
  if (file_type != 0 && file_type != 1) in.fail("unknown MSH file type " + std::to_string(file_type) + " (0 is ASCII, 1 binary)");
  if (v >= 2.0 && v < 3.0) {
    d.major_version = 2;
  } else if (v >= 4.1 && v < 4.2) {
    d.major_version = 4;
  } else {
    in.fail("MSH version " + std::string(ver) + " is not supported; save as MSH 4.1 or 2.2 (Gmsh option Mesh.MshFileVersion)");
  }
  in.end_line("the format line is 'version file-type data-size'");
  if (file_type == 1) {
    if (data_size != 4 && data_size != 8) in.fail("binary MSH with a data size of " + std::to_string(data_size) + " (4 or 8)");
    d.binary_size = static_cast<int>(data_size);
    ByteReader b(in.path(), in.text(), false);
    b.seek(in.offset());
    const std::uint32_t one = b.get<std::uint32_t>("the integer 1 that gives the byte order");
    if (one != 1 && one != 0x01000000u) b.fail_at(in.offset(), "expected the integer 1 (the byte order) after the format line");
    d.big_endian = one != 1;
    in.advance_to(b.offset());
    in.skip_line();
  }
  expect_end(in, "$EndMeshFormat", "");
}

void parse_physical_names(TextScanner& in, MshData& d) {
  const long long n = in.integer_in("number of physical names", 0, kMaxCount);
  in.end_line("the count of physical names");
  for (long long i = 0; i < n; ++i) {
    if (in.at_end()) in.fail("file ends inside $PhysicalNames");
    MshPhysicalName p;
    p.dim = static_cast<int>(in.integer_in("physical dimension", 0, 3));
    p.tag = static_cast<int>(in.integer_in("physical tag", INT32_MIN, INT32_MAX, true));
    std::string_view name = in.rest_of_line();
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
    p.name = std::string(name);
    d.physical_names.push_back(std::move(p));
  }
  expect_end(in, "$EndPhysicalNames", "wrong count of physical names?");
}

void parse_entities(TextScanner& in, MshData& d, std::array<bool, 4>& any_physical) {
  long long count[4];
  const char* what[4] = {"number of point entities", "number of curve entities", "number of surface entities",
                         "number of volume entities"};
  count[0] = in.integer_in(what[0], 0, kMaxCount);
  for (int k = 1; k < 4; ++k) count[k] = in.integer_in(what[k], 0, kMaxCount, true);
  in.end_line("the $Entities counts line has 4 numbers");
  for (int dim = 0; dim < 4; ++dim) {
    for (long long i = 0; i < count[dim]; ++i) {
      if (in.at_end()) in.fail("file ends inside $Entities");
      const int tag = static_cast<int>(in.integer_in("entity tag", INT32_MIN, INT32_MAX));
      const int coords = dim == 0 ? 3 : 6;
      for (int c = 0; c < coords; ++c) (void)in.real_in_line("entity coordinate");
      const long long np = in.integer_in("number of physical tags", 0, kMaxCount, true);
      std::vector<int> tags;
      for (long long k = 0; k < np; ++k) {
        tags.push_back(static_cast<int>(in.integer_in("physical tag", INT32_MIN, INT32_MAX, true)));
        any_physical[dim] = true;
      }
      d.entity_physicals[dim][tag] = std::move(tags);
      if (dim > 0) {
        const long long nb = in.integer_in("number of bounding entities", 0, kMaxCount, true);
        for (long long k = 0; k < nb; ++k) (void)in.integer_in_line("bounding entity tag");
      }
      in.end_line("an entity line");
    }
  }
  expect_end(in, "$EndEntities", "wrong entity counts?");
}

// Reads "x y z" (the first coordinate may start a new line when `x_starts_line`).
void add_node(TextScanner& in, MshData& d, long long tag, bool x_starts_line, bool strict_end) {
  Vec3 p;
  p.x = x_starts_line ? in.real("node x coordinate") : in.real_in_line("node x coordinate");
  const auto line = static_cast<std::uint32_t>(in.line());
  p.y = in.real_in_line("node y coordinate");
  p.z = in.real_in_line("node z coordinate");
  if (!is_finite(p)) in.fail("node " + std::to_string(tag) + " has a coordinate that is NaN or infinite");
  if (strict_end) {
    in.end_line("a node line is 'tag x y z'");
  } else {
    in.skip_line();  // parametric coordinates
  }
  d.nodes.push_back(p);
  d.node_tag.push_back(tag);
  d.node_line.push_back(line);
}

void parse_nodes(TextScanner& in, MshData& d) {
  const std::size_t cap = in.text().size() / 6 + 1;  // a node takes at least 6 bytes
  if (d.major_version == 2) {
    const long long n = in.integer_in("number of nodes", 0, kMaxCount);
    in.end_line("the node count line");
    d.nodes.reserve(std::min<std::size_t>(static_cast<std::size_t>(n), cap));
    for (long long i = 0; i < n; ++i) {
      if (in.at_end())
        in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " nodes $Nodes announced");
      const std::string_view t = in.token("node tag");
      long long tag = 0;
      if (!parse_integer(t, tag)) {
        in.fail("expected a node tag, found '" + quote_token(t) + "'" + (t.front() == '$' ? " (wrong node count?)" : ""));
      }
      add_node(in, d, tag, false, true);
    }
    expect_end(in, "$EndNodes", "wrong node count?");
    return;
  }
  const long long blocks = in.integer_in("number of node blocks", 0, kMaxCount);
  const long long total = in.integer_in("number of nodes", 0, kMaxCount, true);
  (void)in.integer_in_line("minimum node tag");
  (void)in.integer_in_line("maximum node tag");
  in.end_line("the $Nodes header is 'blocks nodes min-tag max-tag'");
  d.nodes.reserve(std::min<std::size_t>(static_cast<std::size_t>(total), cap));
  std::vector<long long> tags;
  for (long long b = 0; b < blocks; ++b) {
    if (in.at_end()) in.fail("file ends inside $Nodes (block " + std::to_string(b + 1) + " of " + std::to_string(blocks) + ")");
    (void)in.integer_in("entity dimension", 0, 3);
    (void)in.integer_in_line("entity tag");
    const long long parametric = in.integer_in("parametric flag", 0, 1, true);
    const long long nn = in.integer_in("number of nodes in the block", 0, kMaxCount, true);
    const std::size_t block_line = in.line();
    in.end_line("a node block header is 'dim entity parametric count'");
    if (static_cast<long long>(d.nodes.size()) + nn > total) {
      in.fail_at(block_line,
                 "the node blocks hold more than the " + std::to_string(total) + " nodes the $Nodes header announced");
    }
    tags.clear();
    for (long long i = 0; i < nn; ++i) {
      if (in.at_end()) in.fail("file ends inside a node block");
      const std::string_view t = in.token("node tag");
      long long tag = 0;
      if (!parse_integer(t, tag)) in.fail("expected a node tag, found '" + quote_token(t) + "' (wrong node count?)");
      in.end_line("a node tag line has one number");
      tags.push_back(tag);
    }
    for (long long i = 0; i < nn; ++i) {
      if (in.at_end()) in.fail("file ends inside a node block");
      add_node(in, d, tags[static_cast<std::size_t>(i)], true, parametric == 0);
    }
  }
  if (static_cast<long long>(d.nodes.size()) != total) {
    in.fail("the node blocks hold " + std::to_string(d.nodes.size()) + " nodes but the $Nodes header announced " +
            std::to_string(total));
  }
  expect_end(in, "$EndNodes", "wrong node count?");
}

// Reads the node tags of a kept element on the current line and appends their indices.
void read_element_nodes(TextScanner& in, MshData& d, const NodeMap& map, int nodes) {
  for (int k = 0; k < nodes; ++k) {
    const long long tag = in.integer_in_line("element node tag");
    const std::uint32_t idx = map.find(tag);
    if (idx == UINT32_MAX) in.fail("element refers to node " + std::to_string(tag) + ", which is not in $Nodes");
    d.elem_nodes.push_back(idx);
  }
  in.end_line("too many nodes for the element type?");
  d.elem_start.push_back(static_cast<std::uint32_t>(d.elem_nodes.size()));
}

void skip_element(MshData& d, int dim, std::size_t line) {
  if (d.skipped[dim]++ == 0) d.first_skipped_line[dim] = line;
}

MshElementType checked_type(TextScanner& in, long long type) {
  const MshElementType t = msh_element_type(static_cast<int>(type));
  if (type < 0 || type > 1000 || t.dim < 0) in.fail("unknown or unsupported Gmsh element type " + std::to_string(type));
  return t;
}

void parse_elements(TextScanner& in, MshData& d, unsigned dims, const NodeMap& map) {
  auto wanted = [dims](int dim) { return ((dims >> dim) & 1u) != 0; };
  auto keep = [&](int type, int dim, int entity, int physical, std::size_t line) {
    d.elem_type.push_back(type);
    d.elem_dim.push_back(dim);
    d.elem_entity.push_back(entity);
    d.elem_physical.push_back(physical);
    d.elem_line.push_back(static_cast<std::uint32_t>(line));
  };
  if (d.major_version == 2) {
    const long long n = in.integer_in("number of elements", 0, kMaxCount);
    in.end_line("the element count line");
    for (long long i = 0; i < n; ++i) {
      if (in.at_end())
        in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " elements $Elements announced");
      const std::string_view t = in.token("element tag");
      long long tag = 0;
      if (!parse_integer(t, tag)) {
        in.fail("expected an element tag, found '" + quote_token(t) + "'" + (t.front() == '$' ? " (wrong element count?)" : ""));
      }
      const std::size_t line = in.line();
      const long long code = in.integer_in_line("element type");
      const MshElementType type = checked_type(in, code);
      const long long ntags = in.integer_in("number of element tags", 0, 1000, true);
      int physical = 0, entity = 0;
      for (long long k = 0; k < ntags; ++k) {
        const long long v = in.integer_in("element tag value", INT32_MIN, INT32_MAX, true);
        if (k == 0) physical = static_cast<int>(v);
        if (k == 1) entity = static_cast<int>(v);
      }
      if (!wanted(type.dim)) {
        skip_element(d, type.dim, line);
        in.skip_line();
        continue;
      }
      keep(static_cast<int>(code), type.dim, entity, physical, line);
      read_element_nodes(in, d, map, type.nodes);
    }
    expect_end(in, "$EndElements", "wrong element count?");
    return;
  }
  const long long blocks = in.integer_in("number of element blocks", 0, kMaxCount);
  const long long total = in.integer_in("number of elements", 0, kMaxCount, true);
  (void)in.integer_in_line("minimum element tag");
  (void)in.integer_in_line("maximum element tag");
  in.end_line("the $Elements header is 'blocks elements min-tag max-tag'");
  long long seen = 0;
  for (long long b = 0; b < blocks; ++b) {
    if (in.at_end())
      in.fail("file ends inside $Elements (block " + std::to_string(b + 1) + " of " + std::to_string(blocks) + ")");
    const int edim = static_cast<int>(in.integer_in("entity dimension", 0, 3));
    const int etag = static_cast<int>(in.integer_in("entity tag", INT32_MIN, INT32_MAX, true));
    const long long code = in.integer_in_line("element type");
    const MshElementType type = checked_type(in, code);
    const long long ne = in.integer_in("number of elements in the block", 0, kMaxCount, true);
    const std::size_t block_line = in.line();
    in.end_line("an element block header is 'dim entity type count'");
    if (type.dim != edim) {
      in.fail_at(block_line, "element type " + std::to_string(code) + " (" + type.name + ") in an entity of dimension " +
                                 std::to_string(edim));
    }
    seen += ne;
    if (seen > total)
      in.fail_at(block_line,
                 "the element blocks hold more than the " + std::to_string(total) + " elements the $Elements header announced");
    const auto it = d.entity_physicals[edim].find(etag);
    const int physical = it == d.entity_physicals[edim].end() || it->second.empty() ? 0 : it->second.front();
    for (long long i = 0; i < ne; ++i) {
      if (in.at_end()) in.fail("file ends inside an element block");
      const std::string_view t = in.token("element tag");
      long long tag = 0;
      if (!parse_integer(t, tag)) in.fail("expected an element tag, found '" + quote_token(t) + "' (wrong element count?)");
      if (!wanted(edim)) {
        skip_element(d, edim, in.line());
        in.skip_line();
        continue;
      }
      keep(static_cast<int>(code), edim, etag, physical, in.line());
      read_element_nodes(in, d, map, type.nodes);
    }
  }
  if (seen != total) {
    in.fail("the element blocks hold " + std::to_string(seen) + " elements but the $Elements header announced " +
            std::to_string(total));
  }
  expect_end(in, "$EndElements", "wrong element count?");
}

// Binary sections (Gmsh's layout: ints of 4 bytes, size_t of the data size, doubles). Each
// starts at the scanner's offset and, once read, moves the scanner past it and its line end.
class MshBinary {
 public:
  MshBinary(TextScanner& in, const MshData& d) : in_(in), r_(in.path(), in.text(), d.big_endian), size_t_(d.binary_size) {
    r_.seek(in.offset());
  }
  ~MshBinary() = default;
  int integer(std::string_view what) { return r_.get<std::int32_t>(what); }
  long long size(std::string_view what, long long most = kMaxCount) {
    const long long v = size_t_ == 8 ? r_.integer(BinType::u64, what) : r_.integer(BinType::u32, what);
    if (v > most)
      r_.fail(std::string(what) + " " + std::to_string(v) + " is out of range (at most " + std::to_string(most) + ")");
    return v;
  }
  double real(std::string_view what) { return r_.get<double>(what); }
  void skip(std::size_t bytes, std::string_view what) {
    r_.need(bytes, what);
    r_.seek(r_.offset() + bytes);
  }
  [[noreturn]] void fail(const std::string& what) const { r_.fail(what); }
  // Moves the scanner past the binary data and the line break after it.
  void done() {
    in_.advance_to(r_.offset());
    if (in_.offset() < in_.text().size() && in_.text()[in_.offset()] == '\n') in_.advance_to(in_.offset() + 1);
  }
  std::size_t size_t_bytes() const { return static_cast<std::size_t>(size_t_); }
  std::size_t remaining() const { return r_.remaining(); }

 private:
  TextScanner& in_;
  ByteReader r_;
  int size_t_;
};

// The header of a 4.1 $Nodes or $Elements section: blocks and total count (the tag range skipped).
std::pair<long long, long long> block_header(MshBinary& b, const std::string& what) {
  const long long blocks = b.size("the number of " + what + " blocks");
  const long long total = b.size("the number of " + what + "s");
  (void)b.size("the minimum " + what + " tag");
  (void)b.size("the maximum " + what + " tag");
  return {blocks, total};
}

void parse_entities_binary(TextScanner& in, MshData& d, std::array<bool, 4>& any_physical) {
  MshBinary b(in, d);
  long long count[4];
  for (long long& c : count) c = b.size("an entity count");
  for (int dim = 0; dim < 4; ++dim) {
    for (long long i = 0; i < count[dim]; ++i) {
      const int tag = b.integer("an entity tag");
      b.skip(8 * (dim == 0 ? 3 : 6), "the entity's coordinates");
      const long long np = b.size("the number of physical tags", static_cast<long long>(b.remaining() / 4));
      std::vector<int> tags;
      for (long long k = 0; k < np; ++k) {
        tags.push_back(b.integer("a physical tag"));
        any_physical[dim] = true;
      }
      d.entity_physicals[dim][tag] = std::move(tags);
      if (dim > 0)
        b.skip(4 * static_cast<std::size_t>(b.size("the number of bounding entities", static_cast<long long>(b.remaining() / 4))),
               "the bounding entities");
    }
  }
  b.done();
  expect_end(in, "$EndEntities", "wrong entity counts?");
}

void add_binary_node(MshBinary& b, MshData& d, long long tag) {
  Vec3 p;
  p.x = b.real("a node coordinate");
  p.y = b.real("a node coordinate");
  p.z = b.real("a node coordinate");
  if (!is_finite(p)) b.fail("node " + std::to_string(tag) + " has a coordinate that is NaN or infinite");
  d.nodes.push_back(p);
  d.node_tag.push_back(tag);
  d.node_line.push_back(0);
}

void parse_nodes_binary(TextScanner& in, MshData& d) {
  if (d.major_version == 2) {
    const long long n = in.integer_in("number of nodes", 0, kMaxCount);
    in.end_line("the node count line");
    MshBinary b(in, d);
    if (static_cast<std::size_t>(n) > b.remaining() / 28)
      b.fail("the " + std::to_string(n) + " nodes announced do not fit in the file");
    d.nodes.reserve(static_cast<std::size_t>(n));
    for (long long i = 0; i < n; ++i) add_binary_node(b, d, b.integer("a node tag"));
    b.done();
    expect_end(in, "$EndNodes", "wrong node count?");
    return;
  }
  MshBinary b(in, d);
  const auto [blocks, total] = block_header(b, "node");
  if (static_cast<std::size_t>(total) > b.remaining() / 24)
    b.fail("the " + std::to_string(total) + " nodes announced do not fit in the file");
  d.nodes.reserve(static_cast<std::size_t>(total));
  std::vector<long long> tags;
  for (long long k = 0; k < blocks; ++k) {
    const int dim = b.integer("the entity dimension");
    (void)b.integer("the entity tag");
    const int parametric = b.integer("the parametric flag");
    if (dim < 0 || dim > 3 || parametric < 0 || parametric > 1)
      b.fail("a node block header with dimension " + std::to_string(dim) + " and parametric flag " + std::to_string(parametric));
    const long long nn = b.size("the number of nodes in the block");
    if (static_cast<long long>(d.nodes.size()) + nn > total)
      b.fail("the node blocks hold more than the " + std::to_string(total) + " nodes the $Nodes header announced");
    tags.clear();
    for (long long i = 0; i < nn; ++i) tags.push_back(b.size("a node tag", INT64_MAX));
    for (long long i = 0; i < nn; ++i) {
      add_binary_node(b, d, tags[static_cast<std::size_t>(i)]);
      if (parametric) b.skip(8 * static_cast<std::size_t>(dim), "the parametric coordinates");
    }
  }
  if (static_cast<long long>(d.nodes.size()) != total) {
    b.fail("the node blocks hold " + std::to_string(d.nodes.size()) + " nodes but the $Nodes header announced " +
           std::to_string(total));
  }
  b.done();
  expect_end(in, "$EndNodes", "wrong node count?");
}

void parse_elements_binary(TextScanner& in, MshData& d, unsigned dims, const NodeMap& map) {
  auto wanted = [dims](int dim) { return ((dims >> dim) & 1u) != 0; };
  auto node = [&](MshBinary& b, long long tag) {
    const std::uint32_t idx = map.find(tag);
    if (idx == UINT32_MAX) b.fail("element refers to node " + std::to_string(tag) + ", which is not in $Nodes");
    d.elem_nodes.push_back(idx);
  };
  auto type_of = [](MshBinary& b, long long code) {
    const MshElementType t = msh_element_type(static_cast<int>(code));
    if (code < 0 || code > 1000 || t.dim < 0) b.fail("unknown or unsupported Gmsh element type " + std::to_string(code));
    return t;
  };
  auto keep = [&](int type, int dim, int entity, int physical) {
    d.elem_type.push_back(type);
    d.elem_dim.push_back(dim);
    d.elem_entity.push_back(entity);
    d.elem_physical.push_back(physical);
    d.elem_line.push_back(0);
  };
  if (d.major_version == 2) {
    const long long n = in.integer_in("number of elements", 0, kMaxCount);
    in.end_line("the element count line");
    MshBinary b(in, d);
    long long seen = 0;
    while (seen < n) {
      const int code = b.integer("an element type");
      const MshElementType type = type_of(b, code);
      const long long follow = b.integer("the number of elements that follow");
      const long long ntags = b.integer("the number of tags");
      if (follow < 1 || follow > n - seen || ntags < 0 || ntags > 1000)
        b.fail("an element block header with " + std::to_string(follow) + " elements and " + std::to_string(ntags) + " tags");
      for (long long i = 0; i < follow; ++i) {
        (void)b.integer("an element tag");
        int physical = 0, entity = 0;
        for (long long k = 0; k < ntags; ++k) {
          const int v = b.integer("an element tag value");
          if (k == 0) physical = v;
          if (k == 1) entity = v;
        }
        if (!wanted(type.dim)) {
          skip_element(d, type.dim, 0);
          b.skip(4 * static_cast<std::size_t>(type.nodes), "the element's nodes");
          continue;
        }
        keep(code, type.dim, entity, physical);
        for (int k = 0; k < type.nodes; ++k) node(b, b.integer("an element node tag"));
        d.elem_start.push_back(static_cast<std::uint32_t>(d.elem_nodes.size()));
      }
      seen += follow;
    }
    b.done();
    expect_end(in, "$EndElements", "wrong element count?");
    return;
  }
  MshBinary b(in, d);
  const auto [blocks, total] = block_header(b, "element");
  long long seen = 0;
  for (long long k = 0; k < blocks; ++k) {
    const int edim = b.integer("the entity dimension");
    const int etag = b.integer("the entity tag");
    const int code = b.integer("the element type");
    const MshElementType type = type_of(b, code);
    const long long ne = b.size("the number of elements in the block");
    if (type.dim != edim) {
      b.fail("element type " + std::to_string(code) + " (" + type.name + ") in an entity of dimension " + std::to_string(edim));
    }
    seen += ne;
    if (seen > total)
      b.fail("the element blocks hold more than the " + std::to_string(total) + " elements the $Elements header announced");
    if (static_cast<std::size_t>(ne) > b.remaining() / (b.size_t_bytes() * (1 + static_cast<std::size_t>(type.nodes))))
      b.fail("the " + std::to_string(ne) + " elements of the block do not fit in the file");
    const auto it = d.entity_physicals[edim].find(etag);
    const int physical = it == d.entity_physicals[edim].end() || it->second.empty() ? 0 : it->second.front();
    for (long long i = 0; i < ne; ++i) {
      (void)b.size("an element tag", INT64_MAX);
      if (!wanted(edim)) {
        skip_element(d, edim, 0);
        b.skip(b.size_t_bytes() * static_cast<std::size_t>(type.nodes), "the element's nodes");
        continue;
      }
      keep(code, edim, etag, physical);
      for (int n = 0; n < type.nodes; ++n) node(b, b.size("an element node tag", INT64_MAX));
      d.elem_start.push_back(static_cast<std::uint32_t>(d.elem_nodes.size()));
    }
  }
  if (seen != total) {
    b.fail("the element blocks hold " + std::to_string(seen) + " elements but the $Elements header announced " +
           std::to_string(total));
  }
  b.done();
  expect_end(in, "$EndElements", "wrong element count?");
}

}  // namespace

MshData parse_msh(const std::string& path, unsigned dims) {
  TextScanner in(path);
  MshData d;
  std::array<bool, 4> any_physical{false, false, false, false};
  NodeMap map;
  bool have_nodes = false, have_elements = false;
  if (in.at_end()) in.fail("empty file (expected $MeshFormat)");
  while (!in.at_end()) {
    const std::size_t line = in.line();
    const std::string_view head = in.rest_of_line();
    if (d.major_version == 0) {
      if (head == "$NOD")
        in.fail_at(line, "MSH version 1 is not supported; save as MSH 4.1 or 2.2 (Gmsh option Mesh.MshFileVersion)");
      if (head != "$MeshFormat") in.fail_at(line, "not a Gmsh MSH file: expected $MeshFormat, found '" + quote_token(head) + "'");
      parse_format(in, d);
      continue;
    }
    if (head.empty() || head[0] != '$' || head.find(' ') != std::string_view::npos) {
      in.fail_at(line, "expected a section header such as $Nodes, found '" + quote_token(head) + "'");
    }
    if (head == "$MeshFormat") {
      in.fail_at(line, "a second $MeshFormat section");
    } else if (head == "$PhysicalNames") {
      parse_physical_names(in, d);
    } else if (head == "$Entities" && d.major_version == 4) {
      d.binary_size ? parse_entities_binary(in, d, any_physical) : parse_entities(in, d, any_physical);
    } else if (head == "$PartitionedEntities") {
      in.fail_at(line, "partitioned MSH files are not supported; save the mesh unpartitioned");
    } else if (head == "$Nodes") {
      if (have_nodes) in.fail_at(line, "a second $Nodes section");
      d.binary_size ? parse_nodes_binary(in, d) : parse_nodes(in, d);
      map.build(d, in);
      have_nodes = true;
    } else if (head == "$Elements") {
      if (!have_nodes) in.fail_at(line, "$Elements comes before $Nodes");
      if (have_elements) in.fail_at(line, "a second $Elements section");
      d.binary_size ? parse_elements_binary(in, d, dims, map) : parse_elements(in, d, dims, map);
      have_elements = true;
    } else {
      skip_section(in, head, line);
    }
  }
  if (!have_nodes) in.fail("no $Nodes section in the file");
  if (!have_elements) in.fail("no $Elements section in the file");
  for (int k = 0; k < 4; ++k) d.physical_from_entities[k] = d.major_version == 4 && any_physical[static_cast<std::size_t>(k)];
  return d;
}

int msh_group(const MshData& d, std::size_t e) {
  if (d.major_version == 4) {
    return d.physical_from_entities[d.elem_dim[e]] ? d.elem_physical[e] : d.elem_entity[e];
  }
  return d.elem_physical[e] != 0 ? d.elem_physical[e] : d.elem_entity[e];
}

PolyMesh read_msh_surface(const std::string& path) {
  MshData d = parse_msh(path, 1u << 2);
  if (d.skipped[3] > 0) {
    throw InputError(path, d.first_skipped_line[3],
                     "the file holds " + std::to_string(d.skipped[3]) +
                         " volume elements; a surface file may only hold triangles and quads (export the "
                         "boundary surface only, for example as a physical surface group without the volume)");
  }
  const std::size_t ne = d.elem_type.size();
  if (ne == 0) throw InputError(path, 0, "no surface elements (triangles or quads) in the file");
  for (std::size_t e = 0; e < ne; ++e) {
    if (d.elem_type[e] != 2 && d.elem_type[e] != 3) {
      throw InputError(path, d.elem_line[e],
                       "element type " + std::to_string(d.elem_type[e]) + " (" + msh_element_type(d.elem_type[e]).name +
                           ") is not supported in a surface: only first-order triangles and quads (Gmsh option "
                           "Mesh.ElementOrder = 1)");
    }
  }
  PolyMesh m;
  m.points = std::move(d.nodes);
  m.point_line = d.node_line;
  std::vector<char> used(m.points.size(), 0);
  // An element of an entity in several physical groups is one face per group: MSH 2.2 repeats
  // the element once per group, MSH 4.1 lists the groups on the entity. A negative physical
  // tag (Gmsh's group of the reversed entity) is the group of the positive tag with the face
  // reversed, as Gmsh itself writes it in MSH 2.2.
  for (std::size_t e = 0; e < ne; ++e) {
    const std::span<const std::uint32_t> fv(d.elem_nodes.data() + d.elem_start[e], d.elem_start[e + 1] - d.elem_start[e]);
    for (std::uint32_t v : fv) used[v] = 1;
    const std::vector<int>* physicals = nullptr;
    if (d.major_version == 4 && d.physical_from_entities[2]) {
      const auto it = d.entity_physicals[2].find(d.elem_entity[e]);
      if (it != d.entity_physicals[2].end() && !it->second.empty()) physicals = &it->second;
    }
    if (!physicals) {
      m.add_face(fv, msh_group(d, e), d.elem_line[e]);
      continue;
    }
    for (int p : *physicals) {
      const bool reversed = p < 0 && p != INT32_MIN;
      m.add_face(fv, reversed ? -p : p, d.elem_line[e]);
      if (reversed) m.flip_face(m.num_faces() - 1);
    }
  }
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) {
      throw InputError(path, d.node_line[i],
                       "node " + std::to_string(d.node_tag[i]) +
                           " is used by no triangle or quad (unused vertex); if the model has physical groups, Gmsh "
                           "saves only their elements: put every boundary surface in one, or set Mesh.SaveAll = 1");
    }
  }
  std::vector<int> tags(m.face_group);
  std::sort(tags.begin(), tags.end());
  for (const MshPhysicalName& p : d.physical_names) {
    if (p.dim == 2 && std::binary_search(tags.begin(), tags.end(), p.tag)) m.group_names.emplace_back(p.tag, p.name);
  }
  return m;
}

}  // namespace hexcycle::io
