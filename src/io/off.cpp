#include "io/off.h"

#include <algorithm>

#include "io/atomic_file.h"
#include "io/text_format.h"
#include "io/text_scanner.h"

namespace hexcycle::io {

PolyMesh read_off(const std::string& path) {
  TextScanner in(path);
  in.set_comment('#');
  if (in.at_end()) in.fail("empty file (expected the OFF header)");
  const std::string_view head = in.token("the OFF header");
  // Optional prefixes: ST (texture), C (colour), N (normal); 4 (homogeneous) and n (dimension) are refused.
  if (head.size() < 3 || head.substr(head.size() - 3) != "OFF") {
    in.fail("not an OFF file: the first word is '" + quote_token(head) + "', expected OFF");
  }
  const std::string_view prefix = head.substr(0, head.size() - 3);
  for (char c : prefix) {
    if (c == '4' || c == 'n')
      in.fail("'" + quote_token(head) + "' (homogeneous or n-dimensional OFF) is not supported; use 3D OFF");
    if (c != 'S' && c != 'T' && c != 'C' && c != 'N') in.fail("unknown OFF header '" + quote_token(head) + "'");
  }
  long long nv = 0;
  if (!in.line_done()) {
    // The counts may follow the header on the same line.
    const std::string_view t = in.token_in_line("the vertex count");
    if (t == "BINARY") in.fail("binary OFF is not supported; save the file as ASCII OFF");
    if (!parse_integer(t, nv)) in.fail("expected the vertex count, found '" + quote_token(t) + "'");
  } else {
    nv = in.integer("the vertex count");
  }
  const std::size_t counts_line = in.line();
  const long long nf = in.integer_in_line("the face count");
  if (!in.line_done()) (void)in.integer_in_line("the edge count");
  in.end_line("the counts line is 'vertices faces edges'");
  if (nv < 0 || nv >= static_cast<long long>(UINT32_MAX))
    in.fail_at(counts_line, "vertex count " + std::to_string(nv) + " is out of range");
  if (nf <= 0 || nf >= static_cast<long long>(UINT32_MAX)) {
    in.fail_at(counts_line, nf == 0 ? std::string("the file has no faces (face count 0)")
                                    : "face count " + std::to_string(nf) + " is out of range");
  }
  PolyMesh m;
  // Never trust a count for memory: a number takes at least two bytes of the file.
  const std::size_t cap = in.text().size() / 2 + 1;
  m.points.reserve(std::min<std::size_t>(static_cast<std::size_t>(nv), cap / 3));
  for (long long i = 0; i < nv; ++i) {
    if (in.at_end())
      in.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(nv) + " vertices the header announced");
    Vec3 p;
    p.x = in.real("vertex x coordinate");
    m.point_line.push_back(static_cast<std::uint32_t>(in.line()));
    p.y = in.real_in_line("vertex y coordinate");
    p.z = in.real_in_line("vertex z coordinate");
    if (!is_finite(p)) in.fail("vertex " + std::to_string(i) + " has a coordinate that is NaN or infinite");
    in.skip_line();  // colour, normal or texture values of COFF/NOFF/STOFF
    m.points.push_back(p);
  }
  m.face_start.reserve(std::min<std::size_t>(static_cast<std::size_t>(nf), cap / 4) + 1);
  std::uint32_t face[64];
  std::vector<std::uint32_t> big;
  for (long long f = 0; f < nf; ++f) {
    if (in.at_end())
      in.fail("file ends after " + std::to_string(f) + " of the " + std::to_string(nf) + " faces the header announced");
    const long long k = in.integer("face vertex count");
    const auto line = static_cast<std::uint32_t>(in.line());
    if (k < 3) in.fail("face " + std::to_string(f) + " has " + std::to_string(k) + " vertices; a face needs at least 3");
    if (k > nv)
      in.fail("face " + std::to_string(f) + " has " + std::to_string(k) + " vertices but the file has only " +
              std::to_string(nv));
    std::uint32_t* dst = face;
    if (k > 64) {
      big.resize(static_cast<std::size_t>(k));
      dst = big.data();
    }
    for (long long j = 0; j < k; ++j) {
      const long long v = in.integer_in_line("face vertex index");
      if (v < 0 || v >= nv) {
        in.fail("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) + " but the vertices are numbered 0.." +
                std::to_string(nv - 1));
      }
      dst[j] = static_cast<std::uint32_t>(v);
    }
    in.skip_line();  // optional face colour
    m.add_face(std::span<const std::uint32_t>(dst, static_cast<std::size_t>(k)), 0, line);
  }
  if (!in.at_end()) {
    in.fail("unexpected data after the " + std::to_string(nf) + " faces the header announced (wrong counts?)");
  }
  return m;
}

void write_off(const std::string& path, const PolyMesh& mesh) {
  AtomicFile file(path);
  {
    TextOut out(file.stream());
    out << "OFF\n" << mesh.points.size() << ' ' << mesh.num_faces() << " 0\n";
    for (const Vec3& p : mesh.points) out.point(p) << '\n';
    for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
      const auto fv = mesh.face(f);
      out << fv.size();
      for (std::uint32_t v : fv) out << ' ' << v;
      out << '\n';
    }
  }
  file.commit();
}

}  // namespace hexcycle::io
