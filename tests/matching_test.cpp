// Tests for the b-matching solver: brute force on tiny random instances, structured cases with
// known optima, refinement-model instances on box-surface dual graphs. Every optimal solution is
// checked with verify() (primal feasibility and the dual certificate).
#include <doctest/doctest.h>
#include <pthread.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <queue>
#include <random>
#include <stdexcept>
#include <vector>

#include "matching/bmatching.h"

using namespace hexcycle::matching;

namespace {

constexpr std::int64_t kNoSol = std::numeric_limits<std::int64_t>::max();

// Exact minimum of sum C_e(x_e) by enumeration (costs scaled by lcm so they are integers: we
// compare doubles with a tolerance instead; the instances use integer slopes or small ones).
double brute_force(const Problem& p, bool& feasible) {
  const std::size_t m = p.edges.size();
  std::vector<std::int64_t> x(m);
  for (std::size_t e = 0; e < m; ++e) x[e] = p.edges[e].lower;
  double best = std::numeric_limits<double>::infinity();
  feasible = false;
  for (;;) {
    std::vector<std::int64_t> deg(p.num_nodes, 0);
    for (std::size_t e = 0; e < m; ++e) {
      deg[p.edges[e].u] += x[e];
      deg[p.edges[e].v] += x[e];
    }
    if (deg == p.b) {
      double c = 0;
      for (std::size_t e = 0; e < m; ++e) c += edge_cost(p.edges[e], x[e]);
      feasible = true;
      best = std::min(best, c);
    }
    std::size_t i = 0;
    while (i < m && x[i] == p.edges[i].upper) {
      x[i] = p.edges[i].lower;
      ++i;
    }
    if (i == m) break;
    ++x[i];
  }
  return best;
}

Problem random_tiny(std::mt19937& rng, bool integer_slopes) {
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  Problem p;
  p.num_nodes = static_cast<std::uint32_t>(uni(1, 6));
  const int m = uni(0, 8);
  for (int i = 0; i < m; ++i) {
    Edge e;
    e.u = static_cast<std::uint32_t>(uni(0, static_cast<int>(p.num_nodes) - 1));
    e.v = uni(0, 3) == 0 ? e.u : static_cast<std::uint32_t>(uni(0, static_cast<int>(p.num_nodes) - 1));
    e.lower = uni(0, 3) == 0 ? uni(1, 2) : 0;
    e.upper = e.lower + uni(0, 3);
    if (uni(0, 4) > 0 && e.upper > e.lower) {
      std::vector<int> slopes;
      for (std::int64_t k = e.lower; k < e.upper; ++k) slopes.push_back(uni(-6, 6));
      std::sort(slopes.begin(), slopes.end());
      std::int64_t c = uni(-5, 5);
      std::vector<CostPoint> pts{{e.lower, c}};
      for (std::size_t k = 0; k < slopes.size(); ++k) {
        c += slopes[k];
        pts.push_back({e.lower + static_cast<std::int64_t>(k) + 1, c});
      }
      if (!integer_slopes && pts.size() > 2 && uni(0, 1) == 0) pts.erase(pts.begin() + 1);
      e.cost = pts;
    }
    p.edges.push_back(e);
  }
  p.b.assign(p.num_nodes, 0);
  if (uni(0, 3) > 0) {  // b from a random x: feasible for the bounds, parity consistent
    for (const Edge& e : p.edges) {
      const std::int64_t xv = uni(static_cast<int>(e.lower), static_cast<int>(e.upper));
      p.b[e.u] += xv;
      p.b[e.v] += xv;
    }
    if (uni(0, 5) == 0) p.b[static_cast<std::size_t>(uni(0, static_cast<int>(p.num_nodes) - 1))] += uni(1, 2);
  } else {
    for (auto& bv : p.b) bv = uni(0, 5);
  }
  return p;
}

void check_against_brute_force(const Problem& p, const Options& opt) {
  bool feasible;
  const double best = brute_force(p, feasible);
  Solution s;
  REQUIRE_NOTHROW(s = solve_bmatching(p, opt));
  REQUIRE((s.status == Status::Optimal) == feasible);
  if (!feasible) {
    CHECK(!s.infeasibility_reason.empty());
    return;
  }
  CHECK(s.cost_value == doctest::Approx(best));
  const VerifyResult v = verify(p, s);
  INFO(v.message);
  CHECK(v.ok);
}

}  // namespace

