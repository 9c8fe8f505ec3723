#include "pipeline/assembly.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "hex/complex.h"
#include "surface/assembly_cancel.h"
#include "surface/assembly_refine.h"
#include "surface/collapse.h"
#include "surface/handle_parity.h"

namespace hexcycle::pipeline {

namespace {

// Sorted point ids of a quad: the key that identifies a face whatever its orientation.
using QuadKey = std::array<std::uint32_t, 4>;
QuadKey key_of(std::array<std::uint32_t, 4> q) {
  std::sort(q.begin(), q.end());
  return q;
}

bool needs_polygon_split(const Assembly& a) {
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    if (a.mesh.face(f).size() != 4) return true;
  }
  for (const AssemblyRegion& r : a.regions) {
    if (r.faces.size() % 2 != 0) return true;
  }
  return false;
}

// Step 3's segment count per chord class (surface/assembly_refine.h): of the floor and the
// ceiling of the median of length / target over the class's edges (at least 1), the one with
// the smaller Σ |log(s_e / n)| (that sum is convex in log n, its minimum at the median). Throws
// InputError when the refined quads would exceed the quad limit (before any allocation).
std::vector<int> refine_counts(const Assembly& a, const surface::ChordClasses& classes, const std::string& source,
                               const Options& options) {
  std::vector<int> counts(classes.count, 1);
  if (options.density.type == DensityType::keep || options.density.type == DensityType::input) return counts;
  const RegionSurface first = region_surface(a, 0);
  const surface::DensityField field = density_field(options.density, first.mesh);
  if (field.keep) return counts;
  std::vector<std::vector<double>> wants(classes.count);
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> group_of;  // each edge once, in the group of its first face
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const std::uint32_t u = fv[i], v = fv[(i + 1) % fv.size()];
      group_of.emplace(std::make_pair(std::min(u, v), std::max(u, v)), a.mesh.face_group[f]);
    }
  }
  for (const auto& [e, group] : group_of) {
    const Vec3 p = a.mesh.points[e.first], q = a.mesh.points[e.second];
    wants[classes.of(e.first, e.second)].push_back(norm(q - p) / field.size_at(0.5 * (p + q), group));
  }
  std::vector<double> n(classes.count, 1);  // as doubles until the limit is checked (a size of 1e-300 asks for 1e300)
  for (std::uint32_t c = 0; c < classes.count; ++c) {
    std::vector<double>& w = wants[c];
    if (w.empty()) continue;
    std::sort(w.begin(), w.end());
    const double median = w[w.size() / 2];
    const auto cost = [&](double k) {
      double sum = 0;
      for (double x : w) sum += std::abs(std::log(x / k));
      return sum;
    };
    const double lo = std::max(1.0, std::floor(median)), hi = std::max(1.0, std::ceil(median));
    n[c] = cost(hi) < cost(lo) ? hi : lo;
  }
  double quads = 0;
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    quads += n[classes.of(fv[0], fv[1])] * n[classes.of(fv[1], fv[2])];
  }
  if (!(quads <= options.limits.max_quads)) {
    throw InputError(source, 0,
                     fmt::format("the density asks for about {:.3g} quads: more than the limit of {:.3g} quads (job key "
                                 "limits.max_quads, flag --max-quads)",
                                 quads, options.limits.max_quads));
  }
  for (std::uint32_t c = 0; c < classes.count; ++c) counts[c] = static_cast<int>(n[c]);
  return counts;
}

