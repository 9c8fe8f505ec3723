// bmatch_bench: time and peak memory of solve_bmatching on refinement-model instances (dual
// graphs of box surfaces, §3.2.1) and on random sparse instances where b binds; optionally
// LEMON's MaxWeightedPerfectMatching on the standard reduction (node splitting) as a peer.
//   bmatch_bench [--max-quads N] [--lemon-max-quads N] [--seed S] [--cold] [--stats] [--box A B C TMAX]
//                [--random N]
// (--cold: no jump-start; --box: a single refinement instance; --random: a single random sparse
// instance of N nodes; --stats: solver counters).
// seconds = wall clock, cpu_s = process CPU time of the solve (the ratio to LEMON is of CPU
// times, which a busy shared machine distorts less).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "matching/bmatching.h"

#ifdef HEXCYCLE_HAVE_LEMON
#include <lemon/list_graph.h>
#include <lemon/matching.h>
#endif

using namespace hexcycle::matching;

namespace {

// Dual graph of the surface of an a x b x c box of unit quads: one node per quad, one edge per
// shared primal edge (4-regular).
struct DualGraph {
  std::uint32_t nodes = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
};

DualGraph box_dual(int a, int b, int c) {
  const int dim[3] = {a, b, c};
  const std::uint64_t M = static_cast<std::uint64_t>(std::max({a, b, c})) + 1;
  auto key = [&](int x, int y, int z) { return (static_cast<std::uint64_t>(x) * M + y) * M + z; };
  std::unordered_map<std::uint64_t, std::uint32_t> first;  // primal edge -> first quad
  DualGraph g;
  for (int d = 0; d < 3; ++d) {
    const int p = (d + 1) % 3, q = (d + 2) % 3;
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < dim[p]; ++i)
        for (int j = 0; j < dim[q]; ++j) {
          const std::uint32_t quad = g.nodes++;
          int corner[4][3];
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            corner[k][d] = side * dim[d];
            corner[k][p] = i + di[k];
            corner[k][q] = j + dj[k];
          }
          for (int k = 0; k < 4; ++k) {
            const int* s = corner[k];
            const int* t = corner[(k + 1) % 4];
            std::uint64_t ka = key(s[0], s[1], s[2]), kb = key(t[0], t[1], t[2]);
            if (ka > kb) std::swap(ka, kb);
            const std::uint64_t ek = ka * (M * M * M) + kb;
            auto [it, fresh] = first.emplace(ek, quad);
            if (!fresh) g.edges.push_back({it->second, quad});
          }
        }
  }
  return g;
}

// §3.2.1 refinement instance: lower 1, V-shaped cost w |x - t| around a target t in
// [1, max_target], upper 2 t + 2, a free loop per node, b(v) = incident uppers rounded up to even.
Problem refinement(const DualGraph& dg, int max_target, std::mt19937& rng) {
  Problem p;
  p.num_nodes = dg.nodes;
  p.b.assign(dg.nodes, 0);
  std::uniform_int_distribution<int> tgt(1, max_target), wt(1, 3);
  std::vector<std::int64_t> up(dg.nodes, 0);
  for (auto [u, v] : dg.edges) {
    Edge e;
    e.u = u;
    e.v = v;
    const std::int64_t t = tgt(rng), w = wt(rng);
    e.lower = 1;
    e.upper = 2 * t + 2;
    if (t > 1) e.cost = {{1, w * (t - 1)}, {t, 0}, {e.upper, w * (e.upper - t)}};
    else e.cost = {{1, 0}, {e.upper, w * (e.upper - 1)}};
    up[u] += e.upper;
    up[v] += e.upper;
    p.edges.push_back(e);
  }
  for (std::uint32_t v = 0; v < dg.nodes; ++v) {
    p.b[v] = up[v] + (up[v] & 1);
    p.edges.push_back({v, v, 0, up[v], {}});
  }
  return p;
}

