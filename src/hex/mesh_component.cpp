#include "hex/mesh_component.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <iterator>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "hex/complex.h"
#include "hex/split.h"

namespace hexcycle::hex {

namespace {

// The complex's mesh and bookkeeping moved into the result (stats: build_complex).
void take_peel(MeshComponentResult& out, PeelResult&& p) {
  out.mesh = std::move(p.mesh);
  out.scheme = std::move(p.steps);
  out.hex_sheet = std::move(p.hex_sheet);
}

// Checks the complex, smooths the interior and measures; returns the number of hexes still
// inverted or degenerate (0: done). Throws MeshingError (stage "hex complex") without smoothing
// when an interior edge lies in fewer than three hexes (find_thin_interior_edge).
std::size_t check_and_smooth(MeshComponentResult& out, const SurfaceMesh& ball, const HexOptions& options) {
  if (options.glue) out.mesh = glue_ball_mesh(out.mesh, *options.glue);
  const SurfaceMesh& surface = options.glue ? options.glue->solid : ball;
  out.mesh.hex_group.assign(out.mesh.hexes.size(), options.group);
  out.stats.hexes = out.mesh.hexes.size();
  out.stats.points = out.mesh.points.size();
  out.stats.interior_points = out.mesh.points.size() - surface.num_vertices();
  {
    const auto t0 = std::chrono::steady_clock::now();
    if (options.validate) validate_hex_complex(out.mesh, surface, options.glue ? options.glue->euler : 1);
    const std::optional<std::string> thin = find_thin_interior_edge(out.mesh, surface);
    out.stats.check_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (thin) throw MeshingError(options.component, Stage::hex_complex, "no embedding exists: " + *thin);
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
  // How the untangling went: whether more rounds might have helped.
  std::string trend;
  const std::vector<std::size_t>& ic = out.stats.smoothing.inverted_corners;
  if (!ic.empty()) {
    trend = "; untangling: " + std::to_string(ic.front()) + " inverted corners after round 1, " + std::to_string(ic.back()) +
            " after round " + std::to_string(ic.size());
    constexpr std::size_t kWindow = 10;
    if (out.stats.smoothing.stalled) {
      trend += " (stopped: no fewer inverted corners over the last " + std::to_string(options.embed.smoothing.stall_rounds) +
               " rounds)";
    } else if (ic.size() > kWindow) {
      trend += ic.back() < ic[ic.size() - 1 - kWindow] ? " (still falling: more rounds, stages.hex.untangle_rounds, may help)"
                                                       : " (not falling over the last " + std::to_string(kWindow) + " rounds)";
    }
  }
  // On a glued solid, whether a disc left the solid: the usual reason its hexes stay inverted.
  std::string disc;
  if (options.glue) {
    disc = disc_outside_solid(*options.glue, out.mesh.points);
    if (!disc.empty()) disc = "; " + disc;
  }
  throw MeshingError(options.component, Stage::hex_smoothing,
                     std::to_string(out.quality.inverted) + " of " + std::to_string(out.quality.hexes) +
                         " hexes are still inverted or degenerate after smoothing" +
                         (out.stats.pillowed ? " (with a pillow layer)" : "") +
                         (options.embed.smooth ? "" : " (smoothing was off)") + "; worst: " + worst + infeasible + disc + trend);
}

// The order a peel followed, as an external scheme (ChordRefs name surface vertices, so it is
// valid for any surface with the same connectivity).
Scheme scheme_of(const std::vector<SchemeStep>& steps) {
  Scheme s;
  for (const SchemeStep& st : steps) s.order.push_back(st.chord);
  return s;
}

// The search and build counters of a peel (or of split parts) added to `st`.
void add_stats(HexStats& st, const SchemeStats& p) {
  st.search_seconds += p.search_seconds;
  st.build_seconds += p.build_seconds;
  st.eliminations += p.eliminations;
  st.backtracks += p.backtracks;
  st.feasibility_checks += p.feasibility_checks;
  st.external_scheme_used = st.external_scheme_used || p.external_used;
  st.combinatorial_search_used = st.combinatorial_search_used || p.combinatorial_used;
}
void add_stats(HexStats& st, const HexStats& parts) {
  SchemeStats p;
  p.search_seconds = parts.search_seconds;
  p.build_seconds = parts.build_seconds;
  p.eliminations = parts.eliminations;
  p.backtracks = parts.backtracks;
  p.feasibility_checks = parts.feasibility_checks;
  p.external_used = parts.external_scheme_used;
  p.combinatorial_used = parts.combinatorial_search_used;
  add_stats(st, p);
  st.split_seconds += parts.split_seconds;
  st.splits += parts.splits;
  st.splits_rejected += parts.splits_rejected;
}

PeelResult build_complex(const SurfaceMesh& s, std::size_t fixed, std::size_t original, const HexOptions& options,
                         const std::optional<Scheme>& external, int depth, HexStats& st);

// Appends `sub`, the complex of a surface whose vertex i is point parent[i] of `out`: its other
// points are appended, its hexes and steps renamed (a sub-complex's steps name its own points,
// its disc points too when it was split), its sheets numbered from `sheet_base`. Returns the
// first sheet number after them. O(|sub|).
std::uint32_t append_complex(PeelResult& out, const PeelResult& sub, const std::vector<std::uint32_t>& parent,
                             std::uint32_t sheet_base) {
  std::vector<std::uint32_t> map(sub.mesh.points.size());
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (i < parent.size()) {
      map[i] = parent[i];
    } else {
      map[i] = static_cast<std::uint32_t>(out.mesh.points.size());
      out.mesh.points.push_back(sub.mesh.points[i]);
    }
  }
  for (auto hx : sub.mesh.hexes) {
    for (auto& i : hx) i = map[i];
    out.mesh.hexes.push_back(hx);
  }
  std::uint32_t top = sheet_base;
  for (std::uint32_t h : sub.hex_sheet) {
    out.hex_sheet.push_back(sheet_base + h);
    top = std::max(top, sheet_base + h + 1);
  }
  for (SchemeStep step : sub.steps) {
    step.chord = {map[step.chord.u], map[step.chord.v]};
    out.steps.push_back(step);
  }
  return top;
}

// The coarse vertex of every vertex of the surface left by a Lemma 5 prefix: every face of
// `rest` copies a quad of the refinement (origin_face), which lies in one coarse quad; this map
// is an isomorphism (Lemma 5's proof; tests check it), and the rotation of each face is the one
// that maps its neighbours to the coarse quad's. Throws std::logic_error naming the broken
// guarantee when a face maps to no coarse quad or the vertex map is not a bijection. O(n).
std::vector<std::uint32_t> coarse_vertices(const PeelSurface& rest, const Scheme& order) {
  const SurfaceMesh& m = rest.mesh;
  const SurfaceMesh& c = order.coarse;
  auto broken = [](const std::string& why) {
    return std::logic_error("Lemma 5 guarantee 'the inserted curves leave the coarse mesh' broken: " + why);
  };
  if (m.num_faces() != c.num_faces() || m.num_vertices() != c.num_vertices()) {
    throw broken(std::to_string(m.num_faces()) + " quads and " + std::to_string(m.num_vertices()) + " vertices left for " +
                 std::to_string(c.num_faces()) + " and " + std::to_string(c.num_vertices()));
  }
  std::vector<std::uint32_t> image(m.num_faces());
  for (FaceId f : m.faces()) {
    const std::uint32_t o = rest.origin_face[f.idx()];
    if (o >= order.coarse_face.size() || order.coarse_face[o] >= c.num_faces()) throw broken("face without a coarse quad");
    image[f.idx()] = order.coarse_face[o];
  }
  constexpr std::uint32_t kUnset = UINT32_MAX;
  std::vector<std::uint32_t> to_coarse(m.num_vertices(), kUnset);
  for (FaceId f : m.faces()) {
    std::array<HalfedgeId, 4> h{}, g{};
    h[0] = m.halfedge(f);
    g[0] = c.halfedge(FaceId(image[f.idx()]));
    for (std::size_t i = 1; i < 4; ++i) h[i] = m.next(h[i - 1]), g[i] = c.next(g[i - 1]);
    int rotation = -1;
    for (int k = 0; k < 4 && rotation < 0; ++k) {
      bool all = true;
      for (std::size_t i = 0; i < 4 && all; ++i) {
        all = image[m.face(SurfaceMesh::twin(h[i])).idx()] ==
              c.face(SurfaceMesh::twin(g[(i + static_cast<std::size_t>(k)) % 4])).idx();
      }
      if (all) rotation = k;
    }
    if (rotation < 0) throw broken("the neighbours of face " + std::to_string(f.idx()) + " are not its coarse quad's");
    for (std::size_t i = 0; i < 4; ++i) {
      const std::uint32_t v = m.from(h[i]).idx(), w = c.from(g[(i + static_cast<std::size_t>(rotation)) % 4]).idx();
      if (to_coarse[v] != kUnset && to_coarse[v] != w)
        throw broken("vertex " + std::to_string(v) + " maps to two coarse vertices");
      to_coarse[v] = w;
    }
  }
  std::vector<char> hit(c.num_vertices(), 0);
  for (std::uint32_t v = 0; v < m.num_vertices(); ++v) {
    if (to_coarse[v] == kUnset || hit[to_coarse[v]]++) throw broken("the vertex map is not a bijection");
  }
  return to_coarse;
}

// Lemma 5 with any complex of the coarse mesh: the refinement's curves (the first
// external.inserted entries) are peeled in that order (peel_prefix); the surface left has the
// coarse mesh's connectivity and is meshed as a component of its own (build_complex, with its
// splits and searches), its complex glued on. The proof of Lemma 5 needs nothing of the coarse
// complex but that it exists, so this meshes whenever the coarse mesh does, also when its complex
// comes from split parts (whose orders are not schemes of the refinement). nullopt when a part
// fails or the glued complex has an interior edge in fewer than three hexes. The coarse mesh's
// complex depends on neither `s` nor `fixed` (its points are fixed as they are), so once it has
// failed (st.lemma5_coarse_failed) the next call returns nullopt at once: under a pillow, or in
// the pipeline's retry, it would repeat the same search.
std::optional<PeelResult> glue_lemma5(const SurfaceMesh& s, std::size_t fixed, const HexOptions& options, const Scheme& external,
                                      int depth, HexStats& st) {
  const bool by_coarse = external.coarse.num_faces() > 0;
  if (by_coarse && st.lemma5_coarse_failed) {
    spdlog::debug("{}: Lemma 5: not tried again (the coarse mesh found no complex before)", options.component);
    return std::nullopt;
  }
  const auto t0 = std::chrono::steady_clock::now();
  SchemeOptions so = options.scheme;
  so.fixed_vertices = fixed;
  so.original_vertices = s.num_vertices();
  PrefixPeel pre;
  try {
    pre = peel_prefix(s, so, external, external.inserted, options.component);
  } catch (const MeshingError& e) {
    spdlog::debug("{}: Lemma 5: the {} inserted curves could not be peeled: {}", options.component, external.inserted, e.why());
    return std::nullopt;
  }
  add_stats(st, pre.complex.stats);
  // With the coarse mesh in the order, the coarse surface left is the coarse mesh itself (same
  // connectivity, coarse_vertices): its complex is the one an attempt would search on it, on
  // its own geometry and with its points fixed (the peeled surface's geometry is only the initial
  // embedding's guess). The glued complex keeps the peeled positions of its boundary, and the
  // smoother moves the rest. Without it, the peeled surface is searched.
  Renumbered rest;
  std::size_t rest_fixed = 0;
  const SurfaceMesh* coarse = &rest.mesh;
  if (by_coarse) {
    const std::vector<std::uint32_t> to_coarse = coarse_vertices(pre.rest, external);
    rest.parent.assign(to_coarse.size(), 0);
    for (std::size_t v = 0; v < to_coarse.size(); ++v) rest.parent[to_coarse[v]] = pre.rest.global[v];
    coarse = &external.coarse;
    rest_fixed = coarse->num_vertices();
  } else {
    rest = renumber_part(pre.rest.mesh, pre.rest.global);  // input points first
    rest_fixed = static_cast<std::size_t>(
        std::count_if(rest.parent.begin(), rest.parent.end(), [&](std::uint32_t g) { return g < fixed; }));
  }
  spdlog::debug("{}: Lemma 5: {} inserted curves peeled in {:.1f} s ({} hexes); the coarse surface left has {} quads",
                options.component, external.inserted,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), pre.complex.mesh.hexes.size(),
                coarse->num_faces());
  HexStats sub_stats;
  PeelResult sub;
  try {
    sub = build_complex(*coarse, rest_fixed, coarse->num_vertices(), options, std::nullopt, depth, sub_stats);
  } catch (const MeshingError& e) {
    spdlog::debug("{}: Lemma 5: the coarse surface left ({} quads) failed: stage {}", options.component, coarse->num_faces(),
                  e.stage_name());
    st.lemma5_coarse_failed = st.lemma5_coarse_failed || by_coarse;
    return std::nullopt;
  }
  for (std::size_t i = 0; i < rest.parent.size(); ++i) sub.mesh.points[i] = pre.complex.mesh.points[rest.parent[i]];
  PeelResult out = std::move(pre.complex);
  append_complex(out, sub, rest.parent, static_cast<std::uint32_t>(out.steps.size()));
  out.mesh.hex_group.assign(out.mesh.hexes.size(), 0);
  if (options.validate) validate_hex_complex(out.mesh, s);
  if (find_thin_interior_edge(out.mesh, s)) {
    spdlog::debug("{}: Lemma 5: the glued complex leaves an interior edge in fewer than three hexes", options.component);
    return std::nullopt;
  }
  add_stats(st, sub_stats);
  st.lemma5_glued = true;
  return out;
}

// The two parts' complexes of a split may share only the disc's edges: both were built alone,
// and either may join two points of C by an edge inside it, which the other may also have (inside
// it, or as an input edge between two points of C off C). Glued, that edge is one edge of both:
// the union is no ball (its Euler characteristic is 2 instead of 1, and a face with all four
// points on C may lie in three hexes). Returns such an edge, or nullopt. Part k's hexes are
// mesh.hexes[first_hex[k] .. first_hex[k + 1]); the disc is the last faces of parts.part[0].
// O(C log C).
std::optional<std::string> meet_outside_disc(const HexMesh& mesh, const std::size_t first_hex[3], const SplitParts& parts) {
  using Edge = std::pair<std::uint32_t, std::uint32_t>;
  auto edges_of = [&](int k) {
    std::vector<Edge> e;
    for (std::size_t h = first_hex[k]; h < first_hex[k + 1]; ++h) {
      for (const auto& [a, b] : kHexEdges) {
        const std::uint32_t u = mesh.hexes[h][static_cast<std::size_t>(a)], v = mesh.hexes[h][static_cast<std::size_t>(b)];
        e.emplace_back(std::min(u, v), std::max(u, v));
      }
    }
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    return e;
  };
  const std::vector<Edge> e0 = edges_of(0), e1 = edges_of(1);
  std::vector<Edge> both;
  std::set_intersection(e0.begin(), e0.end(), e1.begin(), e1.end(), std::back_inserter(both));
  std::vector<Edge> disc;
  const SurfaceMesh& p0 = parts.part[0];
  const std::size_t first_disc = p0.num_faces() - parts.disc_quads;
  for (std::size_t f = first_disc; f < p0.num_faces(); ++f) {
    const std::vector<VertexId> fv = p0.face_vertices(FaceId(static_cast<std::uint32_t>(f)));
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const std::uint32_t u = parts.global[0][fv[i].idx()], v = parts.global[0][fv[(i + 1) % fv.size()].idx()];
      disc.emplace_back(std::min(u, v), std::max(u, v));
    }
  }
  std::sort(disc.begin(), disc.end());
  for (const Edge& e : both) {
    if (!std::binary_search(disc.begin(), disc.end(), e)) {
      return "points " + std::to_string(e.first) + " and " + std::to_string(e.second) + " are joined in both parts";
    }
  }
  return std::nullopt;
}

