#include "hex/mesh_component.h"

#include <chrono>
#include <cstdio>

#include "core/errors.h"
#include "hex/complex.h"

namespace hexcycle::hex {

MeshComponentResult mesh_component(const SurfaceMesh& surface, const HexOptions& options,
                                   const std::optional<Scheme>& external) {
  MeshComponentResult out;
  PeelResult p = peel(surface, options.scheme, external, options.component);
  out.stats.search_seconds = p.stats.search_seconds;
  out.stats.build_seconds = p.stats.build_seconds;
  out.stats.eliminations = p.stats.eliminations;
  out.stats.backtracks = p.stats.backtracks;
  out.stats.feasibility_checks = p.stats.feasibility_checks;
  out.stats.external_scheme_used = p.stats.external_used;
  out.stats.combinatorial_search_used = p.stats.combinatorial_used;
  out.mesh = std::move(p.mesh);
  out.mesh.hex_group.assign(out.mesh.hexes.size(), options.group);
  out.scheme = std::move(p.steps);
  out.hex_sheet = std::move(p.hex_sheet);
  out.stats.hexes = out.mesh.hexes.size();
  out.stats.points = out.mesh.points.size();
  out.stats.interior_points = out.mesh.points.size() - surface.num_vertices();
  if (options.validate) {
    const auto t0 = std::chrono::steady_clock::now();
    validate_hex_complex(out.mesh, surface);
    out.stats.check_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  EmbedResult e = smooth_interior(out.mesh, surface.num_vertices(), options.embed);
  out.stats.smooth_seconds = e.seconds;
  out.stats.smoothing = std::move(e.smoothing);
  out.quality = std::move(e.quality);
  if (out.quality.inverted > 0) {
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
                           (options.embed.smooth ? "" : " (smoothing was off)") + "; worst: " + worst + infeasible);
  }
  return out;
}

}  // namespace hexcycle::hex
