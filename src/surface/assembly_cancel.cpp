#include "surface/assembly_cancel.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "core/union_find.h"

namespace hexcycle::surface {

namespace {

std::uint64_t edge_key(std::uint32_t u, std::uint32_t v) {
  return (static_cast<std::uint64_t>(std::min(u, v)) << 32) | std::max(u, v);
}

// The lanes of one region, as ports 8k + p: port p (a block side, cancel.h) of the region's face
// k, numbered in its assembly face's stored order (so a template means the same pairing in every
// region of the face). across[q] is the port on the other side of q's edge in this region.
struct RegionLanes {
  std::vector<std::uint32_t> face;  // assembly face of region face k
  std::vector<std::uint32_t> across;
};

RegionLanes region_lanes(const Assembly& a, const RegionSurface& s) {
  const SurfaceMesh& m = s.mesh;
  RegionLanes l;
  l.face = s.face;
  l.across.assign(8 * m.num_faces(), 0);
  // The port of halfedge h at its from (or to) vertex: on the side j of the assembly face that
  // joins the same two points, 2j at the side's first stored point, 2j + 1 at its second.
  const auto port = [&](HalfedgeId h, bool at_from) {
    const FaceId f = m.face(h);
    const auto v = a.mesh.face(s.face[f.idx()]);
    const std::uint32_t p = s.point[m.from(h).idx()], q = s.point[m.to(h).idx()];
    for (std::uint32_t j = 0; j < 4; ++j) {
      const std::uint32_t x = v[j], y = v[(j + 1) % 4];
      if ((x == p && y == q) || (x == q && y == p)) return 8 * f.idx() + 2 * j + ((at_from ? p : q) == x ? 0u : 1u);
    }
    throw std::logic_error("cancel_assembly invariant 'region faces are assembly faces' broken");
  };
  for (HalfedgeId h : m.halfedges()) {
    const HalfedgeId t = SurfaceMesh::twin(h);
    l.across[port(h, true)] = port(t, false);
    l.across[port(h, false)] = port(t, true);
  }
  return l;
}

// Region faces in which two lanes of one chord cross, with templates at `templated` (by
// assembly face), ascending. O(n α(n)).
std::vector<std::uint32_t> marked_blocks(const RegionLanes& l, const std::vector<char>& templated) {
  const std::size_t n = l.face.size();
  UnionFind uf(8 * n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const auto& lane = templated[l.face[k]] ? kTemplateLane : kSplitLane;
    for (std::uint32_t p = 0; p < 8; ++p) {
      if (p < lane[p]) uf.unite(8 * k + p, 8 * k + lane[p]);
      const std::uint32_t q = 8 * k + p;
      if (q < l.across[q]) uf.unite(q, l.across[q]);
    }
  }
  std::vector<std::uint32_t> marked;
  for (std::uint32_t k = 0; k < n; ++k) {
    const auto& crossing = templated[l.face[k]] ? kTemplateCrossing : kSplitCrossing;
    for (const auto& c : crossing) {
      if (uf.find(8 * k + c[0]) == uf.find(8 * k + c[1])) {
        marked.push_back(k);
        break;
      }
    }
  }
  return marked;
}

struct RegionInput {
  RegionSurface surface;
  ChordSet chords;
  long euler = 0, genus = 0;
  bool simple = false, three_connected = false;
};

RegionSurface region_or_throw(const Assembly& a, std::size_t r) {
  try {
    return region_surface(a, r);
  } catch (const FormatError& e) {
    throw MeshingError(a.regions[r].name, Stage::cancel, std::string("the region is not a closed manifold: ") + e.what());
  }
}

void check_output(const Assembly& in, const std::vector<RegionInput>& inputs, const AssemblyCancelResult& r, bool connectivity,
                  std::vector<RegionCancelStats>& stats) {
  const Assembly& out = r.assembly;
  const auto fail = [&](const std::string& region, const std::string& check) {
    throw std::logic_error("cancel_assembly (Lemma 1) guarantee '" + check + "' broken on region '" + region + "'");
  };
  if (r.origin.size() != out.mesh.num_faces() || out.face_side.size() != out.mesh.num_faces() ||
      out.regions.size() != in.regions.size()) {
    fail("(all)", "one origin and one side pair per face");
  }
  // Every output face is in exactly the regions its sides name, as its input face is.
  std::vector<std::uint8_t> uses(out.mesh.num_faces(), 0);
  for (std::size_t k = 0; k < out.regions.size(); ++k) {
    const AssemblyRegion& reg = out.regions[k];
    for (std::size_t i = 0; i < reg.faces.size(); ++i) {
      const std::uint32_t f = reg.faces[i];
      const auto& side = out.face_side[f];
      if ((i > 0 && reg.faces[i - 1] >= f) ||
          (side[0] != static_cast<std::int32_t>(k) && side[1] != static_cast<std::int32_t>(k))) {
        fail(reg.name, "its faces ascending and on its side");
      }
      ++uses[f];
    }
  }
  for (std::size_t f = 0; f < out.mesh.num_faces(); ++f) {
    const auto& side = out.face_side[f];
    if (side != in.face_side[r.origin[f].face.idx()] || uses[f] != (side[1] >= 0 ? 2 : 1)) {
      fail(out.regions[static_cast<std::size_t>(side[0])].name, "interface faces shared by both their regions");
    }
  }
  for (std::size_t k = 0; k < out.regions.size(); ++k) {
    const std::string& name = out.regions[k].name;
    RegionSurface s;
    try {
      s = region_surface(out, k);
    } catch (const FormatError&) {
      fail(name, "every region a closed manifold");
    }
    s.mesh.validate();
    const ChordSet chords = compute_chords(s.mesh);
    RegionCancelStats& st = stats[k];
    st.quads_after = s.mesh.num_faces();
    st.chords_after = chords.chords.size();
    st.self_intersecting_after = chords.self_intersecting();
    if (!is_connected(s.mesh) || s.mesh.euler_characteristic() != inputs[k].euler) fail(name, "the Euler characteristic kept");
    if (st.self_intersecting_after != 0) fail(name, "every chord is simple");
    if (!connectivity) continue;
    if (inputs[k].simple && find_non_simple(s.mesh)) fail(name, "the mesh is simple");
    if (inputs[k].three_connected && find_3connectivity_violation(s.mesh)) fail(name, "the mesh is 3-connected");
  }
}

std::vector<const RegionSurface*> surfaces_of(const std::vector<RegionInput>& inputs) {
  std::vector<const RegionSurface*> out;
  for (const RegionInput& ri : inputs) out.push_back(&ri.surface);
  return out;
}

// close_templates with the regions' surfaces at hand.
TemplateClosure close_templates(const Assembly& a, const std::vector<const RegionSurface*>& surfaces, std::vector<char> templated,
                                bool complete_stalled) {
  TemplateClosure c;
  std::vector<RegionLanes> lanes;
  lanes.reserve(a.regions.size());
  for (std::size_t r = 0; r < a.regions.size(); ++r) lanes.push_back(region_lanes(a, *surfaces[r]));
  std::vector<std::vector<std::uint32_t>> marked(a.regions.size());
  std::vector<char> dirty(a.regions.size(), 1);  // regions with a template added since their marks
  for (;;) {
    std::vector<std::uint32_t> fresh;
    for (std::size_t r = 0; r < a.regions.size(); ++r) {
      if (dirty[r]) marked[r] = marked_blocks(lanes[r], templated);
      dirty[r] = 0;
      for (std::uint32_t k : marked[r]) {
        if (!templated[lanes[r].face[k]]) fresh.push_back(lanes[r].face[k]);
      }
    }
    if (fresh.empty() && complete_stalled) {  // every face of the first stalled region
      for (std::size_t r = 0; r < a.regions.size() && fresh.empty(); ++r) {
        if (marked[r].empty()) continue;
        for (std::uint32_t f : lanes[r].face) {
          if (!templated[f]) fresh.push_back(f);
        }
        if (fresh.empty()) throw std::logic_error("cancel_assembly invariant 'a region templated whole is simple' broken");
        ++c.completed_regions;
      }
    }
    if (fresh.empty()) break;
    std::sort(fresh.begin(), fresh.end());
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    for (std::uint32_t f : fresh) {
      templated[f] = 1;
      for (std::int32_t s : a.face_side[f]) {
        if (s >= 0) dirty[static_cast<std::size_t>(s)] = 1;
      }
    }
    c.added.push_back(fresh.size());
    spdlog::debug("cancel_assembly: round {} adds {} templates", c.added.size(), fresh.size());
  }
  for (std::size_t r = 0; r < a.regions.size() && c.stalled_region < 0; ++r) {
    if (marked[r].empty()) continue;
    c.stalled_region = static_cast<std::int32_t>(r);
    c.stalled_face = lanes[r].face[marked[r].front()];
  }
  c.templated = std::move(templated);
  return c;
}

}  // namespace

TemplateClosure close_templates(const Assembly& a, std::vector<char> templated, bool complete_stalled) {
  std::vector<RegionSurface> surfaces;
  std::vector<const RegionSurface*> ptr;
  surfaces.reserve(a.regions.size());
  for (std::size_t r = 0; r < a.regions.size(); ++r) surfaces.push_back(region_or_throw(a, r));
  for (const RegionSurface& s : surfaces) ptr.push_back(&s);
  return close_templates(a, ptr, std::move(templated), complete_stalled);
}

AssemblyCancelResult apply_templates(const Assembly& a, const std::vector<char>& templated) {
  AssemblyCancelResult r;
  Assembly& out = r.assembly;
  const PolyMesh& in = a.mesh;
  PolyMesh& p = out.mesh;
  p.points = in.points;
  p.group_names = in.group_names;
  std::unordered_map<std::uint64_t, std::uint32_t> mid;  // edge -> its midpoint (ids assigned in face order)
  mid.reserve(2 * in.face_verts.size());
  for (std::size_t f = 0; f < in.num_faces(); ++f) {
    const auto v = in.face(f);
    for (std::size_t j = 0; j < 4; ++j) {
      const auto [it, fresh] = mid.try_emplace(edge_key(v[j], v[(j + 1) % 4]), static_cast<std::uint32_t>(p.points.size()));
      if (fresh) p.points.push_back((in.points[v[j]] + in.points[v[(j + 1) % 4]]) * 0.5);
    }
  }
  std::vector<std::uint32_t> first_piece(in.num_faces() + 1, 0);
  for (std::size_t f = 0; f < in.num_faces(); ++f) {
    const auto v = in.face(f);
    std::array<std::uint32_t, 8> o{};
    std::array<Vec3, 4> corners;
    for (std::size_t j = 0; j < 4; ++j) {
      o[2 * j] = v[j];
      o[2 * j + 1] = mid.at(edge_key(v[j], v[(j + 1) % 4]));
      corners[j] = in.points[v[j]];
    }
    const bool t = templated[f] != 0;
    const std::uint32_t line = f < in.face_line.size() ? in.face_line[f] : 0;
    append_block(p, o, corners, t, in.face_group[f], line);
    for (std::uint8_t k = t ? 4 : 0; k < (t ? 16 : 4); ++k) {
      r.origin.push_back({FaceId(f), k});
      out.face_side.push_back(a.face_side[f]);
    }
    first_piece[f + 1] = static_cast<std::uint32_t>(r.origin.size());
    if (t) r.templated.push_back(static_cast<std::uint32_t>(f));
  }
  if (!in.point_line.empty()) {
    p.point_line = in.point_line;
    p.point_line.resize(p.points.size(), 0);
  }
  out.regions.reserve(a.regions.size());
  for (const AssemblyRegion& reg : a.regions) {
    AssemblyRegion o;
    o.name = reg.name;
    o.tag = reg.tag;
    for (std::size_t i = 0; i < reg.faces.size(); ++i) {
      const std::uint32_t f = reg.faces[i];
      for (std::uint32_t g = first_piece[f]; g < first_piece[f + 1]; ++g) {
        o.faces.push_back(g);
        o.reversed.push_back(reg.reversed[i]);
        o.source.push_back(i < reg.source.size() ? reg.source[i] : f);
      }
    }
    out.regions.push_back(std::move(o));
  }
  r.stats.quads_before = in.num_faces();
  r.stats.quads_after = p.num_faces();
  r.stats.templates = r.templated.size();
  r.stats.split = true;
  return r;
}

AssemblyCancelResult cancel_assembly(const Assembly& a, const AssemblyCancelOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nf = a.mesh.num_faces();
  for (std::size_t f = 0; f < nf; ++f) {
    if (a.mesh.face(f).size() != 4) {
      const std::int32_t r = a.face_side[f][0];
      throw MeshingError(r >= 0 ? a.regions[static_cast<std::size_t>(r)].name : "assembly", Stage::cancel,
                         a.mesh.face_label(f) + " is not a quad");
    }
  }
  // The regions' input: surfaces, chords, topology.
  std::vector<RegionInput> inputs(a.regions.size());
  std::vector<RegionCancelStats> region_stats(a.regions.size());
  std::vector<char> templated(nf, 0);
  std::size_t self_intersecting = 0;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    RegionInput& ri = inputs[r];
    const std::string& name = a.regions[r].name;
    ri.surface = region_or_throw(a, r);
    const SurfaceMesh& m = ri.surface.mesh;
    if (!is_connected(m)) throw MeshingError(name, Stage::cancel, "the region is not one connected surface");
    ri.euler = m.euler_characteristic();
    ri.genus = genus(m);
    const std::optional<std::string> non_simple = find_non_simple(m);
    ri.simple = !non_simple;
    ri.three_connected = ri.simple && ri.genus == 0 && !find_3connectivity_violation(m);
    if (options.require_3connected) {
      if (non_simple) throw MeshingError(name, Stage::cancel, *non_simple);
      if (ri.genus == 0) {
        if (auto bad = find_3connectivity_violation(m)) throw MeshingError(name, Stage::cancel, *bad);
      }
    }
    ri.chords = compute_chords(m);
    RegionCancelStats& st = region_stats[r];
    st.quads_before = m.num_faces();
    st.chords_before = ri.chords.chords.size();
    st.self_intersecting_before = ri.chords.self_intersecting();
    self_intersecting += st.self_intersecting_before;
    for (const Chord& c : ri.chords.chords) {
      st.self_crossings_before += c.self_crossings;
      for (FaceId f : c.self_crossing_quads) templated[ri.surface.face[f.idx()]] = 1;
    }
  }
  if (self_intersecting == 0 && !options.always_split) {
    AssemblyCancelResult r;
    r.assembly = a;
    r.origin.reserve(nf);
    for (std::size_t f = 0; f < nf; ++f) r.origin.push_back({FaceId(f), 0});
    r.stats.quads_before = r.stats.quads_after = nf;
    for (RegionCancelStats& st : region_stats) {
      st.quads_after = st.quads_before;
      st.chords_after = st.chords_before;
    }
    r.stats.regions = std::move(region_stats);
    r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  const std::size_t initial = static_cast<std::size_t>(std::count(templated.begin(), templated.end(), 1));

  const TemplateClosure closure = close_templates(a, surfaces_of(inputs), std::move(templated), options.complete_stalled);
  if (closure.stalled_region >= 0) {
    const auto r = static_cast<std::size_t>(closure.stalled_region);
    const std::size_t total = static_cast<std::size_t>(std::count(closure.templated.begin(), closure.templated.end(), 1));
    throw MeshingError(a.regions[r].name, Stage::cancel,
                       "the §3.1 templates cannot make its chords simple: in the template of " +
                           a.mesh.face_label(closure.stalled_face) + " (one of " + std::to_string(total) +
                           " templates) two lanes of one chord cross, and no quad without a template is passed twice by "
                           "a chord, so the closure cannot part them (two chords of the region that cross an odd number "
                           "of times, as on a region of genus > 0; this one has genus " +
                           std::to_string(inputs[r].genus) + "; complete_stalled templates the whole region)");
  }
  templated = closure.templated;
  std::vector<std::size_t> added = closure.added;
  const std::size_t completed = closure.completed_regions;

  AssemblyCancelResult result = apply_templates(a, templated);
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    for (std::uint32_t f : a.regions[r].faces) region_stats[r].templates += templated[f] ? 1 : 0;
  }
  check_output(a, inputs, result, options.require_3connected, region_stats);
  result.stats.templates_initial = initial;
  result.stats.rounds = added.size();
  result.stats.completed_regions = completed;
  result.stats.added = std::move(added);
  result.stats.regions = std::move(region_stats);
  result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace hexcycle::surface