// Splits `s` along `sep` and builds both parts (build_complex, one level deeper), glued along
// the disc and checked against `s`; nullopt when a part finds no scheme, the parts' complexes
// meet outside the disc (meet_outside_disc) or the glued complex has an interior edge in fewer
// than three hexes, or split_along finds the disc degenerate (DegenerateDisc). Throws as split_along otherwise.
std::optional<PeelResult> split_complex(const SurfaceMesh& s, const ChordSet& chords, const Separator& sep, std::size_t fixed,
                                        std::size_t original, const HexOptions& options, int depth, HexStats& st) {
  SplitParts parts;
  try {
    parts = split_along(s, chords, sep);
  } catch (const DegenerateDisc& e) {
    spdlog::debug("{}: split level {}: separator not used: {}", options.component, depth, e.what());
    return std::nullopt;
  }
  PeelResult out;
  out.mesh.points = s.positions().raw();
  out.mesh.points.insert(out.mesh.points.end(), parts.disc_positions.begin(), parts.disc_positions.end());
  HexStats sub_stats;
  std::uint32_t sheet_base = 0;
  std::size_t first_hex[3] = {0, 0, 0};  // part k's hexes: [first_hex[k], first_hex[k + 1])
  for (int k = 0; k < 2; ++k) {
    const Renumbered part = renumber_part(parts.part[k], parts.global[k]);
    const auto below = [&](std::size_t bound) {
      return static_cast<std::size_t>(
          std::count_if(part.parent.begin(), part.parent.end(), [&](std::uint32_t g) { return g < bound; }));
    };
    PeelResult sub;
    try {
      sub = build_complex(part.mesh, below(fixed), below(original), options, std::nullopt, depth + 1, sub_stats);
    } catch (const MeshingError& e) {
      spdlog::debug("{}: split level {}: part {} ({} quads) failed: stage {}", options.component, depth + 1, k,
                    part.mesh.num_faces(), e.stage_name());
      return std::nullopt;  // this part has no scheme within the budget: the caller peels `s` whole
    }
    first_hex[k + 1] = out.mesh.hexes.size() + sub.mesh.hexes.size();
    sheet_base = append_complex(out, sub, part.parent, sheet_base);
  }
  out.mesh.hex_group.assign(out.mesh.hexes.size(), 0);
  if (const std::optional<std::string> why = meet_outside_disc(out.mesh, first_hex, parts)) {
    spdlog::debug("{}: split level {}: the parts' complexes meet outside the disc: {}", options.component, depth, *why);
    ++st.splits_rejected;
    return std::nullopt;
  }
  if (options.validate) validate_hex_complex(out.mesh, s);  // the two parts glue into a ball bounded by s
  // Both parts may have left a disc edge in a single hex (scheme.h makes that a last resort):
  // the glued complex has no embedding, and the caller peels `s` whole.
  if (find_thin_interior_edge(out.mesh, s)) {
    spdlog::debug("{}: split level {}: the glued parts leave an interior edge in fewer than three hexes", options.component,
                  depth);
    ++st.splits_rejected;
    return std::nullopt;
  }
  add_stats(st, sub_stats);
  ++st.splits;
  return out;
}

