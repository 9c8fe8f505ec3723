// verify: primal feasibility, cost, and the dual certificate (see bmatching.h).
#include <algorithm>
#include <cmath>
#include <string>

#include "matching/graph.h"

namespace hexcycle::matching {

VerifyResult verify(const Problem& p, const Solution& s) {
  VerifyResult r;
  if (s.status != Status::Optimal) {
    r.ok = true;
    r.message = "infeasible (no certificate checked)";
    return r;
  }
  try {
    validate_problem(p);
  } catch (const std::exception& ex) {
    r.message = ex.what();
    return r;
  }
  if (s.x.size() != p.edges.size()) {
    r.message = "x has the wrong size";
    return r;
  }
  std::vector<std::int64_t> deg(p.num_nodes, 0);
  double cost = 0;
  for (std::size_t e = 0; e < p.edges.size(); ++e) {
    const Edge& ed = p.edges[e];
    if (s.x[e] < ed.lower || s.x[e] > ed.upper) {
      r.message = "edge " + std::to_string(e) + ": x out of [lower, upper]";
      return r;
    }
    deg[ed.u] += s.x[e];
    deg[ed.v] += s.x[e];
    cost += edge_cost(ed, s.x[e]);
  }
  for (std::uint32_t v = 0; v < p.num_nodes; ++v)
    if (deg[v] != p.b[v]) {
      r.message = "node " + std::to_string(v) + ": degree " + std::to_string(deg[v]) + " != b " + std::to_string(p.b[v]);
      return r;
    }
  if (std::abs(cost - s.cost_value) > 1e-6 * (1 + std::abs(cost))) {
    r.message = "reported cost differs from the recomputed cost";
    return r;
  }
  // Dual certificate on the piece graph.
  const detail::PieceGraph g = detail::build_piece_graph(p);
  if (s.node_dual.size() != g.n || s.cost_scale != g.scale) {
    r.message = "certificate missing or for another scale";
    return r;
  }
  std::vector<std::int64_t> px;
  detail::fill_pieces(g, p, s.x, px);
  std::vector<std::int64_t> rc(g.m());
  for (std::uint32_t e = 0; e < g.m(); ++e) rc[e] = 4 * g.slope[e] - s.node_dual[g.eu[e]] - s.node_dual[g.ev[e]];
  std::vector<char> in(g.n, 0), inf(g.m(), 0);
  for (std::size_t bi = 0; bi < s.blossoms.size(); ++bi) {
    const BlossomDual& b = s.blossoms[bi];
    const std::string name = "blossom " + std::to_string(bi);
    if (b.z < 0) {
      r.message = name + ": negative dual";
      return r;
    }
    for (std::uint32_t v : b.nodes) {
      if (v >= g.n) {
        r.message = name + ": node out of range";
        return r;
      }
      in[v] = 1;
    }
    std::int64_t bs = 0, uf = 0, xin = 0, xf = 0;
    for (std::uint32_t v : b.nodes) bs += g.b[v];
    for (const PieceRef& f : b.f) {
      if (f.edge >= p.edges.size() || g.first_piece[f.edge] + f.piece >= g.first_piece[f.edge + 1]) {
        r.message = name + ": F piece out of range";
        return r;
      }
      const std::uint32_t e = g.first_piece[f.edge] + f.piece;
      if (in[g.eu[e]] == in[g.ev[e]]) {
        r.message = name + ": F piece not in the cut";
        return r;
      }
      inf[e] = 1;
      rc[e] += b.z;
      uf += g.cap[e];
      xf += px[e];
    }
    for (std::uint32_t e = 0; e < g.m(); ++e)
      if (in[g.eu[e]] && in[g.ev[e]]) {
        rc[e] += b.z;
        xin += px[e];
      }
    if ((bs + uf) % 2 == 0) {
      r.message = name + ": b(S) + u(F) is even";
      return r;
    }
    if (b.z > 0 && xin + xf != (bs + uf - 1) / 2) {
      r.message = name + ": positive dual but not tight";
      return r;
    }
    for (std::uint32_t v : b.nodes) in[v] = 0;
    for (const PieceRef& f : b.f) inf[g.first_piece[f.edge] + f.piece] = 0;
  }
  for (std::uint32_t e = 0; e < g.m(); ++e) {
    if ((px[e] < g.cap[e] && rc[e] < 0) || (px[e] > 0 && rc[e] > 0)) {
      r.message = "edge " + std::to_string(g.src_edge[e]) + " piece " + std::to_string(g.src_piece[e]) +
                  ": complementary slackness violated (reduced cost " + std::to_string(rc[e]) + ")";
      return r;
    }
  }
  r.ok = true;
  r.message = g.exact ? "optimal (certificate verified)" : "optimal for the rounded slopes (certificate verified)";
  return r;
}

}  // namespace hexcycle::matching
