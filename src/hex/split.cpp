#include "hex/split.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/topology.h"
#include "core/union_find.h"
#include "flow/planar_cut.h"

namespace hexcycle::hex {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

Vec3 face_centroid(const SurfaceMesh& m, FaceId f) {
  Vec3 c;
  const std::vector<VertexId> vs = m.face_vertices(f);
  for (VertexId v : vs) c += m.position(v);
  return c / static_cast<double>(vs.size());
}

// Dual adjacency in CSR form: the faces across the sides of each face, in boundary order.
struct DualGraph {
  std::vector<std::uint32_t> start, nbr;
};

DualGraph dual_graph(const SurfaceMesh& m) {
  DualGraph g;
  g.start.reserve(m.num_faces() + 1);
  g.start.push_back(0);
  for (FaceId f : m.faces()) {
    const HalfedgeId h0 = m.halfedge(f);
    HalfedgeId h = h0;
    do {
      g.nbr.push_back(m.face(SurfaceMesh::twin(h)).idx());
      h = m.next(h);
    } while (h != h0);
    g.start.push_back(static_cast<std::uint32_t>(g.nbr.size()));
  }
  return g;
}

// Breadth-first search from `sources` (in the given order) never entering a face with
// blocked[f]; returns the visiting order, and the distances in *dist if given.
std::vector<std::uint32_t> bfs(const DualGraph& g, const std::vector<std::uint32_t>& sources, const std::vector<char>& blocked,
                               std::vector<std::uint32_t>* dist = nullptr) {
  const std::size_t n = g.start.size() - 1;
  std::vector<std::uint32_t> d(n, kNone), order;
  order.reserve(n);
  for (std::uint32_t s : sources) {
    if (blocked[s] || d[s] != kNone) continue;
    d[s] = 0;
    order.push_back(s);
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::uint32_t f = order[i];
    for (std::uint32_t k = g.start[f]; k < g.start[f + 1]; ++k) {
      const std::uint32_t h = g.nbr[k];
      if (blocked[h] || d[h] != kNone) continue;
      d[h] = d[f] + 1;
      order.push_back(h);
    }
  }
  if (dist) *dist = std::move(d);
  return order;
}

// The halfedges with face on side 0 and twin on side 1, chained into one cycle starting at the
// smallest; empty with *why set if they do not form one simple cycle.
std::vector<HalfedgeId> boundary_cycle(const SurfaceMesh& m, const std::vector<std::uint8_t>& side, std::string* why) {
  std::vector<HalfedgeId> out_of(m.num_vertices());
  std::size_t count = 0;
  HalfedgeId first;
  for (HalfedgeId h : m.halfedges()) {
    if (side[m.face(h).idx()] != 0 || side[m.face(SurfaceMesh::twin(h)).idx()] != 1) continue;
    if (!first.valid()) first = h;
    ++count;
    const VertexId v = m.from(h);
    if (out_of[v.idx()].valid()) {
      *why = "the cycle is not simple: vertex " + std::to_string(v.idx()) + " is on it twice";
      return {};
    }
    out_of[v.idx()] = h;
  }
  if (count == 0) {
    *why = "side 0 or side 1 is empty";
    return {};
  }
  std::vector<HalfedgeId> cycle;
  HalfedgeId h = first;
  do {
    cycle.push_back(h);
    h = out_of[m.to(h).idx()];
  } while (h.valid() && h != first && cycle.size() <= count);
  if (cycle.size() != count) {
    *why = "the boundary of side 0 is " + std::to_string(count) + " edges but its cycle through halfedge " +
           std::to_string(first.idx()) + " has " + std::to_string(cycle.size()) + " (not separating along one cycle)";
    return {};
  }
  return cycle;
}

// Positions i (of C) with label(i) == label(i+1), cyclically.
std::vector<std::size_t> equal_neighbours(const ChordSet& chords, const std::vector<HalfedgeId>& cycle) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < cycle.size(); ++i) {
    const std::size_t j = (i + 1) % cycle.size();
    if (chords.edge_chord[SurfaceMesh::edge(cycle[i]).idx()] == chords.edge_chord[SurfaceMesh::edge(cycle[j]).idx()])
      out.push_back(i);
  }
  return out;
}

struct PairCut {
  std::vector<std::uint8_t> side;
  std::vector<HalfedgeId> cycle;
};

