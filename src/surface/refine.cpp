#include "surface/refine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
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

// The chord-uniform refinement: one segment count n per coarse chord, n - 1 points on each of its
// edges. n is the integer nearest, in log scale, the median of the segments s_e its edges want:
// Σ_e |log(s_e / n)| is convex in log n with its minimum at the median, so the best integer is
// the median's floor or ceiling. n = 1 leaves the chord whole (§3.2.1's zero rule holds
// trivially), whether or not the model froze it. Only first-rule cycles, a grid in every coarse
// quad. O(Σ chord lengths).
std::vector<std::int64_t> chord_uniform(const SurfaceMesh& m, const ChordSet& chords, const detail::Model& model) {
  std::vector<std::int64_t> x(m.num_edges(), 0);
  std::vector<double> s;
  for (std::size_t c = 0; c < chords.chords.size(); ++c) {
    s.clear();
    for (HalfedgeId h : chords.chords[c].crossed) s.push_back(std::max(model.targets[SurfaceMesh::edge(h).idx()] + 1, 1e-9));
    const auto mid = s.begin() + static_cast<long>(s.size() / 2);
    std::nth_element(s.begin(), mid, s.end());
    const double median = *mid;
    auto cost = [&](double n) {
      double sum = 0;
      for (double se : s) sum += std::abs(std::log(se / n));
      return sum;
    };
    const double lo = std::max(1.0, std::floor(median)), hi = std::max(1.0, std::ceil(median));
    const auto n = static_cast<std::int64_t>(cost(hi) < cost(lo) ? hi : lo);
    for (HalfedgeId h : chords.chords[c].crossed) x[SurfaceMesh::edge(h).idx()] = n - 1;
  }
  return x;
}

// Mean |log(length / target)| over the refined edges (a refined quad has its coarse quad's group). O(n).
double refinement_fit(const SurfaceMesh& refined, const DensityField& field) {
  double sum = 0;
  const std::vector<double> r = length_ratios(refined, field);
  for (double x : r) sum += std::abs(std::log(x));
  return r.empty() ? 0.0 : sum / static_cast<double>(r.size());
}

// The first check a layout of x fails (its own, then Lemmas 3–4 when options.check), or "".
std::string layout_failure(const SurfaceMesh& coarse, const detail::Layout& lay, const std::vector<std::int64_t>& x,
                           const RefineOptions& options) {
  if (!lay.ok || !options.check) return lay.reason;
  return check_refinement(coarse, lay.mesh, x);
}

}  // namespace

std::string check_refinement(const SurfaceMesh& coarse, const SurfaceMesh& refined,
                             const std::vector<std::int64_t>& subdivisions) {
  if (!refined.is_quad_mesh()) return "the refinement is all quads";
  if (!is_connected(refined) || genus(refined) != genus(coarse)) return "the refinement is connected, of the coarse surface's genus";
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
      if (next_id >= refined.num_vertices() || !adjacent(prev, next_id))
        return "every coarse edge is split into x_e + 1 refined edges";
      prev = next_id++;
    }
    if (!adjacent(prev, coarse.to(h).idx())) return "every coarse edge is split into x_e + 1 refined edges";
  }
  return {};
}

