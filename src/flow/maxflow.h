#pragma once
// Maximum s-t flow and a minimum cut on a directed graph with integer capacities
// (Dinic's blocking-flow algorithm). Generic: knows nothing of meshes.
#include <cstdint>
#include <string>
#include <vector>

namespace hexcycle::flow {

struct Arc {
  std::uint32_t from = 0, to = 0;
  std::int64_t capacity = 0;  // ≥ 0
};

struct FlowProblem {
  std::uint32_t num_nodes = 0;
  std::vector<Arc> arcs;
  std::uint32_t source = 0, sink = 0;
};

struct FlowStats {
  std::size_t phases = 0;  // breadth-first layerings
  std::size_t augmenting_paths = 0;
  double seconds = 0;
};

struct FlowResult {
  std::int64_t value = 0;
  std::vector<std::int64_t> flow;  // per input arc
  std::vector<char> source_side;   // per node: reachable from the source in the residual graph
  FlowStats stats;
};

// Throws std::invalid_argument naming the arc or node: index out of range, negative
// capacity, source == sink, capacity sum overflowing int64.
void validate_flow_problem(const FlowProblem& p);

// Maximum flow from source to sink; source_side is the minimum cut's source side (the
// nodes reachable from s in the residual graph). Deterministic: arcs are scanned in input
// order. O(V² E) worst case, much less in practice. Calls validate_flow_problem.
FlowResult max_flow(const FlowProblem& p);

// Certificate check: capacity bounds, conservation at every node but s and t, value equal to
// the net outflow of s and to the capacity of the cut (source_side, rest), s on the source
// side and t not. Returns "" when all hold, else the first violation. O(V + E).
std::string verify_flow(const FlowProblem& p, const FlowResult& r);

}  // namespace hexcycle::flow