// §4.1 (iv), local exchange steps: while the smaller side holds fewer than `target` faces, the
// face of the larger side that is cheapest to move across C (its edges to its own side become
// cut, those to the other side not: Δ = caps of the first − caps of the second; ties by id) moves
// to the smaller side. Only moves that keep C one simple cycle are taken: the face's edges on the
// other side form one run, and its vertices between two of its own side's edges are not on C
// (so both sides stay discs). Faces with fixed[f] == 1 + side never move (D1 with its far side
// stays on side 0, D2's on side 1: condition iii). false if the target cannot be reached. O(F log F).
bool exchange_balance(const SurfaceMesh& m, const std::vector<std::int64_t>& caps, const std::vector<char>& fixed,
                      std::size_t target, std::vector<std::uint8_t>& side, SplitStats& stats) {
  const std::size_t nf = m.num_faces();
  std::size_t count[2] = {0, 0};
  for (std::uint8_t x : side) ++count[x];
  const std::uint8_t to = count[0] < count[1] ? 0 : 1, from = 1 - to;
  auto on_cycle = [&](VertexId v) {
    const HalfedgeId h0 = m.halfedge(v);
    HalfedgeId h = h0;
    do {
      if (side[m.face(h).idx()] != side[m.face(SurfaceMesh::twin(h)).idx()]) return true;
      h = m.rotate(h);
    } while (h != h0);
    return false;
  };
  // Δ of moving f, or nullopt if f may not move.
  auto move_cost = [&](std::uint32_t f) -> std::optional<std::int64_t> {
    if (side[f] != from || fixed[f] == 1 + from) return std::nullopt;
    std::vector<HalfedgeId> hs;
    const HalfedgeId h0 = m.halfedge(FaceId(f));
    HalfedgeId h = h0;
    do hs.push_back(h), h = m.next(h);
    while (h != h0);
    const std::size_t k = hs.size();
    std::vector<char> across(k);
    std::int64_t delta = 0;
    std::size_t runs = 0, n_across = 0;
    for (std::size_t i = 0; i < k; ++i) {
      across[i] = side[m.face(SurfaceMesh::twin(hs[i])).idx()] == to;
      n_across += across[i];
      delta += across[i] ? -caps[SurfaceMesh::edge(hs[i]).idx()] : caps[SurfaceMesh::edge(hs[i]).idx()];
    }
    if (n_across == 0 || n_across == k) return std::nullopt;
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t before = (i + k - 1) % k;
      runs += across[i] && !across[before];
      if (!across[i] && !across[before] && on_cycle(m.from(hs[i]))) return std::nullopt;
    }
    if (runs != 1) return std::nullopt;
    return delta;
  };
  using Item = std::pair<std::int64_t, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  auto offer = [&](std::uint32_t f) {
    if (const auto d = move_cost(f)) heap.push({*d, f});
  };
  for (std::uint32_t f = 0; f < nf; ++f) offer(f);
  while (count[to] < target) {
    if (heap.empty()) return false;
    const auto [d, f] = heap.top();
    heap.pop();
    const auto now = move_cost(f);
    if (!now) continue;
    if (*now != d) {
      heap.push({*now, f});
      continue;
    }
    side[f] = to;
    ++count[to];
    ++stats.exchanges;
    // Faces sharing a vertex with f may have become movable, or changed their Δ.
    for (VertexId v : m.face_vertices(FaceId(f))) {
      const HalfedgeId v0 = m.halfedge(v);
      HalfedgeId h = v0;
      do {
        offer(m.face(h).idx());
        h = m.rotate(h);
      } while (h != v0);
    }
  }
  return true;
}

// §4.1 (iii) for one chord pair: S0 is D1 and its side away from D2, T0 likewise; `order` is
// the breadth-first order from S0 that does not enter T0 (how S0 grows). The same for every cut
// of the pair. overlap: S0 and T0 share a face (the pair gives no separator).
struct PairSeeds {
  std::vector<char> s0, t0;
  std::vector<std::uint32_t> s0_list, t0_list, order;
  bool overlap = false;
};

PairSeeds pair_seeds(const SurfaceMesh& m, const DualGraph& g, const ChordSet& chords, std::uint32_t d1, std::uint32_t d2) {
  const std::size_t nf = m.num_faces();
  PairSeeds p;
  std::vector<char> in1(nf, 0), in2(nf, 0);
  std::vector<std::uint32_t> q1, q2;
  for (FaceId f : chords.chords[d1].quads) in1[f.idx()] = 1, q1.push_back(f.idx());
  for (FaceId f : chords.chords[d2].quads) in2[f.idx()] = 1, q2.push_back(f.idx());
  p.s0.assign(nf, 1);
  p.t0.assign(nf, 1);
  for (std::uint32_t f : bfs(g, q2, in1)) p.s0[f] = 0;
  for (std::uint32_t f : bfs(g, q1, in2)) p.t0[f] = 0;
  for (std::uint32_t f = 0; f < nf; ++f) {
    if (p.s0[f] && p.t0[f]) {
      p.overlap = true;
      return p;
    }
    if (p.s0[f]) p.s0_list.push_back(f);
    if (p.t0[f]) p.t0_list.push_back(f);
  }
  p.order = bfs(g, p.s0_list, p.t0);
  return p;
}

