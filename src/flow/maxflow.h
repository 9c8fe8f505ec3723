#pragma once
// Maximum s-t flow and a minimum cut on a directed graph with integer capacities: push-relabel
// (max_flow, the one to use) and Dinic's blocking flows (max_flow_dinic, the tests' cross-check).
// Generic: knows nothing of meshes.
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
  std::size_t phases = 0;  // Dinic: breadth-first layerings
  std::size_t augmenting_paths = 0;  // Dinic
  std::size_t pushes = 0, relabels = 0, global_relabels = 0, gaps = 0;  // push-relabel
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

// Maximum flow from source to sink by push-relabel: highest-label selection, global
// relabelling (backward breadth-first search from t) every O(V + E) of work and the gap
// heuristic, then the preflow's excess returned to s. source_side is the minimum cut's source
// side (the nodes reachable from s in the residual graph: the same set for every maximum flow,
// so it equals max_flow_dinic's). Deterministic. O(V² √E) worst case. Calls
// validate_flow_problem.
FlowResult max_flow(const FlowProblem& p);

// The same result by Dinic's algorithm (arcs scanned in input order); flow may differ, value
// and source_side do not. O(V² E) worst case. Calls validate_flow_problem.
FlowResult max_flow_dinic(const FlowProblem& p);

// Certificate check: capacity bounds, conservation at every node but s and t, value equal to
// the net outflow of s and to the capacity of the cut (source_side, rest), s on the source
// side and t not, source_side exactly the nodes reachable from s in the flow's residual graph.
// Returns "" when all hold, else the first violation. O(V + E).
std::string verify_flow(const FlowProblem& p, const FlowResult& r);

}  // namespace hexcycle::flow