namespace {

// The first straight corner (see find_straight_corner) as (quad, vertex).
std::optional<std::pair<std::uint32_t, std::uint32_t>> straight_corner(const SurfaceMesh& coarse, const SurfaceMesh& refined) {
  for (FaceId f : refined.faces()) {
    HalfedgeId h = refined.halfedge(f);
    for (int k = 0; k < 4; ++k, h = refined.next(h)) {
      if (refined.from(h).idx() < coarse.num_vertices()) continue;  // a coarse corner keeps its angle
      const Vec3 p = refined.position(refined.from(h));
      const Vec3 a = refined.position(refined.to(h)) - p, b = refined.position(refined.from(refined.prev(h))) - p;
      if (norm(cross(a, b)) <= 1e-9 * norm(a) * norm(b) && dot(a, b) < 0) return std::pair{f.idx(), refined.from(h).idx()};
    }
  }
  return std::nullopt;
}

// The coarse edge whose subdivision point refined vertex `v` is (ids V + Σ x before e), or none
// for a coarse vertex or an interior point.
std::optional<EdgeId> subdivided_edge(const SurfaceMesh& coarse, const std::vector<std::int64_t>& x, std::uint32_t v) {
  if (v < coarse.num_vertices()) return std::nullopt;
  std::int64_t at = v - static_cast<std::int64_t>(coarse.num_vertices());
  for (EdgeId e : coarse.edges()) {
    if (at < x[e.idx()]) return e;
    at -= x[e.idx()];
  }
  return std::nullopt;
}

std::string corner_label(const std::pair<std::uint32_t, std::uint32_t>& c) {
  return "quad " + std::to_string(c.first) + " at vertex " + std::to_string(c.second);
}

// The chord to copy twice against the straight corner `c` of a layout: the chord of the corner's
// coarse edge, else one of the two chords of its coarse quad, the first not copied twice yet;
// none (chords.size()) when all are.
std::size_t chord_to_copy(const SurfaceMesh& coarse, const ChordSet& chords, const std::vector<std::int64_t>& x,
                          const std::vector<FaceId>& coarse_face, const std::pair<std::uint32_t, std::uint32_t>& c,
                          const std::vector<char>& two_copies) {
  std::vector<std::size_t> candidates;
  if (const auto e = subdivided_edge(coarse, x, c.second)) candidates.push_back(chords.edge_chord[e->idx()]);
  HalfedgeId g = coarse.halfedge(coarse_face[c.first]);
  for (int k = 0; k < 2; ++k, g = coarse.next(g)) candidates.push_back(chords.edge_chord[SurfaceMesh::edge(g).idx()]);
  for (std::size_t cand : candidates) {
    if (!two_copies[cand]) return cand;
  }
  return chords.chords.size();
}

// A refinement other than the general layout's: its subdivisions, decomposition and layout.
struct Candidate {
  std::vector<std::int64_t> x;
  detail::Decomposition d;
  detail::Layout lay;
};

// The chord-uniform candidate against the general layout `general` of decomposition `gd`
// (checked): returned when the field is uniform, it passes the same checks and fits the field
// better. Sets the uniform_* and general_fit stats. It has no turns, so none of the general
// layout's crossings around them; a general layout of first-rule cycles only is a grid already.
std::optional<Candidate> uniform_candidate(const SurfaceMesh& coarse, const ChordSet& chords, const detail::Model& model,
                                           const DensityField& field, const RefineOptions& options,
                                           const detail::Decomposition& gd, const detail::Layout& general, RefineStats& stats) {
  if (!field.is_uniform()) {
    stats.uniform_unused = "the density field is graded";
    return std::nullopt;
  }
  if (std::all_of(gd.curves.begin(), gd.curves.end(),
                  [](const detail::Curve& c) { return c.kind == detail::Curve::Kind::canonical; })) {
    stats.uniform_unused = "the general layout is a grid already";
    return std::nullopt;
  }
  auto t = Clock::now();
  Candidate c;
  c.x = chord_uniform(coarse, chords, model);
  c.d = detail::decompose(coarse, chords, c.x);
  stats.seconds_decomposition += since(t);
  t = Clock::now();
  c.lay = detail::layout(coarse, chords, c.x, c.d);
  stats.seconds_layout += since(t);
  t = Clock::now();
  std::string why = layout_failure(coarse, c.lay, c.x, options);
  if (why.empty()) {
    if (const auto corner = straight_corner(coarse, c.lay.mesh)) why = "a straight corner at " + corner_label(*corner);
  }
  stats.seconds_checks += since(t);
  stats.general_fit = refinement_fit(general.mesh, field);
  if (why.empty()) {
    stats.uniform_fit = refinement_fit(c.lay.mesh, field);
    if (stats.uniform_fit >= stats.general_fit) why = "it fits the field no better";
  }
  stats.uniform_unused = why;
  stats.uniform_used = why.empty();
  if (!why.empty()) {
    spdlog::debug("{}: chord-uniform refinement not used: {}", options.name, why);
    return std::nullopt;
  }
  return c;
}

}  // namespace

std::string find_straight_corner(const SurfaceMesh& coarse, const SurfaceMesh& refined) {
  const auto c = straight_corner(coarse, refined);
  return c ? corner_label(*c) : std::string{};
}

