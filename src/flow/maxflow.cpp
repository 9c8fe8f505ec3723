#include "flow/maxflow.h"

#include <chrono>
#include <limits>
#include <stdexcept>

namespace hexcycle::flow {

void validate_flow_problem(const FlowProblem& p) {
  // Push-relabel keeps a flag in the top bit of a node id and indexes 2 · arcs in 32 bits.
  constexpr std::uint32_t kMax = (1u << 31) - 1;
  if (p.num_nodes > kMax) throw std::invalid_argument("more than 2^31 - 1 nodes");
  if (p.arcs.size() > kMax) throw std::invalid_argument("more than 2^31 - 1 arcs");
  if (p.source >= p.num_nodes) throw std::invalid_argument("source node " + std::to_string(p.source) + " out of range");
  if (p.sink >= p.num_nodes) throw std::invalid_argument("sink node " + std::to_string(p.sink) + " out of range");
  if (p.source == p.sink) throw std::invalid_argument("source and sink are the same node");
  std::int64_t total = 0;
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    const Arc& a = p.arcs[i];
    if (a.from >= p.num_nodes || a.to >= p.num_nodes) {
      throw std::invalid_argument("arc " + std::to_string(i) + " has an end out of range");
    }
    if (a.capacity < 0) throw std::invalid_argument("arc " + std::to_string(i) + " has a negative capacity");
    if (a.capacity > std::numeric_limits<std::int64_t>::max() - total) {
      throw std::invalid_argument("capacities sum past the 64-bit range at arc " + std::to_string(i));
    }
    total += a.capacity;
  }
}

namespace {

// Residual graph in compressed form: residual arc 2i is input arc i, 2i+1 its reverse.
struct Residual {
  std::vector<std::uint32_t> head;   // per residual arc
  std::vector<std::int64_t> cap;     // residual capacity per residual arc
  std::vector<std::uint32_t> start;  // CSR: residual arcs out of node v
  std::vector<std::uint32_t> out;
};

Residual build(const FlowProblem& p) {
  Residual g;
  const std::size_t m = p.arcs.size();
  g.head.resize(2 * m);
  g.cap.resize(2 * m);
  g.start.assign(p.num_nodes + 1, 0);
  for (std::size_t i = 0; i < m; ++i) {
    g.head[2 * i] = p.arcs[i].to;
    g.head[2 * i + 1] = p.arcs[i].from;
    g.cap[2 * i] = p.arcs[i].capacity;
    g.cap[2 * i + 1] = 0;
    ++g.start[p.arcs[i].from + 1];
    ++g.start[p.arcs[i].to + 1];
  }
  for (std::uint32_t v = 0; v < p.num_nodes; ++v) g.start[v + 1] += g.start[v];
  g.out.resize(2 * m);
  std::vector<std::uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < m; ++i) {
    g.out[fill[p.arcs[i].from]++] = static_cast<std::uint32_t>(2 * i);
    g.out[fill[p.arcs[i].to]++] = static_cast<std::uint32_t>(2 * i + 1);
  }
  return g;
}

}  // namespace