// §4.1 for one chord pair: forced sets, min cut, bond, re-cuts against equal neighbours.
std::optional<PairCut> cut_pair(const SurfaceMesh& m, const DualGraph& g, const flow::PlanarSeparator& separator,
                                const ChordSet& chords, std::vector<std::int64_t> caps, const PairSeeds& seeds, double fraction,
                                const SplitOptions& opt, SplitStats& stats) {
  const std::size_t nf = m.num_faces();
  if (seeds.overlap) return std::nullopt;
  const std::vector<char>&s0 = seeds.s0, &t0 = seeds.t0;
  const std::vector<std::uint32_t>&s0_list = seeds.s0_list, &t0_list = seeds.t0_list;
  const auto target = static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(nf)));
  if (s0_list.size() + target > nf || t0_list.size() + target > nf) return std::nullopt;
  std::vector<char> forced(nf, 0);  // 1 source, 2 sink
  std::vector<char> fixed(nf, 0);   // exchange balancing: 1 for S0, 2 for T0
  for (std::uint32_t f = 0; f < nf; ++f) fixed[f] = s0[f] ? 1 : t0[f] ? 2 : 0;
  if (opt.balance == SplitBalance::exchange) {
    forced = fixed;
  } else {
    const std::vector<std::uint32_t>& order = seeds.order;
    const std::size_t take = std::max(s0_list.size(), target);
    if (order.size() < take) return std::nullopt;
    for (std::size_t i = 0; i < take; ++i) forced[order[i]] = 1;
  }
  if (opt.balance == SplitBalance::grow) {
    std::vector<char> block(nf, 0);
    for (std::uint32_t f = 0; f < nf; ++f) block[f] = forced[f] == 1;
    std::vector<std::uint32_t> order = bfs(g, t0_list, block);
    const std::size_t take = std::max(t0_list.size(), target);
    if (order.size() < take) return std::nullopt;
    for (std::size_t i = 0; i < take; ++i) forced[order[i]] = 2;
  }
  // The planar separating cut between the faces forced to the source side (1) and to the sink
  // side (2); then the bond: the sink side's components other than the one holding the sink go
  // to the source side. Side 1 is the sink's.
  auto min_cut_side = [&](const std::vector<char>& forced_faces) {
    const flow::PlanarCut c = separator.cut(std::vector<std::uint8_t>(forced_faces.begin(), forced_faces.end()), caps);
    ++stats.flows;
    stats.flow_seconds += c.stats.seconds;
    std::vector<char> is_s(nf);
    std::uint32_t a_sink = kNone;
    for (std::uint32_t f = 0; f < nf; ++f) {
      is_s[f] = c.face_side[f] == 0 ? 1 : 0;
      if (forced_faces[f] == 2 && a_sink == kNone) a_sink = f;
    }
    std::vector<std::uint8_t> side(nf, 0);
    for (std::uint32_t f : bfs(g, {a_sink}, is_s)) side[f] = 1;
    return side;
  };
  for (std::size_t round = 0; round <= opt.max_recuts; ++round) {
    std::vector<std::uint8_t> side = min_cut_side(forced);
    if (opt.balance == SplitBalance::exchange) {
      if (!exchange_balance(m, caps, fixed, target, side, stats)) return std::nullopt;
      // The exchange steps leave a ragged cycle: the minimum cut of a band of
      // exchange_band faces either side of it straightens it, then exchange steps restore
      // the balance the straightening lost.
      if (opt.exchange_band > 0) {
        std::vector<std::uint32_t> near;
        for (EdgeId e : m.edges()) {
          const std::uint32_t a = m.face(SurfaceMesh::halfedge(e, 0)).idx(), b = m.face(SurfaceMesh::halfedge(e, 1)).idx();
          if (side[a] != side[b]) near.push_back(a), near.push_back(b);
        }
        std::vector<std::uint32_t> dist;
        bfs(g, near, std::vector<char>(nf, 0), &dist);
        std::vector<char> band_forced(nf, 0);
        for (std::uint32_t f = 0; f < nf; ++f)
          band_forced[f] = fixed[f] ? fixed[f] : dist[f] >= opt.exchange_band ? static_cast<char>(1 + side[f]) : 0;
        side = min_cut_side(band_forced);
        if (!exchange_balance(m, caps, fixed, target, side, stats)) return std::nullopt;
      }
    }
    std::string why;
    std::vector<HalfedgeId> cycle = boundary_cycle(m, side, &why);
    if (cycle.empty()) return std::nullopt;
    const std::vector<std::size_t> bad = equal_neighbours(chords, cycle);
    if (bad.empty() || round == opt.max_recuts) return PairCut{std::move(side), std::move(cycle)};
    ++stats.recuts;
    for (std::size_t i : bad) {
      for (std::size_t j : {i, (i + 1) % cycle.size()}) {
        std::int64_t& c = caps[SurfaceMesh::edge(cycle[j]).idx()];
        c = std::min<std::int64_t>(c * 8, std::int64_t{1} << 40);
      }
    }
  }
  return std::nullopt;  // max_recuts + 1 rounds always return above
}

}  // namespace

std::vector<double> separator_edge_costs(const SurfaceMesh& m, const SplitOptions& opt) {
  std::vector<Vec3> normal(m.num_faces()), centre(m.num_faces());
  for (FaceId f : m.faces()) normal[f.idx()] = face_normal(m, f), centre[f.idx()] = face_centroid(m, f);
  const double sharp = opt.sharp_angle_deg * std::acos(-1.0) / 180;
  std::vector<double> cost(m.num_edges());
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0);
    const std::uint32_t f = m.face(h).idx(), g = m.face(SurfaceMesh::twin(h)).idx();
    const double angle = std::acos(std::clamp(dot(normal[f], normal[g]), -1.0, 1.0));
    double w = 1;
    if (angle > sharp) {
      const bool convex = dot(centre[g] - centre[f], normal[f] - normal[g]) < 0;
      w = convex ? opt.convex_weight : opt.concave_weight;
    }
    cost[e.idx()] = norm(m.position(m.to(h)) - m.position(m.from(h))) * w;
  }
  return cost;
}

std::string check_separator(const SurfaceMesh& m, const ChordSet& chords, const Separator& sep) {
  if (sep.face_side.size() != m.num_faces())
    return "face_side has " + std::to_string(sep.face_side.size()) + " entries for " + std::to_string(m.num_faces()) + " faces";
  if (chords.edge_chord.size() != m.num_edges()) return "the chord set is not the surface's";
  if (const std::size_t bad = chords.self_intersecting(); bad > 0)
    return "the surface has " + std::to_string(bad) + " self-intersecting chords (cancel them first, §3.1)";
  for (std::size_t f = 0; f < sep.face_side.size(); ++f)
    if (sep.face_side[f] > 1) return "face_side of face " + std::to_string(f) + " is neither 0 nor 1";
  if (sep.cycle.size() < 4) return "the cycle has " + std::to_string(sep.cycle.size()) + " edges (at least 4 needed)";
  std::vector<char> seen(m.num_vertices(), 0);
  for (std::size_t i = 0; i < sep.cycle.size(); ++i) {
    const HalfedgeId h = sep.cycle[i];
    if (!h.valid() || h.idx() >= m.num_halfedges()) return "cycle[" + std::to_string(i) + "] is not a halfedge";
    if (sep.face_side[m.face(h).idx()] != 0 || sep.face_side[m.face(SurfaceMesh::twin(h)).idx()] != 1)
      return "cycle[" + std::to_string(i) + "] does not have side 0 on its left and side 1 on its right (not separating)";
    if (m.to(h) != m.from(sep.cycle[(i + 1) % sep.cycle.size()]))
      return "cycle[" + std::to_string(i) + "] and the next halfedge are not consecutive";
    if (seen[m.from(h).idx()]++) return "the cycle is not simple: vertex " + std::to_string(m.from(h).idx()) + " is on it twice";
  }
  std::size_t boundary = 0;
  for (HalfedgeId h : m.halfedges())
    boundary += sep.face_side[m.face(h).idx()] == 0 && sep.face_side[m.face(SurfaceMesh::twin(h)).idx()] == 1;
  if (boundary != sep.cycle.size())
    return "the boundary between the sides has " + std::to_string(boundary) + " edges, the cycle " +
           std::to_string(sep.cycle.size()) + " (the sides are not separated by the cycle alone)";
  std::vector<std::uint32_t> count(chords.chords.size(), 0);
  for (HalfedgeId h : sep.cycle) ++count[chords.edge_chord[SurfaceMesh::edge(h).idx()]];
  for (std::size_t c = 0; c < count.size(); ++c)
    if (count[c] % 2) return "chord " + std::to_string(c) + " crosses the cycle an odd number of times";
  return "";
}

