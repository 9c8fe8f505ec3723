// Validation, cost evaluation and the internal piece graph.
#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "matching/graph.h"
#include "matching/huge_pages.h"

namespace hexcycle::matching {
namespace {

__extension__ typedef __int128 i128;

[[noreturn]] void bad_edge(std::size_t e, const std::string& what) {
  throw std::invalid_argument("edge " + std::to_string(e) + ": " + what);
}

}  // namespace

void validate_problem(const Problem& p) {
  if (p.b.size() != p.num_nodes)
    throw std::invalid_argument("b has " + std::to_string(p.b.size()) + " entries, expected " + std::to_string(p.num_nodes));
  for (std::size_t v = 0; v < p.b.size(); ++v)
    if (p.b[v] < 0) throw std::invalid_argument("node " + std::to_string(v) + ": negative b");
  for (std::size_t e = 0; e < p.edges.size(); ++e) {
    const Edge& ed = p.edges[e];
    if (ed.u >= p.num_nodes || ed.v >= p.num_nodes) bad_edge(e, "node index out of range");
    if (ed.lower < 0) bad_edge(e, "negative lower bound");
    if (ed.lower > ed.upper) bad_edge(e, "lower > upper");
    if (ed.upper > (std::int64_t{1} << 40)) bad_edge(e, "upper bound too large");
    if (ed.cost.empty()) continue;
    if (ed.cost.front().x != ed.lower || ed.cost.back().x != ed.upper) bad_edge(e, "cost points do not span [lower, upper]");
    for (std::size_t i = 0; i < ed.cost.size(); ++i) {
      if (ed.cost[i].cost > (std::int64_t{1} << 52) || ed.cost[i].cost < -(std::int64_t{1} << 52))
        bad_edge(e, "cost value too large");
      if (i > 0 && ed.cost[i].x <= ed.cost[i - 1].x) bad_edge(e, "cost x not strictly increasing");
    }
    for (std::size_t i = 2; i < ed.cost.size(); ++i) {
      const CostPoint &a = ed.cost[i - 2], &b = ed.cost[i - 1], &c = ed.cost[i];
      // slope(a,b) <= slope(b,c)
      if (i128(b.cost - a.cost) * (c.x - b.x) > i128(c.cost - b.cost) * (b.x - a.x))
        bad_edge(e, "cost not convex at point " + std::to_string(i - 1));
    }
  }
}

double edge_cost(const Edge& e, std::int64_t x) {
  if (e.cost.empty()) return 0.0;
  for (std::size_t i = 1; i < e.cost.size(); ++i) {
    if (x <= e.cost[i].x) {
      const CostPoint &a = e.cost[i - 1], &b = e.cost[i];
      const std::int64_t num = (b.cost - a.cost) * (x - a.x);
      const std::int64_t dx = b.x - a.x;
      if (num % dx == 0) return static_cast<double>(a.cost + num / dx);
      return static_cast<double>(a.cost) + static_cast<double>(num) / static_cast<double>(dx);
    }
  }
  return static_cast<double>(e.cost.back().cost);
}

namespace detail {

PieceGraph build_piece_graph(const Problem& p) {
  PieceGraph g;
  g.n = p.num_nodes;
  g.b = p.b;
  // Scale: lcm of the denominators of the non-integer slopes.
  constexpr std::int64_t kMaxScale = std::int64_t{1} << 20;
  std::int64_t scale = 1;
  bool exact = true;
  for (const Edge& e : p.edges)
    for (std::size_t i = 1; i < e.cost.size() && exact; ++i) {
      const std::int64_t dc = e.cost[i].cost - e.cost[i - 1].cost, dx = e.cost[i].x - e.cost[i - 1].x;
      if (dc % dx == 0) continue;  // integer slope (the common case: no gcd)
      const std::int64_t den = dx / std::gcd(dc < 0 ? -dc : dc, dx);
      const std::int64_t l = std::lcm(scale, den);
      if (l > kMaxScale) exact = false;
      else scale = l;
    }
  if (!exact) scale = kMaxScale;
  g.scale = scale;
  g.exact = exact;
  g.first_piece.reserve(p.edges.size() + 1);
  // reserved to an upper bound, so the arrays are not copied while they grow
  std::size_t max_pieces = 0;
  for (const Edge& e : p.edges) max_pieces += e.cost.size() > 2 ? e.cost.size() - 1 : 1;
  for (auto* a : {&g.eu, &g.ev, &g.src_edge, &g.src_piece}) reserve_huge(*a, max_pieces);
  for (auto* a : {&g.cap, &g.slope}) reserve_huge(*a, max_pieces);
  for (std::size_t ei = 0; ei < p.edges.size(); ++ei) {
    const Edge& e = p.edges[ei];
    g.first_piece.push_back(g.m());
    g.b[e.u] -= e.lower;  // a loop subtracts twice, as it counts twice
    g.b[e.v] -= e.lower;
    const CostPoint flat[2] = {{e.lower, 0}, {e.upper, 0}};
    const CostPoint* pts = e.cost.empty() ? flat : e.cost.data();
    const std::size_t npts = e.cost.empty() ? 2 : e.cost.size();
    std::uint32_t piece = 0;
    std::size_t i = 1;
    while (i < npts) {
      // merge collinear pieces
      std::size_t j = i;
      const std::int64_t dc0 = pts[i].cost - pts[i - 1].cost, dx0 = pts[i].x - pts[i - 1].x;
      while (j + 1 < npts && i128(pts[j + 1].cost - pts[j].cost) * dx0 == i128(dc0) * (pts[j + 1].x - pts[j].x)) ++j;
      const std::int64_t cap = pts[j].x - pts[i - 1].x;
      const std::int64_t dc = pts[j].cost - pts[i - 1].cost;
      if (cap == 0) {
        i = j + 1;
        continue;
      }
      std::int64_t slope;
      std::int64_t scaled;
      if (exact && !__builtin_mul_overflow(dc, scale, &scaled)) {
        slope = scaled / cap;  // exact: scale clears the slope's denominator
      } else if (exact) {
        slope = static_cast<std::int64_t>(i128(dc) * scale / cap);
      } else {
        const long double s = static_cast<long double>(dc) * scale / static_cast<long double>(cap);
        slope = static_cast<std::int64_t>(s < 0 ? s - 0.5L : s + 0.5L);
      }
      if (cap > 0) {
        g.eu.push_back(e.u);
        g.ev.push_back(e.v);
        g.cap.push_back(cap);
        g.slope.push_back(slope);
        g.src_edge.push_back(static_cast<std::uint32_t>(ei));
        g.src_piece.push_back(piece++);
      }
      i = j + 1;
    }
  }
  g.first_piece.push_back(g.m());
  g.adj_start.assign(g.n + 1, 0);
  for (std::uint32_t e = 0; e < g.m(); ++e) {
    ++g.adj_start[g.eu[e] + 1];
    if (g.ev[e] != g.eu[e]) ++g.adj_start[g.ev[e] + 1];
  }
  for (std::uint32_t v = 0; v < g.n; ++v) g.adj_start[v + 1] += g.adj_start[v];
  assign_huge(g.adj, g.adj_start[g.n], 0u);
  std::vector<std::uint32_t> pos(g.adj_start.begin(), g.adj_start.end() - 1);
  for (std::uint32_t e = 0; e < g.m(); ++e) {
    g.adj[pos[g.eu[e]]++] = e;
    if (g.ev[e] != g.eu[e]) g.adj[pos[g.ev[e]]++] = e;
  }
  return g;
}

void fill_pieces(const PieceGraph& g, const Problem& p, const std::vector<std::int64_t>& x, std::vector<std::int64_t>& piece_x) {
  piece_x.assign(g.m(), 0);
  for (std::size_t ei = 0; ei < p.edges.size(); ++ei) {
    std::int64_t rest = x[ei] - p.edges[ei].lower;
    for (std::uint32_t k = g.first_piece[ei]; k < g.first_piece[ei + 1]; ++k) {
      const std::int64_t t = std::min(rest, g.cap[k]);
      piece_x[k] = t;
      rest -= t;
    }
  }
}

}  // namespace detail
}  // namespace hexcycle::matching
