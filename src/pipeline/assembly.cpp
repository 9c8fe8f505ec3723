#include "pipeline/assembly.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "surface/assembly_refine.h"

namespace hexcycle::pipeline {

namespace {

// Sorted point ids of a quad: the key that identifies a face whatever its orientation.
using QuadKey = std::array<std::uint32_t, 4>;
QuadKey key_of(std::array<std::uint32_t, 4> q) {
  std::sort(q.begin(), q.end());
  return q;
}

// VTK_HEXAHEDRON's six faces.
constexpr int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

bool needs_polygon_split(const Assembly& a) {
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    if (a.mesh.face(f).size() != 4) return true;
  }
  for (const AssemblyRegion& r : a.regions) {
    if (r.faces.size() % 2 != 0) return true;
  }
  return false;
}

// Step 3's k: the median of edge length / target size over the assembly's edges, rounded, at
// least 1. Throws InputError when k² × quads exceeds the quad limit (before any allocation).
int refine_factor(const Assembly& a, const std::string& source, const Options& options) {
  if (options.density.type == DensityType::keep || options.density.type == DensityType::input) return 1;
  const RegionSurface first = region_surface(a, 0);
  const surface::DensityField field = density_field(options.density, first.mesh);
  if (field.keep) return 1;
  std::vector<double> ratio;
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const Vec3 p = a.mesh.points[fv[i]], q = a.mesh.points[fv[(i + 1) % fv.size()]];
      ratio.push_back(norm(q - p) / field.size_at(0.5 * (p + q), a.mesh.face_group[f]));
    }
  }
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2), ratio.end());
  const double median = ratio[ratio.size() / 2];
  const double quads = median * median * static_cast<double>(a.mesh.num_faces());
  if (!(quads <= options.limits.max_quads)) {
    throw InputError(source, 0,
                     fmt::format("the density asks for about {:.3g} quads (each quad into {:.3g} × {:.3g}): more than the "
                                 "limit of {:.3g} quads (job key limits.max_quads, flag --max-quads)",
                                 quads, median, median, options.limits.max_quads));
  }
  return std::max(1, static_cast<int>(std::lround(median)));
}

}  // namespace

void check_glued(const Assembly& a, const hex::HexMesh& mesh, const std::vector<std::int32_t>& hex_region) {
  const auto fail = [](const std::string& check, const std::string& what) {
    throw std::logic_error("glued assembly mesh: check '" + check + "' failed: " + what);
  };
  // (face key, hex) for every hex face, sorted by key.
  std::vector<std::pair<QuadKey, std::uint32_t>> faces;
  faces.reserve(mesh.hexes.size() * 6);
  std::vector<char> used(mesh.points.size(), 0);
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    for (const auto& f : kHexFaces) {
      faces.push_back({key_of({mesh.hexes[h][f[0]], mesh.hexes[h][f[1]], mesh.hexes[h][f[2]], mesh.hexes[h][f[3]]}),
                       static_cast<std::uint32_t>(h)});
    }
    for (std::uint32_t v : mesh.hexes[h]) used[v] = 1;
  }
  if (std::find(used.begin(), used.end(), 0) != used.end()) fail("points used", "a point is in no hex");
  std::sort(faces.begin(), faces.end());
  std::map<QuadKey, std::int32_t> assembly_face;  // key -> assembly face
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    if (fv.size() != 4) fail("quads", a.mesh.face_label(f) + " is not a quad");
    assembly_face[key_of({fv[0], fv[1], fv[2], fv[3]})] = static_cast<std::int32_t>(f);
  }
  std::vector<char> seen(a.mesh.num_faces(), 0);
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i;
    while (j < faces.size() && faces[j].first == faces[i].first) ++j;
    const auto it = assembly_face.find(faces[i].first);
    if (j - i > 2) fail("face in at most two hexes", "a face is in " + std::to_string(j - i) + " hexes");
    if (j - i == 1 && it == assembly_face.end()) fail("boundary is the surface", "a boundary face is no face of the assembly");
    if (it != assembly_face.end()) {
      const auto f = static_cast<std::size_t>(it->second);
      seen[f] = 1;
      const auto [r0, r1] = a.face_side[f];
      if (r1 < 0 && j - i != 1)
        fail("outer faces in one hex", a.mesh.face_label(f) + " is in " + std::to_string(j - i) + " hexes");
      if (r1 >= 0) {
        if (j - i != 2) fail("interface faces in two hexes", a.mesh.face_label(f) + " is in one hex only");
        const std::int32_t h0 = hex_region[faces[i].second], h1 = hex_region[faces[i + 1].second];
        if (!((h0 == r0 && h1 == r1) || (h0 == r1 && h1 == r0))) {
          fail("interface faces between their regions", a.mesh.face_label(f) + " is not between hexes of its two regions");
        }
      }
    }
    i = j;
  }
  if (std::find(seen.begin(), seen.end(), 0) != seen.end()) {
    fail("surface is the boundary", "a face of the assembly is a face of no hex");
  }
}

