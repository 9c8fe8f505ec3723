#include "matching/min_cost_flow.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace hexcycle::matching::detail {
namespace {
constexpr std::int64_t kInf = std::numeric_limits<std::int64_t>::max() / 4;
constexpr std::uint32_t kUnset = 0xffffffffu;
}  // namespace

DoubleCoverFlow::DoubleCoverFlow(const PieceGraph& g)
    : g_(g), n_(g.n), fa_(g.m(), 0), fb_(g.m(), 0), pot_(2 * static_cast<std::size_t>(g.n), 0),
      ex_(2 * static_cast<std::size_t>(g.n), 0) {
  for (std::uint32_t v = 0; v < n_; ++v) {
    ex_[v] = g.b[v];
    ex_[n_ + v] = -g.b[v];
  }
  // Saturate the negative-cost arcs: potentials 0 are then feasible; the imbalances they leave
  // are routed like the supplies.
  for (std::uint32_t e = 0; e < g.m(); ++e) {
    if (g.slope[e] >= 0) continue;
    const std::uint32_t u = g.eu[e], v = g.ev[e];
    const std::int64_t c = g.cap[e];
    if (u == v) {
      fa_[e] = 2 * c;
      ex_[v] -= 2 * c;
      ex_[n_ + v] += 2 * c;
    } else {
      fa_[e] = c;
      ex_[u] -= c;
      ex_[n_ + v] += c;
      fb_[e] = c;
      ex_[v] -= c;
      ex_[n_ + u] += c;
    }
  }
}

DoubleCoverFlow::Arc DoubleCoverFlow::arc(std::uint32_t x, std::uint32_t i) const {
  const bool right = x >= n_;
  const std::uint32_t v = right ? x - n_ : x;
  const std::uint32_t e = g_.adj[i];
  const std::uint32_t eu = g_.eu[e], ev = g_.ev[e];
  if (eu == ev) {
    if (!right) return {n_ + v, 2 * g_.cap[e] - fa_[e], g_.slope[e]};
    return {v, fa_[e], -g_.slope[e]};
  }
  const std::uint32_t w = eu == v ? ev : eu;
  // v' is the tail of arc a iff v == eu; v'' is the head of arc a iff v == ev.
  const bool use_a = right ? v == ev : v == eu;
  const std::int64_t f = use_a ? fa_[e] : fb_[e];
  if (!right) return {n_ + w, g_.cap[e] - f, g_.slope[e]};
  return {w, f, -g_.slope[e]};
}

void DoubleCoverFlow::push(std::uint32_t x, std::uint32_t i, std::int64_t amount) {
  const bool right = x >= n_;
  const std::uint32_t v = right ? x - n_ : x;
  const std::uint32_t e = g_.adj[i];
  const std::uint32_t eu = g_.eu[e], ev = g_.ev[e];
  const bool use_a = eu == ev || (right ? v == ev : v == eu);
  std::int64_t& f = use_a ? fa_[e] : fb_[e];
  f += right ? -amount : amount;
  ex_[x] -= amount;
  ex_[arc(x, i).head] += amount;
}

bool DoubleCoverFlow::balanced() const {
  for (std::int64_t e : ex_)
    if (e != 0) return false;
  return true;
}

void DoubleCoverFlow::solve(std::uint32_t max_phases) {
  complete_ = false;
  for (phases_ = 0;;) {
    if (balanced()) {
      complete_ = true;
      return;
    }
    if (phases_ == max_phases) return;
    ++phases_;
    if (!dijkstra()) {
      complete_ = true;
      return;
    }
    blocking_flow();
  }
}

// Shortest reduced-cost distances from all nodes with excess; raises the potentials by them
// (capped at the largest distance found, which keeps every residual reduced cost >= 0).
bool DoubleCoverFlow::dijkstra() {
  const std::uint32_t nn = 2 * n_;
  dist_.assign(nn, kInf);
  using Item = std::pair<std::int64_t, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  for (std::uint32_t x = 0; x < nn; ++x)
    if (ex_[x] > 0) {
      dist_[x] = 0;
      pq.push({0, x});
    }
  std::int64_t maxd = 0;
  bool sink_reached = false;
  while (!pq.empty()) {
    const auto [d, x] = pq.top();
    pq.pop();
    if (d != dist_[x]) continue;
    maxd = std::max(maxd, d);
    if (ex_[x] < 0) sink_reached = true;
    const std::uint32_t v = x >= n_ ? x - n_ : x;
    for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
      const Arc a = arc(x, i);
      if (a.residual <= 0) continue;
      const std::int64_t nd = d + a.cost + pot_[x] - pot_[a.head];
      if (nd < dist_[a.head]) {
        dist_[a.head] = nd;
        pq.push({nd, a.head});
      }
    }
  }
  if (!sink_reached) return false;
  for (std::uint32_t x = 0; x < nn; ++x) pot_[x] += std::min(dist_[x], maxd);
  return true;
}