// Step 2's first part: in every region with self-crossings, the diagonal collapses of the
// component path (surface/collapse.h) on what no other region uses: a point of another region
// is frozen, so interfaces and branching edges stay exactly. Returns the assembly rebuilt from
// the regions' new surfaces (points compacted, interfaces found again by their points), or
// nullopt when no collapse was taken. O(regions · collapse).
std::optional<Assembly> collapse_own_faces(const Assembly& a, const Options& options, std::size_t& collapses) {
  std::vector<int> users(a.mesh.points.size(), 0), last(a.mesh.points.size(), -1);
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    for (std::uint32_t f : a.regions[r].faces) {
      for (std::uint32_t v : a.mesh.face(f)) {
        if (last[v] != static_cast<int>(r)) ++users[v], last[v] = static_cast<int>(r);
      }
    }
  }
  PolyMesh soup;
  soup.points = a.mesh.points;
  soup.group_names = a.mesh.group_names;
  collapses = 0;
  std::vector<std::uint32_t> verts;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const RegionSurface s = region_surface(a, r);
    const int tag = a.regions[r].tag;
    std::optional<surface::CollapseResult> col;
    if (compute_chords(s.mesh).self_intersecting() > 0) {
      surface::CollapseOptions lo;
      lo.name = a.regions[r].name;
      lo.sharp_angle_deg = options.surface.sharp_angle;
      lo.frozen.resize(s.mesh.num_vertices());
      for (std::size_t k = 0; k < s.point.size(); ++k) lo.frozen[k] = users[s.point[k]] > 1;
      try {
        col = surface::collapse_self_crossings(s.mesh, lo);
      } catch (const MeshingError& e) {
        spdlog::debug("{}: no diagonal collapses ({})", a.regions[r].name, e.why());
      }
      if (col && col->stats.collapses == 0) col.reset();
    }
    if (!col) {
      for (FaceId f : s.mesh.faces()) {
        verts.clear();
        for (VertexId v : s.mesh.face_vertices(f)) verts.push_back(s.point[v.idx()]);
        soup.add_face(verts, tag, s.face_line[f.idx()]);
      }
      continue;
    }
    collapses += col->stats.collapses;
    spdlog::info("{}: {} diagonal collapses away from the interfaces removed {} of {} self-crossings", a.regions[r].name,
                 col->stats.collapses, col->stats.self_crossings_before - col->stats.self_crossings_after,
                 col->stats.self_crossings_before);
    for (VertexId v : col->mesh.vertices()) {
      soup.points[s.point[col->input_vertex[v.idx()].idx()]] = col->mesh.position(v);  // frozen ones are unmoved
    }
    for (FaceId f : col->mesh.faces()) {
      verts.clear();
      for (VertexId v : col->mesh.face_vertices(f)) verts.push_back(s.point[col->input_vertex[v.idx()].idx()]);
      soup.add_face(verts, tag, s.face_line[col->input_face[f.idx()].idx()]);
    }
  }
  if (collapses == 0) return std::nullopt;
  // The merged corners' second points are gone: compact.
  std::vector<std::uint32_t> id(soup.points.size(), UINT32_MAX);
  PolyMesh compact;
  compact.group_names = soup.group_names;
  for (std::size_t f = 0; f < soup.num_faces(); ++f) {
    verts.clear();
    for (std::uint32_t v : soup.face(f)) {
      if (id[v] == UINT32_MAX) {
        id[v] = static_cast<std::uint32_t>(compact.points.size());
        compact.points.push_back(soup.points[v]);
      }
      verts.push_back(id[v]);
    }
    compact.add_face(verts, soup.face_group[f], soup.face_line[f]);
  }
  std::optional<Assembly> b = assembly_from_groups(compact, "");
  if (!b || b->regions.size() != a.regions.size()) {
    throw std::logic_error("assembly invariant 'the collapsed regions are the same assembly' broken");
  }
  for (std::size_t r = 0; r < a.regions.size(); ++r) b->regions[r].name = a.regions[r].name;
  orient_assembly(*b, true);
  return b;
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
    for (const auto& f : hex::kHexFaces) {
      const auto& c = mesh.hexes[h];
      faces.push_back({key_of({c[static_cast<std::size_t>(f[0])], c[static_cast<std::size_t>(f[1])],
                               c[static_cast<std::size_t>(f[2])], c[static_cast<std::size_t>(f[3])]}),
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
  // A region with handles is cut into a ball in its hex stage (as a component is); step 3b
  // makes its quads and cutting cycles even.
  Assembly a = input;
  // 1. All quads, every region even.
  if (needs_polygon_split(a)) {
    if (!options.surface.modify) {
      throw InputError(source, 0,
                       "the assembly has faces that are not quads or a region with an odd number of quads; splitting them "
                       "changes the surface (stages.surface.modify is false)");
    }
    // The ladder: the parity split (§3.3's first phase: only the faces it must split), else every
    // face into its n quads, which makes every region even.
    const surface::EdgeParity parity = surface::solve_edge_parity(a);
    steps.parity_patches = parity.patches;
    steps.parity_branching_unknowns = parity.branching_unknowns;
    std::optional<Assembly> by_parity;
    if (!parity.solved) {
      steps.parity_unused = "the GF(2) system for the branching edges has no solution";
    } else {
      by_parity = surface::split_by_parity(a, parity, &steps.parity);
      for (const AssemblyRegion& r : by_parity->regions) {
        if (r.faces.size() % 2 != 0) {
          steps.parity_unused = "region '" + r.name + "' has an odd number of quads after the parity split";
          by_parity.reset();
          break;
        }
      }
    }
    if (by_parity) {
      a = std::move(*by_parity);
      steps.polygon_split = "parity";
    } else {
      a = surface::split_polygons(a);
      steps.polygon_split = "all";
      spdlog::info("{}: every face split into quads: {}", source, steps.parity_unused);
    }
    steps.polygons_split = true;
  }
  // 2. Self-intersecting chords, over all regions: §3.1 across the regions.
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    steps.self_intersecting += compute_chords(region_surface(a, r).mesh).self_intersecting();
  }
  if (steps.self_intersecting > 0) {
    if (!options.surface.modify) {
      throw InputError(source, 0,
                       "the assembly's regions have " + std::to_string(steps.self_intersecting) +
                           " self-intersecting chords; they can only be removed by changing the surface "
                           "(stages.surface.modify is false)");
    }
    if (std::optional<Assembly> collapsed = collapse_own_faces(a, options, steps.collapses)) {
      a = std::move(*collapsed);
      steps.self_intersecting_after_collapses = 0;
      for (std::size_t r = 0; r < a.regions.size(); ++r) {
        steps.self_intersecting_after_collapses += compute_chords(region_surface(a, r).mesh).self_intersecting();
      }
    } else {
      steps.self_intersecting_after_collapses = steps.self_intersecting;
    }
  }
  if (steps.self_intersecting_after_collapses > 0) {
    try {
      surface::AssemblyCancelResult c = surface::cancel_assembly(a);
      steps.cancel_templates = c.stats.templates;
      steps.cancel_templates_initial = c.stats.templates_initial;
      steps.cancel_rounds = c.stats.rounds;
      a = std::move(c.assembly);
      spdlog::info(
          "{}: §3.1 across the regions: {} self-intersecting chords, {} templates ({} for the closure, {} "
          "rounds), {} quads",
          source, steps.self_intersecting, c.stats.templates, c.stats.templates - c.stats.templates_initial, c.stats.rounds,
          a.mesh.num_faces());
    } catch (const MeshingError& e) {
      out.failure = Failure::of(e);
      out.failed = a.regions.size();
      spdlog::error("{}", e.what());
      out.final = std::move(a);
      return out;
    }
  }
  // 3. The density: §3.3's b-matching, else one count per chord class (the ladder in assembly.h).
  {
    const surface::ChordClasses classes = surface::chord_classes(a);
    const std::vector<int> counts = refine_counts(a, classes, source, options);  // throws above the quad limit
    steps.chord_classes = classes.count;
    steps.min_count = counts.empty() ? 1 : *std::min_element(counts.begin(), counts.end());
    steps.max_count = counts.empty() ? 1 : *std::max_element(counts.begin(), counts.end());
    const bool refines = options.density.type != DensityType::keep && options.density.type != DensityType::input;
    const surface::DensityField field =
        refines ? density_field(options.density, region_surface(a, 0).mesh) : surface::DensityField{};
    if (refines && !field.keep) {
      surface::AssemblyRefineOptions ro;
      ro.max_quads = options.limits.max_quads;
      surface::AssemblyRefineResult r = surface::refine_assembly(a, field, ro);
      steps.bmatching = r.stats;
      Assembly grid = steps.max_count > 1 ? surface::subdivide_classes(a, classes, counts) : a;
      if (!r.ok) {
        steps.refine_fallback = "check '" + r.reason + "' failed";
      } else if (!(static_cast<double>(r.stats.quads) <= options.limits.max_quads)) {
        steps.refine_fallback =
            fmt::format("its {} quads are above the limit of {:.3g}", r.stats.quads, options.limits.max_quads);
      } else {
        steps.fit_bmatching = surface::assembly_fit(r.assembly, field);
        if (field.is_uniform()) {
          steps.fit_chord_classes = surface::assembly_fit(grid, field);
          if (!(steps.fit_bmatching < steps.fit_chord_classes)) {
            steps.refine_fallback =
                fmt::format("the size is uniform and the chord-class grid fits it no worse ({:.4f} against {:.4f})",
                            steps.fit_chord_classes, steps.fit_bmatching);
          }
        }
      }
      if (steps.refine_fallback.empty()) {
        steps.refine_rung = "bmatching";
        a = std::move(r.assembly);
      } else {
        steps.refine_rung = "chord_classes";
        spdlog::info("{}: step 3 by chord classes, not the b-matching: {}", source, steps.refine_fallback);
        a = std::move(grid);
      }
    }
  }
  // 3b. Regions with handles: an even number of quads and even cutting cycles, or no hex mesh
  // exists (surface/handle_parity.h); with the surface prescribed their hex stage says which.
  if (options.surface.modify) {
    surface::AssemblyParityFix fix = surface::even_handles(a);
    steps.regions_with_handles = fix.regions_with_handles;
    steps.handle_parity_doubled = fix.doubled;
    steps.handle_parity_all_doubled = fix.all_doubled;
    if (fix.doubled > 0) {
      spdlog::info("{}: {} chord classes doubled so that every region with handles is even ({} -> {} quads{})", source,
                   fix.doubled, fix.quads_before, fix.quads_after, fix.all_doubled ? ", every class" : "");
      a = std::move(fix.assembly);
    }
  }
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
