#pragma once
// Maximum s-t flow and a minimum cut on a directed graph with integer capacities: push-relabel
// (max_flow; min_cut when only the cut and its value are wanted) and Dinic's blocking flows
// (max_flow_dinic, the tests' cross-check). Generic: knows nothing of meshes.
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
  std::size_t phases = 0;                                               // Dinic: breadth-first layerings
  std::size_t augmenting_paths = 0;                                     // Dinic
  std::size_t pushes = 0, relabels = 0, global_relabels = 0, gaps = 0;  // push-relabel
  double seconds = 0;
  double build_seconds = 0;  // push-relabel: CPU seconds building the residual graph from the arcs
  std::size_t restarts = 0;  // min_cut: times the other direction took over (see min_cut)
  bool reversed = false;     // min_cut: the reversed problem's preflow gave the result
};

struct FlowResult {
  std::int64_t value = 0;
  std::vector<std::int64_t> flow;  // per input arc
  std::vector<char> source_side;   // per node: reachable from the source in the residual graph
  FlowStats stats;
};

struct CutResult {
  std::int64_t value = 0;
  std::vector<char> source_side;      // per node, as FlowResult::source_side
  std::vector<std::int64_t> preflow;  // per input arc, only when asked for (see min_cut)
  FlowStats stats;
};

// Throws std::invalid_argument naming the arc or node: index out of range, negative
// capacity, source == sink, capacity sum overflowing int64, 2^31 or more nodes or arcs.
void validate_flow_problem(const FlowProblem& p);

// Maximum flow from source to sink by push-relabel: highest-label selection, global
// relabelling (backward breadth-first search from t) every O(V + E) of work and the gap
// heuristic, then the preflow's excess returned to s. source_side is the minimum cut's source
// side (the nodes reachable from s in the residual graph: the same set for every maximum flow,
// so it equals max_flow_dinic's). Deterministic. O(V² √E) worst case. Calls
// validate_flow_problem.
FlowResult max_flow(const FlowProblem& p);

// The value and source_side of max_flow without a flow per arc: push-relabel's phase 1 on the
// reversed problem (a maximum preflow from sink to source; the nodes that reach the source in
// its residual graph are max_flow's source_side) and both phases on the problem itself take
// turns with a doubling work budget until one finishes (their speeds differ widely, either
// way). With with_preflow, preflow holds the result's preflow per input arc in the input's
// direction: every node but s and t sends out at least what it receives, s's net outflow is the
// value (so value ≤ every cut's capacity), for verify_cut. Deterministic. O(V² √E) worst case.
// Calls validate_flow_problem.
CutResult min_cut(const FlowProblem& p, bool with_preflow = false);

// The same result by Dinic's algorithm (arcs scanned in input order); flow may differ, value
// and source_side do not. O(V² E) worst case. Calls validate_flow_problem.
FlowResult max_flow_dinic(const FlowProblem& p);

// Certificate check: capacity bounds, conservation at every node but s and t, value equal to
// the net outflow of s and to the capacity of the cut (source_side, rest), s on the source
// side and t not, source_side exactly the nodes reachable from s in the flow's residual graph.
// Returns "" when all hold, else the first violation. O(V + E).
std::string verify_flow(const FlowProblem& p, const FlowResult& r);

// The same check for min_cut's result with its preflow: capacity bounds, outflow ≥ inflow at
// every node but s and t (instead of conservation), value = net outflow of s = the cut's
// capacity, source_side the residual reachable set of s. O(V + E).
std::string verify_cut(const FlowProblem& p, const CutResult& r);

}  // namespace hexcycle::flow
