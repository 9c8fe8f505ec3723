#include "hex/scheme.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include "core/chords.h"
#include "core/errors.h"
#include "core/progress.h"
#include "hex/complex.h"
#include "hex/scheme_search.h"

namespace hexcycle::hex {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Option {
  std::uint32_t chord = 0;  // index in the level's ChordSet
  Side side = Side::left;
  std::uint32_t origin = 0;  // original chord index
  int ext_rank = 0;          // position in the external order (external mode), else 0
  long bucket = 0;           // score in steps of 0.05
  double score = 0, alignment = 0;
  bool sharp = false;
  bool folds = false;         // the new surface would fold back onto itself along the merged edges
  bool pinned = false;        // a hex corner with all four points on the input surface would be flat or inverted
  bool disc_single = false;   // an edge of a split's disc would end in a single hex (valence_deviation)
  double valence = 0;         // valence_deviation
  std::size_t side_size = 0;  // |A|, computed when the option's group is reached
  int la_class = 0;           // lookahead attempt: 0 near the best lookahead, 1 below it (0 otherwise)
};

// A corner pinned by the fixed boundary scoring below this can never become a good hex corner.
constexpr double kPinnedSJ = 0.02;

// Faces meeting at more than 150° between their normals: the surface folds back onto itself.
constexpr double kFoldCos = -0.8660254037844386;

// Edge valences of the hex complex built so far, for the valence term of the score (scheme.h):
// hexes per edge (by hex-mesh point ids) and the target valence of the input surface's edges.
class Valences {
 public:
  static std::uint64_t key(std::uint32_t u, std::uint32_t v) {
    return u < v ? (std::uint64_t{u} << 32) | v : (std::uint64_t{v} << 32) | u;
  }
  // Target of every input edge: its interior dihedral angle over 90°, so a flat edge wants two
  // hexes and a right-angled convex one a single hex. O(n).
  explicit Valences(const SurfaceMesh& m) {
    for (EdgeId e : m.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const FaceId f = m.face(h), g = m.face(SurfaceMesh::twin(h));
      const Vec3 nf = quad_normal(m, f), ng = quad_normal(m, g);
      const double turn = std::acos(std::clamp(dot(nf, ng), -1.0, 1.0));  // 0 when flat
      // Convex when g's far side lies below f's plane.
      const Vec3 far = m.position(m.to(m.next(SurfaceMesh::twin(h))));
      const bool convex = dot(far - m.position(m.from(h)), nf) < 0;
      const double angle = convex ? std::numbers::pi - turn : std::numbers::pi + turn;
      target_[key(m.from(h).idx(), m.to(h).idx())] = std::clamp(angle / (std::numbers::pi / 2), 0.5, 3.5);
    }
  }
  void add(const std::array<std::uint32_t, 8>& hx, int sign) {
    for (const auto& e : kHexEdges) count_[key(hx[static_cast<std::size_t>(e[0])], hx[static_cast<std::size_t>(e[1])])] += sign;
  }
  int hexes(std::uint32_t u, std::uint32_t v) const {
    const auto it = count_.find(key(u, v));
    return it == count_.end() ? 0 : it->second;
  }
  double target(std::uint32_t u, std::uint32_t v) const {
    const auto it = target_.find(key(u, v));
    return it == target_.end() ? 4.0 : it->second;
  }