// Random sparse graph, average degree ~6, capacities 1..4, convex 2-piece costs, loops on a
// third of the nodes, b from a random x (so feasible) plus parity fixes: b binds everywhere.
Problem random_sparse(std::uint32_t n, std::mt19937& rng) {
  Problem p;
  p.num_nodes = n;
  p.b.assign(n, 0);
  std::uniform_int_distribution<std::uint32_t> node(0, n - 1);
  std::uniform_int_distribution<int> capd(1, 4), sl(-50, 50);
  for (std::uint32_t i = 0; i < 3 * n; ++i) {
    Edge e;
    e.u = node(rng);
    e.v = node(rng);
    if (e.u == e.v) continue;
    e.upper = capd(rng);
    int s1 = sl(rng), s2 = sl(rng);
    if (s1 > s2) std::swap(s1, s2);
    const std::int64_t mid = e.upper / 2;
    if (mid > 0 && mid < e.upper) e.cost = {{0, 0}, {mid, s1 * mid}, {e.upper, s1 * mid + s2 * (e.upper - mid)}};
    else e.cost = {{0, 0}, {e.upper, s1 * e.upper}};
    const std::int64_t xv = std::uniform_int_distribution<std::int64_t>(0, e.upper)(rng);
    p.b[e.u] += xv;
    p.b[e.v] += xv;
    p.edges.push_back(e);
  }
  for (std::uint32_t v = 0; v < n; v += 3) p.edges.push_back({v, v, 0, 2, {{0, 0}, {2, 40}}});
  return p;
}

double peak_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

#ifdef HEXCYCLE_HAVE_LEMON
// Standard reduction to perfect matching for LEMON (peer only): every node v becomes b(v)
// copies; a non-loop edge e = uv with capacity c = upper - lower becomes, per unit of each
// linear piece, a gadget (two nodes a, a' joined by a zero-cost edge; copies of u joined to a,
// copies of v to a', with the piece slope on the u side). A loop unit gets a gadget whose both
// sides attach to copies of v. Lower bounds are pre-assigned. Max weight = -cost.
double lemon_solve(const Problem& p, bool& ok, std::size_t& lemon_nodes) {
  using namespace lemon;
  ListGraph g;
  ListGraph::EdgeMap<long long> w(g);
  std::vector<std::int64_t> b = p.b;
  for (const Edge& e : p.edges) {
    b[e.u] -= e.lower;
    b[e.v] -= e.lower;
  }
  std::vector<std::vector<ListGraph::Node>> copies(p.num_nodes);
  for (std::uint32_t v = 0; v < p.num_nodes; ++v) {
    if (b[v] < 0) {
      ok = false;
      return 0;
    }
    for (std::int64_t k = 0; k < b[v]; ++k) copies[v].push_back(g.addNode());
  }
  double base = 0;
  for (const Edge& e : p.edges) {
    base += edge_cost(e, e.lower);
    for (std::int64_t x = e.lower; x < e.upper; ++x) {
      const long long slope = static_cast<long long>(edge_cost(e, x + 1) - edge_cost(e, x));
      const ListGraph::Node a = g.addNode(), a2 = g.addNode();
      w[g.addEdge(a, a2)] = 0;
      for (auto c : copies[e.u]) w[g.addEdge(c, a)] = -slope;
      for (auto c : copies[e.v]) w[g.addEdge(c, a2)] = 0;
    }
  }
  lemon_nodes = static_cast<std::size_t>(countNodes(g));
  MaxWeightedPerfectMatching<ListGraph, ListGraph::EdgeMap<long long>> mwpm(g, w);
  ok = mwpm.run();
  return ok ? base - static_cast<double>(mwpm.matchingWeight()) : 0;
}
#endif

struct Row {
  std::string name;
  std::size_t nodes, edges;
};

bool g_jumpstart = true;
bool g_stats = false;

void run(const std::string& name, const Problem& p, std::size_t lemon_max_nodes) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  Options opt;
  opt.jumpstart = g_jumpstart;
  const Solution s = solve_bmatching(p, opt);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double mem = peak_mb();
  std::string peer = "-";
#ifdef HEXCYCLE_HAVE_LEMON
  // size of the node-split reduction: sum over units of (b(u) + b(v) + 1) edges
  double red = 0;
  for (const Edge& e : p.edges) red += static_cast<double>(e.upper - e.lower) * (p.b[e.u] + p.b[e.v] + 1);
  if (p.num_nodes <= lemon_max_nodes && red <= 4e6) {
    bool ok = false;
    std::size_t ln = 0;
    const auto l0 = std::chrono::steady_clock::now();
    const std::clock_t lc0 = std::clock();
    const double lc = lemon_solve(p, ok, ln);
    const double lsecs = std::chrono::duration<double>(std::chrono::steady_clock::now() - l0).count();
    const double lcpu = static_cast<double>(std::clock() - lc0) / CLOCKS_PER_SEC;
    char buf[200];
    std::snprintf(buf, sizeof buf, "%.3fs cpu %.3fs (%zu nodes) x%.0f cpu %s", lsecs, lcpu, ln, lcpu / std::max(cpu, 1e-6),
                  !ok ? "infeasible" : (std::abs(lc - s.cost_value) < 1e-6 ? "same cost" : "COST DIFFERS"));
    peer = buf;
  } else {
    peer = "skipped (too large for the reduction)";
  }
