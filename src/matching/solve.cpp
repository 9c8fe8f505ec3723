// solve_bmatching: validation, piece graph, jump-start, blossom phase, mapping back.
#include <chrono>
#include <cmath>

#include "matching/phases.h"

namespace hexcycle::matching {
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Solution solve_bmatching(const Problem& p, const Options& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  validate_problem(p);
  Solution sol;
  const detail::PieceGraph g = detail::build_piece_graph(p);
  sol.cost_scale = g.scale;
  sol.stats.exact = g.exact;
  sol.stats.pieces = g.m();
  for (std::uint32_t v = 0; v < g.n; ++v)
    if (g.b[v] < 0) {
      sol.infeasibility_reason = "node " + std::to_string(v) + ": the lower bounds of its edges exceed b";
      sol.stats.seconds_total = seconds_since(t0);
      return sol;
    }
  const auto t1 = std::chrono::steady_clock::now();
  detail::StartState st = opt.jumpstart ? detail::jump_start(g) : detail::cold_start(g);
  sol.stats.jumpstart_phases = st.phases;
  if (st.budget_exceeded) {
    sol.stats.jumpstart_abandoned = true;
    st = detail::cold_start(g);
  }
  sol.stats.seconds_jumpstart = seconds_since(t1);
  if (!st.feasible) {
    sol.infeasibility_reason = st.reason;
    sol.stats.seconds_total = seconds_since(t0);
    return sol;
  }
  for (std::int64_t d : st.def) sol.stats.deficient_after_jumpstart += static_cast<std::size_t>(d);
  std::int64_t total_def = 0;
  for (std::int64_t d : st.def) total_def += d;
  if (total_def % 2 != 0) {
    sol.infeasibility_reason = "the sum of b is odd";
    sol.stats.seconds_total = seconds_since(t0);
    return sol;
  }
  const auto t2 = std::chrono::steady_clock::now();
  detail::BlossomResult br = detail::blossom_phase(g, st, opt.check_invariants);
  sol.stats.seconds_blossom = seconds_since(t2);
  sol.stats.blossoms_formed = br.blossoms_formed;
  sol.stats.dual_updates = br.dual_updates;
  sol.stats.augmentations = br.augmentations;
  sol.stats.blossoms_expanded = br.expanded;
  sol.stats.search_restarts = br.restarts;
  sol.stats.events = br.events;
  sol.stats.stale_events = br.stale_events;
  sol.stats.max_nesting = br.max_depth;
  if (!br.feasible) {
    sol.infeasibility_reason = br.reason;
    sol.stats.seconds_total = seconds_since(t0);
    return sol;
  }
  sol.status = Status::Optimal;
  sol.x.resize(p.edges.size());
  for (std::size_t e = 0; e < p.edges.size(); ++e) {
    std::int64_t v = p.edges[e].lower;
    for (std::uint32_t k = g.first_piece[e]; k < g.first_piece[e + 1]; ++k) v += st.x[k];
    sol.x[e] = v;
  }
  double total = 0;
  for (std::size_t e = 0; e < p.edges.size(); ++e) total += edge_cost(p.edges[e], sol.x[e]);
  sol.cost_value = total;
  sol.cost = static_cast<std::int64_t>(std::llround(total));
  sol.node_dual = std::move(st.pi);
  for (BlossomDual& b : br.blossoms) {
    for (PieceRef& r : b.f) r = {g.src_edge[r.edge], g.src_piece[r.edge]};
    sol.blossoms.push_back(std::move(b));
  }
  sol.stats.final_blossoms = sol.blossoms.size();
  sol.stats.seconds_total = seconds_since(t0);
  return sol;
}

}  // namespace hexcycle::matching
