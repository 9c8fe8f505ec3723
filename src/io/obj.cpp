#include "io/obj.h"

#include <iomanip>
#include <map>

#include "io/atomic_file.h"
#include "io/line_reader.h"

namespace hexcycle::io {

PolyMesh read_obj(const std::string& path) {
  LineReader in(path);
  PolyMesh m;
  std::map<std::string, int> groups;
  int group = 0;
  std::vector<std::uint32_t> face;
  while (in.next()) {
    std::string_view s = in.line();
    if (auto hash = s.find('#'); hash != std::string_view::npos) s = s.substr(0, hash);
    const auto tok = split_ws(s);
    if (tok.empty()) continue;
    if (tok[0] == "v") {
      if (tok.size() < 4 || tok.size() > 5) in.fail("vertex line needs 3 coordinates, found " + std::to_string(tok.size() - 1));
      Vec3 p;
      double c[3];
      for (int i = 0; i < 3; ++i) {
        if (!parse_double(tok[1 + i], c[i])) in.fail("vertex coordinate '" + std::string(tok[1 + i]) + "' is not a number");
      }
      p = {c[0], c[1], c[2]};
      if (!is_finite(p)) in.fail("vertex coordinate is NaN or infinite");
      m.points.push_back(p);
      m.point_line.push_back(static_cast<std::uint32_t>(in.number()));
    } else if (tok[0] == "f") {
      if (tok.size() < 4) in.fail("face needs at least 3 vertices, found " + std::to_string(tok.size() - 1));
      face.clear();
      for (std::size_t i = 1; i < tok.size(); ++i) {
        std::string_view t = tok[i].substr(0, tok[i].find('/'));
        long long idx = 0;
        if (!parse_int(t, idx) || idx == 0) in.fail("face vertex '" + std::string(tok[i]) + "' is not a vertex index");
        const long long n = static_cast<long long>(m.points.size());
        const long long zero_based = idx > 0 ? idx - 1 : n + idx;
        if (zero_based < 0 || zero_based >= n) {
          in.fail("face vertex " + std::to_string(idx) + " does not exist (" + std::to_string(n) + " vertices so far)");
        }
        face.push_back(static_cast<std::uint32_t>(zero_based));
      }
      m.add_face(face, group, static_cast<std::uint32_t>(in.number()));
    } else if (tok[0] == "g" || tok[0] == "o" || tok[0] == "usemtl") {
      const std::string name = tok.size() > 1 ? std::string(tok[1]) : std::string();
      auto [it, inserted] = groups.try_emplace(name, static_cast<int>(groups.size()) + 1);
      if (inserted) m.group_names.emplace_back(it->second, name);
      group = it->second;
    } else if (tok[0] == "vt" || tok[0] == "vn" || tok[0] == "s" || tok[0] == "mtllib" || tok[0] == "vp") {
      continue;
    } else if (tok[0] == "l" || tok[0] == "p") {
      in.fail("OBJ '" + std::string(tok[0]) + "' elements are not surfaces");
    } else {
      in.fail("unknown OBJ statement '" + std::string(tok[0]) + "'");
    }
  }
  if (m.num_faces() == 0) throw InputError(path, 0, "no faces in file");
  return m;
}

void write_obj(const std::string& path, const PolyMesh& mesh) {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "# hexcycle surface: " << mesh.points.size() << " vertices, " << mesh.num_faces() << " faces\n";
  out << std::setprecision(17);
  for (const Vec3& p : mesh.points) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  int group = 0;
  bool first = true;
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    const int g = f < mesh.face_group.size() ? mesh.face_group[f] : 0;
    if (first || g != group) {
      std::string name = "group" + std::to_string(g);
      for (const auto& [tag, nm] : mesh.group_names) {
        if (tag == g && !nm.empty()) name = nm;
      }
      if (!(first && g == 0)) out << "g " << name << '\n';
      group = g;
      first = false;
    }
    out << 'f';
    for (std::uint32_t v : mesh.face(f)) out << ' ' << v + 1;
    out << '\n';
  }
  file.commit();
}

}  // namespace hexcycle::io
