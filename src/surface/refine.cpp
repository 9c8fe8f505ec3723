#include "surface/refine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "surface/refine_detail.h"

namespace hexcycle::surface {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The same refinement with one subdivision number per coarse chord (its edges' mean target):
// only first-rule cycles, a grid in every coarse quad.
std::vector<std::int64_t> chord_uniform(const SurfaceMesh& m, const ChordSet& chords, const detail::Model& model) {
  std::vector<std::int64_t> x(m.num_edges(), 0);
  for (std::size_t c = 0; c < chords.chords.size(); ++c) {
    if (model.frozen_chord[c]) continue;
    double sum = 0;
    for (HalfedgeId h : chords.chords[c].crossed) sum += model.targets[SurfaceMesh::edge(h).idx()];
    const auto xc = std::max<std::int64_t>(1, std::llround(sum / static_cast<double>(chords.chords[c].crossed.size())));
    for (HalfedgeId h : chords.chords[c].crossed) x[SurfaceMesh::edge(h).idx()] = xc;
  }
  return x;
}

}  // namespace

std::string check_refinement(const SurfaceMesh& coarse, const SurfaceMesh& refined, const std::vector<std::int64_t>& subdivisions) {
  if (!refined.is_quad_mesh()) return "the refinement is all quads";
  if (!is_connected(refined) || genus(refined) != 0) return "the refinement is a connected genus-0 surface";
  if (find_non_simple(refined)) return "the refinement is simple (Lemma 3)";
  if (find_3connectivity_violation(refined)) return "the refinement is 3-connected (Lemma 3)";
  if (compute_chords(refined).self_intersecting() != 0) return "every chord of the refinement is simple (Lemma 4)";
  if (refined.num_vertices() < coarse.num_vertices()) return "the coarse vertices are kept";
  for (VertexId v : coarse.vertices()) {
    if (refined.position(v) != coarse.position(v)) return "the coarse vertices are kept";
  }
  // Every coarse edge e is the refined path from(e), p_0, ..., p_{x-1}, to(e) (ids V + Σ x before e).
  std::vector<std::vector<std::uint32_t>> nbr(refined.num_vertices());
  for (HalfedgeId h : refined.halfedges()) nbr[refined.from(h).idx()].push_back(refined.to(h).idx());
  for (auto& n : nbr) std::sort(n.begin(), n.end());
  auto adjacent = [&](std::uint32_t a, std::uint32_t b) { return std::binary_search(nbr[a].begin(), nbr[a].end(), b); };
  std::uint32_t next_id = static_cast<std::uint32_t>(coarse.num_vertices());
  for (EdgeId e : coarse.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    std::uint32_t prev = coarse.from(h).idx();
    for (std::int64_t i = 0; i < subdivisions[e.idx()]; ++i) {
      if (next_id >= refined.num_vertices() || !adjacent(prev, next_id)) return "every coarse edge is split into x_e + 1 refined edges";
      prev = next_id++;
    }
    if (!adjacent(prev, coarse.to(h).idx())) return "every coarse edge is split into x_e + 1 refined edges";
  }
  return {};
}

std::string find_straight_corner(const SurfaceMesh& coarse, const SurfaceMesh& refined) {
  for (FaceId f : refined.faces()) {
    HalfedgeId h = refined.halfedge(f);
    for (int k = 0; k < 4; ++k, h = refined.next(h)) {
      if (refined.from(h).idx() < coarse.num_vertices()) continue;  // a coarse corner keeps its angle
      const Vec3 p = refined.position(refined.from(h));
      const Vec3 a = refined.position(refined.to(h)) - p, b = refined.position(refined.from(refined.prev(h))) - p;
      if (norm(cross(a, b)) <= 1e-9 * norm(a) * norm(b) && dot(a, b) < 0) {
        return "quad " + std::to_string(f.idx()) + " at vertex " + std::to_string(refined.from(h).idx());
      }
    }
  }
  return {};
}

RefineResult refine(const SurfaceMesh& coarse, const DensityField& field, const RefineOptions& options) {
  RefineResult r;
  r.stats.coarse_quads = coarse.num_faces();
  if (!coarse.is_quad_mesh()) throw MeshingError(options.name, "refine", "the coarse surface is not all quads");
  const ChordSet chords = compute_chords(coarse);
  if (chords.self_intersecting() != 0) {
    throw MeshingError(options.name, "refine", std::to_string(chords.self_intersecting()) + " chords self-intersect (run cancel first)");
  }
  if (field.keep) {
    r.mesh = coarse;
    r.subdivisions.assign(coarse.num_edges(), 0);
    for (FaceId f : coarse.faces()) r.coarse_face.push_back(f);
    for (const Chord& c : chords.chords) {
      const HalfedgeId h = c.crossed[0];
      r.order.chords.push_back({coarse.from(h).idx(), coarse.to(h).idx()});
    }
    r.stats.quads = coarse.num_faces();
    return r;
  }
  auto t = Clock::now();
  const detail::Model model = detail::build_model(coarse, chords, field, options);
  for (char fz : model.frozen_chord) r.stats.chords_frozen += fz != 0;
  r.stats.seconds_model = since(t);
  t = Clock::now();
  const matching::Solution sol = matching::solve_bmatching(model.problem);
  r.stats.seconds_matching = since(t);
  if (sol.status != matching::Status::Optimal) {
    throw MeshingError(options.name, "refine", "the refinement model is infeasible: " + sol.infeasibility_reason);
  }
  r.stats.matching_cost = sol.cost;
  std::vector<std::int64_t> x(sol.x.begin(), sol.x.begin() + static_cast<long>(coarse.num_edges()));
  for (FaceId f : coarse.faces()) {  // Lemma 2: an even number of added points per quad
    std::int64_t sum = 0;
    HalfedgeId h = coarse.halfedge(f);
    for (int k = 0; k < 4; ++k, h = coarse.next(h)) sum += x[SurfaceMesh::edge(h).idx()];
    if (sum % 2) throw std::logic_error("refine guarantee 'even subdivision per quad (Lemma 2)' broken at quad " + std::to_string(f.idx()));
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    t = Clock::now();
    const detail::Decomposition d = detail::decompose(coarse, chords, x);
    r.stats.seconds_decomposition += since(t);
    t = Clock::now();
    detail::Layout lay = detail::layout(coarse, chords, x, d);
    r.stats.seconds_layout += since(t);
    std::string broken = lay.reason;
    if (lay.ok && options.check) {
      t = Clock::now();
      broken = check_refinement(coarse, lay.mesh, x);
      r.stats.seconds_checks += since(t);
    }
    if (broken.empty() && attempt == 0) {
      // A straight corner at an added point (three corners on one coarse edge) cannot be the
      // corner of a valid hexahedron with the surface fixed: the general layout is not used then.
      const std::string straight = find_straight_corner(coarse, lay.mesh);
      if (!straight.empty()) broken = "no refined quad has a straight corner at an added point (" + straight + ")";
    }
    if (broken.empty()) {
      r.stats.canonical_cycles = r.stats.turning_cycles = r.stats.paths = r.stats.turns = 0;
      for (const detail::Curve& c : d.curves) {
        const auto n = static_cast<std::size_t>(c.copies);
        if (c.kind == detail::Curve::Kind::canonical) r.stats.canonical_cycles += n;
        else if (c.kind == detail::Curve::Kind::cycle) r.stats.turning_cycles += n;
        else r.stats.paths += n;
        r.stats.turns += n * c.turns;
      }
      r.stats.path_splits = d.path_splits;
      r.mesh = std::move(lay.mesh);
      r.coarse_face = std::move(lay.coarse_face);
      r.subdivisions = x;
      r.order.chords.assign(lay.inserted_edge.rbegin(), lay.inserted_edge.rend());
      r.order.inserted = r.order.chords.size();
      r.order.chords.insert(r.order.chords.end(), lay.chord_edge.begin(), lay.chord_edge.end());
      r.stats.quads = r.mesh.num_faces();
      return r;
    }
    if (attempt == 1 || !options.fallback) {
      throw std::logic_error("refine guarantee '" + broken + "' broken on component '" + options.name + "'");
    }
    spdlog::warn("{}: general layout failed ({}); using the chord-uniform refinement", options.name, broken);
    r.stats.fallback_used = true;
    r.stats.fallback_reason = broken;
    x = chord_uniform(coarse, chords, model);
  }
  throw std::logic_error("unreachable");
}

}  // namespace hexcycle::surface