#else
  (void)lemon_max_nodes;
  peer = "LEMON not found";
#endif
  std::printf("%-28s %9u %10zu %9.3f %8.3f %7.3f %8.3f %8.1f %8s %8zu %8zu  %s\n", name.c_str(), p.num_nodes, p.edges.size(),
              secs, cpu, s.stats.seconds_jumpstart, s.stats.seconds_blossom, mem,
              s.status == Status::Optimal ? "optimal" : "infeas", s.stats.deficient_after_jumpstart, s.stats.blossoms_formed,
              peer.c_str());
  if (g_stats)
    std::printf(
        "  stats: pieces %zu augmentations %zu dual_updates %zu formed %zu expanded %zu restarts %zu final %zu events %zu stale "
        "%zu nesting %zu jump %.3f (%zu phases) blossom %.3f%s\n",
        s.stats.pieces, s.stats.augmentations, s.stats.dual_updates, s.stats.blossoms_formed, s.stats.blossoms_expanded,
        s.stats.search_restarts, s.stats.final_blossoms, s.stats.events, s.stats.stale_events, s.stats.max_nesting,
        s.stats.seconds_jumpstart, s.stats.jumpstart_phases, s.stats.seconds_blossom,
        s.stats.jumpstart_abandoned ? " (jump-start abandoned)" : "");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t max_quads = 1000000, lemon_max = 3000;
  unsigned seed = 1;
  int one[4] = {0, 0, 0, 4};
  std::uint32_t one_random = 0;
  const char* usage =
      "usage: bmatch_bench [--max-quads N] [--lemon-max-quads N] [--seed S] [--box A B C TMAX] [--random N]"
      " [--cold] [--stats]\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const int rest = argc - i - 1;  // arguments after this one
    auto number = [&](int k) { return std::strtoull(argv[i + k], nullptr, 10); };
    if (a == "--cold") {
      g_jumpstart = false;
    } else if (a == "--stats") {
      g_stats = true;
    } else if (a == "--box" && rest >= 4) {  // one instance only
      for (int k = 0; k < 4; ++k) one[k] = static_cast<int>(number(1 + k));
      i += 4;
    } else if (a == "--random" && rest >= 1) {
      one_random = static_cast<std::uint32_t>(number(1));
      ++i;
    } else if (a == "--max-quads" && rest >= 1) {
      max_quads = number(1);
      ++i;
    } else if (a == "--lemon-max-quads" && rest >= 1) {
      lemon_max = number(1);
      ++i;
    } else if (a == "--seed" && rest >= 1) {
      seed = static_cast<unsigned>(number(1));
      ++i;
    } else if (a == "--help" || a == "-h") {
      std::printf("%s", usage);
      return 0;
    } else {
      std::fprintf(stderr, "bmatch_bench: unknown or incomplete option '%s'\n%s", a.c_str(), usage);
      return 2;
    }
  }
  std::mt19937 rng(seed);
  std::printf("%-28s %9s %10s %9s %8s %7s %8s %8s %8s %8s %8s  %s\n", "instance", "nodes", "edges", "seconds", "cpu_s", "jump",
              "blossom", "peakMB", "status", "deficit", "blossoms",
              "LEMON MaxWeightedPerfectMatching on node-split reduction (time, ratio)");
  if (one_random > 0) {
    run("random sparse n=" + std::to_string(one_random), random_sparse(one_random, rng), lemon_max);
    return 0;
  }
  if (one[0] > 0) {
    const DualGraph dg = box_dual(one[0], one[1], one[2]);
    run("box", refinement(dg, one[3], rng), lemon_max);
    return 0;
  }
  struct Box {
    int a, b, c;
  };
  const Box boxes[] = {{10, 10, 20}, {40, 40, 41}, {120, 120, 150}, {400, 400, 425}};  // 1e3 .. 1e6 quads
  for (const Box& bx : boxes) {
    const DualGraph dg = box_dual(bx.a, bx.b, bx.c);
    if (dg.nodes > max_quads * 1.3) continue;
    for (int tmax : {1, 4, 16}) {
      const Problem p = refinement(dg, tmax, rng);
      run("box " + std::to_string(bx.a) + "x" + std::to_string(bx.b) + "x" + std::to_string(bx.c) + " t<=" + std::to_string(tmax),
          p, lemon_max);
    }
  }
  for (std::uint32_t n : {1000u, 10000u, 100000u, 1000000u}) {
    if (n > max_quads) continue;
    const Problem p = random_sparse(n, rng);
    run("random sparse n=" + std::to_string(n), p, lemon_max);
  }
  return 0;
}