std::vector<Separator> find_separators(const SurfaceMesh& m, const ChordSet& chords, const SplitOptions& opt, SplitStats& stats,
                                       std::size_t max_count) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nf = m.num_faces(), nc = chords.chords.size();
  if (chords.edge_chord.size() != m.num_edges() || chords.face_chords.size() != nf)
    throw std::invalid_argument("find_separator: the chord set is not the surface's");
  if (const std::size_t bad = chords.self_intersecting(); bad > 0)
    throw std::invalid_argument("find_separator: the surface has " + std::to_string(bad) +
                                " self-intersecting chords (cancel them first, §3.1)");
  std::vector<std::pair<double, Separator>> found;  // (score, separator) in the order met
  if (nc < 2 || nf < 8 || max_count == 0) return {};
  const std::vector<double> cost = separator_edge_costs(m, opt);
  double mean = 0;
  for (double c : cost) mean += c;
  mean /= static_cast<double>(cost.size());
  const double scale = mean > 0 ? 1000 / mean : 1;
  std::vector<std::int64_t> caps(cost.size());
  for (std::size_t e = 0; e < cost.size(); ++e) caps[e] = std::max<std::int64_t>(1, std::llround(cost[e] * scale));
  const DualGraph g = dual_graph(m);
  flow::PlanarGraph planar;
  planar.num_vertices = static_cast<std::uint32_t>(m.num_vertices());
  planar.num_faces = static_cast<std::uint32_t>(nf);
  for (HalfedgeId h : m.halfedges()) {
    planar.tail.push_back(m.from(h).idx());
    planar.next.push_back(m.next(h).idx());
    planar.face.push_back(m.face(h).idx());
  }
  planar.length = caps;
  const flow::PlanarSeparator separator(std::move(planar));
  const std::vector<char> none(nf, 0);
  auto chord_dist = [&](const std::vector<std::uint32_t>& d, std::uint32_t c) {
    std::uint32_t r = kNone;
    for (FaceId f : chords.chords[c].quads) r = std::min(r, d[f.idx()]);
    return r;
  };
  // Candidates: farthest-point sampling over chords (mean dual BFS distance of their quads),
  // seeded by the chord farthest from chord 0. Pairs of candidates without a common quad
  // (distance ≥ 1) are tried farthest first.
  const std::size_t want =
      std::min<std::size_t>(nc, 2 + static_cast<std::size_t>(std::ceil(std::sqrt(2.0 * static_cast<double>(opt.max_pairs)))));
  std::vector<std::uint32_t> mind(nf, kNone), cand;
  std::vector<std::vector<std::uint32_t>> cand_dist;
  auto bfs_from = [&](std::uint32_t c) {
    std::vector<std::uint32_t> src, dist;
    for (FaceId f : chords.chords[c].quads) src.push_back(f.idx());
    bfs(g, src, none, &dist);
    return dist;
  };
  // Farthest by mean distance of its quads (a chord crossing a candidate may still be far away).
  auto farthest = [&](const std::vector<std::uint32_t>& d) {
    std::uint32_t best_c = kNone;
    double far = 0;
    for (std::uint32_t c = 0; c < nc; ++c) {
      double sum = 0;
      for (FaceId f : chords.chords[c].quads) sum += d[f.idx()] == kNone ? 0 : d[f.idx()];
      const double x = sum / static_cast<double>(chords.chords[c].length());
      if (x > far) far = x, best_c = c;
    }
    return best_c;
  };
  for (std::uint32_t c = farthest(bfs_from(0)); c != kNone && cand.size() < want; c = farthest(mind)) {
    cand.push_back(c);
    cand_dist.push_back(bfs_from(c));
    for (std::size_t f = 0; f < nf; ++f) mind[f] = std::min(mind[f], cand_dist.back()[f]);
  }
  struct Pair {
    std::uint32_t dist, a, b;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < cand.size(); ++i)
    for (std::size_t j = i + 1; j < cand.size(); ++j) {
      const std::uint32_t d = chord_dist(cand_dist[i], cand[j]);
      if (d != kNone && d >= 1) pairs.push_back({d, cand[i], cand[j]});
    }
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.dist > y.dist; });
  if (pairs.size() > opt.max_pairs) pairs.resize(opt.max_pairs);
  for (const Pair& pr : pairs) {
    const std::uint32_t d1 = pr.a, d2 = pr.b;
    ++stats.pairs_tried;
    std::vector<double> fractions{opt.min_side_fraction};
    if (opt.tight_side_fraction > opt.min_side_fraction) fractions.push_back(opt.tight_side_fraction);
    bool any = false;
    std::vector<SplitOptions> ways{opt};
    if (opt.balance == SplitBalance::both) {
      ways = {opt, opt};
      ways[0].balance = SplitBalance::grow;
      ways[1].balance = SplitBalance::exchange;
    }
    const PairSeeds seeds = pair_seeds(m, g, chords, d1, d2);
    for (const SplitOptions& way : ways)
      for (double fraction : fractions) {
        std::optional<PairCut> cut = cut_pair(m, g, separator, chords, caps, seeds, fraction, way, stats);
        if (!cut) continue;
        any = true;
        Separator s;
        s.face_side = std::move(cut->side);
        s.cycle = std::move(cut->cycle);
        for (HalfedgeId h : s.cycle) s.cost += cost[SurfaceMesh::edge(h).idx()];
        for (std::uint8_t x : s.face_side) ++s.faces[x];
        s.chord[0] = d1;
        s.chord[1] = d2;
        const double imbalance =
            std::abs(static_cast<double>(s.faces[0]) - static_cast<double>(s.faces[1])) / static_cast<double>(nf);
        const double score = s.cost * (1 + opt.balance_weight * imbalance);
        const bool seen =
            std::any_of(found.begin(), found.end(), [&](const auto& f) { return f.second.face_side == s.face_side; });
        if (!seen) found.emplace_back(score, std::move(s));
      }
    if (!any) ++stats.rejected_pairs;
  }
  // Cheapest first; equal scores keep the order met (pairs farthest first), so results repeat.
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Separator> out;
  for (std::size_t k = 0; k < found.size() && k < max_count; ++k) out.push_back(std::move(found[k].second));
  stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::optional<Separator> find_separator(const SurfaceMesh& m, const ChordSet& chords, const SplitOptions& opt,
                                        SplitStats& stats) {
  std::vector<Separator> all = find_separators(m, chords, opt, stats, 1);
  if (all.empty()) return std::nullopt;
  return std::move(all.front());
}

