#pragma once
// An all-hexahedral volume mesh: points, 8 point indices per hex in VTK_HEXAHEDRON order
// (0-1-2-3 the bottom quad counter-clockwise seen from above, 4-5-6-7 the top quad above
// them), one group tag per hex (the region of an assembly) and optional names of the tags.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/vec3.h"

namespace hexcycle::hex {

struct HexMesh {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 8>> hexes;
  std::vector<int> hex_group;                            // one per hex, or empty (all 0)
  std::vector<std::pair<int, std::string>> group_names;  // optional names of hex_group tags, by tag
};

}  // namespace hexcycle::hex