RefineResult refine(const SurfaceMesh& coarse, const DensityField& field, const RefineOptions& options) {
  RefineResult r;
  r.stats.coarse_quads = coarse.num_faces();
  if (!coarse.is_quad_mesh()) throw MeshingError(options.name, Stage::refine, "the coarse surface is not all quads");
  const ChordSet chords = compute_chords(coarse);
  if (chords.self_intersecting() != 0) {
    throw MeshingError(options.name, Stage::refine,
                       std::to_string(chords.self_intersecting()) + " chords self-intersect (run cancel first)");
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
  // A straight corner at an added point (three corners on one coarse edge) cannot be the corner
  // of a valid hexahedron with the surface fixed, and comes from a turn whose inner run has no
  // copy of its chord beside it (layout.cpp, run_sides). The chord of the corner's coarse edge
  // then gets two copies (lower bound 2: one on each side) and the model is solved again, at
  // most max_straight_retries times; after that, the chord-uniform refinement.
  std::vector<char> two_copies(chords.chords.size(), 0);
  for (std::size_t retry = 0;; ++retry) {
    auto t = Clock::now();
    const detail::Model model = detail::build_model(coarse, chords, field, options, two_copies);
    r.stats.chords_frozen = 0;
    for (char fz : model.frozen_chord) r.stats.chords_frozen += fz != 0;
    r.stats.seconds_model += since(t);
    t = Clock::now();
    const matching::Solution sol = matching::solve_bmatching(model.problem);
    r.stats.seconds_matching += since(t);
    if (sol.status != matching::Status::Optimal) {
      throw MeshingError(options.name, Stage::refine, "the refinement model is infeasible: " + sol.infeasibility_reason);
    }
    r.stats.matching_cost = sol.cost;
    std::vector<std::int64_t> x(sol.x.begin(), sol.x.begin() + static_cast<long>(coarse.num_edges()));
    for (FaceId f : coarse.faces()) {  // Lemma 2: an even number of added points per quad
      std::int64_t sum = 0;
      HalfedgeId h = coarse.halfedge(f);
      for (int k = 0; k < 4; ++k, h = coarse.next(h)) sum += x[SurfaceMesh::edge(h).idx()];
      if (sum % 2)
        throw std::logic_error("refine guarantee 'even subdivision per quad (Lemma 2)' broken at quad " +
                               std::to_string(f.idx()));
    }
    for (int attempt = 0; attempt < 2; ++attempt) {
      t = Clock::now();
      const detail::Decomposition d = detail::decompose(coarse, chords, x);
      r.stats.seconds_decomposition += since(t);
      t = Clock::now();
      detail::Layout lay = detail::layout(coarse, chords, x, d);
      r.stats.seconds_layout += since(t);
      t = Clock::now();
      std::string broken = layout_failure(coarse, lay, x, options);
      r.stats.seconds_checks += since(t);
      if (broken.empty() && attempt == 0) {
        if (const auto corner = straight_corner(coarse, lay.mesh)) {
          const std::size_t c = chord_to_copy(coarse, chords, x, lay.coarse_face, *corner, two_copies);
          if (c < chords.chords.size() && retry < options.max_straight_retries) {
            two_copies[c] = 1;
            ++r.stats.straight_retries;
            spdlog::debug("{}: straight corner ({}); chord {} gets two copies", options.name, corner_label(*corner), c);
            break;  // solve again
          }
          broken = "no refined quad has a straight corner at an added point (" + corner_label(*corner) + ")";
        }
      }
      if (broken.empty()) {
        std::optional<Candidate> u;
        if (attempt == 0 && options.uniform_candidate)
          u = uniform_candidate(coarse, chords, model, field, options, d, lay, r.stats);
        const detail::Decomposition& dd = u ? u->d : d;
        detail::Layout& ll = u ? u->lay : lay;
        r.stats.canonical_cycles = r.stats.turning_cycles = r.stats.paths = r.stats.turns = 0;
        for (const detail::Curve& c : dd.curves) {
          const auto n = static_cast<std::size_t>(c.copies);
          if (c.kind == detail::Curve::Kind::canonical) r.stats.canonical_cycles += n;
          else if (c.kind == detail::Curve::Kind::cycle) r.stats.turning_cycles += n;
          else r.stats.paths += n;
          r.stats.turns += n * c.turns;
        }
        r.stats.path_splits = dd.path_splits;
        r.mesh = std::move(ll.mesh);
        r.coarse_face = std::move(ll.coarse_face);
        r.subdivisions = u ? u->x : x;
        r.order.chords.assign(ll.inserted_edge.rbegin(), ll.inserted_edge.rend());
        r.order.inserted = r.order.chords.size();
        r.order.chords.insert(r.order.chords.end(), ll.chord_edge.begin(), ll.chord_edge.end());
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
  }
  throw std::logic_error("unreachable");
}

}  // namespace hexcycle::surface