 private:
  std::unordered_map<std::uint64_t, int> count_;  // looked up only: its order reaches nothing
  std::unordered_map<std::uint64_t, double> target_;
};

// Mean deviation of the final valences from their targets over the edges the sheet on `side`
// completes (the A walk: +1 hex; the contracted rungs a_i b_i: + the faces of A at a_i) and the
// overshoot on the B walk (+1 hex, stays on the surface). Sets `disc_single` when a completed
// edge of the peeled surface with an endpoint at or above `original` (a vertex of a split's
// disc, SchemeOptions::original_vertices) ends in a single hex: the part glued on the disc's
// other side then must give it at least two (an interior edge of fewer than three hexes cannot
// be embedded), and one hex spanning the flat disc has a flat corner. O(|C| · degree).
double valence_deviation(const PeelSurface& s, const Chord& ch, const std::vector<std::uint32_t>& mark, std::uint32_t c,
                         Side side, const Valences& val, std::size_t original, bool& disc_single) {
  const SurfaceMesh& m = s.mesh;
  const std::size_t n = ch.length();
  double dev = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const HalfedgeId h = ch.crossed[i], hn = ch.crossed[(i + 1) % n];
    const VertexId a = side == Side::left ? m.from(h) : m.to(h), b = side == Side::left ? m.to(h) : m.from(h);
    const VertexId a2 = side == Side::left ? m.from(hn) : m.to(hn), b2 = side == Side::left ? m.to(hn) : m.from(hn);
    const std::uint32_t ga = s.global[a.idx()], gb = s.global[b.idx()];
    const std::uint32_t ga2 = s.global[a2.idx()], gb2 = s.global[b2.idx()];
    int faces_a = 0;
    const HalfedgeId h0 = m.halfedge(a);
    HalfedgeId g = h0;
    do {
      faces_a += mark[m.face(g).idx()] != c;
      g = m.rotate(g);
    } while (g != h0);
    const int rung = val.hexes(ga, gb) + faces_a, walk = val.hexes(ga, ga2) + 1;
    dev += std::abs(rung - val.target(ga, gb));
    if (ga != ga2) dev += std::abs(walk - val.target(ga, ga2));
    // An edge still in no hex is an edge of the peeled surface (points 0..n-1).
    const auto on_disc = [&](std::uint32_t u, std::uint32_t v) { return u >= original || v >= original; };
    disc_single = disc_single || (rung == 1 && on_disc(ga, gb)) || (ga != ga2 && walk == 1 && on_disc(ga, ga2));
    if (gb != gb2) dev += std::max(0.0, val.hexes(gb, gb2) + 1 - val.target(gb, gb2));
  }
  return dev / static_cast<double>(3 * n);
}

struct Level {
  PeelSurface surface;
  ChordSet chords;
  std::vector<Option> options;
  std::size_t cursor = 0, group_end = 0;
  std::size_t hexes_before = 0, points_before = 0;  // output sizes before the sheet that made this level
  std::vector<char> side_mark;                      // side_face_count's scratch
  std::vector<FaceId> side_queue;
};

// Smallest scaled Jacobian of the sheet's hex corners at the walk vertices of side A whose four
// points are all input-surface points (hex-mesh ids below `fixed`): smoothing cannot move them,
// so a corner that is flat or inverted there stays so. At walk vertex a with image b, the hex
// of a face f of A around a has the corner (a; next in f, previous in f, b); it is valid when b
// lies inside f's plane. 1 when there is no such corner. O(|C| · degree).
double pinned_corner_sj(const PeelSurface& s, const Chord& ch, const std::vector<std::uint32_t>& mark, std::uint32_t c, Side side,
                        std::size_t fixed) {
  const SurfaceMesh& m = s.mesh;
  double worst = 1;
  for (HalfedgeId hc : ch.crossed) {
    const VertexId a = side == Side::left ? m.from(hc) : m.to(hc);
    const VertexId b = side == Side::left ? m.to(hc) : m.from(hc);
    if (s.global[a.idx()] >= fixed || s.global[b.idx()] >= fixed) continue;
    const HalfedgeId h0 = m.halfedge(a);
    HalfedgeId h = h0;
    do {
      if (mark[m.face(h).idx()] != c) {
        const VertexId nxt = m.to(h), prv = m.from(m.prev(h));
        if (s.global[nxt.idx()] < fixed && s.global[prv.idx()] < fixed) {
          const Vec3 pa = m.position(a);
          const Vec3 e1 = m.position(nxt) - pa, e2 = m.position(prv) - pa, e3 = m.position(b) - pa;
          const double den = norm(e1) * norm(e2) * norm(e3);
          worst = std::min(worst, den > 0 ? -dot(cross(e1, e2), e3) / den : -1.0);
        }
      }
      h = m.rotate(h);
    } while (h != h0);
  }
  return worst;
}