TEST_CASE("tiny random instances agree with brute force") {
  std::mt19937 rng(12345);
  int infeasible = 0;
  for (int it = 0; it < 1500; ++it) {
    const Problem p = random_tiny(rng, it % 2 == 0);
    CAPTURE(it);
    for (bool js : {true, false}) {
      Options opt;
      opt.jumpstart = js;
      opt.check_invariants = true;
      CAPTURE(js);
      check_against_brute_force(p, opt);
    }
    bool f;
    brute_force(p, f);
    infeasible += f ? 0 : 1;
  }
  CHECK(infeasible > 50);
}

TEST_CASE("cold start exercises blossoms, nesting and expansion") {
  std::mt19937 rng(999);
  std::size_t formed = 0, expanded = 0, final_blossoms = 0, nested = 0;
  for (int it = 0; it < 1500; ++it) {
    const Problem p = random_tiny(rng, true);
    Options opt;
    opt.jumpstart = false;
    const Solution s = solve_bmatching(p, opt);
    formed += s.stats.blossoms_formed;
    expanded += s.stats.blossoms_expanded;
    final_blossoms += s.blossoms.size();
    for (std::size_t i = 0; i < s.blossoms.size(); ++i)
      for (std::size_t j = 0; j < s.blossoms.size(); ++j)
        if (i != j && s.blossoms[i].nodes.size() < s.blossoms[j].nodes.size() &&
            std::includes(s.blossoms[j].nodes.begin(), s.blossoms[j].nodes.end(), s.blossoms[i].nodes.begin(),
                          s.blossoms[i].nodes.end()))
          ++nested;
  }
  CHECK(formed > 100);
  CHECK(expanded > 0);
  CHECK(final_blossoms > 50);
  CHECK(nested > 0);
}

TEST_CASE("medium random instances verify") {
  std::mt19937 rng(4242);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::size_t formed = 0, exp = 0, fb = 0, feas = 0;
  for (int it = 0; it < 400; ++it) {
    Problem p;
    p.num_nodes = static_cast<std::uint32_t>(uni(2, 40));
    const int m = uni(1, 3 * static_cast<int>(p.num_nodes));
    for (int i = 0; i < m; ++i) {
      Edge e;
      e.u = static_cast<std::uint32_t>(uni(0, static_cast<int>(p.num_nodes) - 1));
      e.v = uni(0, 4) == 0 ? e.u : static_cast<std::uint32_t>(uni(0, static_cast<int>(p.num_nodes) - 1));
      e.lower = uni(0, 2) == 0 ? uni(0, 2) : 0;
      e.upper = e.lower + uni(0, 6);
      if (e.upper > e.lower) {
        std::vector<int> slopes;
        for (std::int64_t k = e.lower; k < e.upper; ++k) slopes.push_back(uni(-20, 20));
        std::sort(slopes.begin(), slopes.end());
        std::int64_t c = 0;
        e.cost.push_back({e.lower, c});
        for (std::size_t k = 0; k < slopes.size(); ++k) {
          c += slopes[k];
          e.cost.push_back({e.lower + static_cast<std::int64_t>(k) + 1, c});
        }
      }
      p.edges.push_back(e);
    }
    p.b.assign(p.num_nodes, 0);
    for (const Edge& e : p.edges) {
      const std::int64_t xv = uni(static_cast<int>(e.lower), static_cast<int>(e.upper));
      p.b[e.u] += xv;
      p.b[e.v] += xv;
    }
    if (uni(0, 3) == 0) p.b[0] += 1;
    CAPTURE(it);
    for (bool js : {true, false}) {
      Options opt;
      opt.jumpstart = js;
      opt.check_invariants = true;
      Solution s;
      REQUIRE_NOTHROW(s = solve_bmatching(p, opt));
      if (s.status == Status::Optimal) {
        ++feas;
        const VerifyResult v = verify(p, s);
        INFO(v.message);
        CHECK(v.ok);
      }
      formed += s.stats.blossoms_formed;
      exp += s.stats.blossoms_expanded;
      fb += s.stats.final_blossoms;
    }
  }
  CHECK(feas > 400);
  CHECK(formed > 0);
  CHECK(exp > 0);
  CHECK(fb > 0);
}