FlowResult max_flow_dinic(const FlowProblem& p) {
  validate_flow_problem(p);
  const auto t0 = std::chrono::steady_clock::now();
  Residual g = build(p);
  const std::uint32_t n = p.num_nodes;
  std::vector<std::int32_t> level(n);
  std::vector<std::uint32_t> it(n);
  std::vector<std::uint32_t> queue(n);
  std::vector<std::uint32_t> path;  // residual arcs of the current path
  FlowResult r;
  auto bfs = [&]() {
    std::fill(level.begin(), level.end(), -1);
    std::size_t qh = 0, qt = 0;
    level[p.source] = 0;
    queue[qt++] = p.source;
    while (qh < qt) {
      const std::uint32_t v = queue[qh++];
      for (std::uint32_t k = g.start[v]; k < g.start[v + 1]; ++k) {
        const std::uint32_t a = g.out[k];
        if (g.cap[a] > 0 && level[g.head[a]] < 0) {
          level[g.head[a]] = level[v] + 1;
          queue[qt++] = g.head[a];
        }
      }
    }
    return level[p.sink] >= 0;
  };
  while (bfs()) {
    ++r.stats.phases;
    for (std::uint32_t v = 0; v < n; ++v) it[v] = g.start[v];
    // Iterative depth-first search for augmenting paths in the level graph.
    for (;;) {
      path.clear();
      std::uint32_t v = p.source;
      bool found = false;
      while (true) {
        if (v == p.sink) {
          found = true;
          break;
        }
        bool advanced = false;
        for (; it[v] < g.start[v + 1]; ++it[v]) {
          const std::uint32_t a = g.out[it[v]];
          const std::uint32_t w = g.head[a];
          if (g.cap[a] > 0 && level[w] == level[v] + 1) {
            path.push_back(a);
            v = w;
            advanced = true;
            break;
          }
        }
        if (advanced) continue;
        // Dead end: retreat and never come back to v in this phase.
        level[v] = -1;
        if (path.empty()) break;
        const std::uint32_t a = path.back();
        path.pop_back();
        v = g.head[a ^ 1u];
        ++it[v];
      }
      if (!found) break;
      std::int64_t push = std::numeric_limits<std::int64_t>::max();
      for (std::uint32_t a : path) push = std::min(push, g.cap[a]);
      for (std::uint32_t a : path) {
        g.cap[a] -= push;
        g.cap[a ^ 1u] += push;
      }
      r.value += push;
      ++r.stats.augmenting_paths;
    }
  }
  r.flow.resize(p.arcs.size());
  for (std::size_t i = 0; i < p.arcs.size(); ++i) r.flow[i] = p.arcs[i].capacity - g.cap[2 * i];
  // Source side of the minimum cut: reachable from s in the final residual graph.
  r.source_side.assign(n, 0);
  std::size_t qh = 0, qt = 0;
  r.source_side[p.source] = 1;
  queue[qt++] = p.source;
  while (qh < qt) {
    const std::uint32_t v = queue[qh++];
    for (std::uint32_t k = g.start[v]; k < g.start[v + 1]; ++k) {
      const std::uint32_t a = g.out[k];
      if (g.cap[a] > 0 && !r.source_side[g.head[a]]) {
        r.source_side[g.head[a]] = 1;
        queue[qt++] = g.head[a];
      }
    }
  }
  r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

namespace {

// preflow: the reversed preflow of min_cut (outflow ≥ inflow at inner nodes) instead of a flow.
std::string verify(const FlowProblem& p, std::int64_t value, const std::vector<std::int64_t>& flow,
                   const std::vector<char>& source_side, bool preflow) {
  if (flow.size() != p.arcs.size()) return "one flow value per arc";
  if (source_side.size() != p.num_nodes) return "one cut side per node";
  std::vector<std::int64_t> excess(p.num_nodes, 0);
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    if (flow[i] < 0 || flow[i] > p.arcs[i].capacity) return "arc " + std::to_string(i) + " violates its capacity";
    excess[p.arcs[i].to] += flow[i];
    excess[p.arcs[i].from] -= flow[i];
  }
  for (std::uint32_t v = 0; v < p.num_nodes; ++v) {
    if (v == p.source || v == p.sink) continue;
    if (!preflow && excess[v] != 0) return "flow is not conserved at node " + std::to_string(v);
    if (preflow && excess[v] > 0) return "node " + std::to_string(v) + " receives more than it sends";
  }
  if (-excess[p.source] != value) return "value differs from the source's net outflow";
  if (!source_side[p.source] || source_side[p.sink]) return "cut does not separate source and sink";
  std::int64_t cut = 0;
  for (const Arc& a : p.arcs) {
    if (source_side[a.from] && !source_side[a.to]) cut += a.capacity;
  }
  if (cut != value) return "flow value " + std::to_string(value) + " differs from cut capacity " + std::to_string(cut);
  // source_side is the residual reachable set of s (the same set for every maximum flow).
  std::vector<std::uint32_t> start(p.num_nodes + 1, 0), adj;
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    start[p.arcs[i].from + 1] += flow[i] < p.arcs[i].capacity;
    start[p.arcs[i].to + 1] += flow[i] > 0;
  }
  for (std::uint32_t v = 0; v < p.num_nodes; ++v) start[v + 1] += start[v];
  adj.resize(start[p.num_nodes]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    const Arc& a = p.arcs[i];
    if (flow[i] < a.capacity) adj[fill[a.from]++] = a.to;
    if (flow[i] > 0) adj[fill[a.to]++] = a.from;
  }
  std::vector<char> reached(p.num_nodes, 0);
  std::vector<std::uint32_t> queue{p.source};
  reached[p.source] = 1;
  for (std::size_t qh = 0; qh < queue.size(); ++qh)
    for (std::uint32_t k = start[queue[qh]]; k < start[queue[qh] + 1]; ++k)
      if (!reached[adj[k]]) reached[adj[k]] = 1, queue.push_back(adj[k]);
  for (std::uint32_t v = 0; v < p.num_nodes; ++v)
    if ((reached[v] != 0) != (source_side[v] != 0))
      return "node " + std::to_string(v) + (reached[v] ? " is" : " is not") +
             " reachable from the source in the residual graph, source_side says otherwise";
  return "";
}

}  // namespace

std::string verify_flow(const FlowProblem& p, const FlowResult& r) { return verify(p, r.value, r.flow, r.source_side, false); }

std::string verify_cut(const FlowProblem& p, const CutResult& r) { return verify(p, r.value, r.preflow, r.source_side, true); }

}  // namespace hexcycle::flow