// Scores every (chord, side) of a level; see scheme.h.
std::vector<Option> score_options(const PeelSurface& s, const ChordSet& cs, const ChordSet& original,
                                  const std::vector<int>& ext_rank, const SchemeOptions& opt, std::size_t fixed,
                                  const Valences& val) {
  const SurfaceMesh& m = s.mesh;
  std::vector<Vec3> normal(m.num_faces());
  for (FaceId f : m.faces()) normal[f.idx()] = quad_normal(m, f);
  const double cos_sharp = std::cos(opt.sharp_angle_deg * std::numbers::pi / 180);
  std::vector<std::uint32_t> mark(m.num_faces(), UINT32_MAX);
  std::vector<Option> out;
  for (std::uint32_t c = 0; c < cs.chords.size(); ++c) {
    const Chord& ch = cs.chords[c];
    for (FaceId q : ch.quads) mark[q.idx()] = c;
    bool sharp_l = true, sharp_r = true;
    double align_l = 0, align_r = 0, fold_l = 1, fold_r = 1;
    auto side_normal = [&](VertexId v) {
      Vec3 n;
      const HalfedgeId h0 = m.halfedge(v);
      HalfedgeId h = h0;
      do {
        if (mark[m.face(h).idx()] != c) n += normal[m.face(h).idx()];
        h = m.rotate(h);
      } while (h != h0);
      return normalized(n);
    };
    for (std::size_t i = 0; i < ch.length(); ++i) {
      const HalfedgeId h = ch.crossed[i];
      const Vec3 nq = normal[ch.quads[i].idx()];
      sharp_l = sharp_l && dot(nq, normal[m.face(SurfaceMesh::twin(m.prev(h))).idx()]) < cos_sharp;
      sharp_r = sharp_r && dot(nq, normal[m.face(SurfaceMesh::twin(m.next(h))).idx()]) < cos_sharp;
      const VertexId l = m.from(h), r = m.to(h);
      const Vec3 d = normalized(m.position(r) - m.position(l));
      align_l += dot(d, -side_normal(l));
      align_r += dot(-d, -side_normal(r));
      // Fold test: the new surface along the merged edge, between the face g kept on side B
      // and the copy φ(f) of the face f of side A (predicted: walk vertices moved to the other
      // walk, the other two by the mean contracted-edge displacement).
      const HalfedgeId nxt = ch.crossed[(i + 1) % ch.length()];
      const Vec3 disp = ((m.position(r) - m.position(l)) + (m.position(m.to(nxt)) - m.position(m.from(nxt)))) * 0.5;
      for (Side side : {Side::left, Side::right}) {
        const HalfedgeId ha = side == Side::left ? m.prev(h) : m.next(h);
        const HalfedgeId hb = side == Side::left ? m.next(h) : m.prev(h);
        const FaceId g = m.face(SurfaceMesh::twin(hb));
        // twin(ha) is the side of f (the face of A across the strip) along the A walk.
        const HalfedgeId t = SurfaceMesh::twin(ha);
        const double sgn = side == Side::left ? 1.0 : -1.0;
        const Vec3 p0 = m.position(m.from(t)) + disp * sgn, p1 = m.position(m.to(t)) + disp * sgn;
        const Vec3 p2 = m.position(m.to(m.next(t))) + disp * sgn, p3 = m.position(m.to(m.next(m.next(t)))) + disp * sgn;
        const double fold = dot(normal[g.idx()], normalized(cross(p2 - p0, p3 - p1)));
        double& worst = side == Side::left ? fold_l : fold_r;
        worst = std::min(worst, fold);
      }
    }
    const std::uint32_t origin = origin_chord(s.mesh, s.origin_face, original, ch);
    for (Side side : {Side::left, Side::right}) {
      Option o;
      o.chord = c;
      o.side = side;
      o.origin = origin;
      o.ext_rank = ext_rank.empty() ? 0 : ext_rank[origin];
      o.sharp = sharp_l || sharp_r;
      o.alignment = (side == Side::left ? align_l : align_r) / static_cast<double>(ch.length());
      o.folds = (side == Side::left ? fold_l : fold_r) < kFoldCos;
      o.pinned = pinned_corner_sj(s, ch, mark, c, side, fixed) < kPinnedSJ;
      o.valence = valence_deviation(s, ch, mark, c, side, val, opt.original_vertices, o.disc_single);
      o.score = (o.sharp ? 1.0 : 0.0) + o.alignment - opt.valence_weight * o.valence - (o.folds ? 10.0 : 0.0) -
                (o.pinned ? 20.0 : 0.0) - (o.disc_single ? 20.0 : 0.0);
      o.bucket = std::lround(o.score * 20);
      out.push_back(o);
    }
  }
  return out;
}

