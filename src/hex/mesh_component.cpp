#include "hex/mesh_component.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "core/errors.h"
#include "hex/complex.h"

namespace hexcycle::hex {

namespace {

Vec3 face_area_normal(const SurfaceMesh& m, FaceId f) {
  const HalfedgeId h0 = m.halfedge(f);
  const Vec3 p0 = m.position(m.from(h0)), p1 = m.position(m.to(h0));
  const Vec3 p2 = m.position(m.to(m.next(h0))), p3 = m.position(m.to(m.next(m.next(h0))));
  return cross(p2 - p0, p3 - p1) * 0.5;
}

// The peel's mesh and bookkeeping moved into the result.
void take_peel(MeshComponentResult& out, PeelResult&& p) {
  out.stats.search_seconds += p.stats.search_seconds;
  out.stats.build_seconds += p.stats.build_seconds;
  out.stats.eliminations = p.stats.eliminations;
  out.stats.backtracks += p.stats.backtracks;
  out.stats.feasibility_checks += p.stats.feasibility_checks;
  out.stats.external_scheme_used = p.stats.external_used;
  out.stats.combinatorial_search_used = p.stats.combinatorial_used;
  out.mesh = std::move(p.mesh);
  out.scheme = std::move(p.steps);
  out.hex_sheet = std::move(p.hex_sheet);
}

// Checks the complex, smooths the interior and measures; returns the number of hexes still
// inverted or degenerate (0: done).
std::size_t check_and_smooth(MeshComponentResult& out, const SurfaceMesh& surface, const HexOptions& options) {
  out.mesh.hex_group.assign(out.mesh.hexes.size(), options.group);
  out.stats.hexes = out.mesh.hexes.size();
  out.stats.points = out.mesh.points.size();
  out.stats.interior_points = out.mesh.points.size() - surface.num_vertices();
  if (options.validate) {
    const auto t0 = std::chrono::steady_clock::now();
    validate_hex_complex(out.mesh, surface);
    out.stats.check_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  EmbedResult e = smooth_interior(out.mesh, surface.num_vertices(), options.embed);
  out.stats.smooth_seconds += e.seconds;
  out.stats.smoothing = std::move(e.smoothing);
  out.quality = std::move(e.quality);
  return out.quality.inverted;
}

[[noreturn]] void throw_smoothing_failure(const MeshComponentResult& out, const HexOptions& options) {
  const std::vector<HexQuality> q = hex_qualities(out.mesh);
  std::string worst;
  for (std::size_t k = 0; k < out.quality.worst_hexes.size() && k < 10; ++k) {
    const std::uint32_t h = out.quality.worst_hexes[k];
    char buf[96];
    std::snprintf(buf, sizeof buf, "%shex %u (scaled Jacobian %.3g, sheet %u)", k ? ", " : "", h, q[h].scaled_jacobian,
                  out.hex_sheet[h]);
    worst += buf;
  }
  std::string infeasible;
  if (out.stats.smoothing.fixed_inverted_corners > 0) {
    infeasible = "; " + std::to_string(out.stats.smoothing.fixed_inverted_corners) +
                 " inverted corners have all four points on the input surface, so no smoothing can repair them (hexes";
    for (std::uint32_t h : out.stats.smoothing.infeasible_hexes) infeasible += " " + std::to_string(h);
    infeasible += ")";
  }
  throw MeshingError(options.component, "hex smoothing",
                     std::to_string(out.quality.inverted) + " of " + std::to_string(out.quality.hexes) +
                         " hexes are still inverted or degenerate after smoothing" +
                         (out.stats.pillowed ? " (with a pillow layer)" : "") +
                         (options.embed.smooth ? "" : " (smoothing was off)") + "; worst: " + worst + infeasible);
}

// The order a peel followed, as an external scheme (ChordRefs name surface vertices, so it is
// valid for any surface with the same connectivity).
Scheme scheme_of(const std::vector<SchemeStep>& steps) {
  Scheme s;
  for (const SchemeStep& st : steps) s.order.push_back(st.chord);
  return s;
}

}  // namespace

const char* to_string(PillowMode m) {
  switch (m) {
    case PillowMode::automatic: return "auto";
    case PillowMode::always: return "always";
    case PillowMode::never: return "never";
  }
  return "?";
}

SurfaceMesh pillow_inner_surface(const SurfaceMesh& surface, double depth) {
  SurfaceMesh inner = surface;
  std::vector<Vec3> normal(surface.num_faces());
  for (FaceId f : surface.faces()) normal[f.idx()] = face_area_normal(surface, f);
  for (VertexId v : surface.vertices()) {
    Vec3 n;
    double length = 0;
    int k = 0;
    const HalfedgeId h0 = surface.halfedge(v);
    HalfedgeId h = h0;
    do {
      n += normal[surface.face(h).idx()];
      length += norm(surface.position(surface.to(h)) - surface.position(v));
      ++k;
      h = surface.rotate(h);
    } while (h != h0);
    inner.set_position(v, surface.position(v) - normalized(n) * (depth * length / k));
  }
  return inner;
}

MeshComponentResult mesh_component(const SurfaceMesh& surface, const HexOptions& options,
                                   const std::optional<Scheme>& external) {
  MeshComponentResult out;
  PeelResult p = peel(surface, options.scheme, external, options.component);
  const std::size_t pinned = static_cast<std::size_t>(
      std::count_if(p.steps.begin(), p.steps.end(), [](const SchemeStep& s) { return s.pinned; }));
  const Scheme found = scheme_of(p.steps);
  std::string reason;
  if (options.pillow == PillowMode::always) {
    reason = "asked for";
  } else if (options.pillow == PillowMode::automatic && pinned > 0) {
    reason = std::to_string(pinned) + " of " + std::to_string(p.steps.size()) +
             " sheets would have corners pinned flat by the input surface";
  } else {
    take_peel(out, std::move(p));
    const std::size_t bad = check_and_smooth(out, surface, options);
    if (bad == 0) return out;
    if (options.pillow != PillowMode::automatic) throw_smoothing_failure(out, options);
    reason = std::to_string(bad) + " hexes stayed inverted without it";
    out = MeshComponentResult{};
  }

  // Pillow layer: one hex per input quad between the surface and an inner copy of it whose
  // points are free; the copy has the same connectivity, so the order found above is valid
  // for it and serves as the fallback of its own (geometric) search.
  const std::size_t n = surface.num_vertices();
  const SurfaceMesh inner = pillow_inner_surface(surface, options.pillow_depth);
  SchemeOptions so = options.scheme;
  so.fixed_boundary = false;
  const bool keep_external = external && so.mode == SchemeMode::external;
  PeelResult q = peel(inner, so, keep_external ? external : std::optional<Scheme>(found), options.component);
  HexMesh mesh;
  mesh.points = surface.positions().raw();
  mesh.points.insert(mesh.points.end(), q.mesh.points.begin(), q.mesh.points.end());
  std::vector<std::uint32_t> sheet;
  for (FaceId f : surface.faces()) {
    const std::vector<VertexId> fv = surface.face_vertices(f);
    std::array<std::uint32_t, 8> hx{};
    for (std::size_t k = 0; k < 4; ++k) {
      hx[k] = static_cast<std::uint32_t>(n + fv[k].idx());  // bottom: the inner copy
      hx[k + 4] = fv[k].idx();                              // top: the input quad (outward)
    }
    mesh.hexes.push_back(hx);
    sheet.push_back(0);
  }
  for (auto hx : q.mesh.hexes) {
    for (auto& i : hx) i += static_cast<std::uint32_t>(n);
    mesh.hexes.push_back(hx);
  }
  for (std::uint32_t s : q.hex_sheet) sheet.push_back(s + 1);
  q.mesh = std::move(mesh);
  q.hex_sheet = std::move(sheet);
  const double search_before = out.stats.search_seconds;
  take_peel(out, std::move(q));
  out.stats.search_seconds += search_before;
  out.stats.pillowed = true;
  out.stats.pillow_reason = reason;
  if (check_and_smooth(out, surface, options) > 0) throw_smoothing_failure(out, options);
  return out;
}

}  // namespace hexcycle::hex