// ---------------------------------------------------------------------------------- §4.2

namespace {

// The disc of Algorithm 1 in the orientation of part 1 (C = c_0 c_1 … counter-clockwise in the
// drawing, the disc on its left). Vertices: ≥ 0 the C vertex cycle[i]'s from (encoded as i), and
// the regions r encoded as kRegion + r.
constexpr std::uint32_t kRegion = 1u << 31;

struct Disc {
  std::vector<std::array<std::uint32_t, 4>> quads;
  std::uint32_t regions = 0;
  std::size_t corner_quads = 0;
};

// The inner disc: the dual of Algorithm 1's path arrangement for the inner cycle's labels.
// Returns the crossing quads (region codes, counter-clockwise) and, per inner edge t, the region
// of its start vertex b_t in *inner.
std::vector<std::array<std::uint32_t, 4>> arrangement(const std::vector<std::uint32_t>& label, std::vector<std::uint32_t>* inner,
                                                      std::uint32_t* regions) {
  const std::size_t m = label.size();
  // Pairing: each first unprocessed end with the next unprocessed end of its label.
  std::vector<std::uint32_t> partner(m, kNone), next_same(m, kNone),
      last(*std::max_element(label.begin(), label.end()) + 1, kNone);
  for (std::size_t i = m; i-- > 0;) next_same[i] = last[label[i]], last[label[i]] = static_cast<std::uint32_t>(i);
  std::vector<std::array<std::uint32_t, 2>> path;  // (start, end), in laying order
  std::vector<std::uint32_t> path_of(m, kNone);
  for (std::uint32_t v = 0; v < m; ++v) {
    if (partner[v] != kNone) continue;
    std::uint32_t w = next_same[v];
    while (w != kNone && partner[w] != kNone) w = next_same[w];
    if (w == kNone)
      throw std::logic_error("split check 'pairing' failed: label " + std::to_string(label[v]) + " has an odd count");
    partner[v] = w, partner[w] = v;
    path_of[v] = path_of[w] = static_cast<std::uint32_t>(path.size());
    path.push_back({v, w});
  }
  // Crossings: path P = (s, e) crosses each earlier path whose end lies in (s, e), in boundary
  // order, near that end; an earlier path's later crossings follow its own ones, in laying order.
  std::vector<std::array<std::uint32_t, 2>> cross_paths;  // (earlier, later)
  std::vector<std::vector<std::uint32_t>> early(path.size()), late(path.size());
  for (std::uint32_t p = 0; p < path.size(); ++p) {
    const auto [s, e] = path[p];
    for (std::uint32_t w = s + 1; w < e; ++w) {
      const std::uint32_t q = path_of[w];
      if (path[q][1] != w || path[q][0] > s) continue;
      const auto x = static_cast<std::uint32_t>(cross_paths.size());
      cross_paths.push_back({q, p});
      early[p].push_back(x);
      late[q].push_back(x);
    }
  }
  // Corners: crossing x has 4x+k between its outgoing directions k and k+1 (counter-clockwise:
  // 0 earlier forward, 1 later forward, 2 earlier back, 3 later back — the later path crosses
  // from the earlier one's right, where the earlier one's interval lies, to its left). End i has
  // a left corner (arc i-1..i) and a right corner (arc i..i+1) seen walking into the disc.
  const auto nx = static_cast<std::uint32_t>(cross_paths.size());
  const std::uint32_t base = 4 * nx;
  auto end_l = [&](std::uint32_t i) { return base + 2 * i; };
  auto end_r = [&](std::uint32_t i) { return base + 2 * i + 1; };
  UnionFind uf(base + 2 * m);
  for (std::uint32_t i = 0; i < m; ++i) uf.unite(end_r(i), end_l(static_cast<std::uint32_t>((i + 1) % m)));
  for (std::uint32_t p = 0; p < path.size(); ++p) {
    std::vector<std::uint32_t> nodes = early[p];
    nodes.insert(nodes.end(), late[p].begin(), late[p].end());
    auto fwd = [&](std::uint32_t x) { return cross_paths[x][0] == p ? 0u : 1u; };
    std::uint32_t left = end_l(path[p][0]), right = end_r(path[p][0]);
    for (std::uint32_t x : nodes) {
      const std::uint32_t back = fwd(x) + 2;
      uf.unite(left, 4 * x + (back + 3) % 4);
      uf.unite(right, 4 * x + back);
      left = 4 * x + fwd(x);
      right = 4 * x + (fwd(x) + 3) % 4;
    }
    uf.unite(left, end_r(path[p][1]));
    uf.unite(right, end_l(path[p][1]));
  }
  std::vector<std::uint32_t> region(base + 2 * m, kNone);
  *regions = 0;
  auto reg = [&](std::uint32_t corner) {
    std::uint32_t& r = region[uf.find(corner)];
    if (r == kNone) r = (*regions)++;
    return kRegion + r;
  };
  inner->clear();
  for (std::uint32_t i = 0; i < m; ++i) inner->push_back(reg(end_l(i)));  // b_0, b_1, … first
  std::vector<std::array<std::uint32_t, 4>> quads;
  for (std::uint32_t x = 0; x < nx; ++x) quads.push_back({reg(4 * x), reg(4 * x + 1), reg(4 * x + 2), reg(4 * x + 3)});
  return quads;
}

// The whole disc. Ring quad i is (c_i, c_{i+1}, b_{t+1}, b_t) for its inner edge t, labelled L_i.
// Neighbouring equal labels L_i == L_{i+1} get a corner quad K = (c_{i+1}, k2, x, k1) between
// ring quads i and i+1 (k1 = b_{t+1}, x = b_{t+2}, k2 = b_{t+3}), which breaks the outer cycle
// into arcs A_0 … A_{r-1} (A_j from the j-th corner quad to the next, counter-clockwise; r ≥ 2,
// one more corner quad opposite when only one is needed, else the single arc would pass its
// corner quad twice). K's inner edges carry A_j (right) and A_{j-1} (left), so the inner labels
// read L_i, A_j, A_{j-1}, L_{i+1}: no two neighbours are equal any more, and the paths of A_j,
// A_{j-1} (whose other ends are at other corner quads) cross the path of L_i.
Disc mesh_disc(const std::vector<std::uint32_t>& label) {
  const std::size_t m = label.size();
  const std::uint32_t arc0 = *std::max_element(label.begin(), label.end()) + 1;
  std::vector<char> corner(m, 0);  // corner quad after ring quad i
  std::size_t r = 0;
  for (std::size_t i = 0; i < m; ++i) r += corner[i] = label[i] == label[(i + 1) % m];
  if (r == 1) {
    const std::size_t i = static_cast<std::size_t>(std::find(corner.begin(), corner.end(), 1) - corner.begin());
    corner[(i + m / 2) % m] = 1;
    r = 2;
  }
  std::vector<std::uint32_t> inner_label, ring_edge(m);
  std::uint32_t j = 0;
  for (std::size_t i = 0; i < m; ++i) {
    ring_edge[i] = static_cast<std::uint32_t>(inner_label.size());
    inner_label.push_back(label[i]);
    if (!corner[i]) continue;
    inner_label.push_back(arc0 + j);
    inner_label.push_back(arc0 + static_cast<std::uint32_t>((j + r - 1) % r));
    ++j;
  }
  Disc d;
  std::vector<std::uint32_t> b;
  std::vector<std::array<std::uint32_t, 4>> crossings = arrangement(inner_label, &b, &d.regions);
  const std::size_t mi = inner_label.size();
  for (std::uint32_t i = 0; i < m; ++i) {
    const auto next = static_cast<std::uint32_t>((i + 1) % m);
    const std::size_t t = ring_edge[i];
    d.quads.push_back({i, next, b[(t + 1) % mi], b[t]});
    if (corner[i]) {
      d.quads.push_back({next, b[(t + 3) % mi], b[(t + 2) % mi], b[(t + 1) % mi]});
      ++d.corner_quads;
    }
  }
  d.quads.insert(d.quads.end(), crossings.begin(), crossings.end());
  return d;
}

// Uniform-Laplacian harmonic positions of the free vertices (conjugate gradients per coordinate).
std::size_t harmonic(const std::vector<std::vector<std::uint32_t>>& nbr, std::size_t nfree, std::vector<Vec3>& pos) {
  // Unknowns 0..nfree-1; vertices ≥ nfree are fixed.
  std::vector<Vec3> b(nfree), x(nfree), r(nfree), p(nfree), ap(nfree);
  for (std::size_t v = 0; v < nfree; ++v)
    for (std::uint32_t u : nbr[v])
      if (u >= nfree) b[v] += pos[u];
  auto apply = [&](const std::vector<Vec3>& in, std::vector<Vec3>& out) {
    for (std::size_t v = 0; v < nfree; ++v) {
      Vec3 s = in[v] * static_cast<double>(nbr[v].size());
      for (std::uint32_t u : nbr[v])
        if (u < nfree) s -= in[u];
      out[v] = s;
    }
  };
  for (std::size_t v = 0; v < nfree; ++v) x[v] = pos[v];
  apply(x, ap);
  Vec3 rr, bb;
  for (std::size_t v = 0; v < nfree; ++v) {
    r[v] = b[v] - ap[v], p[v] = r[v];
    rr += {r[v].x * r[v].x, r[v].y * r[v].y, r[v].z * r[v].z};
    bb += {b[v].x * b[v].x, b[v].y * b[v].y, b[v].z * b[v].z};
  }
  const double tol = 1e-24 * std::max(1e-300, bb.x + bb.y + bb.z);
  std::size_t it = 0;
  for (; it < 20 * nfree + 100 && rr.x + rr.y + rr.z > tol; ++it) {
    apply(p, ap);
    Vec3 pap;
    for (std::size_t v = 0; v < nfree; ++v) pap += {p[v].x * ap[v].x, p[v].y * ap[v].y, p[v].z * ap[v].z};
    const Vec3 alpha{pap.x > 0 ? rr.x / pap.x : 0, pap.y > 0 ? rr.y / pap.y : 0, pap.z > 0 ? rr.z / pap.z : 0};
    Vec3 rr2;
    for (std::size_t v = 0; v < nfree; ++v) {
      x[v] += {alpha.x * p[v].x, alpha.y * p[v].y, alpha.z * p[v].z};
      r[v] -= {alpha.x * ap[v].x, alpha.y * ap[v].y, alpha.z * ap[v].z};
      rr2 += {r[v].x * r[v].x, r[v].y * r[v].y, r[v].z * r[v].z};
    }
    const Vec3 beta{rr.x > 0 ? rr2.x / rr.x : 0, rr.y > 0 ? rr2.y / rr.y : 0, rr.z > 0 ? rr2.z / rr.z : 0};
    for (std::size_t v = 0; v < nfree; ++v) p[v] = r[v] + Vec3{beta.x * p[v].x, beta.y * p[v].y, beta.z * p[v].z};
    rr = rr2;
  }
  for (std::size_t v = 0; v < nfree; ++v) pos[v] = x[v];
  return it;
}

[[noreturn]] void fail(const std::string& check, const std::string& what) {
  throw std::logic_error("split check '" + check + "' failed: " + what);
}

void check_parts(const SplitParts& s, const std::vector<std::uint32_t>& cycle_global, const std::vector<std::uint8_t>& face_side,
                 std::size_t disc_quads) {
  std::vector<std::uint32_t> covered(face_side.size(), 0);
  std::vector<std::vector<std::uint32_t>> disc[2];
  for (int k = 0; k < 2; ++k) {
    const SurfaceMesh& p = s.part[k];
    const std::string who = "part " + std::to_string(k) + ": ";
    try {
      p.validate();
    } catch (const std::exception& e) {
      fail("manifold", who + e.what());
    }
    if (!p.is_quad_mesh()) fail("manifold", who + "not all quads");
    if (!is_connected(p) || genus(p) != 0) fail("genus", who + "genus " + std::to_string(genus(p)) + " or not connected");
    if (auto why = find_non_simple(p)) fail("simple", who + *why);
    if (auto why = find_3connectivity_violation(p)) fail("3-connected", who + *why);
    const ChordSet cs = compute_chords(p);
    if (cs.self_intersecting() != 0) fail("chords", who + std::to_string(cs.self_intersecting()) + " self-intersecting chords");
    // Every edge of C is an edge of the part.
    std::vector<std::uint32_t> local(s.global[k].size() + 1 + *std::max_element(s.global[k].begin(), s.global[k].end()), kNone);
    for (std::uint32_t v = 0; v < s.global[k].size(); ++v) local[s.global[k][v]] = v;
    for (std::size_t i = 0; i < cycle_global.size(); ++i) {
      const std::uint32_t a = local[cycle_global[i]], b = local[cycle_global[(i + 1) % cycle_global.size()]];
      bool found = false;
      if (a != kNone && b != kNone) {
        const HalfedgeId h0 = p.halfedge(VertexId(a));
        HalfedgeId h = h0;
        do {
          found = found || p.to(h).idx() == b;
          h = p.rotate(h);
        } while (h != h0);
      }
      if (!found) fail("cycle edges", who + "edge " + std::to_string(i) + " of C is missing");
    }
    if (s.input_face[k].size() != p.num_faces()) fail("partition", who + "input_face has the wrong size");
    for (FaceId f : p.faces()) {
      const std::uint32_t in = s.input_face[k][f.idx()];
      if (in == kNone) {
        std::vector<std::uint32_t> vs;
        for (VertexId v : p.face_vertices(f)) vs.push_back(s.global[k][v.idx()]);
        disc[k].push_back(std::move(vs));
      } else {
        if (in >= face_side.size() || face_side[in] != k)
          fail("partition", who + "face " + std::to_string(f.idx()) + " is from the other side");
        ++covered[in];
      }
    }
  }
  for (std::size_t f = 0; f < covered.size(); ++f)
    if (covered[f] != 1) fail("partition", "input face " + std::to_string(f) + " is in " + std::to_string(covered[f]) + " parts");
  if (disc[0].size() != disc_quads || disc[1].size() != disc_quads) fail("disc", "the parts do not hold all disc quads");
  for (std::size_t j = 0; j < disc_quads; ++j) {
    std::vector<std::uint32_t> a = disc[0][j], b = disc[1][j];
    std::reverse(a.begin(), a.end());
    bool same = false;
    for (std::size_t r = 0; r < a.size() && !same; ++r) {
      same = a == b;
      std::rotate(a.begin(), a.begin() + 1, a.end());
    }
    if (!same) fail("disc", "disc quad " + std::to_string(j) + " is not the same quad reversed in both parts");
  }
}

}  // namespace