void sort_options(std::vector<Option>& out) {
  std::sort(out.begin(), out.end(), [](const Option& a, const Option& b) {
    if (a.ext_rank != b.ext_rank) return a.ext_rank < b.ext_rank;
    if (a.la_class != b.la_class) return a.la_class < b.la_class;
    if (a.bucket != b.bucket) return a.bucket > b.bucket;
    if (a.origin != b.origin) return a.origin < b.origin;
    return a.side < b.side;
  });
}

bool same_group(const Option& a, const Option& b) {
  return a.ext_rank == b.ext_rank && a.la_class == b.la_class && a.bucket == b.bucket;
}

// Lookahead classes (scheme.h): chords whose elimination leaves at least 90% of the best
// lookahead's feasible chords come first, so that geometry chooses only among eliminations
// that keep the search away from dead ends.
void classify_by_lookahead(std::vector<Option>& options, const SurfaceMesh& m, const ChordSet& cs, SchemeStats& st) {
  SearchStats ss;
  const Lookahead la = lookahead(m, cs, ss);
  st.feasibility_checks += ss.feasibility_checks;
  long best = 0;
  for (std::size_t c = 0; c < cs.chords.size(); ++c) best = std::max(best, la.after[c]);
  for (Option& o : options) o.la_class = la.after[o.chord] >= best - best / 10 ? 0 : 1;
}

// The next feasible option of a level (advancing its cursor past it), or nullopt.
std::optional<Option> next_feasible(Level& L, SchemeStats& st) {
  const SurfaceMesh& m = L.surface.mesh;
  while (L.cursor < L.options.size()) {
    if (L.cursor >= L.group_end) {
      std::size_t e = L.cursor;
      while (e < L.options.size() && same_group(L.options[e], L.options[L.cursor])) ++e;
      for (std::size_t k = L.cursor; k < e; ++k) {
        Option& o = L.options[k];
        o.side_size = side_face_count(m, L.chords.chords[o.chord], o.side, L.side_mark, L.side_queue);
      }
      std::stable_sort(L.options.begin() + static_cast<std::ptrdiff_t>(L.cursor),
                       L.options.begin() + static_cast<std::ptrdiff_t>(e), [](const Option& a, const Option& b) {
                         if (a.side_size != b.side_size) return a.side_size < b.side_size;
                         if (a.origin != b.origin) return a.origin < b.origin;
                         return a.side < b.side;
                       });
      L.group_end = e;
    }
    const Option o = L.options[L.cursor++];
    ++st.feasibility_checks;
    if (check_elimination(m, L.chords.chords[o.chord], o.side).feasible()) return o;
  }
  return std::nullopt;
}

// Why every chord of a dead end is blocked, for the error message.
std::string dead_end_report(const Level& L, const SurfaceMesh& original, const ChordSet& ochords, std::size_t eliminations) {
  const SurfaceMesh& m = L.surface.mesh;
  std::string s = "after " + std::to_string(eliminations) + " eliminations the surface (" + std::to_string(m.num_faces()) +
                  " quads, " + std::to_string(L.chords.chords.size()) + " chords) has no feasible elimination";
  if (L.chords.chords.size() <= 3) {
    s += ": only " + std::to_string(L.chords.chords.size()) + " chords remain but the surface is not a single hexahedron's";
    return s;
  }
  s += ":";
  const std::size_t shown = std::min<std::size_t>(L.chords.chords.size(), 12);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order;  // (origin, current index)
  for (std::uint32_t c = 0; c < L.chords.chords.size(); ++c) {
    order.emplace_back(origin_chord(L.surface.mesh, L.surface.origin_face, ochords, L.chords.chords[c]), c);
  }
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < shown; ++k) {
    const Chord& ch = L.chords.chords[order[k].second];
    const ChordRef ref = chord_ref(original, ochords.chords[order[k].first]);
    s += " chord through original edge (" + std::to_string(ref.u) + "," + std::to_string(ref.v) + ") of length " +
         std::to_string(ch.length()) + ":";
    for (Side side : {Side::left, Side::right}) {
      const Feasibility f = check_elimination(m, ch, side);
      s += std::string(" ") + side_name(side) + " side " + blocker_name(f.blocker) +
           (f.detail.empty() ? "" : " (" + f.detail + ")") + (side == Side::left ? ";" : ".");
    }
  }
  if (shown < L.chords.chords.size()) s += " ... and " + std::to_string(L.chords.chords.size() - shown) + " more chords";
  return s;
}

