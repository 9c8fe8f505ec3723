#include "io/ply.h"

#include <optional>

#include "io/byte_reader.h"
#include "io/text_scanner.h"

namespace hexcycle::io {

namespace {

std::optional<BinType> ply_type(std::string_view s) {
  if (auto t = bin_type_named(s, {"char", "uchar", "short", "ushort", "int", "uint", "", "", "float", "double"})) return t;
  return bin_type_named(s, {"int8", "uint8", "int16", "uint16", "int32", "uint32", "", "", "float32", "float64"});
}

struct PlyProperty {
  std::string name;
  BinType type = BinType::f32;
  bool list = false;
  BinType count_type = BinType::u8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::size_t line = 0;
  std::vector<PlyProperty> props;
};

// The values of one element instance, from the ASCII body or the binary one.
class Values {
 public:
  Values(TextScanner& text, ByteReader* bin) : text_(text), bin_(bin) {}
  double real(BinType t, std::string_view what) { return bin_ ? bin_->real(t, what) : text_.real(what); }
  long long integer(BinType t, std::string_view what) {
    if (bin_) return bin_->integer(t, what);
    if (bin_is_real(t)) {
      const double v = text_.real(what);
      if (!(v > -9e15 && v < 9e15) || v != static_cast<double>(static_cast<long long>(v)))
        fail(std::string(what) + " is not an integer");
      return static_cast<long long>(v);
    }
    return text_.integer(what);
  }
  [[noreturn]] void fail(const std::string& what) const {
    if (bin_) bin_->fail(what);
    text_.fail(what);
  }
  std::size_t line() const { return bin_ ? 0 : text_.line(); }