DiscMesh algorithm1_disc(const std::vector<std::uint32_t>& label, const std::vector<Vec3>& boundary) {
  const std::size_t len = label.size();
  if (boundary.size() != len || len < 2) throw std::invalid_argument("algorithm1_disc: sizes disagree or fewer than 2 edges");
  {
    std::vector<std::uint32_t> sorted = label;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 0; i < len;) {
      std::size_t j = i;
      while (j < len && sorted[j] == sorted[i]) ++j;
      if ((j - i) % 2 != 0)
        throw std::invalid_argument("algorithm1_disc: label " + std::to_string(sorted[i]) + " occurs an odd number of times");
      i = j;
    }
  }
  const Disc disc = mesh_disc(label);
  DiscMesh out;
  out.interior = disc.regions;
  out.corner_quads = disc.corner_quads;
  auto local = [&](std::uint32_t code) { return code >= kRegion ? static_cast<std::uint32_t>(len + (code - kRegion)) : code; };
  for (const auto& q : disc.quads) out.quads.push_back({local(q[0]), local(q[1]), local(q[2]), local(q[3])});
  // Harmonic positions: unknowns are the interior vertices (0..R-1 here), the boundary fixed (R..R+len-1).
  const std::size_t nr = disc.regions;
  std::vector<std::vector<std::uint32_t>> nbr(nr + len);
  auto unknown = [&](std::uint32_t v) {
    return v >= len ? v - static_cast<std::uint32_t>(len) : static_cast<std::uint32_t>(nr + v);
  };
  for (const auto& q : out.quads)
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t a = unknown(q[k]), b = unknown(q[(k + 1) % 4]);
      nbr[a].push_back(b), nbr[b].push_back(a);
    }
  for (auto& l : nbr) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  // Every disc vertex needs three neighbours. Two arcs leaving a corner quad can cross at once
  // (tests/data/hex/degenerate_disc.obj), which leaves the corner quad's inner vertex with two:
  // a surface holding the disc would not be 3-connected.
  for (std::size_t r = 0; r < nr; ++r) {
    if (nbr[r].size() < 3) {
      throw DegenerateDisc("disc vertex " + std::to_string(r) + " has " + std::to_string(nbr[r].size()) + " neighbours");
    }
  }
  std::vector<Vec3> pos(nr + len);
  Vec3 centre;
  for (std::size_t i = 0; i < len; ++i) pos[nr + i] = boundary[i], centre += boundary[i];
  for (std::size_t r = 0; r < nr; ++r) pos[r] = centre / static_cast<double>(len);
  out.harmonic_iterations = harmonic(nbr, nr, pos);
  out.interior_positions.assign(pos.begin(), pos.begin() + static_cast<std::ptrdiff_t>(nr));
  return out;
}

