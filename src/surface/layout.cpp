// §3.2.3: the layout of a decomposed b-matching as a cycle arrangement and its dual.
//
// Levels (the ε of the insertion, made exact). Coarse edge e is crossed by its coarse chord A
// and by x_e inserted curves; each crossing is a port, the midpoint of one refined edge on e.
// Every crossing has a level, its signed offset from A (negative on A's left, A's left seen
// from ref = the halfedge through which A enters a quad over e): A itself 0; the o-th of the N
// phase-2 lanes N - o (a path's two lanes N - o and N - o - 1, the outer one farther), so a
// newer curve runs nearer the chord it follows, between it and everything inserted before it
// (Fig. 8); copy i on a side of a coarse chord ±(N + 1 + i) (copy j of a chord, a first-rule
// cycle of Fig. 6, on the left for even j, on the right for odd j). Ports are ordered across e
// by level.
//
// Sides. A phase-2 cycle runs on one side of the dual edges it follows per run of straight
// passes (run_sides below): every turn has at least one of its runs on the turn's outer side, so
// it goes around the far side of its quad's centre and is never cut off at the corner it turns
// around (a turn with both runs outside crosses both chords of its quad, the insertion "on the
// left of a right turn" of §3.2.3; one with a single run outside crosses one of them). Paths are
// split at their turns by the decomposition, so a path is straight: one closed curve with two
// lanes straddling its chord (Fig. 7), the outer lane on the path's left, the inner one (newer,
// nearer) on A's other side. A turning path given to the layout runs on one side of its chords.
//
// Picture. Each coarse quad is drawn in level space, the square [-half, half]^2 with its centre
// where its two chords cross; a segment runs along the lines at its ports' levels (the offsets
// of the half dual edges it follows): straight through opposite sides, an L through adjacent
// sides (corner where its two lines meet), and at a path's end a turn-back around the centre
// capped half a level beyond its inner lane, crossing the chord A' of its side there (the
// boundary of a thin neighbourhood of a path that ends at the centre); if both lanes are on one
// side of A' (a turning path), the outer lane crosses A' past the centre, comes back on the
// mirror of the inner lane and crosses A' again just before the centre into the inner lane.
// All pieces are axis-parallel at distinct coordinates, so every crossing is exact and curves
// sharing a corridor are nested by level.
//
// Arrangement. Each crossing is a refined quad; the faces of the arrangement (refined vertices)
// are found by union-find over the four corners of every crossing and the boundary gaps between
// consecutive ports (subdivision points and coarse corners). A face touching two different gaps
// would not be a refinement: that is checked. Interior vertices start at the mean of their
// corners' crossings, mapped to the coarse quad's (u, v) through the ports' uniform positions;
// in a coarse quad where that folds a refined quad, they are relaxed towards the mean of their
// neighbours (Tutte's embedding, boundary fixed) until nothing folds, at most 60 sweeps.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/errors.h"
#include "core/union_find.h"
#include "surface/refine_detail.h"