// The steps of build_complex's ladder; each returns a complex or passes on to the next, the last
// returns one or throws.
enum class ComplexStep : std::uint8_t {
  glue_lemma5,         // Lemma 5 with the coarse mesh meshed on its own (glue_lemma5)
  split_unattractive,  // when no chord is attractive (§4): a split, its parts built recursively
  peel_geometric,      // the geometric peel without the lookahead retry and the combinatorial search
  peel_cheap,          // the geometric peel with its lookahead retry, without the combinatorial search
  split,               // a split whose parts search in full (unless split_unattractive made one)
  peel_last,           // the whole peel with the combinatorial search (without its lookahead retry)
  peel_full,           // the whole peel with every search, when nothing else is allowed
};

// The order of build_complex's attempts (see there).
std::vector<ComplexStep> complex_ladder(bool may_split, bool lemma5, bool lemma5_first, bool lookahead) {
  std::vector<ComplexStep> ladder;
  if (lemma5 && lemma5_first) ladder.push_back(ComplexStep::glue_lemma5);
  if (may_split) ladder.push_back(ComplexStep::split_unattractive);
  if (lemma5) {
    ladder.push_back(ComplexStep::peel_geometric);
    ladder.push_back(ComplexStep::glue_lemma5);
    if (lookahead) ladder.push_back(ComplexStep::peel_cheap);
  } else if (may_split) {
    ladder.push_back(ComplexStep::peel_cheap);
  }
  if (may_split) ladder.push_back(ComplexStep::split);
  ladder.push_back(may_split || lemma5 ? ComplexStep::peel_last : ComplexStep::peel_full);
  return ladder;
}