SplitParts split_along(const SurfaceMesh& m, const ChordSet& chords, const Separator& sep) {
  if (std::string why = check_separator(m, chords, sep); !why.empty()) throw std::invalid_argument("split_along: " + why);
  const std::size_t n = m.num_vertices(), len = sep.cycle.size();
  std::vector<std::uint32_t> label(len), cycle_global(len);
  std::vector<Vec3> boundary(len);
  for (std::size_t i = 0; i < len; ++i) {
    label[i] = chords.edge_chord[SurfaceMesh::edge(sep.cycle[i]).idx()];
    cycle_global[i] = m.from(sep.cycle[i]).idx();
    boundary[i] = m.position(VertexId(cycle_global[i]));
  }
  const DiscMesh disc = algorithm1_disc(label, boundary);
  SplitParts s;
  s.disc_points = disc.interior;
  s.disc_quads = disc.quads.size();
  s.corner_quads = disc.corner_quads;
  s.harmonic_iterations = disc.harmonic_iterations;
  s.disc_positions = disc.interior_positions;
  auto global = [&](std::uint32_t v) { return v >= len ? static_cast<std::uint32_t>(n + (v - len)) : cycle_global[v]; };
  for (int k = 0; k < 2; ++k) {
    std::vector<std::uint32_t> to_local(n + disc.interior, kNone);
    std::vector<std::vector<std::uint32_t>> faces;
    for (FaceId f : m.faces()) {
      if (sep.face_side[f.idx()] != k) continue;
      std::vector<std::uint32_t> vs;
      for (VertexId v : m.face_vertices(f)) vs.push_back(v.idx());
      faces.push_back(std::move(vs));
      s.input_face[k].push_back(f.idx());
    }
    for (const auto& q : disc.quads) {
      std::vector<std::uint32_t> vs;
      for (std::uint32_t v : q) vs.push_back(global(v));
      if (k == 0) std::reverse(vs.begin(), vs.end());
      faces.push_back(std::move(vs));
      s.input_face[k].push_back(kNone);
    }
    for (const auto& f : faces)
      for (std::uint32_t v : f) to_local[v] = 0;
    PolyMesh poly;
    for (std::uint32_t v = 0; v < to_local.size(); ++v) {
      if (to_local[v] == kNone) continue;
      to_local[v] = static_cast<std::uint32_t>(s.global[k].size());
      s.global[k].push_back(v);
      poly.points.push_back(v < n ? m.position(VertexId(v)) : s.disc_positions[v - n]);
    }
    for (std::size_t j = 0; j < faces.size(); ++j) {
      for (std::uint32_t& v : faces[j]) v = to_local[v];
      const std::uint32_t in = s.input_face[k][j];
      poly.add_face(faces[j], in == kNone ? 0 : m.group(FaceId(in)));
    }
    try {
      s.part[k] = SurfaceMesh::from_poly(poly);
    } catch (const std::exception& e) {
      fail("manifold", "part " + std::to_string(k) + ": " + e.what());
    }
  }
  check_parts(s, cycle_global, sep.face_side, disc.quads.size());
  return s;
}

Renumbered renumber_part(const SurfaceMesh& part, const std::vector<std::uint32_t>& global) {
  std::vector<std::uint32_t> order(part.num_vertices());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return global[a] < global[b]; });
  std::vector<std::uint32_t> id(order.size());
  for (std::uint32_t k = 0; k < order.size(); ++k) id[order[k]] = k;
  const PolyMesh p = part.to_poly();
  PolyMesh q;
  for (std::uint32_t v : order) q.points.push_back(p.points[v]);
  for (std::size_t f = 0; f < p.num_faces(); ++f) {
    std::vector<std::uint32_t> fv;
    for (std::uint32_t v : p.face(f)) fv.push_back(id[v]);
    q.add_face(fv, p.face_group[f]);
  }
  Renumbered r{SurfaceMesh::from_poly(q), {}};
  for (std::uint32_t v : order) r.parent.push_back(global[v]);
  return r;
}

}  // namespace hexcycle::hex