namespace {

Edge plain(std::uint32_t u, std::uint32_t v, std::int64_t lo, std::int64_t up, std::vector<CostPoint> c = {}) {
  return Edge{u, v, lo, up, std::move(c)};
}

Solution solve_checked(const Problem& p, bool invariants = true) {
  Options opt;
  opt.check_invariants = invariants;
  const Solution s = solve_bmatching(p, opt);
  if (s.status == Status::Optimal) {
    const VerifyResult v = verify(p, s);
    INFO(v.message);
    CHECK(v.ok);
  }
  return s;
}

// Successive shortest paths (Bellman-Ford) min-cost flow for bipartite b-matching: left nodes
// supply b, right nodes demand b; unit-slope arcs per piece. Returns kNoSol if infeasible.
std::int64_t bipartite_mcf(const Problem& p, const std::vector<bool>& left) {
  struct Arc {
    int to;
    std::int64_t cap, cost;
  };
  const int n = static_cast<int>(p.num_nodes) + 2, s = n - 2, t = n - 1;
  std::vector<Arc> arcs;
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  auto add = [&](int a, int b, std::int64_t cap, std::int64_t cost) {
    adj[static_cast<std::size_t>(a)].push_back(static_cast<int>(arcs.size()));
    arcs.push_back({b, cap, cost});
    adj[static_cast<std::size_t>(b)].push_back(static_cast<int>(arcs.size()));
    arcs.push_back({a, 0, -cost});
  };
  std::int64_t base = 0, need = 0;
  for (std::uint32_t v = 0; v < p.num_nodes; ++v) {
    if (left[v]) add(s, static_cast<int>(v), p.b[v], 0);
    else add(static_cast<int>(v), t, p.b[v], 0);
  }
  std::vector<std::int64_t> shift(p.num_nodes, 0);
  for (const Edge& e : p.edges) {
    const int a = static_cast<int>(left[e.u] ? e.u : e.v), b = static_cast<int>(left[e.u] ? e.v : e.u);
    base += static_cast<std::int64_t>(edge_cost(e, e.lower));
    shift[e.u] += e.lower;
    shift[e.v] += e.lower;
    for (std::int64_t x = e.lower; x < e.upper; ++x)
      add(a, b, 1, static_cast<std::int64_t>(edge_cost(e, x + 1) - edge_cost(e, x)));
  }
  // lower bounds reduce the supplies and demands (arc 2 v is node v's source or sink arc)
  {
    std::size_t k = 0;
    need = 0;
    for (std::uint32_t v = 0; v < p.num_nodes; ++v, k += 2) {
      const std::int64_t r = p.b[v] - shift[v];
      if (r < 0) return kNoSol;
      arcs[k].cap = r;
      if (left[v]) need += r;
    }
  }
  std::int64_t flow = 0, cost = 0;
  for (;;) {
    std::vector<std::int64_t> dist(static_cast<std::size_t>(n), std::numeric_limits<std::int64_t>::max() / 4);
    std::vector<int> pre(static_cast<std::size_t>(n), -1);
    dist[static_cast<std::size_t>(s)] = 0;
    for (int round = 0; round < n; ++round) {
      bool ch = false;
      for (int v = 0; v < n; ++v) {
        if (dist[static_cast<std::size_t>(v)] >= std::numeric_limits<std::int64_t>::max() / 4) continue;
        for (int id : adj[static_cast<std::size_t>(v)]) {
          const Arc& a = arcs[static_cast<std::size_t>(id)];
          if (a.cap > 0 && dist[static_cast<std::size_t>(v)] + a.cost < dist[static_cast<std::size_t>(a.to)]) {
            dist[static_cast<std::size_t>(a.to)] = dist[static_cast<std::size_t>(v)] + a.cost;
            pre[static_cast<std::size_t>(a.to)] = id;
            ch = true;
          }
        }
      }
      if (!ch) break;
    }
    if (pre[static_cast<std::size_t>(t)] < 0) break;
    for (int v = t; v != s;) {
      const int id = pre[static_cast<std::size_t>(v)];
      arcs[static_cast<std::size_t>(id)].cap -= 1;
      arcs[static_cast<std::size_t>(id ^ 1)].cap += 1;
      cost += arcs[static_cast<std::size_t>(id)].cost;
      v = arcs[static_cast<std::size_t>(id ^ 1)].to;
    }
    ++flow;
  }
  if (flow != need) return kNoSol;
  for (std::uint32_t v = 0; v < p.num_nodes; ++v)
    if (!left[v] && arcs[2 * v].cap != 0) return kNoSol;
  return base + cost;
}

// Dual graph of the surface of an a x b x c box of unit quads (4-regular, one node per quad).
std::vector<std::pair<std::uint32_t, std::uint32_t>> box_dual(int a, int b, int c, std::uint32_t& nodes) {
  const int dim[3] = {a, b, c};
  std::map<std::pair<std::array<int, 3>, std::array<int, 3>>, std::uint32_t> first;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  nodes = 0;
  for (int d = 0; d < 3; ++d) {
    const int p = (d + 1) % 3, q = (d + 2) % 3;
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < dim[p]; ++i)
        for (int j = 0; j < dim[q]; ++j) {
          const std::uint32_t quad = nodes++;
          std::array<std::array<int, 3>, 4> cr{};
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            cr[static_cast<std::size_t>(k)][static_cast<std::size_t>(d)] = side * dim[d];
            cr[static_cast<std::size_t>(k)][static_cast<std::size_t>(p)] = i + di[k];
            cr[static_cast<std::size_t>(k)][static_cast<std::size_t>(q)] = j + dj[k];
          }
          for (std::size_t k = 0; k < 4; ++k) {
            auto e = std::minmax(cr[k], cr[(k + 1) % 4]);
            auto [it, fresh] = first.emplace(std::make_pair(e.first, e.second), quad);
            if (!fresh) edges.push_back({it->second, quad});
          }
        }
  }
  return edges;
}