// Dinic on the zero-reduced-cost residual arcs, from the nodes with excess to the nodes with a
// deficit, until no such path remains. Iterative: paths may be long.
void DoubleCoverFlow::blocking_flow() {
  const std::uint32_t nn = 2 * n_;
  std::vector<std::uint32_t> q, path_nodes, path_arcs;
  q.reserve(nn);
  auto under = [&](std::uint32_t x) { return x >= n_ ? x - n_ : x; };
  for (;;) {
    level_.assign(nn, kUnset);
    q.clear();
    for (std::uint32_t x = 0; x < nn; ++x)
      if (ex_[x] > 0) {
        level_[x] = 0;
        q.push_back(x);
      }
    const std::size_t num_sources = q.size();
    bool reached = false;
    for (std::size_t h = 0; h < q.size(); ++h) {
      const std::uint32_t x = q[h];
      if (ex_[x] < 0) reached = true;
      const std::uint32_t v = under(x);
      for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
        const Arc a = arc(x, i);
        if (a.residual > 0 && level_[a.head] == kUnset && a.cost + pot_[x] - pot_[a.head] == 0) {
          level_[a.head] = level_[x] + 1;
          q.push_back(a.head);
        }
      }
    }
    if (!reached) return;
    it_.resize(nn);
    for (std::uint32_t x = 0; x < nn; ++x) it_[x] = g_.adj_start[under(x)];
    std::int64_t progress = 0;
    for (std::size_t k0 = 0; k0 < num_sources; ++k0) {
      const std::uint32_t s = q[k0];
      while (ex_[s] > 0 && level_[s] == 0) {
        path_nodes.assign(1, s);
        path_arcs.clear();
        std::int64_t sent = 0;
        while (!path_nodes.empty()) {
          const std::uint32_t x = path_nodes.back();
          if (x != s && ex_[x] < 0) {
            std::int64_t f = std::min(ex_[s], -ex_[x]);
            for (std::size_t k = 0; k < path_arcs.size(); ++k)
              f = std::min(f, arc(path_nodes[k], path_arcs[k]).residual);
            for (std::size_t k = 0; k < path_arcs.size(); ++k) push(path_nodes[k], path_arcs[k], f);
            sent = f;
            break;
          }
          const std::uint32_t end = g_.adj_start[under(x) + 1];
          bool advanced = false;
          for (; it_[x] < end; ++it_[x]) {
            const Arc a = arc(x, it_[x]);
            if (a.residual > 0 && level_[a.head] == level_[x] + 1 && a.cost + pot_[x] - pot_[a.head] == 0) {
              path_arcs.push_back(it_[x]);
              path_nodes.push_back(a.head);
              advanced = true;
              break;
            }
          }
          if (advanced) continue;
          level_[x] = kUnset;  // dead end for this phase
          path_nodes.pop_back();
          if (path_nodes.empty()) break;
          path_arcs.pop_back();
          ++it_[path_nodes.back()];
        }
        if (sent == 0) break;
        progress += sent;
      }
    }
    if (progress == 0) return;
  }
}

std::vector<bool> DoubleCoverFlow::residual_reachable() const {
  const std::uint32_t nn = 2 * n_;
  std::vector<bool> seen(nn, false);
  std::vector<std::uint32_t> st;
  for (std::uint32_t x = 0; x < nn; ++x)
    if (ex_[x] > 0) {
      seen[x] = true;
      st.push_back(x);
    }
  while (!st.empty()) {
    const std::uint32_t x = st.back();
    st.pop_back();
    const std::uint32_t v = x >= n_ ? x - n_ : x;
    for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
      const Arc a = arc(x, i);
      if (a.residual > 0 && !seen[a.head]) {
        seen[a.head] = true;
        st.push_back(a.head);
      }
    }
  }
  return seen;
}

}  // namespace hexcycle::matching::detail