// What a step records of the option taken (chord, scores, flags; not the sheet). O(1).
SchemeStep step_of(const Option& o, const SurfaceMesh& surface, const ChordSet& original) {
  SchemeStep step;
  step.chord = chord_ref(surface, original.chords[o.origin]);
  step.score = o.score;
  step.sharp = o.sharp;
  step.alignment = o.alignment;
  step.folds = o.folds;
  step.pinned = o.pinned;
  step.disc_single = o.disc_single;
  return step;
}

// A level of the peel: the surface, its chords and its options scored (with the lookahead
// classes if asked) and sorted. `input_vertices`: the peeled input's vertex count. O(scoring).
// With prefix > 0 only the options of chords ranked below it are kept (peel_prefix).
Level make_level(PeelSurface s, const ChordSet& original, const std::vector<int>& ext_rank, const SchemeOptions& opt,
                 std::size_t input_vertices, const Valences& val, bool with_lookahead, SchemeStats& st, std::size_t prefix = 0) {
  Level L;
  L.surface = std::move(s);
  L.chords = compute_chords(L.surface.mesh);
  L.options = score_options(L.surface, L.chords, original, ext_rank, opt, std::min(opt.fixed_vertices, input_vertices), val);
  if (prefix > 0) {
    std::erase_if(L.options, [&](const Option& o) { return static_cast<std::size_t>(o.ext_rank) >= prefix; });
  }
  if (with_lookahead && L.chords.chords.size() > 3) classify_by_lookahead(L.options, L.surface.mesh, L.chords, st);
  sort_options(L.options);
  st.options_scored += L.options.size();
  return L;
}

struct Attempt {
  std::optional<PeelResult> result;
  std::string failure;
  PeelSurface rest;  // prefix mode: the surface left after the prefix
};

// The geometric peel (with the external ranks first when given). Prefix mode (prefix > 0): only
// the chords ranked below `prefix` are eliminated, and the search stops when none is left.
Attempt run_search(const SurfaceMesh& surface, const ChordSet& original, const SchemeOptions& opt,
                   const std::vector<int>& ext_rank, bool with_lookahead = false, std::size_t prefix = 0) {
  Attempt out;
  PeelResult r;
  r.mesh.points = surface.positions().raw();
  std::vector<SchemeStep> steps;
  std::deque<Level> levels;
  auto t = Clock::now();
  Valences val(surface);
  auto open_level = [&](PeelSurface s, std::size_t hexes_before, std::size_t points_before) {
    Level L = make_level(std::move(s), original, ext_rank, opt, surface.num_vertices(), val, with_lookahead, r.stats, prefix);
    L.hexes_before = hexes_before;
    L.points_before = points_before;
    levels.push_back(std::move(L));
    if (levels.size() > static_cast<std::size_t>(std::max(opt.max_depth, 0)) + 1) levels.pop_front();
  };
  open_level(make_peel_surface(surface), 0, r.mesh.points.size());
  std::string first_dead_end;
  while (true) {
    if (with_lookahead && r.stats.feasibility_checks > opt.lookahead_max_checks) {
      r.stats.search_seconds += since(t);
      out.failure = "the lookahead's budget of " + std::to_string(opt.lookahead_max_checks) +
                    " feasibility checks is spent after " + std::to_string(steps.size()) + " eliminations (" +
                    std::to_string(r.stats.backtracks) + " backtracks)" +
                    (first_dead_end.empty() ? "" : "; the first dead end: " + first_dead_end);
      return out;
    }
    Level& L = levels.back();
    if (prefix > 0 && L.options.empty()) {  // every chord of the prefix is eliminated
      out.rest = std::move(L.surface);
      break;
    }
    if (prefix == 0 && L.surface.mesh.num_faces() == 6) {
      if (const auto cube = cube_hex(L.surface.mesh)) {
        std::array<std::uint32_t, 8> hx{};
        for (int k = 0; k < 8; ++k) hx[static_cast<std::size_t>(k)] = L.surface.global[(*cube)[static_cast<std::size_t>(k)]];
        r.mesh.hexes.push_back(hx);
        r.hex_sheet.push_back(static_cast<std::uint32_t>(steps.size()));
        break;
      }
    }
    std::optional<Option> o;
    if (L.chords.chords.size() > 3 || prefix > 0) o = next_feasible(L, r.stats);
    if (!o) {
      if (first_dead_end.empty()) first_dead_end = dead_end_report(L, surface, original, steps.size());
      if (levels.size() <= 1 || r.stats.backtracks >= static_cast<std::size_t>(std::max(opt.max_backtracks, 0))) {
        r.stats.search_seconds += since(t);
        out.failure = "no perfect cycle elimination scheme found (" + std::to_string(r.stats.backtracks) + " backtracks, " +
                      std::to_string(r.stats.feasibility_checks) + " feasibility checks); the first dead end: " + first_dead_end;
        return out;
      }
      for (std::size_t k = L.hexes_before; k < r.mesh.hexes.size(); ++k) val.add(r.mesh.hexes[k], -1);
      r.mesh.hexes.resize(L.hexes_before);
      r.hex_sheet.resize(L.hexes_before);
      r.mesh.points.resize(L.points_before);
      steps.pop_back();
      levels.pop_back();
      ++r.stats.backtracks;
      continue;
    }
    r.stats.search_seconds += since(t);
    t = Clock::now();
    const Chord& ch = L.chords.chords[o->chord];
    SchemeStep step = step_of(*o, surface, original);
    {
      const HalfedgeId h = ch.crossed[0];
      const HalfedgeId a_edge = o->side == Side::left ? L.surface.mesh.prev(h) : L.surface.mesh.next(h);
      step.side_face = L.surface.origin_face[L.surface.mesh.face(SurfaceMesh::twin(a_edge)).idx()];
    }
    const std::size_t hexes_before = r.mesh.hexes.size(), points_before = r.mesh.points.size();
    Sheet sh = eliminate(L.surface, ch, o->side, static_cast<std::uint32_t>(points_before), opt.sweeps);
    step.sheet_hexes = sh.hexes.size();
    for (const auto& hx : sh.hexes) {
      val.add(hx, 1);
      r.mesh.hexes.push_back(hx);
      r.hex_sheet.push_back(static_cast<std::uint32_t>(steps.size()));
    }
    r.mesh.points.insert(r.mesh.points.end(), sh.fresh_points.begin(), sh.fresh_points.end());
    steps.push_back(step);
    if (progress::active()) progress::step("hex: " + std::to_string(steps.size()) + " eliminations");
    r.stats.build_seconds += since(t);
    t = Clock::now();
    open_level(std::move(sh.next), hexes_before, points_before);
  }
  r.stats.search_seconds += since(t);
  r.stats.eliminations = steps.size();
  r.steps = std::move(steps);
  r.mesh.hex_group.assign(r.mesh.hexes.size(), 0);
  out.result = std::move(r);
  return out;
}

}  // namespace