// The hex complex of `s` (points 0..n-1 its vertices; vertices below `fixed` are fixed points,
// vertices from `original` on lie inside the discs of enclosing splits), by complex_ladder.
// When the split is allowed (options.split, depth, size), the order is:
//  1. when no chord is attractive (§4), a split along a separating cycle (split.h), both parts
//     built recursively;
//  2. the geometric peel (with the lookahead retry) without its most expensive fallback, the
//     combinatorial search (scheme.h);
//  3. when that finds no scheme, the split (if 1 did not try it): smaller parts are easier to
//     search (§4: a balanced partition also speeds meshing up), and a part that finds no scheme
//     is split again, down to max_split_depth;
//  4. the whole peel with the combinatorial search.
// Without the split, the whole peel only. When `external` names a refinement's inserted curves
// (Scheme::inserted), Lemma 5 with the coarse mesh meshed on its own (glue_lemma5) has a
// guarantee, and the attempts ahead of it are only the cheap ones, so that a large refinement
// does not spend its time on searches that fail before the guaranteed way: in 1 the parts search
// geometrically only (no lookahead, no combinatorial search, also in their splits), and 2 is the
// geometric peel, then glue_lemma5, then the lookahead retry; 3 and 4 follow as above (without
// the split: the geometric peel, glue_lemma5, then the whole peel). The geometric peel goes ahead
// of glue_lemma5 because it gives better hexes when it succeeds. With options.lemma5_first,
// glue_lemma5 comes first of all. The stats are added to `st`. Throws as peel does.
PeelResult build_complex(const SurfaceMesh& s, std::size_t fixed, std::size_t original, const HexOptions& options,
                         const std::optional<Scheme>& external, int depth, HexStats& st) {
  SchemeOptions so = options.scheme;
  so.fixed_vertices = fixed;
  so.original_vertices = original;
  // The combinatorial search's budget shrinks 4× per split level: the 2^depth parts of a level
  // share half of the level above's, so all levels together cost less than twice the top's
  // (parts whose search fails would otherwise multiply the most expensive fallback).
  const int shift = std::min(2 * depth, 63);  // (a shift by the width or more is undefined)
  so.search.max_checks >>= shift;
  so.search.max_states >>= shift;
  const bool may_split = options.split != SplitMode::never && depth < options.max_split_depth &&
                         s.num_faces() >= options.min_split_faces && !(external && options.scheme.mode == SchemeMode::external);
  auto peel_with = [&](const SchemeOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      PeelResult p = peel(s, o, external, options.component);
      add_stats(st, p.stats);
      return p;
    } catch (const MeshingError& e) {
      spdlog::debug("{}: split level {}: peel of {} quads ({}) failed after {:.1f} s", options.component, depth, s.num_faces(),
                    o.combinatorial             ? "with the combinatorial search"
                    : o.lookahead_max_faces > 0 ? "geometric and lookahead"
                                                : "geometric",
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      throw;
    }
  };
  std::optional<MeshingError> failed;  // the last peel that found no scheme
  auto try_peel = [&](const SchemeOptions& o) -> std::optional<PeelResult> {
    try {
      return peel_with(o);
    } catch (const MeshingError& e) {
      if (e.stage() != Stage::hex_scheme) throw;
      failed = e;
    }
    return std::nullopt;
  };
  SchemeOptions cheap = so;  // no combinatorial search
  cheap.combinatorial = false;
  SchemeOptions geometric = cheap;  // nor the lookahead retry
  geometric.lookahead_max_faces = 0;
  SchemeOptions last = so;
  last.lookahead_max_faces = 0;  // when the cheap peel failed; the geometric search is cheap to repeat
  // The last attempt: the whole peel with the combinatorial search; without that search it would
  // only repeat the geometric peel that failed above (the parts of a quick split).
  auto last_peel = [&]() {
    if (!so.combinatorial && failed) throw *failed;
    return peel_with(last);
  };
  const bool lemma5 = external && external->inserted > 0;
  bool split_tried = false;  // with the full searches in the parts
  // A split whose parts search with the full options, or geometrically only (`full` false: no
  // lookahead, no combinatorial search, also in their own splits).
  auto try_split = [&](bool full) -> std::optional<PeelResult> {
    split_tried = split_tried || full;
    HexOptions quick = options;
    quick.scheme.lookahead_max_faces = 0;
    quick.scheme.combinatorial = false;
    const HexOptions& o = full ? options : quick;
    const auto t0 = std::chrono::steady_clock::now();
    const ChordSet chords = compute_chords(s);
    SplitStats ss;
    // Several separators at the top only: below, each would multiply the searches of the levels under it.
    const std::vector<Separator> seps = find_separators(
        s, chords, o.split_options, ss, depth == 0 ? static_cast<std::size_t>(std::max(o.split_candidates, 0)) : 1);
    st.split_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    spdlog::debug("{}: split level {}: {} quads, {} separators{}", options.component, depth, s.num_faces(), seps.size(),
                  full ? "" : " (parts: geometric search only)");
    for (const Separator& sep : seps) {
      if (std::optional<PeelResult> r = split_complex(s, chords, sep, fixed, original, o, depth, st)) return r;
    }
    return std::nullopt;
  };
  for (const ComplexStep step : complex_ladder(may_split, lemma5, options.lemma5_first, so.lookahead_max_faces > 0)) {
    std::optional<PeelResult> r;
    switch (step) {
      case ComplexStep::glue_lemma5: r = glue_lemma5(s, fixed, options, *external, depth, st); break;
      case ComplexStep::split_unattractive: {
        const auto t0 = std::chrono::steady_clock::now();
        const std::optional<SchemeStep> first = best_first_step(s, so);
        st.split_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!(first && !first->pinned && first->score >= options.attractive_score)) r = try_split(!lemma5);
        break;
      }
      case ComplexStep::peel_geometric: r = try_peel(geometric); break;
      case ComplexStep::peel_cheap: r = try_peel(cheap); break;
      case ComplexStep::split:
        if (!split_tried) r = try_split(true);
        break;
      case ComplexStep::peel_last: return last_peel();
      case ComplexStep::peel_full: return peel_with(so);
    }
    if (r) return std::move(*r);
  }
  throw std::logic_error("build_complex invariant 'the ladder ends with a peel' broken");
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
  for (FaceId f : surface.faces()) normal[f.idx()] = quad_area_normal(surface, f);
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

