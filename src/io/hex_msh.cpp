// Hex meshes as Gmsh MSH 4.1 ASCII (element type 5, node order = VTK's) with the names of the
// groups in $PhysicalNames; MSH 2.2 is read too.
#include <algorithm>

#include "core/errors.h"
#include "io/hex_io.h"
#include "io/msh.h"

namespace hexcycle::io {

namespace {

// Blocks for runs of elements with the same group: entity tags 1..k by increasing group,
// physical tag = group when > 0. Keeps the element order.
void add_blocks(std::vector<MshWriteBlock>& blocks, int dim, int type, const std::vector<int>& groups, std::size_t count,
                const std::uint32_t* nodes, std::size_t per) {
  std::vector<int> distinct(groups);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  const std::size_t first = blocks.size();
  for (std::size_t e = 0; e < count; ++e) {
    const int g = groups.empty() ? 0 : groups[e];
    const int entity =
        groups.empty() ? 1 : static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), g) - distinct.begin()) + 1;
    if (blocks.size() == first || blocks.back().entity != entity) blocks.push_back({dim, entity, g > 0 ? g : 0, type, {}});
    blocks.back().nodes.insert(blocks.back().nodes.end(), nodes + e * per, nodes + (e + 1) * per);
  }
}

// $PhysicalNames entries of dimension `dim`: each group > 0 of `groups`, in increasing order,
// with the first non-empty name that `names` gives it (a group without one gets no entry).
void add_names(std::vector<MshPhysicalName>& out, int dim, const std::vector<int>& groups,
               const std::vector<std::pair<int, std::string>>& names) {
  std::vector<int> distinct(groups);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  for (int g : distinct) {
    if (g <= 0) continue;
    const auto it = std::find_if(names.begin(), names.end(), [g](const auto& n) { return n.first == g && !n.second.empty(); });
    if (it != names.end()) out.push_back({dim, g, it->second});
  }
}

// The $PhysicalNames entries of dimension `dim` whose tag is among `groups`, in file order.
std::vector<std::pair<int, std::string>> names_read(const MshData& d, int dim, const std::vector<int>& groups) {
  std::vector<int> tags(groups);
  std::sort(tags.begin(), tags.end());
  std::vector<std::pair<int, std::string>> out;
  for (const MshPhysicalName& p : d.physical_names) {
    if (p.dim == dim && std::binary_search(tags.begin(), tags.end(), p.tag)) out.emplace_back(p.tag, p.name);
  }
  return out;
}

}  // namespace

void write_hex_msh(const std::string& path, const hex::HexMesh& mesh, const HexBoundary* boundary) {
  std::vector<MshWriteBlock> blocks;
  std::vector<MshPhysicalName> names;
  if (boundary && !boundary->quads.empty()) {
    add_blocks(blocks, 2, 3, boundary->quad_group, boundary->quads.size(), boundary->quads.front().data(), 4);
    add_names(names, 2, boundary->quad_group, boundary->group_names);
  }
  std::vector<int> groups = mesh.hex_group;
  if (std::all_of(groups.begin(), groups.end(), [](int g) { return g == 0; })) groups.clear();
  if (!mesh.hexes.empty()) {
    add_blocks(blocks, 3, 5, groups, mesh.hexes.size(), mesh.hexes.front().data(), 8);
    add_names(names, 3, groups, mesh.group_names);
  }
  write_msh41(path, mesh.points, blocks, names);
}

hex::HexMesh read_hex_msh(const std::string& path, HexBoundary* boundary) {
  MshData d = parse_msh(path, (1u << 3) | (boundary ? 1u << 2 : 0u));
  hex::HexMesh m;
  std::vector<int> groups;
  bool any_physical = false;
  for (std::size_t e = 0; e < d.elem_type.size(); ++e) {
    const std::uint32_t* v = d.elem_nodes.data() + d.elem_start[e];
    if (d.elem_dim[e] == 2) {
      if (d.elem_type[e] == 3) {
        boundary->quads.push_back({v[0], v[1], v[2], v[3]});
        boundary->quad_group.push_back(msh_group(d, e));
      }
      continue;
    }
    if (d.elem_type[e] != 5) {
      throw InputError(path, d.elem_line[e],
                       "element type " + std::to_string(d.elem_type[e]) + " (" + msh_element_type(d.elem_type[e]).name +
                           ") is not a first-order hexahedron; a hex mesh may only hold type 5");
    }
    m.hexes.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
    groups.push_back(d.elem_physical[e]);
    any_physical = any_physical || d.elem_physical[e] != 0;
  }
  if (m.hexes.empty()) throw InputError(path, 0, "no hexahedra in the file");
  m.points = std::move(d.nodes);
  if (any_physical) {
    m.group_names = names_read(d, 3, groups);
    m.hex_group = std::move(groups);
  }
  if (boundary) boundary->group_names = names_read(d, 2, boundary->quad_group);
  return m;
}

}  // namespace hexcycle::io