AssemblyResult mesh_assembly(const Assembly& input, const std::string& source, const Options& options) {
  AssemblyResult out;
  AssemblyStepsReport& steps = out.steps;
  steps.faces_in = input.mesh.num_faces();
  steps.interface_faces_in = input.interface_faces();
  steps.branching_edges_in = branching_edges(input).size();
  Assembly a = input;
  // 1. All quads, every region even.
  if (needs_polygon_split(a)) {
    if (!options.surface.modify) {
      throw InputError(source, 0,
                       "the assembly has faces that are not quads or a region with an odd number of quads; splitting them "
                       "changes the surface (stages.surface.modify is false)");
    }
    a = surface::split_polygons(a).assembly;
    steps.polygons_split = true;
  }
  // 2. Self-intersecting chords, over all regions.
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const RegionSurface s = region_surface(a, r);
    const std::size_t n = compute_chords(s.mesh).self_intersecting();
    steps.self_intersecting += n;
    if (n > 0) {
      throw InputError(source, 0,
                       "region '" + a.regions[r].name + "' has " + std::to_string(n) +
                           " self-intersecting chords; cancelling them across the regions of an assembly (§3.1 with "
                           "Fig. 4) is not built yet");
    }
  }
  // 3. The density, uniformly.
  steps.refine_factor = refine_factor(a, source, options);
  if (steps.refine_factor > 1) a = surface::subdivide_quads(a, steps.refine_factor).assembly;
  steps.quads = a.mesh.num_faces();
  steps.interface_quads = a.interface_faces();
  steps.branching_edges = branching_edges(a).size();

  // 4. Every region with its surface kept.
  Options kept = options;
  kept.surface.modify = false;
  kept.density = DensitySpec{};
  kept.density.type = DensityType::keep;
  std::vector<RegionSurface> surfaces;
  for (std::size_t r = 0; r < a.regions.size(); ++r) surfaces.push_back(region_surface(a, r));
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const AssemblyRegion& reg = a.regions[r];
    ComponentInfo info{reg.name, source, surfaces[r].face_line, reg.tag};
    check_component(surfaces[r].mesh, info, kept);
  }
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const AssemblyRegion& reg = a.regions[r];
    ComponentInfo info{reg.name, source, surfaces[r].face_line, reg.tag};
    out.regions.push_back(run_component(surfaces[r].mesh, info, kept));
    if (out.regions.back().status == ComponentStatus::failed) ++out.failed;
  }
  // 5. Glue.
  if (out.failed == 0 && options.hex.enabled) {
    hex::HexMesh glued;
    glued.points = a.mesh.points;
    std::vector<std::int32_t> hex_region;
    for (std::size_t r = 0; r < a.regions.size(); ++r) {
      const hex::HexMesh& m = out.regions[r].hex->mesh->mesh;
      const std::vector<std::uint32_t>& point = surfaces[r].point;
      std::vector<std::uint32_t> to(m.points.size());
      for (std::size_t v = 0; v < m.points.size(); ++v) {
        if (v < point.size()) {
          to[v] = point[v];
        } else {
          to[v] = static_cast<std::uint32_t>(glued.points.size());
          glued.points.push_back(m.points[v]);
        }
      }
      for (auto hx : m.hexes) {
        for (std::uint32_t& v : hx) v = to[v];
        glued.hexes.push_back(hx);
        glued.hex_group.push_back(a.regions[r].tag);
        hex_region.push_back(static_cast<std::int32_t>(r));
      }
    }
    for (std::size_t r = 0; r < a.regions.size(); ++r) glued.group_names.emplace_back(a.regions[r].tag, a.group_name(r));
    check_glued(a, glued, hex_region);
    out.quality = hex::mesh_quality(glued);
    spdlog::info("{}: {} regions glued: {} hexes, {} interface quads, min scaled Jacobian {:.3f}", source, a.regions.size(),
                 glued.hexes.size(), steps.interface_quads, out.quality->min_scaled_jacobian);
    out.mesh = std::move(glued);
  }
  out.final = std::move(a);
  return out;
}

}  // namespace hexcycle::pipeline