namespace hexcycle::surface::detail {

namespace {

constexpr std::uint32_t kNone = UINT32_MAX;

// A lane crossing edge e: which lane, which of its crossings (index into lane_port), and its
// level in the frame of e's chord A (negative on A's left).
struct Slot {
  std::uint32_t lane, k;
  double level;
};

struct Segment {
  std::uint32_t lane;
  double s0, s1;  // perimeter coordinates of the two ports (side index + position along it)
  std::uint32_t side0, side1;
  std::int64_t pos0, pos1;  // port positions along the canonical halfedge of the coarse edge
  double t0, t1;            // the ports' levels along the quad's halfedges (lateral coordinates in level space)
};

// The side of travel of a phase-2 curve per edge (1 = on its left), for the edge entering pass
// j + 1: one side per run of straight passes (a run follows one coarse chord), chosen by dynamic
// programming so that every turn has at least one of its two runs on its outer side (else it is
// cut off at its corner: no refinement), preferring at a turn with only one run outside that the
// inner run lies on a side of its chord where a copy runs (Fig. 8: "between e and one of the
// previously inserted copies"; without one, the turn's crossing with a chord is the first thing
// beside a coarse edge and makes a quad with three corners on it), and then the outer side of
// the turn ending each run. O(passes).
std::vector<char> run_sides(const SurfaceMesh& m, const Curve& cv, const ChordSet& chords, const std::vector<HalfedgeId>& ref,
                            const std::vector<std::int64_t>& copies_on_chord) {
  const bool path = cv.kind == Curve::Kind::path;
  const std::size_t n = cv.passes.size(), nedges = path ? n - 1 : n;
  std::vector<std::size_t> turn_pass;  // passes that turn, in order
  std::vector<int> outer;              // their outer side (1 left: a right turn)
  for (std::size_t i = 0; i < n; ++i) {
    const Pass& p = cv.passes[i];
    if (!p.in.valid() || !p.out.valid() || p.out == m.next(m.next(p.in))) continue;
    turn_pass.push_back(i);
    outer.push_back(p.out == m.next(p.in) ? 1 : 0);
  }
  const std::size_t t = turn_pass.size();
  std::vector<char> side(nedges, 1);
  if (t == 0) return side;
  // Runs: run r ends at turn r (run t of a path follows the last turn; a cycle's run 0 also
  // follows turn t - 1). Edge j enters pass j + 1 and lies on the run ending at the first turn at
  // or after pass j + 1.
  const std::size_t runs = path ? t + 1 : t;
  std::vector<std::size_t> run_of(nedges);
  for (std::size_t j = 0; j < nedges; ++j) {
    const std::size_t next = (j + 1) % n;
    const auto it = std::lower_bound(turn_pass.begin(), turn_pass.end(), next);
    run_of[j] = it == turn_pass.end() ? (path ? t : 0) : static_cast<std::size_t>(it - turn_pass.begin());
  }
  std::vector<std::array<char, 2>> copy_on(runs, {0, 0});  // per run and side of travel: a copy of its chord runs there
  for (std::size_t j = 0; j < nedges; ++j) {
    const HalfedgeId g = SurfaceMesh::twin(cv.passes[j].out);
    const std::size_t e = SurfaceMesh::edge(g).idx();
    const std::int64_t copies = copies_on_chord[chords.edge_chord[e]];
    for (int s = 0; s < 2; ++s) {
      const bool a_left = (s == 1) == (g == ref[e]);
      copy_on[run_of[j]][static_cast<std::size_t>(s)] = static_cast<char>(copies >= (a_left ? 1 : 2));
    }
  }
  constexpr long kCut = 1L << 40, kFlat = 1L << 20;
  auto turn_cost = [&](std::size_t k, std::size_t r_in, int s_in, std::size_t r_out, int s_out) -> long {
    const bool in_out = s_in == outer[k], out_out = s_out == outer[k];
    if (!in_out && !out_out) return kCut;
    if (in_out && out_out) return 0;
    return in_out ? (copy_on[r_out][static_cast<std::size_t>(s_out)] ? 0 : kFlat)
                  : (copy_on[r_in][static_cast<std::size_t>(s_in)] ? 0 : kFlat);
  };
  auto run_cost = [&](std::size_t r, int s) -> long {  // prefer the outer side of the turn ending the run
    const std::size_t k = r < t ? r : t - 1;
    return s == outer[k] ? 0 : 1;
  };
  // best[r][s]: cost of runs 0..r with run r on side s; from[r][s] the side of run r - 1.
  std::vector<int> choice(runs, 1);
  long best_total = -1;
  for (int first = 0; first < 2; ++first) {
    std::vector<std::array<long, 2>> best(runs);
    std::vector<std::array<int, 2>> from(runs, {0, 0});
    for (int s = 0; s < 2; ++s) best[0][static_cast<std::size_t>(s)] = path || s == first ? run_cost(0, s) : kCut * 4;
    for (std::size_t r = 1; r < runs; ++r) {
      for (int s = 0; s < 2; ++s) {
        long b = -1;
        for (int sp = 0; sp < 2; ++sp) {
          const long c = best[r - 1][static_cast<std::size_t>(sp)] + turn_cost(r - 1, r - 1, sp, r, s);
          if (b < 0 || c < b) b = c, from[r][static_cast<std::size_t>(s)] = sp;
        }
        best[r][static_cast<std::size_t>(s)] = b + run_cost(r, s);
      }
    }
    int last = 0;
    long total = -1;
    for (int s = 0; s < 2; ++s) {
      const long c = best[runs - 1][static_cast<std::size_t>(s)] + (path ? 0 : turn_cost(t - 1, runs - 1, s, 0, first));
      if (total < 0 || c < total) total = c, last = s;
    }
    if (best_total < 0 || total < best_total) {
      best_total = total;
      for (std::size_t r = runs; r-- > 0;) {
        choice[r] = last;
        last = from[r][static_cast<std::size_t>(last)];
      }
    }
    if (path) break;
  }
  for (std::size_t j = 0; j < nedges; ++j) side[j] = static_cast<char>(choice[run_of[j]]);
  return side;
}

int side_of(const SurfaceMesh& m, FaceId q, HalfedgeId h) {
  HalfedgeId g = m.halfedge(q);
  for (int k = 0; k < 4; ++k, g = m.next(g)) {
    if (g == h) return k;
  }
  throw std::logic_error("layout invariant 'a pass halfedge belongs to its quad' broken");
}

}  // namespace

Layout layout(const SurfaceMesh& m, const ChordSet& chords, const std::vector<std::int64_t>& x, const Decomposition& d) {
  Layout out;
  const std::size_t ne = m.num_edges();
  // Reference halfedge of each edge: where its chord enters a quad over it.
  std::vector<HalfedgeId> ref(ne);
  for (const Chord& c : chords.chords) {
    for (HalfedgeId h : c.crossed) ref[SurfaceMesh::edge(h).idx()] = h;
  }
  // Lanes: coarse chords first (lane c = chord c), then inserted lanes.
  std::vector<std::vector<std::int64_t>> lane_port;  // per lane, the port position of each of its crossings
  std::vector<std::vector<double>> lane_level;       // per lane, the signed level of each crossing along 2e
  auto add_lane = [&](std::size_t crossings) {
    lane_port.emplace_back(crossings, -1);
    lane_level.emplace_back(crossings, 0.0);
  };
  for (std::size_t c = 0; c < chords.chords.size(); ++c) add_lane(chords.chords[c].crossed.size());
  double phase2_lanes = 0;
  for (const Curve& cv : d.curves) {
    if (cv.kind != Curve::Kind::canonical)
      phase2_lanes += static_cast<double>(cv.copies * (cv.kind == Curve::Kind::path ? 2 : 1));
  }
  double next_mag = phase2_lanes;
  std::vector<std::vector<Slot>> ports(ne);  // per edge, its crossings with their level in A's frame (negative: A's left)
  struct Placed {
    const Curve* curve;
    std::uint32_t lane_r, lane_l;  // path: right and left lanes; otherwise lane_r only
  };
  std::vector<Placed> placed;
  std::vector<std::int64_t> copies_on_chord(chords.chords.size(), 0);
  std::vector<char> run_left;  // per edge of the current curve: it runs on its left there
  for (const Curve& cv : d.curves) {
    // Side of travel per run (see "Sides" above): run_left[j] for the edge entering pass j + 1.
    const bool path = cv.kind == Curve::Kind::path;
    const std::size_t n = cv.passes.size(), nedges = path ? n - 1 : n;
    if (cv.kind != Curve::Kind::canonical) run_left = run_sides(m, cv, chords, ref, copies_on_chord);
    for (std::int64_t copy = 0; copy < cv.copies; ++copy) {
      const auto lane = static_cast<std::uint32_t>(lane_port.size());
      if (cv.kind == Curve::Kind::canonical) {
        add_lane(n);
        placed.push_back({&cv, lane, kNone});
        const bool left = copies_on_chord[cv.chord] % 2 == 0;
        const double level = (phase2_lanes + 1 + static_cast<double>(copies_on_chord[cv.chord]++ / 2)) * (left ? -1 : 1);
        for (std::size_t j = 0; j < n; ++j)
          ports[SurfaceMesh::edge(cv.passes[j].out).idx()].push_back({lane, static_cast<std::uint32_t>(j), level});
        continue;
      }
      // Lanes: `lane` on the path's right, lane + 1 on its left; the one nearer A is inner (newer).
      add_lane(nedges);
      if (path) add_lane(nedges);
      placed.push_back({&cv, lane, path ? lane + 1 : kNone});
      const double mag = next_mag;
      const bool straight = std::all_of(cv.passes.begin(), cv.passes.end(), [&](const Pass& p) {
        return !p.in.valid() || !p.out.valid() || p.out == m.next(m.next(p.in));
      });
      next_mag -= path ? 2 : 1;
      for (std::size_t j = 0; j < nedges; ++j) {
        const HalfedgeId g = SurfaceMesh::twin(cv.passes[j].out);  // entry into the next quad
        const std::size_t e = SurfaceMesh::edge(g).idx();
        const bool travel_left = run_left[j] != 0;
        const double a_sign = travel_left == (g == ref[e]) ? -1 : 1;  // the chosen side in A's frame
        const auto k = static_cast<std::uint32_t>(j);
        if (!path) {
          ports[e].push_back({lane, k, a_sign * mag});
          continue;
        }
        const std::uint32_t inner = travel_left ? lane : lane + 1, outer = travel_left ? lane + 1 : lane;
        ports[e].push_back({outer, k, a_sign * mag});
        ports[e].push_back({inner, k, (straight ? -a_sign : a_sign) * (mag - 1)});  // a straight path straddles A
      }
    }
  }
  // Port positions along halfedge 2e, by level.
  for (const Chord& c : chords.chords) {
    for (std::size_t i = 0; i < c.crossed.size(); ++i) {
      ports[SurfaceMesh::edge(c.crossed[i]).idx()].push_back(
          {static_cast<std::uint32_t>(&c - chords.chords.data()), static_cast<std::uint32_t>(i), 0});
    }
  }
  for (std::size_t e = 0; e < ne; ++e) {
    std::vector<Slot>& seq = ports[e];
    std::sort(seq.begin(), seq.end(), [](const Slot& a, const Slot& b) { return a.level < b.level; });
    if (static_cast<std::int64_t>(seq.size()) != x[e] + 1) {
      out.reason = "layout: edge " + std::to_string(e) + " has " + std::to_string(seq.size()) +
                   " ports, not x_e + 1 = " + std::to_string(x[e] + 1);
      return out;
    }
    const bool forward = ref[e].idx() % 2 == 0;
    for (std::size_t i = 0; i < seq.size(); ++i) {
      if (i > 0 && seq[i - 1].level == seq[i].level) {
        throw std::logic_error("layout invariant 'the levels across an edge are distinct' broken at edge " + std::to_string(e));
      }
      lane_port[seq[i].lane][seq[i].k] = forward ? static_cast<std::int64_t>(i) : x[e] - static_cast<std::int64_t>(i);
      lane_level[seq[i].lane][seq[i].k] = forward ? seq[i].level : -seq[i].level;
    }
  }
  // Segments per coarse quad.
  std::vector<std::vector<Segment>> segs(m.num_faces());
  auto add_seg = [&](std::uint32_t lane, FaceId q, HalfedgeId h0, std::uint32_t l0, std::size_t k0, HalfedgeId h1,
                     std::uint32_t l1, std::size_t k1) {
    Segment sg{lane, 0, 0, 0, 0, lane_port[l0][k0], lane_port[l1][k1], 0, 0};
    const int side0 = side_of(m, q, h0), side1 = side_of(m, q, h1);
    auto perim = [&](HalfedgeId h, int k, std::int64_t p) {
      const std::int64_t xe = x[SurfaceMesh::edge(h).idx()];
      double t = (static_cast<double>(p) + 0.5) / static_cast<double>(xe + 1);
      if (h.idx() % 2) t = 1 - t;
      return k + t;
    };
    sg.side0 = static_cast<std::uint32_t>(side0);
    sg.side1 = static_cast<std::uint32_t>(side1);
    sg.s0 = perim(h0, side0, sg.pos0);
    sg.s1 = perim(h1, side1, sg.pos1);
    sg.t0 = h0.idx() % 2 ? -lane_level[l0][k0] : lane_level[l0][k0];
    sg.t1 = h1.idx() % 2 ? -lane_level[l1][k1] : lane_level[l1][k1];
    segs[q.idx()].push_back(sg);
  };
  for (std::size_t c = 0; c < chords.chords.size(); ++c) {
    const Chord& ch = chords.chords[c];
    const std::size_t n = ch.crossed.size();
    const auto lc = static_cast<std::uint32_t>(c);
    for (std::size_t i = 0; i < n; ++i) {
      const HalfedgeId hin = ch.crossed[i], hout = m.next(m.next(hin));
      add_seg(lc, ch.quads[i], hin, lc, i, hout, lc, (i + 1) % n);
    }
  }
  for (const Placed& pl : placed) {
    const Curve& cv = *pl.curve;
    const std::size_t n = cv.passes.size();
    const std::uint32_t r = pl.lane_r, l = pl.lane_l;
    if (cv.kind != Curve::Kind::path) {
      for (std::size_t j = 0; j < n; ++j) {
        const Pass& p = cv.passes[j];
        add_seg(r, p.quad, p.in, r, (j + n - 1) % n, p.out, r, j);
      }
      continue;
    }
    for (std::size_t j = 0; j < n; ++j) {
      const Pass& p = cv.passes[j];
      if (j == 0) {
        add_seg(r, p.quad, p.out, l, 0, p.out, r, 0);
      } else if (j + 1 == n) {
        add_seg(r, p.quad, p.in, r, j - 1, p.in, l, j - 1);
      } else {
        add_seg(r, p.quad, p.in, r, j - 1, p.out, r, j);
        add_seg(r, p.quad, p.out, l, j, p.in, l, j - 1);  // one closed curve: one id
      }
    }
  }
  // Refined vertices: coarse vertices, then x_e points per coarse edge.
  std::vector<std::uint32_t> sub_base(ne);
  PolyMesh poly;
  poly.points = m.positions().raw();
  for (std::size_t e = 0; e < ne; ++e) {
    sub_base[e] = static_cast<std::uint32_t>(poly.points.size());
    const HalfedgeId h = SurfaceMesh::halfedge(EdgeId(e));
    const Vec3 a = m.position(m.from(h)), b = m.position(m.to(h));
    for (std::int64_t i = 1; i <= x[e]; ++i)
      poly.points.push_back(a + (b - a) * (static_cast<double>(i) / static_cast<double>(x[e] + 1)));
  }
  auto boundary_vertex = [&](std::size_t e, std::int64_t p) -> std::uint32_t {  // the point before port p along 2e
    const HalfedgeId h = SurfaceMesh::halfedge(EdgeId(e));
    if (p == 0) return m.from(h).idx();
    if (p == x[e] + 1) return m.to(h).idx();
    return sub_base[e] + static_cast<std::uint32_t>(p - 1);
  };
  out.chord_edge.resize(chords.chords.size());
  for (std::size_t c = 0; c < chords.chords.size(); ++c) {
    const std::size_t e = SurfaceMesh::edge(chords.chords[c].crossed[0]).idx();
    const std::int64_t p = lane_port[c][0];  // its crossing of crossed[0]'s edge
    out.chord_edge[c] = {boundary_vertex(e, p), boundary_vertex(e, p + 1)};
  }
  for (const Placed& pl : placed) {
    const Curve& cv = *pl.curve;
    const std::size_t e = SurfaceMesh::edge(cv.passes[0].out).idx();
    const std::int64_t p = lane_port[pl.lane_r][0];
    out.inserted_edge.push_back({boundary_vertex(e, p), boundary_vertex(e, p + 1)});
  }

  // Arrangement in each coarse quad.
  std::vector<double> cu, cv_;  // crossing points (uv) of the current quad
  for (FaceId q : m.faces()) {
    std::vector<Segment>& S = segs[q.idx()];
    const std::size_t ns = S.size();
    // Boundary gaps: ports sorted by perimeter coordinate; gap i follows port i.
    std::vector<std::uint32_t> order(2 * ns);
    std::iota(order.begin(), order.end(), 0u);
    auto port_s = [&](std::uint32_t i) { return i % 2 ? S[i / 2].s1 : S[i / 2].s0; };
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return port_s(a) < port_s(b); });
    std::vector<std::uint32_t> rank(2 * ns);
    for (std::size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<std::uint32_t>(i);
    HalfedgeId hs[4];
    hs[0] = m.halfedge(q);
    for (int k = 1; k < 4; ++k) hs[k] = m.next(hs[k - 1]);
    std::vector<std::uint32_t> gap_vertex(order.size());
    std::vector<std::array<double, 2>> gap_uv(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      const std::uint32_t a = order[i], b = order[(i + 1) % order.size()];
      const Segment& sa = S[a / 2];
      const Segment& sb = S[b / 2];
      const std::uint32_t ka = a % 2 ? sa.side1 : sa.side0, kb = b % 2 ? sb.side1 : sb.side0;
      if (ka == kb && i + 1 < order.size()) {
        const std::int64_t pa = a % 2 ? sa.pos1 : sa.pos0, pb = b % 2 ? sb.pos1 : sb.pos0;
        const std::size_t e = SurfaceMesh::edge(hs[ka]).idx();
        gap_vertex[i] = boundary_vertex(e, std::max(pa, pb));
        const double t0 = static_cast<double>(std::max(pa, pb)) / static_cast<double>(x[e] + 1),
                     t = hs[ka].idx() % 2 ? 1 - t0 : t0;
        constexpr double kx[4] = {0, 1, 1, 0}, ky[4] = {0, 0, 1, 1}, dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};
        gap_uv[i] = {kx[ka] + t * dx[ka], ky[ka] + t * dy[ka]};
      } else {
        if ((ka + 1) % 4 != kb) {
          out.reason = "layout: a side of coarse quad " + std::to_string(q.idx()) + " has no port";
          return out;
        }
        gap_vertex[i] = m.from(hs[kb]).idx();
        gap_uv[i] = {kb == 1 || kb == 2 ? 1.0 : 0.0, kb >= 2 ? 1.0 : 0.0};
      }
    }
    // Level space (see the top of the file): side k is w = -half in its frame, where point(k, t, w)
    // is lateral level t along hs[k] at depth w (w = 0 through the centre).
    using P2 = std::array<double, 2>;
    double half = 0;
    for (const Segment& sg : S) half = std::max({half, std::abs(sg.t0), std::abs(sg.t1)});
    half += 2;
    auto point = [half](std::uint32_t k, double t, double w) -> P2 {
      switch (k) {
        case 0: return {t, w};
        case 1: return {-w, t};
        case 2: return {-t, -w};
        default: return {w, -t};
      }
    };
    std::vector<std::vector<P2>> poly_of(ns);
    for (std::size_t i = 0; i < ns; ++i) {
      const Segment& sg = S[i];
      auto& pl = poly_of[i];
      const std::uint32_t k0 = sg.side0, k1 = sg.side1;
      pl.push_back(point(k0, sg.t0, -half));
      if (k0 == k1) {
        // Turn-back: the outer lane runs to half a level beyond the inner lane's level past the
        // centre, crosses A' there to the mirror of the inner lane, comes back beside it to just
        // inside the side (below every other piece) and crosses A' again into the inner lane.
        const bool outer0 = std::abs(sg.t0) > std::abs(sg.t1);
        const double to = outer0 ? sg.t0 : sg.t1, ti = outer0 ? sg.t1 : sg.t0;
        if (std::abs(to) != std::abs(ti) + 1) {
          out.reason = "layout: a turn-back in coarse quad " + std::to_string(q.idx()) + " has its lanes apart";
          return out;
        }
        const double cap = std::abs(ti) + 0.5, low = -cap;
        if ((to < 0) != (ti < 0)) {  // straddling A (a path over one edge)
          pl.push_back(point(k0, sg.t0, cap));
          pl.push_back(point(k0, sg.t1, cap));
        } else {
          std::array<P2, 4> mid{point(k0, to, cap), point(k0, -ti, cap), point(k0, -ti, low), point(k0, ti, low)};
          if (!outer0) std::reverse(mid.begin(), mid.end());
          pl.insert(pl.end(), mid.begin(), mid.end());
        }
      } else if ((k0 + 2) % 4 == k1) {
        if (sg.t0 != -sg.t1) {
          out.reason = "layout: a straight lane in coarse quad " + std::to_string(q.idx()) + " changes level";
          return out;
        }
      } else {  // a turn: the lateral lines of its two sides meet (even sides: vertical lines)
        const P2 a = point(k0, sg.t0, 0), b = point(k1, sg.t1, 0);
        pl.push_back(k0 % 2 == 0 ? P2{a[0], b[1]} : P2{b[0], a[1]});
      }
      pl.push_back(point(k1, sg.t1, -half));
    }
    // Level space to the quad's (u, v): each side's ports at their uniform positions, linear in
    // between, and the four sides blended (u from the bottom and top maps, v from the left and right).
    std::array<std::vector<std::pair<double, double>>, 4> side_map;  // (lateral level, fraction along hs[k])
    for (const Segment& sg : S) {
      side_map[sg.side0].push_back({sg.t0, sg.s0 - sg.side0});
      side_map[sg.side1].push_back({sg.t1, sg.s1 - sg.side1});
    }
    for (auto& sm : side_map) {
      sm.push_back({-half, 0});
      sm.push_back({half, 1});
      std::sort(sm.begin(), sm.end());
    }
    auto frac = [&](std::uint32_t k, double t) {
      const auto& sm = side_map[k];
      auto it = std::upper_bound(sm.begin(), sm.end(), std::pair<double, double>{t, INFINITY});
      if (it == sm.begin()) return 0.0;
      if (it == sm.end()) return 1.0;
      const auto& [t1, f1] = *it;
      const auto& [t0, f0] = *(it - 1);
      return f0 + (f1 - f0) * (t - t0) / (t1 - t0);
    };
    auto to_uv = [&](double X, double Y) -> P2 {
      const double a = frac(0, X), b = 1 - frac(2, -X), c = 1 - frac(3, -Y), dd = frac(1, Y);
      const double u = (a + (b - a) * c) / (1 - (b - a) * (dd - c));
      return {u, c + (dd - c) * u};
    };
    struct Cross {
      std::uint32_t a, b;
      double ta, tb;  // positions along the polylines (piece index + fraction)
      int sgn;        // sign of cross(d_a, d_b)
      double u, v;    // the crossing point
    };
    std::vector<Cross> X;
    bool degenerate = false;
    // Axis-parallel pieces p0-p1 (of a) and q0-q1 (of b): a crossing strictly inside both.
    auto cross_pieces = [&](const P2& p0, const P2& p1, const P2& q0, const P2& q1, double* ta, double* tb, int* sgn) {
      const bool pv = p0[0] == p1[0], qv = q0[0] == q1[0];
      if (pv == qv) {  // parallel: they must not overlap
        const int c = pv ? 0 : 1;
        if (p0[c] == q0[c] && std::max(p0[1 - c], p1[1 - c]) > std::min(q0[1 - c], q1[1 - c]) &&
            std::max(q0[1 - c], q1[1 - c]) > std::min(p0[1 - c], p1[1 - c])) {
          degenerate = true;
        }
        return false;
      }
      const P2& h0 = pv ? q0 : p0;  // the horizontal piece
      const P2& h1 = pv ? q1 : p1;
      const P2& v0 = pv ? p0 : q0;  // the vertical piece
      const P2& v1 = pv ? p1 : q1;
      const double sx = (v0[0] - h0[0]) * (v0[0] - h1[0]), sy = (h0[1] - v0[1]) * (h0[1] - v1[1]);
      if (sx > 0 || sy > 0) return false;
      if (sx == 0 || sy == 0) {
        degenerate = true;
        return false;
      }
      const double fh = (v0[0] - h0[0]) / (h1[0] - h0[0]), fv = (h0[1] - v0[1]) / (v1[1] - v0[1]);
      *ta = pv ? fv : fh;
      *tb = pv ? fh : fv;
      const double den = (p1[0] - p0[0]) * (q1[1] - q0[1]) - (p1[1] - p0[1]) * (q1[0] - q0[0]);
      *sgn = den > 0 ? 1 : -1;
      return true;
    };
    for (std::uint32_t i = 0; i < ns; ++i) {
      const double lo = std::min(S[i].s0, S[i].s1), hi = std::max(S[i].s0, S[i].s1);
      for (std::uint32_t j = i + 1; j < ns; ++j) {
        const bool in0 = S[j].s0 > lo && S[j].s0<hi, in1 = S[j].s1> lo && S[j].s1 < hi;
        const auto& P = poly_of[i];
        const auto& Q = poly_of[j];
        std::size_t found = 0;
        for (std::size_t pi = 0; pi + 1 < P.size(); ++pi) {
          for (std::size_t qi = 0; qi + 1 < Q.size(); ++qi) {
            double ta = 0, tb = 0;
            int sgn = 0;
            if (!cross_pieces(P[pi], P[pi + 1], Q[qi], Q[qi + 1], &ta, &tb, &sgn)) continue;
            const double cx = P[pi][0] + ta * (P[pi + 1][0] - P[pi][0]), cy = P[pi][1] + ta * (P[pi + 1][1] - P[pi][1]);
            const P2 uv = to_uv(cx, cy);
            X.push_back({i, j, static_cast<double>(pi) + ta, static_cast<double>(qi) + tb, sgn, uv[0], uv[1]});
            ++found;
          }
        }
        if (degenerate) {
          out.reason = "layout: the picture of coarse quad " + std::to_string(q.idx()) + " has two curves on one line";
          return out;
        }
        if (found % 2 != static_cast<std::size_t>(in0 != in1)) {
          out.reason =
              "layout: the picture of coarse quad " + std::to_string(q.idx()) + " has a crossing count of the wrong parity";
          return out;
        }
        if (found && S[i].lane == S[j].lane) {
          out.reason = "layout: lane " + std::to_string(S[i].lane) + " crosses itself in coarse quad " + std::to_string(q.idx());
          return out;
        }
      }
    }
    // Crossings along each segment.
    std::vector<std::vector<std::pair<double, std::uint32_t>>> along(ns);
    for (std::uint32_t c = 0; c < X.size(); ++c) {
      along[X[c].a].push_back({X[c].ta, c});
      along[X[c].b].push_back({X[c].tb, c});
    }
    UnionFind uf;
    const std::uint32_t gap0 = 0;
    for (std::size_t i = 0; i < order.size(); ++i) uf.add();
    const auto corner0 = static_cast<std::uint32_t>(uf.parent.size());
    for (std::size_t c = 0; c < 4 * X.size(); ++c) uf.add();
    // Corner (σa, σb) of crossing c: index 2·(σa < 0) + (σb < 0).
    auto corner = [&](std::uint32_t c, int sa, int sb) { return corner0 + 4 * c + 2 * (sa < 0) + (sb < 0); };
    // For segment s at crossing c: the corner ahead (fwd) or behind, on s's left or right.
    auto slot = [&](std::uint32_t s, std::uint32_t c, bool fwd, bool left) {
      const Cross& k = X[c];
      const int along_sign = fwd ? 1 : -1;
      if (k.a == s) return corner(c, along_sign, left ? k.sgn : -k.sgn);
      return corner(c, left ? -k.sgn : k.sgn, along_sign);
    };
    auto gap_before = [&](std::uint32_t port) { return gap0 + (rank[port] + order.size() - 1) % order.size(); };
    auto gap_after = [&](std::uint32_t port) { return gap0 + rank[port]; };
    for (std::uint32_t s = 0; s < ns; ++s) {
      auto& L = along[s];
      std::sort(L.begin(), L.end());
      const std::uint32_t start = 2 * s, end = 2 * s + 1;
      if (L.empty()) {
        uf.unite(gap_before(start), gap_after(end));
        uf.unite(gap_after(start), gap_before(end));
        continue;
      }
      uf.unite(gap_before(start), slot(s, L.front().second, false, true));
      uf.unite(gap_after(start), slot(s, L.front().second, false, false));
      for (std::size_t i = 0; i + 1 < L.size(); ++i) {
        uf.unite(slot(s, L[i].second, true, true), slot(s, L[i + 1].second, false, true));
        uf.unite(slot(s, L[i].second, true, false), slot(s, L[i + 1].second, false, false));
      }
      uf.unite(gap_after(end), slot(s, L.back().second, true, true));
      uf.unite(gap_before(end), slot(s, L.back().second, true, false));
    }
    // Classes to refined vertices.
    std::vector<std::uint32_t> vid(uf.parent.size(), kNone);
    for (std::size_t i = 0; i < order.size(); ++i) {
      const std::uint32_t r = uf.find(static_cast<std::uint32_t>(gap0 + i));
      if (vid[r] != kNone && vid[r] != gap_vertex[i]) {
        out.reason = "refinement: a refined vertex of coarse quad " + std::to_string(q.idx()) + " touches two boundary points (" +
                     std::to_string(vid[r]) + ", " + std::to_string(gap_vertex[i]) + ")";
        return out;
      }
      vid[r] = gap_vertex[i];
    }
    // Interior vertices: uv = mean of the crossing points around them.
    cu.assign(X.size(), 0);
    cv_.assign(X.size(), 0);
    for (std::size_t c = 0; c < X.size(); ++c) {
      cu[c] = X[c].u;
      cv_[c] = X[c].v;
    }
    std::vector<std::array<double, 3>> acc;  // per class root: Σu, Σv, count (interior only)
    std::vector<std::uint32_t> interior_index(uf.parent.size(), kNone);
    for (std::uint32_t c = 0; c < X.size(); ++c) {
      for (std::uint32_t k = 0; k < 4; ++k) {
        const std::uint32_t r = uf.find(corner0 + 4 * c + k);
        if (vid[r] != kNone && interior_index[r] == kNone) continue;
        if (interior_index[r] == kNone) {
          interior_index[r] = static_cast<std::uint32_t>(acc.size());
          acc.push_back({0, 0, 0});
        }
        acc[interior_index[r]][0] += cu[c];
        acc[interior_index[r]][1] += cv_[c];
        acc[interior_index[r]][2] += 1;
      }
    }
    const auto first_interior = static_cast<std::uint32_t>(poly.points.size());
    for (std::size_t r = 0; r < vid.size(); ++r) {
      if (interior_index[r] != kNone) vid[r] = first_interior + interior_index[r];
    }
    std::vector<std::array<std::uint32_t, 4>> quads(X.size());
    for (std::uint32_t c = 0; c < X.size(); ++c) {
      // Quadrants in ccw order: (+,+), (-,+), (-,-), (+,-) if sgn > 0, reversed otherwise.
      std::array<std::uint32_t, 4>& f = quads[c];
      f = {vid[uf.find(corner(c, 1, 1))], vid[uf.find(corner(c, -1, 1))], vid[uf.find(corner(c, -1, -1))],
           vid[uf.find(corner(c, 1, -1))]};
      if (X[c].sgn < 0) std::swap(f[1], f[3]);
      for (std::size_t i = 0; i < 4; ++i) {
        for (std::size_t j = i + 1; j < 4; ++j) {
          if (f[i] == f[j]) {
            out.reason = "layout: a refined quad in coarse quad " + std::to_string(q.idx()) + " repeats a vertex";
            return out;
          }
        }
      }
    }
    // Interior (u, v): relaxed towards the mean of their neighbours (Tutte's barycentric
    // embedding with the boundary fixed on the square, started from the picture's positions).
    std::vector<std::array<double, 2>> uv(acc.size());
    for (std::size_t i = 0; i < acc.size(); ++i) uv[i] = {acc[i][0] / acc[i][2], acc[i][1] / acc[i][2]};
    std::vector<std::uint32_t> nbr_start(acc.size() + 1, 0), nbr;
    for (const auto& f : quads) {
      for (std::size_t k = 0; k < 4; ++k) {
        if (f[k] >= first_interior) nbr_start[f[k] - first_interior + 1] += 2;
      }
    }
    for (std::size_t i = 0; i < acc.size(); ++i) nbr_start[i + 1] += nbr_start[i];
    nbr.resize(nbr_start.back());
    std::vector<std::uint32_t> fill(nbr_start.begin(), nbr_start.end() - 1);
    for (const auto& f : quads) {
      for (std::size_t k = 0; k < 4; ++k) {
        if (f[k] < first_interior) continue;
        const std::uint32_t i = f[k] - first_interior;
        nbr[fill[i]++] = f[(k + 1) % 4];
        nbr[fill[i]++] = f[(k + 3) % 4];
      }
    }
    std::vector<std::pair<std::uint32_t, std::array<double, 2>>> fixed;  // boundary vertices of this quad and their (u, v)
    for (std::size_t i = 0; i < gap_vertex.size(); ++i) fixed.push_back({gap_vertex[i], gap_uv[i]});
    std::sort(fixed.begin(), fixed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    auto fixed_uv = [&](std::uint32_t v) {
      const auto it = std::lower_bound(fixed.begin(), fixed.end(), v, [](const auto& a, std::uint32_t b) { return a.first < b; });
      return it->second;
    };
    std::vector<std::array<double, 2>> nbr_uv(nbr.size());  // boundary neighbours resolved once
    for (std::size_t k = 0; k < nbr.size(); ++k) {
      if (nbr[k] < first_interior) nbr_uv[k] = fixed_uv(nbr[k]);
    }
    auto uv_of = [&](std::uint32_t v) { return v >= first_interior ? uv[v - first_interior] : fixed_uv(v); };
    auto folded = [&] {  // a corner with an interior vertex is not strictly convex in (u, v)
      for (const auto& f : quads) {
        std::array<std::array<double, 2>, 4> w;
        for (std::size_t k = 0; k < 4; ++k) w[k] = uv_of(f[k]);
        for (std::size_t k = 0; k < 4; ++k) {
          if (f[(k + 3) % 4] < first_interior && f[k] < first_interior && f[(k + 1) % 4] < first_interior) continue;
          const auto &a = w[(k + 3) % 4], &b = w[k], &c = w[(k + 1) % 4];
          if ((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) <= 1e-14) return true;
        }
      }
      return false;
    };
    // Gauss-Seidel sweeps until no fold is left (checked every few sweeps), at most kRelax.
    constexpr int kRelax = 60, kCheck = 5;
    for (int it = 0; it < kRelax && (it % kCheck != 0 || folded()); ++it) {
      for (std::size_t i = 0; i < uv.size(); ++i) {
        double su = 0, sv = 0;
        for (std::uint32_t k = nbr_start[i]; k < nbr_start[i + 1]; ++k) {
          const auto& w = nbr[k] >= first_interior ? uv[nbr[k] - first_interior] : nbr_uv[k];
          su += w[0];
          sv += w[1];
        }
        const double inv = 1.0 / static_cast<double>(nbr_start[i + 1] - nbr_start[i]);
        uv[i] = {su * inv, sv * inv};
      }
    }
    std::array<Vec3, 4> P;
    for (int k = 0; k < 4; ++k) P[static_cast<std::size_t>(k)] = m.position(m.from(hs[k]));
    for (const auto& [u, v] : uv) {
      poly.points.push_back(P[0] * ((1 - u) * (1 - v)) + P[1] * (u * (1 - v)) + P[2] * (u * v) + P[3] * ((1 - u) * v));
    }
    for (const auto& f : quads) {
      poly.add_face({f[0], f[1], f[2], f[3]}, m.group(q));
      out.coarse_face.push_back(q);
    }
  }
  try {
    out.mesh = SurfaceMesh::from_poly(poly);
    out.mesh.validate();
  } catch (const std::exception& e) {
    out.reason = std::string("layout: the refined faces do not form a closed manifold surface: ") + e.what();
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace hexcycle::surface::detail