// §3.2.1 refinement instance: lower 1, w |x - t| around target t, upper 2t + 2, a free loop per
// node with upper = sum of incident uppers, b = that sum rounded up to even.
Problem refinement(std::uint32_t nodes, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges, std::mt19937& rng,
                   std::vector<std::int64_t>& target, std::vector<std::int64_t>& weight) {
  Problem p;
  p.num_nodes = nodes;
  std::vector<std::int64_t> up(nodes, 0);
  std::uniform_int_distribution<int> tg(1, 16), wt(1, 3);
  for (auto [u, v] : edges) {
    const std::int64_t t = tg(rng), w = wt(rng), hi = 2 * t + 2;
    target.push_back(t);
    weight.push_back(w);
    std::vector<CostPoint> c = t > 1 ? std::vector<CostPoint>{{1, w * (t - 1)}, {t, 0}, {hi, w * (hi - t)}}
                                     : std::vector<CostPoint>{{1, 0}, {hi, w * (hi - 1)}};
    p.edges.push_back(plain(u, v, 1, hi, c));
    up[u] += hi;
    up[v] += hi;
  }
  p.b.resize(nodes);
  for (std::uint32_t v = 0; v < nodes; ++v) {
    p.b[v] = up[v] + (up[v] & 1);
    p.edges.push_back(plain(v, v, 0, up[v]));
  }
  return p;
}

