// Fractional jump-start (Müller-Hannemann & Schwartz): the b-matching relaxation without
// odd-set constraints is a transportation problem on the bipartite double cover (v' supplies
// b(v), v'' demands b(v); edge uv gives arcs u'->v'' and v'->u'', a loop v'->v'' of capacity
// 2 u_e). x_e = (f(u'v'') + f(v'u'')) / 2 is an optimal half-integral solution and
// pi_v = p(v'') - p(v') (potentials of the doubled costs) is optimal for it.
#include <algorithm>
#include <string>

#include "matching/huge_pages.h"
#include "matching/min_cost_flow.h"
#include "matching/phases.h"

namespace hexcycle::matching::detail {

StartState cold_start(const PieceGraph& g) {
  StartState st;
  st.x.assign(g.m(), 0);
  st.def = g.b;
  std::vector<std::int64_t> minc(g.n, 0);
  for (std::uint32_t e = 0; e < g.m(); ++e) {
    minc[g.eu[e]] = std::min(minc[g.eu[e]], 2 * g.slope[e]);
    minc[g.ev[e]] = std::min(minc[g.ev[e]], 2 * g.slope[e]);
  }
  st.pi.resize(g.n);
  for (std::uint32_t v = 0; v < g.n; ++v) {
    // even and <= half of every incident cost: floor(minc / 4) * 2
    const std::int64_t q = minc[v] >= 0 ? minc[v] / 4 : -((-minc[v] + 3) / 4);
    st.pi[v] = 2 * q;
  }
  return st;
}

namespace {
constexpr std::uint32_t kMaxPhases = 100000;
constexpr std::uint64_t kWorkPerArc = 8;
}  // namespace

StartState jump_start(const PieceGraph& g) {
  StartState st;
  const std::uint32_t n = g.n;
  DoubleCoverFlow mcf(g);
  // A work budget (arcs scanned, kWorkPerArc per arc of the cover) keeps the jump-start cheap
  // when it would need many phases (random costs: many distinct path lengths, each phase's
  // searches covering most of the graph); if it runs out, the caller falls back to the cold
  // start. Mesh instances need one phase, well within the budget; random sparse ones exceed it
  // in their first phase and would need many more, so they stop after one.
  mcf.solve(kMaxPhases, kWorkPerArc * (g.adj.size() + 2 * static_cast<std::uint64_t>(n)));
  st.phases = mcf.phases();
  if (!mcf.complete()) {
    st.budget_exceeded = true;
    return st;
  }
  if (!mcf.balanced()) {
    st.feasible = false;
    const std::vector<bool> reach = mcf.residual_reachable();
    std::uint32_t bad = kNone;
    std::size_t set_size = 0;
    for (std::uint32_t v = 0; v < n; ++v) {
      if (reach[v]) ++set_size;
      if (bad == kNone && mcf.excess(v) > 0) bad = v;
    }
    if (bad == kNone) {
      st.reason = "the relaxation without odd-set constraints is infeasible";
    } else {
      st.reason = "node " + std::to_string(bad) + " cannot meet its demand b = " + std::to_string(g.b[bad]) +
                  " even fractionally: the edges leaving a set of " + std::to_string(set_size) + " nodes around it are saturated";
    }
    return st;
  }
  assign_huge(st.x, g.m(), std::int64_t{0});
  std::vector<std::int64_t> x2;
  assign_huge(x2, g.m(), std::int64_t{0});
  for (std::uint32_t e = 0; e < g.m(); ++e) x2[e] = mcf.flow_a(e) + mcf.flow_b(e);
  st.pi.resize(n);
  for (std::uint32_t v = 0; v < n; ++v) st.pi[v] = mcf.potential(n + v) - mcf.potential(v);
  // Round. Half-integral non-loop pieces form a graph with even degrees: walk it, cut off
  // simple cycles; even cycles round alternately, odd cycles leave deficiency 1 at their first
  // node. Half-integral loops round down (deficiency 1).
  for (std::uint32_t e = 0; e < g.m(); ++e) st.x[e] = x2[e] / 2;  // floor; fixed below
  std::vector<std::uint32_t> half_start(n + 1, 0), half;
  for (std::uint32_t e = 0; e < g.m(); ++e)
    if ((x2[e] & 1) && g.eu[e] != g.ev[e]) {
      ++half_start[g.eu[e] + 1];
      ++half_start[g.ev[e] + 1];
    }
  for (std::uint32_t v = 0; v < n; ++v) half_start[v + 1] += half_start[v];
  half.resize(half_start[n]);
  {
    std::vector<std::uint32_t> pos(half_start.begin(), half_start.end() - 1);
    for (std::uint32_t e = 0; e < g.m(); ++e)
      if ((x2[e] & 1) && g.eu[e] != g.ev[e]) {
        half[pos[g.eu[e]]++] = e;
        half[pos[g.ev[e]]++] = e;
      }
  }
  std::vector<std::uint32_t> it(half_start.begin(), half_start.end() - 1);
  std::vector<char> used(g.m(), 0);
  std::vector<std::uint32_t> on_stack(n, kNone);  // position in node stack
  std::vector<std::uint32_t> nodes, edges;        // walk: nodes[i] -edges[i]- nodes[i+1]
  for (std::uint32_t start = 0; start < n; ++start) {
    for (;;) {
      while (it[start] < half_start[start + 1] && used[half[it[start]]]) ++it[start];
      if (it[start] == half_start[start + 1]) break;
      nodes.assign(1, start);
      edges.clear();
      on_stack[start] = 0;
      while (!nodes.empty()) {
        const std::uint32_t v = nodes.back();
        while (it[v] < half_start[v + 1] && used[half[it[v]]]) ++it[v];
        if (it[v] == half_start[v + 1]) {  // cannot happen with even degrees; unwind safely
          on_stack[v] = kNone;
          nodes.pop_back();
          if (!edges.empty()) edges.pop_back();
          continue;
        }
        const std::uint32_t e = half[it[v]];
        used[e] = 1;
        const std::uint32_t w = g.other(e, v);
        edges.push_back(e);
        if (on_stack[w] != kNone) {
          // cycle nodes[k..] + back to w
          const std::uint32_t k = on_stack[w];
          const std::size_t len = edges.size() - k;
          for (std::size_t i = 0; i < len; ++i) {
            const std::uint32_t ce = edges[k + i];
            const bool up = (len % 2 == 0) ? (i % 2 == 0) : (i % 2 == 1);
            if (up) ++st.x[ce];
          }
          for (std::size_t i = k + 1; i < nodes.size(); ++i) on_stack[nodes[i]] = kNone;
          nodes.resize(k + 1);
          edges.resize(k);
          if (k == 0 && it[start] == half_start[start + 1]) {
            // walk may continue from start if it has more half edges (checked by outer loop)
          }
          if (nodes.size() == 1) {
            on_stack[nodes[0]] = kNone;
            nodes.clear();
          }
        } else {
          on_stack[w] = static_cast<std::uint32_t>(nodes.size());
          nodes.push_back(w);
        }
      }
    }
  }
  st.def = g.b;
  for (std::uint32_t e = 0; e < g.m(); ++e) {
    st.def[g.eu[e]] -= st.x[e];
    st.def[g.ev[e]] -= st.x[e];
  }
  return st;
}

}  // namespace hexcycle::matching::detail
