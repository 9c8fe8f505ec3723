#pragma once
// Min-cost flow on the bipartite double cover of the piece graph (the b-matching relaxation
// without odd-set constraints, a transportation problem): node v' = v supplies b(v), node
// v'' = n + v demands b(v); piece e = uv gives arcs u' -> v'' and v' -> u'' (capacity cap_e,
// cost slope_e), a loop v' -> v'' of capacity 2 cap_e. The cover is implicit (arcs come from
// the piece graph's incidence lists), so the memory is O(n + m) words and no arc list is built.
// Primal-dual method: negative-cost arcs are saturated first; then, repeatedly, Dijkstra on
// reduced costs from every node with excess raises the potentials by the distances and a
// Dinic blocking flow routes excess to deficits along the zero-reduced-cost residual arcs.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "matching/graph.h"

namespace hexcycle::matching::detail {

class DoubleCoverFlow {
 public:
  // Builds the flow state (negative-cost arcs saturated). O(n + m).
  explicit DoubleCoverFlow(const PieceGraph& g);
  // Routes excess to deficits; gives up (complete() false) before a phase when max_phases
  // phases ran or the arcs scanned exceed max_work. O(phases * (m log n + blocking flow)).
  void solve(std::uint32_t max_phases, std::uint64_t max_work);
  bool complete() const { return complete_; }  // true if balanced or no augmenting path remained
  bool balanced() const;                       // every supply and demand met
  std::uint32_t phases() const { return phases_; }
  std::uint64_t work() const { return work_; }  // arcs scanned (searches of every phase)
  // Flow on piece e: arc eu' -> ev'' (a loop's only arc) and arc ev' -> eu''.
  std::int64_t flow_a(std::uint32_t e) const { return fa_[e]; }
  std::int64_t flow_b(std::uint32_t e) const { return fb_[e]; }
  // Potentials: cost + potential(tail) - potential(head) >= 0 on every residual arc.
  std::int64_t potential(std::uint32_t node) const { return pot_[node]; }
  // Supply minus net outflow (v' nodes) / inflow minus demand (v'' nodes).
  std::int64_t excess(std::uint32_t node) const { return ex_[node]; }
  // Nodes reachable in the residual graph from the nodes with positive excess. O(n + m).
  std::vector<bool> residual_reachable() const;

 private:
  struct Arc {
    std::uint32_t head;
    std::int64_t residual, cost;
  };
  // The i-th arc (incidence slot i of the underlying node) leaving node x.
  Arc arc(std::uint32_t x, std::uint32_t i) const;
  void push(std::uint32_t x, std::uint32_t i, std::int64_t amount);
  bool dijkstra();
  void blocking_flow();
  void refresh_sources();

  const PieceGraph& g_;
  std::uint32_t n_;
  std::vector<std::int64_t> fa_, fb_, pot_, ex_, dist_;
  std::vector<std::uint32_t> level_, it_, sources_, touched_, settled_;
  bool complete_ = false;
  std::uint32_t phases_ = 0;
  std::uint64_t work_ = 0;
};

}  // namespace hexcycle::matching::detail