// Independent check: only parities bind, so the optimum is a minimum-weight T-join (T = nodes
// whose target degree has the wrong parity; each edge flips at cost w). Brute force.
std::int64_t tjoin_brute(std::uint32_t nodes, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges, const Problem& p,
                         const std::vector<std::int64_t>& target, const std::vector<std::int64_t>& w) {
  std::vector<int> odd(nodes, 0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    odd[edges[e].first] ^= static_cast<int>(target[e] & 1);
    odd[edges[e].second] ^= static_cast<int>(target[e] & 1);
  }
  for (std::uint32_t v = 0; v < nodes; ++v) odd[v] ^= static_cast<int>(p.b[v] & 1);
  std::int64_t best = kNoSol;
  const std::size_t m = edges.size();
  for (std::uint64_t mask = 0; mask < (std::uint64_t{1} << m); ++mask) {
    std::vector<int> par(odd);
    std::int64_t c = 0;
    for (std::size_t e = 0; e < m; ++e)
      if (mask >> e & 1) {
        par[edges[e].first] ^= 1;
        par[edges[e].second] ^= 1;
        c += w[e];
      }
    if (std::all_of(par.begin(), par.end(), [](int x) { return x == 0; })) best = std::min(best, c);
  }
  return best;
}

}  // namespace

TEST_CASE("two triangles joined by a bridge force a blossom") {
  Problem p;
  p.num_nodes = 6;
  p.b.assign(6, 1);
  p.edges = {plain(0, 1, 0, 1),
             plain(1, 2, 0, 1),
             plain(2, 0, 0, 1),
             plain(3, 4, 0, 1),
             plain(4, 5, 0, 1),
             plain(5, 3, 0, 1),
             plain(2, 3, 0, 1, {{0, 0}, {1, 10}})};
  const Solution s = solve_checked(p);
  REQUIRE(s.status == Status::Optimal);
  CHECK(s.cost == 10);
  CHECK(s.x[6] == 1);
  CHECK(s.stats.deficient_after_jumpstart == 2);  // the relaxation is 1/2 on both triangles
}

TEST_CASE("capacitated odd cycles with large b and a nested structure") {
  // Pentagon of triangles: five triangles hanging off a central 5-cycle, capacities 2 and 3,
  // costs pushing flow onto the 5-cycle: odd cycles at two levels.
  Problem p;
  p.num_nodes = 10;
  p.b.assign(10, 0);
  for (std::uint32_t i = 0; i < 5; ++i) {
    const std::uint32_t a = i, b = (i + 1) % 5, c = 5 + i;
    p.edges.push_back(plain(a, b, 0, 3, {{0, 0}, {1, -5}, {2, -6}, {3, 0}}));
    p.edges.push_back(plain(a, c, 0, 2, {{0, 0}, {2, 2}}));
    p.edges.push_back(plain(b, c, 0, 2, {{0, 0}, {2, 2}}));
    p.b[a] += 2;  // b from x(ab) = 1, x(ac) = 1, x(bc) = 0
    p.b[b] += 1;
    p.b[c] += 1;
  }
  bool feasible;
  const double best = brute_force(p, feasible);
  const Solution s = solve_checked(p);
  REQUIRE(feasible);
  REQUIRE(s.status == Status::Optimal);
  CHECK(s.cost_value == doctest::Approx(best));
}

TEST_CASE("infeasibility is detected with a reason") {
  Problem odd;  // triangle, b = 1 everywhere: odd total
  odd.num_nodes = 3;
  odd.b = {1, 1, 1};
  odd.edges = {plain(0, 1, 0, 1), plain(1, 2, 0, 1), plain(0, 2, 0, 1)};
  Solution s = solve_bmatching(odd);
  CHECK(s.status == Status::Infeasible);
  CHECK(!s.infeasibility_reason.empty());
  Problem cap;  // node 0 needs 5 but its edges carry at most 3
  cap.num_nodes = 2;
  cap.b = {5, 5};
  cap.edges = {plain(0, 1, 0, 3)};
  s = solve_bmatching(cap);
  CHECK(s.status == Status::Infeasible);
  CHECK(s.infeasibility_reason.find("node 0") != std::string::npos);
  Problem tutte;  // even total, fractionally feasible, but two odd components hang off node 0
  tutte.num_nodes = 7;
  tutte.b.assign(7, 1);
  tutte.edges = {plain(1, 2, 0, 1), plain(2, 3, 0, 1), plain(3, 1, 0, 1), plain(4, 5, 0, 1),
                 plain(5, 6, 0, 1), plain(6, 4, 0, 1), plain(0, 1, 0, 1), plain(0, 4, 0, 1)};
  tutte.b[0] = 1;
  tutte.edges.push_back(plain(0, 0, 0, 1));
  tutte.b[0] = 2;  // 0 can take one unit from each side? No: a loop keeps parity; total 8 is even
  s = solve_bmatching(tutte);
  bool f;
  brute_force(tutte, f);
  CHECK((s.status == Status::Optimal) == f);
  Problem lower;  // lower bounds exceed b
  lower.num_nodes = 2;
  lower.b = {1, 1};
  lower.edges = {plain(0, 1, 2, 3)};
  CHECK(solve_bmatching(lower).status == Status::Infeasible);
}

