// MSH 4.1 ASCII writers (the readers are in msh.cpp).
#include <algorithm>
#include <map>

#include "core/errors.h"
#include "io/atomic_file.h"
#include "io/msh.h"
#include "io/text_format.h"

namespace hexcycle::io {

void write_msh41(const std::string& path, const std::vector<Vec3>& points, const std::vector<MshWriteBlock>& blocks,
                 const std::vector<MshPhysicalName>& names) {
  struct Entity {
    int physical = 0;
    BoundingBox box;
  };
  std::map<std::pair<int, int>, Entity> entities;  // (dim, tag), ordered for deterministic output
  std::size_t total = 0, nonempty = 0;
  int top_dim = 0, top_entity = 1;
  for (const MshWriteBlock& b : blocks) {
    const int per = msh_element_type(b.type).nodes;
    if (b.nodes.empty()) continue;
    ++nonempty;
    total += b.nodes.size() / static_cast<std::size_t>(per);
    Entity& e = entities[{b.dim, b.entity}];
    e.physical = b.physical;
    for (std::uint32_t v : b.nodes) {
      e.box.add(points[v]);
    }
  }
  bool first = true;
  for (const auto& [key, e] : entities) {
    if (first || key.first > top_dim) {  // the smallest tag of the highest dimension
      top_dim = key.first;
      top_entity = key.second;
      first = false;
    }
  }
  AtomicFile file(path);
  {
    TextOut out(file.stream());
    out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
    if (!names.empty()) {
      out << "$PhysicalNames\n" << names.size() << '\n';
      for (const MshPhysicalName& n : names) {
        // A name is one quoted line: a quote or a line break in it (an OBJ group may hold one) would end it.
        std::string name = n.name;
        for (char& c : name) {
          if (c == '"') c = '\'';
          if (c == '\n' || c == '\r') c = ' ';
        }
        out << n.dim << ' ' << n.tag << " \"" << name << "\"\n";
      }
      out << "$EndPhysicalNames\n";
    }
    std::size_t count[4] = {0, 0, 0, 0};
    for (const auto& [key, e] : entities) ++count[key.first];
    out << "$Entities\n" << count[0] << ' ' << count[1] << ' ' << count[2] << ' ' << count[3] << '\n';
    for (const auto& [key, e] : entities) {
      out << key.second << ' ';
      if (key.first == 0) {
        out.point(e.box.lo);
      } else {
        out.point(e.box.lo) << ' ';
        out.point(e.box.hi);
      }
      if (e.physical != 0) {
        out << " 1 " << e.physical;
      } else {
        out << " 0";
      }
      if (key.first > 0) out << " 0";
      out << '\n';
    }
    out << "$EndEntities\n";
    const std::size_t n = points.size();
    out << "$Nodes\n" << (n > 0 ? 1 : 0) << ' ' << n << ' ' << (n > 0 ? 1 : 0) << ' ' << n << '\n';
    if (n > 0) {
      out << top_dim << ' ' << top_entity << " 0 " << n << '\n';
      for (std::size_t i = 1; i <= n; ++i) out << i << '\n';
      for (const Vec3& p : points) out.point(p) << '\n';
    }
    out << "$EndNodes\n";
    out << "$Elements\n" << nonempty << ' ' << total << ' ' << (total > 0 ? 1 : 0) << ' ' << total << '\n';
    std::size_t tag = 1;
    for (const MshWriteBlock& b : blocks) {
      if (b.nodes.empty()) continue;
      const std::size_t per = static_cast<std::size_t>(msh_element_type(b.type).nodes);
      out << b.dim << ' ' << b.entity << ' ' << b.type << ' ' << b.nodes.size() / per << '\n';
      for (std::size_t i = 0; i < b.nodes.size(); i += per) {
        out << tag++;
        for (std::size_t k = 0; k < per; ++k) out << ' ' << b.nodes[i + k] + 1;
        out << '\n';
      }
    }
    out << "$EndElements\n";
  }
  file.commit();
}

void write_msh_surface(const std::string& path, const PolyMesh& mesh) {
  std::vector<int> groups(mesh.face_group.begin(), mesh.face_group.end());
  groups.resize(mesh.num_faces(), 0);
  std::vector<int> distinct(groups);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  auto entity_of = [&](int g) {
    return static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), g) - distinct.begin()) + 1;
  };
  std::vector<MshWriteBlock> blocks;
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    const auto fv = mesh.face(f);
    if (fv.size() != 3 && fv.size() != 4) {
      throw InputError(path, 0,
                       mesh.face_label(f) + " has " + std::to_string(fv.size()) +
                           " sides; MSH stores only triangles and quads (write .obj or .vtk instead)");
    }
    const int type = fv.size() == 3 ? 2 : 3;
    const int g = groups[f];
    if (blocks.empty() || blocks.back().type != type || blocks.back().entity != entity_of(g)) {
      blocks.push_back({2, entity_of(g), g > 0 ? g : 0, type, {}});
    }
    blocks.back().nodes.insert(blocks.back().nodes.end(), fv.begin(), fv.end());
  }
  std::vector<MshPhysicalName> names;
  for (const auto& [tag, name] : mesh.group_names) {
    if (tag > 0 && std::binary_search(distinct.begin(), distinct.end(), tag)) names.push_back({2, tag, name});
  }
  write_msh41(path, mesh.points, blocks, names);
}

}  // namespace hexcycle::io