std::optional<std::uint32_t> chord_of_edge(const SurfaceMesh& surface, const ChordSet& chords, ChordRef ref) {
  if (ref.u >= surface.num_vertices() || ref.v >= surface.num_vertices()) return std::nullopt;
  const HalfedgeId h0 = surface.halfedge(VertexId(ref.u));
  HalfedgeId h = h0;
  do {
    if (surface.to(h).idx() == ref.v) return chords.edge_chord[SurfaceMesh::edge(h).idx()];
    h = surface.rotate(h);
  } while (h != h0);
  return std::nullopt;
}

std::vector<int> scheme_rank(const SurfaceMesh& surface, const ChordSet& chords, const Scheme& scheme) {
  std::vector<int> rank(chords.chords.size(), static_cast<int>(scheme.order.size()));
  for (std::size_t k = 0; k < scheme.order.size(); ++k) {
    const ChordRef ref = scheme.order[k];
    const auto c = chord_of_edge(surface, chords, ref);
    if (!c) {
      throw std::invalid_argument("scheme entry " + std::to_string(k) + ": (" + std::to_string(ref.u) + "," +
                                  std::to_string(ref.v) + ") is not an edge of the surface");
    }
    rank[*c] = std::min(rank[*c], static_cast<int>(k));
  }
  return rank;
}

ChordRef chord_ref(const SurfaceMesh& surface, const Chord& c) {
  return {surface.from(c.crossed[0]).idx(), surface.to(c.crossed[0]).idx()};
}

std::optional<SchemeStep> best_first_step(const SurfaceMesh& surface, const SchemeOptions& options) {
  const ChordSet original = compute_chords(surface);
  if (original.self_intersecting() > 0) return std::nullopt;
  const Valences val(surface);
  SchemeStats st;
  Level L = make_level(make_peel_surface(surface), original, {}, options, surface.num_vertices(), val, false, st);
  const std::optional<Option> o = L.chords.chords.size() > 3 ? next_feasible(L, st) : std::nullopt;
  if (!o) return std::nullopt;
  SchemeStep step = step_of(*o, surface, original);
  step.sheet_hexes = o->side_size;
  return step;
}