TEST_CASE("bipartite instances agree with a simple min-cost flow") {
  std::mt19937 rng(77);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (int it = 0; it < 150; ++it) {
    Problem p;
    const int nl = uni(1, 8), nr = uni(1, 8);
    p.num_nodes = static_cast<std::uint32_t>(nl + nr);
    std::vector<bool> left(p.num_nodes, false);
    for (int i = 0; i < nl; ++i) left[static_cast<std::size_t>(i)] = true;
    p.b.assign(p.num_nodes, 0);
    const int m = uni(1, 25);
    for (int i = 0; i < m; ++i) {
      const auto u = static_cast<std::uint32_t>(uni(0, nl - 1)), v = static_cast<std::uint32_t>(nl + uni(0, nr - 1));
      const std::int64_t lo = uni(0, 1), hi = lo + uni(0, 4);
      std::vector<CostPoint> c{{lo, 0}};
      std::int64_t cv = 0;
      std::vector<int> sl;
      for (std::int64_t x = lo; x < hi; ++x) sl.push_back(uni(-9, 9));
      std::sort(sl.begin(), sl.end());
      for (std::size_t k = 0; k < sl.size(); ++k) {
        cv += sl[k];
        c.push_back({lo + static_cast<std::int64_t>(k) + 1, cv});
      }
      if (hi == lo) c.clear();
      p.edges.push_back(plain(u, v, lo, hi, c));
      const std::int64_t xv = uni(static_cast<int>(lo), static_cast<int>(hi));
      p.b[u] += xv;
      p.b[v] += xv;
    }
    CAPTURE(it);
    const std::int64_t ref = bipartite_mcf(p, left);
    const Solution s = solve_checked(p);
    REQUIRE((s.status == Status::Optimal) == (ref != kNoSol));
    if (ref != kNoSol) CHECK(s.cost == ref);
  }
}

TEST_CASE("refinement model on box surfaces: T-join brute force on small boxes, certificate up to 10^4 quads") {
  std::mt19937 rng(2024);
  struct Box {
    int a, b, c;
    bool brute;
  };
  const Box boxes[] = {{1, 1, 1, true},     {1, 1, 2, true},     {2, 2, 2, false},   {3, 4, 5, false},
                       {10, 10, 10, false}, {20, 20, 25, false}, {40, 40, 41, false}};
  for (const Box& bx : boxes) {
    std::uint32_t nodes = 0;
    const auto edges = box_dual(bx.a, bx.b, bx.c, nodes);
    CAPTURE(nodes);
    REQUIRE(edges.size() == 2 * static_cast<std::size_t>(nodes));  // 4-regular
    for (int rep = 0; rep < (bx.brute ? 5 : 1); ++rep) {
      std::vector<std::int64_t> target, weight;
      const Problem p = refinement(nodes, edges, rng, target, weight);
      const Solution s = solve_checked(p, nodes <= 1000);
      REQUIRE(s.status == Status::Optimal);
      for (std::size_t e = 0; e < edges.size(); ++e) CHECK(std::abs(s.x[e] - target[e]) <= 1);
      if (bx.brute) CHECK(s.cost == tjoin_brute(nodes, edges, p, target, weight));
    }
  }
}