 private:
  TextScanner& text_;
  ByteReader* bin_;
};

}  // namespace

PolyMesh read_ply(const std::string& path) {
  TextScanner in(path);
  if (in.at_end() || in.rest_of_line() != "ply") in.fail_at(1, "not a PLY file: the first line must be 'ply'");
  int format = -1;  // 0 ascii, 1 little endian, 2 big endian
  std::vector<PlyElement> elements;
  bool ended = false;
  while (!ended) {
    if (in.offset() >= in.text().size()) in.fail("the PLY header has no end_header");
    const std::size_t line = in.line();
    const std::string_view whole = in.rest_of_line();
    TextScanner words(path, std::string(whole));
    if (words.at_end()) continue;
    const std::string_view kw = words.token("a header keyword");
    auto fail = [&](const std::string& what) { in.fail_at(line, what); };
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "end_header") {
      ended = true;
    } else if (kw == "format") {
      const std::string_view f = words.at_end() ? std::string_view() : words.token("the format");
      if (f == "ascii") format = 0;
      else if (f == "binary_little_endian") format = 1;
      else if (f == "binary_big_endian") format = 2;
      else fail("unknown PLY format '" + quote_token(f) + "' (ascii, binary_little_endian or binary_big_endian)");
      if (words.at_end() || words.token("the version") != "1.0") fail("only PLY version 1.0 is supported");
    } else if (kw == "element") {
      PlyElement e;
      if (words.at_end()) fail("an element needs a name and a count");
      e.name = std::string(words.token("the element name"));
      if (words.at_end()) fail("element " + quote_token(e.name) + " needs a count");
      const std::string_view c = words.token("the element count");
      if (!parse_integer(c, e.count) || e.count < 0 || e.count > kMaxCount)
        fail("element count '" + quote_token(c) + "' is not a count in [0, " + std::to_string(kMaxCount) + "]");
      e.line = line;
      elements.push_back(std::move(e));
    } else if (kw == "property") {
      if (elements.empty()) fail("a property before any element");
      PlyProperty p;
      std::string_view t = words.at_end() ? std::string_view() : words.token("the property type");
      if (t == "list") {
        p.list = true;
        const std::string_view ct = words.at_end() ? std::string_view() : words.token("the list count type");
        const auto c = ply_type(ct);
        if (!c || bin_is_real(*c)) fail("unknown or non-integer list count type '" + quote_token(ct) + "'");
        p.count_type = *c;
        t = words.at_end() ? std::string_view() : words.token("the list item type");
      }
      const auto ty = ply_type(t);
      if (!ty) fail("unknown property type '" + quote_token(t) + "'");
      p.type = *ty;
      if (words.at_end()) fail("a property needs a name");
      p.name = std::string(words.token("the property name"));
      if (!words.at_end()) fail("unexpected words after the property name");
      elements.back().props.push_back(std::move(p));
    } else {
      fail("unknown PLY header keyword '" + quote_token(kw) + "'");
    }
  }
  if (format < 0) in.fail("the PLY header has no format line");
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex" && !vertex) vertex = &e;
    if (e.name == "face" && !face) face = &e;
  }
  if (!vertex) in.fail("the PLY header declares no vertex element");
  if (!face || face->count == 0) in.fail("the PLY file has no faces");
  int xyz[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < vertex->props.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      if (vertex->props[k].name == std::string(1, static_cast<char>('x' + c)) && !vertex->props[k].list)
        xyz[c] = static_cast<int>(k);
    }
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) in.fail_at(vertex->line, "the vertex element needs properties x, y and z");
  int indices = -1;
  for (std::size_t k = 0; k < face->props.size(); ++k) {
    const PlyProperty& p = face->props[k];
    if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index") && indices < 0) indices = static_cast<int>(k);
  }
  if (indices < 0) in.fail_at(face->line, "the face element needs a list property vertex_indices");
  if (bin_is_real(face->props[static_cast<std::size_t>(indices)].type))
    in.fail_at(face->line, "vertex_indices must be of an integer type");

  std::optional<ByteReader> bin;
  if (format > 0) bin.emplace(path, in.text(), format == 2), bin->seek(in.offset());
  Values val(in, bin ? &*bin : nullptr);
  PolyMesh m;
  // Never trust a count for memory: a value takes at least a byte of the file.
  const std::size_t cap = in.text().size() + 1;
  std::vector<std::uint32_t> fv;
  for (const PlyElement& e : elements) {
    const bool is_vertex = &e == vertex, is_face = &e == face;
    if (is_vertex) m.points.reserve(std::min<std::size_t>(static_cast<std::size_t>(e.count), cap / 3));
    for (long long i = 0; i < e.count; ++i) {
      double c[3] = {0, 0, 0};
      std::uint32_t line = 0;
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& p = e.props[k];
        if (k == 0 && !bin) {
          if (in.at_end())
            in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(e.count) + " " + e.name + " elements");
          line = static_cast<std::uint32_t>(in.line());
        }
        if (!p.list) {
          const double v = val.real(p.type, "a " + e.name + " property");
          for (int a = 0; a < 3; ++a) {
            if (is_vertex && static_cast<int>(k) == xyz[a]) c[a] = v;
          }
          continue;
        }
        const long long n = val.integer(p.count_type, "a list count");
        if (n < 0 || static_cast<std::size_t>(n) > cap) val.fail("list count " + std::to_string(n) + " is out of range");
        const bool keep = is_face && static_cast<int>(k) == indices;
        if (keep) fv.clear();
        for (long long j = 0; j < n; ++j) {
          if (!keep) {
            (void)val.real(p.type, "a list item");
            continue;
          }
          const long long v = val.integer(p.type, "a vertex index");
          if (v < 0 || v >= vertex->count)
            val.fail("face " + std::to_string(i) + " refers to vertex " + std::to_string(v) +
                     " but the vertices are numbered 0.." + std::to_string(vertex->count - 1));
          fv.push_back(static_cast<std::uint32_t>(v));
        }
        if (keep && n < 3)
          val.fail("face " + std::to_string(i) + " has " + std::to_string(n) + " vertices; a face needs at least 3");
      }
      if (is_vertex) {
        const Vec3 p{c[0], c[1], c[2]};
        if (!is_finite(p)) val.fail("vertex " + std::to_string(i) + " has a coordinate that is NaN or infinite");
        m.points.push_back(p);
        m.point_line.push_back(line);
      }
      if (is_face) {
        if (e.count > 0 && vertex->count > 0 && &e < vertex) val.fail("the face element comes before the vertex element");
        m.add_face(fv, 0, line);
      }
      if (!bin && !in.line_done()) in.fail("unexpected values at the end of a " + e.name + " line (wrong property list?)");
    }
  }
  if (bin ? bin->remaining() != 0 : !in.at_end())
    val.fail("unexpected data after the elements the header announced (wrong counts?)");
  if (bin) m.point_line.clear();
  return m;
}

}  // namespace hexcycle::io