PeelResult peel(const SurfaceMesh& surface, const SchemeOptions& options, const std::optional<Scheme>& external,
                const std::string& component) {
  const ChordSet original = compute_chords(surface);
  if (original.self_intersecting() > 0) {
    throw MeshingError(component, Stage::hex_scheme,
                       std::to_string(original.self_intersecting()) +
                           " chords self-intersect; removing them needs the surface stage (§3.1), not built yet");
  }
  const std::vector<int> ext_rank = external ? scheme_rank(surface, original, *external) : std::vector<int>{};
  const auto t0 = Clock::now();
  const bool use_external_first = external && options.mode == SchemeMode::external;
  Attempt a = run_search(surface, original, options, use_external_first ? ext_rank : std::vector<int>{});
  std::string why = a.failure;
  if (!a.result && external && !use_external_first) {
    Attempt b = run_search(surface, original, options, ext_rank);
    if (b.result) {
      b.result->stats.external_used = true;
      b.result->stats.search_seconds = since(t0) - b.result->stats.build_seconds;
      return std::move(*b.result);
    }
    why += "; with the external scheme as the order: " + b.failure;
  }
  if (!a.result && options.lookahead_max_faces > 0 && surface.num_faces() <= options.lookahead_max_faces) {
    Attempt l = run_search(surface, original, options, std::vector<int>{}, true);
    if (l.result) {
      l.result->stats.lookahead_used = true;
      l.result->stats.search_seconds = since(t0) - l.result->stats.build_seconds;
      return std::move(*l.result);
    }
    why += "; with the lookahead: " + l.failure;
  }
  if (!a.result && options.combinatorial) {
    const SearchResult sr = search_scheme(surface, options.search, external);
    if (sr.scheme) {
      Attempt c = run_search(surface, original, options, scheme_rank(surface, original, *sr.scheme));
      if (!c.result) {
        throw std::logic_error("peel guarantee 'a combinatorial scheme can be followed' broken: " + c.failure);
      }
      c.result->stats.external_used = true;
      c.result->stats.combinatorial_used = true;
      c.result->stats.search_seconds = since(t0) - c.result->stats.build_seconds;
      return std::move(*c.result);
    }
    why += "; combinatorial search (" + std::to_string(sr.stats.states) + " states, " + std::to_string(sr.stats.restarts) +
           " descents, " + std::to_string(sr.stats.dead_states) + " dead sets): " + sr.failure;
  }
  if (!a.result) throw MeshingError(component, Stage::hex_scheme, why);
  a.result->stats.external_used = use_external_first;
  return std::move(*a.result);
}

PrefixPeel peel_prefix(const SurfaceMesh& surface, const SchemeOptions& options, const Scheme& order, std::size_t count,
                       const std::string& component) {
  const ChordSet original = compute_chords(surface);
  if (original.self_intersecting() > 0) {
    throw MeshingError(component, Stage::hex_scheme, std::to_string(original.self_intersecting()) + " chords self-intersect");
  }
  if (count == 0 || count > order.order.size()) {
    throw std::invalid_argument("peel_prefix: prefix of " + std::to_string(count) + " entries of an order of " +
                                std::to_string(order.order.size()));
  }
  const std::vector<int> rank = scheme_rank(surface, original, order);
  const std::size_t named = static_cast<std::size_t>(
      std::count_if(rank.begin(), rank.end(), [&](int r) { return static_cast<std::size_t>(r) < count; }));
  if (named != count) {
    throw std::invalid_argument("peel_prefix: the first " + std::to_string(count) + " entries name " + std::to_string(named) +
                                " different chords");
  }
  const auto t0 = Clock::now();
  Attempt a = run_search(surface, original, options, rank, false, count);
  if (!a.result) {
    throw MeshingError(component, Stage::hex_scheme, "the first " + std::to_string(count) + " chords of the order: " + a.failure);
  }
  a.result->stats.external_used = true;
  a.result->stats.search_seconds = since(t0) - a.result->stats.build_seconds;
  return PrefixPeel{std::move(*a.result), std::move(a.rest)};
}

}  // namespace hexcycle::hex