TEST_CASE("long cycle with two terminals: the jump-start's searches run with few sources") {
  // Nodes 0..n-1 on a cycle; every node but the terminals s and t has b = 2 and a free loop of
  // capacity 1, the terminals have b = 1 and no loop. The optimum routes one path from s to t
  // over the cheaper side: its cost is the sum of that side's edge costs. The jump-start's first
  // search starts from every node, its later ones from the few left with excess (the searches
  // that stop at the nearest deficit).
  for (std::uint32_t n : {200u, 3001u}) {
    Problem p;
    p.num_nodes = n;
    p.b.assign(n, 2);
    const std::uint32_t s = 0, t = n / 3;
    p.b[s] = p.b[t] = 1;
    std::int64_t side1 = 0, side2 = 0;
    for (std::uint32_t v = 0; v < n; ++v) {
      const std::int64_t c = 1 + (v * 7919u) % 5;
      p.edges.push_back(plain(v, (v + 1) % n, 0, 1, {{0, 0}, {1, c}}));
      (v < t ? side1 : side2) += c;
      if (v != s && v != t) p.edges.push_back(plain(v, v, 0, 1));
    }
    const Solution sol = solve_checked(p);
    REQUIRE(sol.status == Status::Optimal);
    CHECK(sol.cost == std::min(side1, side2));
    CHECK(!sol.stats.jumpstart_abandoned);
    CHECK(sol.stats.jumpstart_phases >= 2);
  }
}

namespace {

// Chain of triangles (x_{k-1}, u_k, v_k) with x_0 = r, x_k = v_k, and a terminal t hanging off
// v_K; b = 1 everywhere, the triangle edges u_k v_k are free, all others cost 10. The unique
// perfect matching takes r u_1, v_1 u_2, ..., v_K t. From a cold start the cheap edges match
// first, then the trees of r and t each nest one blossom per triangle (one dual update per
// level) and the final augmentation walks through all the levels of one side.
Problem triangle_chain(std::uint32_t k_max) {
  Problem p;
  p.num_nodes = 2 * k_max + 2;
  p.b.assign(p.num_nodes, 1);
  for (std::uint32_t k = 1; k <= k_max; ++k) {
    const std::uint32_t x = k == 1 ? 0 : 2 * (k - 1), u = 2 * k - 1, v = 2 * k;
    p.edges.push_back(plain(x, u, 0, 1, {{0, 0}, {1, 10}}));
    p.edges.push_back(plain(x, v, 0, 1, {{0, 0}, {1, 10}}));
    p.edges.push_back(plain(u, v, 0, 1));
  }
  p.edges.push_back(plain(2 * k_max, 2 * k_max + 1, 0, 1, {{0, 0}, {1, 10}}));
  return p;
}

struct ThreadSolve {
  const Problem* p;
  Options opt;
  Solution sol;
  bool threw = false;
};

void* solve_in_thread(void* arg) {
  auto* t = static_cast<ThreadSolve*>(arg);
  try {
    t->sol = solve_bmatching(*t->p, t->opt);
  } catch (...) {
    t->threw = true;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("deep blossom nesting: an augmentation through 3000 levels runs on a 256 KB stack") {
  // The augmentation used to recurse once per nesting level (about 170 bytes a level: this
  // instance overflowed a 256 KB stack); it now keeps its own stack.
  const std::uint32_t k_max = 6000;
  const Problem p = triangle_chain(k_max);
  ThreadSolve t{&p, {}, {}, false};
  t.opt.jumpstart = false;
  pthread_attr_t attr;
  REQUIRE(pthread_attr_init(&attr) == 0);
  REQUIRE(pthread_attr_setstacksize(&attr, 256 * 1024) == 0);
  pthread_t th;
  REQUIRE(pthread_create(&th, &attr, solve_in_thread, &t) == 0);
  REQUIRE(pthread_join(th, nullptr) == 0);
  pthread_attr_destroy(&attr);
  REQUIRE(!t.threw);
  REQUIRE(t.sol.status == Status::Optimal);
  CHECK(t.sol.cost == 10 * (static_cast<std::int64_t>(k_max) + 1));
  CHECK(t.sol.stats.max_nesting >= k_max / 2 - 1);
  const VerifyResult v = verify(p, t.sol);
  INFO(v.message);
  CHECK(v.ok);
}
