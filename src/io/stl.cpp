#include "io/stl.h"

#include <algorithm>
#include <array>
#include <map>

#include "io/byte_reader.h"
#include "io/text_scanner.h"

namespace hexcycle::io {

namespace {

// Corners at exactly equal coordinates are one vertex, numbered by first appearance.
class Welder {
 public:
  explicit Welder(PolyMesh& m) : m_(m) {}
  std::uint32_t add(const Vec3& p, std::uint32_t line) {
    const auto [it, inserted] = index_.try_emplace({p.x, p.y, p.z}, static_cast<std::uint32_t>(m_.points.size()));
    if (inserted) {
      m_.points.push_back(p);
      m_.point_line.push_back(line);
    }
    return it->second;
  }

 private:
  PolyMesh& m_;
  std::map<std::array<double, 3>, std::uint32_t> index_;
};

void expect_word(TextScanner& in, std::string_view word, std::string_view after) {
  const std::string_view t = in.token(word);
  if (t != word) in.fail("expected '" + std::string(word) + "' " + std::string(after) + ", found '" + quote_token(t) + "'");
}

PolyMesh read_ascii(TextScanner& in) {
  PolyMesh m;
  Welder weld(m);
  std::vector<std::string> names;
  std::vector<std::uint32_t> face;
  while (!in.at_end()) {
    expect_word(in, "solid", "(the start of a solid)");
    names.emplace_back(in.rest_of_line());
    const int group = static_cast<int>(names.size());
    while (true) {
      const std::string_view t = in.token("facet or endsolid");
      if (t == "endsolid") {
        in.rest_of_line();
        break;
      }
      if (t != "facet") in.fail("expected 'facet' or 'endsolid', found '" + quote_token(t) + "'");
      const std::uint32_t line = static_cast<std::uint32_t>(in.line());
      expect_word(in, "normal", "after 'facet'");
      for (int k = 0; k < 3; ++k) (void)in.real_in_line("a normal coordinate");
      in.end_line("the line is 'facet normal nx ny nz'");
      expect_word(in, "outer", "(outer loop)");
      expect_word(in, "loop", "after 'outer'");
      face.clear();
      while (true) {
        const std::string_view v = in.token("vertex or endloop");
        if (v == "endloop") break;
        if (v != "vertex") in.fail("expected 'vertex' or 'endloop', found '" + quote_token(v) + "'");
        Vec3 p;
        p.x = in.real_in_line("vertex x coordinate");
        p.y = in.real_in_line("vertex y coordinate");
        p.z = in.real_in_line("vertex z coordinate");
        if (!is_finite(p)) in.fail("vertex coordinate is NaN or infinite");
        in.end_line("the line is 'vertex x y z'");
        face.push_back(weld.add(p, static_cast<std::uint32_t>(in.line() - 1)));
      }
      if (face.size() < 3) in.fail("a facet needs at least 3 vertices, found " + std::to_string(face.size()));
      expect_word(in, "endfacet", "after 'endloop'");
      m.add_face(face, group, line);
    }
  }
  if (m.num_faces() == 0) in.fail("no facets in the file");
  if (names.size() == 1) {
    std::fill(m.face_group.begin(), m.face_group.end(), 0);
  } else {
    for (std::size_t g = 0; g < names.size(); ++g) m.group_names.emplace_back(static_cast<int>(g + 1), names[g]);
  }
  return m;
}

PolyMesh read_binary(const std::string& path, std::string_view data) {
  ByteReader in(path, data, false);
  in.seek(80);
  const std::uint32_t n = in.get<std::uint32_t>("the triangle count");
  if (n == 0) in.fail_at(80, "the file has no triangles (count 0)");
  if (data.size() != 84 + 50 * static_cast<std::uint64_t>(n)) {
    in.fail_at(80, "binary STL announces " + std::to_string(n) + " triangles, which take " +
                       std::to_string(84 + 50 * static_cast<std::uint64_t>(n)) + " bytes, but the file has " +
                       std::to_string(data.size()) + " (truncated, or an ASCII file not starting with 'solid'?)");
  }
  PolyMesh m;
  Welder weld(m);
  m.points.reserve(n / 2 + 3);
  std::uint32_t tri[3];
  for (std::uint32_t t = 0; t < n; ++t) {
    const std::size_t at = in.offset();
    in.seek(at + 12);  // the normal
    for (std::uint32_t& v : tri) {
      Vec3 p;
      p.x = in.get<float>("a vertex");
      p.y = in.get<float>("a vertex");
      p.z = in.get<float>("a vertex");
      if (!is_finite(p)) in.fail_at(at, "triangle " + std::to_string(t) + " has a coordinate that is NaN or infinite");
      v = weld.add(p, 0);
    }
    in.seek(in.offset() + 2);  // the attribute byte count
    m.add_face(std::span<const std::uint32_t>(tri, 3), 0, 0);
  }
  m.point_line.clear();
  return m;
}

}  // namespace

PolyMesh read_stl(const std::string& path) {
  TextScanner in(path);
  const std::string_view data = in.text();
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    ByteReader b(path, data, false);
    b.seek(80);
    n = b.get<std::uint32_t>("the triangle count");
    // An ASCII file of just that size is all printable text in its first 84 bytes.
    const bool text = data.substr(0, 5) == "solid" && std::all_of(data.begin(), data.begin() + 84, [](char c) {
                        return (c >= 32 && c < 127) || c == '\n' || c == '\r' || c == '\t';
                      });
    if (!text && data.size() == 84 + 50 * static_cast<std::uint64_t>(n)) return read_binary(path, data);
  }
  if (data.substr(0, 5) == "solid") return read_ascii(in);
  if (data.size() < 84) in.fail("not an STL file: too short for a binary STL and not starting with 'solid'");
  return read_binary(path, data);
}

}  // namespace hexcycle::io