namespace {

// One attempt: the complex (with the splits options.split allows), then the pillow as
// PillowMode says. `splits` is set to the number of splits made, also when it throws;
// `coarse_failed` to HexStats::lemma5_coarse_failed, also when it throws.
MeshComponentResult mesh_once(const SurfaceMesh& surface, const HexOptions& options, const std::optional<Scheme>& external,
                              std::size_t& splits, bool& glued5, bool& coarse_failed) {
  MeshComponentResult out;
  struct Report {  // runs on every way out, the throws included
    const HexStats& stats;
    bool& flag;
    ~Report() { flag = stats.lemma5_coarse_failed; }
  } report{out.stats, coarse_failed};
  PeelResult p = build_complex(surface, surface.num_vertices(), surface.num_vertices(), options, external, 0, out.stats);
  splits = out.stats.splits;
  glued5 = out.stats.lemma5_glued;
  const std::size_t pinned =
      static_cast<std::size_t>(std::count_if(p.steps.begin(), p.steps.end(), [](const SchemeStep& s) { return s.pinned; }));
  const Scheme found = scheme_of(p.steps);
  // A complex built from split parts is valid for any surface with the same connectivity, but
  // its order is not one of the surface's (the parts' steps name their own chords): `p` stays
  // intact on every way to the pillow, whose inner copy then reuses it instead of searching again.
  // (An external order in external mode never splits: build_complex's may_split.)
  const bool reuse_split = out.stats.splits > 0 || out.stats.lemma5_glued;
  bool embeddable = true;  // no interior edge in fewer than three hexes
  std::string reason;
  std::optional<MeshComponentResult> plain;  // a valid mesh without the pillow, kept when it does no worse
  if (options.pillow == PillowMode::always) {
    reason = "asked for";
  } else if (options.pillow == PillowMode::automatic && pinned > 0) {
    reason = std::to_string(pinned) + " of " + std::to_string(p.steps.size()) +
             " sheets would have corners pinned flat by the input surface";
  } else {
    // Smoothing may fail and send the complex under a pillow: then it is reused, so `out` gets a copy.
    take_peel(out, reuse_split && options.pillow == PillowMode::automatic ? PeelResult(p) : std::move(p));
    std::size_t bad = 0;
    try {
      bad = check_and_smooth(out, surface, options);
    } catch (const MeshingError& e) {
      if (options.pillow != PillowMode::automatic || e.stage() != Stage::hex_complex) throw;
      reason = "without it " + e.why();
      embeddable = false;  // an interior edge in too few hexes stays so under a pillow
    }
    if (reason.empty() && bad == 0) {
      if (options.pillow != PillowMode::automatic || !(out.quality.min_scaled_jacobian < options.pillow_retry_sj)) return out;
      char buf[128];
      std::snprintf(buf, sizeof buf, "the smallest scaled Jacobian without it is %.3g (below %.3g)",
                    out.quality.min_scaled_jacobian, options.pillow_retry_sj);
      reason = buf;
      out.stats.pillow_retry_min_sj = out.quality.min_scaled_jacobian;
      plain = out;
    }
    if (reason.empty() && options.pillow != PillowMode::automatic) throw_smoothing_failure(out, options);
    if (reason.empty()) reason = std::to_string(bad) + " hexes stayed inverted without it";
    const HexStats keep = out.stats;
    out = MeshComponentResult{};
    out.stats = keep;
    out.stats.smoothing = SmoothResult{};
  }

  // Pillow layer: one hex per input quad between the surface and an inner copy of it whose
  // points are free. The copy has the same connectivity, so the split complex bounds it as it
  // is: its surface points take the copy's positions, its interior points keep the initial
  // embedding (smoothing moves them). Otherwise the copy is searched, with any order of
  // `surface` as the fallback: the external one, else the one found above (not after a split
  // whose glued complex had no embedding: the parts' steps do not name chords of `surface`).
  // Returns the hexes left inverted.
  const auto pillow = [&]() -> std::size_t {
    const std::size_t n = surface.num_vertices();
    const SurfaceMesh inner = pillow_inner_surface(surface, options.pillow_depth);
    PeelResult q;
    if (reuse_split && embeddable) {
      q = std::move(p);
      std::copy(inner.positions().raw().begin(), inner.positions().raw().end(), q.mesh.points.begin());
      out.stats.pillow_reused_split = true;
    } else {
      const std::optional<Scheme> order = external ? external : reuse_split ? std::nullopt : std::optional<Scheme>(found);
      q = build_complex(inner, 0, n, options, order, 0, out.stats);
    }
    splits = out.stats.splits;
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
    for (SchemeStep& step : q.steps) {  // disc points of a split inner copy: hex-mesh ids
      if (step.chord.u >= n) step.chord.u += static_cast<std::uint32_t>(n);
      if (step.chord.v >= n) step.chord.v += static_cast<std::uint32_t>(n);
    }
    take_peel(out, std::move(q));
    out.stats.pillowed = true;
    out.stats.pillow_reason = reason;
    return check_and_smooth(out, surface, options);
  };
  if (!plain) {
    if (pillow() > 0) throw_smoothing_failure(out, options);
    return out;
  }
  // Tried for quality: the pillowed mesh only when it is valid and its smallest scaled Jacobian larger.
  std::string why;
  try {
    if (pillow() > 0) why = "it left inverted hexes";
  } catch (const MeshingError& e) {
    why = e.why();
  }
  if (why.empty() && !(out.quality.min_scaled_jacobian > plain->quality.min_scaled_jacobian)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "its smallest scaled Jacobian is %.3g", out.quality.min_scaled_jacobian);
    why = buf;
  }
  if (why.empty()) return out;
  plain->stats.pillow_tried = reason + "; not kept: " + why;
  splits = plain->stats.splits;
  return std::move(*plain);
}

}  // namespace

std::optional<PeelResult> lemma5_complex(const SurfaceMesh& refined, const HexOptions& options, const Scheme& order,
                                         HexStats& stats) {
  if (order.inserted == 0) throw std::invalid_argument("lemma5_complex: the order names no inserted curve");
  return glue_lemma5(refined, refined.num_vertices(), options, order, 0, stats);
}

MeshAttempt mesh_attempt(const SurfaceMesh& surface, const HexOptions& options, const std::optional<Scheme>& external) {
  MeshAttempt a;
  try {
    a.result = mesh_once(surface, options, external, a.splits, a.lemma5_glued, a.lemma5_coarse_failed);
  } catch (const MeshingError& e) {
    a.failure = e;
  }
  return a;
}

}  // namespace hexcycle::hex
