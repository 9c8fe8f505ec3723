#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "surface/refine_detail.h"

namespace hexcycle::surface::detail {

namespace {

// ∫ ds / h along the edge (Simpson's rule on 8 intervals), with the smaller size of its two faces' groups.
double segments_wanted(const SurfaceMesh& m, EdgeId e, const DensityField& field) {
  const HalfedgeId h = SurfaceMesh::halfedge(e);
  const Vec3 a = m.position(m.from(h)), b = m.position(m.to(h));
  const int g0 = m.group(m.face(h)), g1 = m.group(m.face(SurfaceMesh::twin(h)));
  const double len = norm(b - a);
  constexpr int n = 8;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const Vec3 p = a + (b - a) * (static_cast<double>(i) / n);
    const double hs = std::min(field.size_at(p, g0), field.size_at(p, g1));
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    sum += w / std::max(hs, 1e-300);
  }
  return len * sum / (3.0 * n);
}

}  // namespace

Model build_model(const SurfaceMesh& mesh, const ChordSet& chords, const DensityField& field, const RefineOptions& options,
                  const std::vector<char>& two_copies) {
  Model model;
  const std::size_t ne = mesh.num_edges(), nf = mesh.num_faces();
  model.targets.resize(ne);
  for (EdgeId e : mesh.edges()) {
    const double s = segments_wanted(mesh, e, field);
    if (!std::isfinite(s))
      throw MeshingError(options.name, Stage::refine, "the density field is not finite on edge " + std::to_string(e.idx()));
    model.targets[e.idx()] = s - 1;
  }
  // A chord is frozen (x = 0 on all its edges, so the zero rule of §3.2.1 holds trivially) when
  // that deviates less from the field than refining it: over its edges, with s the segments an
  // edge wants, Σ |log s| (kept whole) <= Σ |log(s / max(2, round s))| (at least one point each,
  // about the target otherwise). log makes an edge twice too long as bad as one half too short,
  // as the 0.8–1.25 band of the report. Otherwise every edge gets >= 1.
  // A chord whose every edge wants >= 1.5 added points gets lower bound 2, so that the
  // decomposition finds two copies of it, one on each side (both sides protect turns, §3.3).
  model.frozen_chord.assign(chords.chords.size(), 0);
  std::vector<std::int64_t> chord_lower(chords.chords.size(), 1);
  for (std::size_t c = 0; c < chords.chords.size(); ++c) {
    bool all_large = true;
    double kept = 0, refined = 0;
    for (HalfedgeId h : chords.chords[c].crossed) {
      const double t = model.targets[SurfaceMesh::edge(h).idx()];
      const double s = std::max(t + 1, 1e-9);
      kept += std::abs(std::log(s));
      refined += std::abs(std::log(s / std::max(2.0, std::round(s))));
      all_large = all_large && t >= 1.5;
    }
    const bool forced = c < two_copies.size() && two_copies[c];
    model.frozen_chord[c] = !forced && options.freeze && kept <= refined;
    if (all_large || forced) chord_lower[c] = 2;
  }
  matching::Problem& p = model.problem;
  p.num_nodes = static_cast<std::uint32_t>(nf);
  p.b.assign(nf, 0);
  p.edges.reserve(ne + nf);
  for (EdgeId e : mesh.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    matching::Edge me;
    me.u = mesh.face(h).idx();
    me.v = mesh.face(SurfaceMesh::twin(h)).idx();
    const double t = model.targets[e.idx()];
    if (model.frozen_chord[chords.edge_chord[e.idx()]]) {
      me.lower = me.upper = 0;
    } else {
      me.lower = chord_lower[chords.edge_chord[e.idx()]];
      me.upper = std::max<std::int64_t>(me.lower + 2,
                                        static_cast<std::int64_t>(std::ceil(options.upper_factor * (std::max(t, 0.0) + 1))));
      // V-shaped convex cost around t: slope ±w outside [floor t, ceil t], in between the
      // interpolation of the rounded values (|slope| <= w keeps it convex).
      const std::int64_t w =
          std::max<std::int64_t>(1, std::llround(static_cast<double>(options.cost_weight) / (std::max(t, 0.0) + 1)));
      const double tc = std::clamp(t, static_cast<double>(me.lower), static_cast<double>(me.upper));
      const auto fl = static_cast<std::int64_t>(std::floor(tc)), ce = static_cast<std::int64_t>(std::ceil(tc));
      const std::int64_t cfl = std::llround(static_cast<double>(w) * (tc - static_cast<double>(fl)));
      const std::int64_t cce = std::llround(static_cast<double>(w) * (static_cast<double>(ce) - tc));
      const double below = std::max(0.0, static_cast<double>(me.lower) - t);  // t below the lower bound
      const std::int64_t base = std::llround(static_cast<double>(w) * below);
      std::vector<matching::CostPoint> pts;
      auto add = [&](std::int64_t x, std::int64_t c) {
        if (pts.empty() || pts.back().x < x) pts.push_back({x, c});
      };
      add(me.lower, base + cfl + w * (fl - me.lower));
      add(fl, base + cfl);
      add(ce, base + cce);
      add(me.upper, base + cce + w * (me.upper - ce));
      me.cost = std::move(pts);
    }
    p.b[me.u] += me.upper;
    p.b[me.v] += me.upper;
    p.edges.push_back(std::move(me));
  }
  for (FaceId f : mesh.faces()) {
    std::int64_t& b = p.b[f.idx()];
    if (b % 2) ++b;
    matching::Edge loop;
    loop.u = loop.v = f.idx();
    loop.lower = 0;
    loop.upper = b / 2;
    p.edges.push_back(std::move(loop));
  }
  return model;
}

}  // namespace hexcycle::surface::detail
