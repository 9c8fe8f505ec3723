#include "matching/min_cost_flow.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <map>
#include <utility>

#include "matching/huge_pages.h"

namespace hexcycle::matching::detail {
namespace {
constexpr std::int64_t kInf = std::numeric_limits<std::int64_t>::max() / 4;
constexpr std::uint32_t kUnset = 0xffffffffu;
constexpr std::uint32_t kSettled = 0xfffffffeu;  // level_ during Dijkstra
constexpr std::uint32_t kDead = 0xfffffffdu;     // level_ of a dead end in a blocking flow round
}  // namespace

DoubleCoverFlow::DoubleCoverFlow(const PieceGraph& g) : g_(g), n_(g.n) {
  for (auto* a : {&fa_, &fb_}) assign_huge(*a, g.m(), std::int64_t{0});
  for (auto* a : {&pot_, &ex_}) assign_huge(*a, 2 * static_cast<std::size_t>(g.n), std::int64_t{0});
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

void DoubleCoverFlow::refresh_sources() {
  std::size_t k = 0;
  for (std::uint32_t x : sources_)
    if (ex_[x] > 0) sources_[k++] = x;
  sources_.resize(k);
}

void DoubleCoverFlow::solve(std::uint32_t max_phases, std::uint64_t max_work) {
  complete_ = false;
  work_ = 0;
  // Pushes never create excess (a path's inner nodes stay balanced, a deficit is filled at most
  // to 0), so the sources are the initial ones, filtered as they drain.
  sources_.clear();
  for (std::uint32_t x = 0; x < 2 * n_; ++x)
    if (ex_[x] > 0) sources_.push_back(x);
  assign_huge(dist_, 2 * static_cast<std::size_t>(n_), kInf);
  assign_huge(level_, 2 * static_cast<std::size_t>(n_), kUnset);
  assign_huge(it_, 2 * static_cast<std::size_t>(n_), 0u);
  for (phases_ = 0;;) {
    refresh_sources();
    if (sources_.empty()) {  // the excesses sum to 0: balanced
      complete_ = true;
      return;
    }
    if (phases_ == max_phases || work_ > max_work) return;
    ++phases_;
    if (!dijkstra()) {
      complete_ = true;
      return;
    }
    blocking_flow();
  }
}

// Shortest reduced-cost distances from all nodes with excess, then potentials raised so that
// the shortest paths to deficits become tight and every residual reduced cost stays >= 0.
// With many sources the search runs to the end and raises each potential by min(d, max d)
// (paths of several lengths become tight at once); with few, it stops at the first deficit
// (distance D) and lowers each settled node by D - d (equivalent, and it touches only the ball).
bool DoubleCoverFlow::dijkstra() {
  const std::uint32_t nn = 2 * n_;
  const bool full = sources_.size() * 32 >= nn;
  // Monotone bucket queue by distance (reduced costs are >= 0): mesh instances have few distinct
  // distances, so buckets beat a binary heap; stale entries are skipped when popped.
  std::map<std::int64_t, std::vector<std::uint32_t>> buckets;
  touched_.clear();
  std::vector<std::uint32_t>& first = buckets[0];
  for (std::uint32_t x : sources_) {
    dist_[x] = 0;
    touched_.push_back(x);
    first.push_back(x);
  }
  std::int64_t maxd = 0;
  bool sink_reached = false;
  settled_.clear();
  while (!buckets.empty()) {
    auto it = buckets.begin();
    if (it->second.empty()) {
      buckets.erase(it);
      continue;
    }
    const std::int64_t d = it->first;
    const std::uint32_t x = it->second.back();
    it->second.pop_back();
    if (d != dist_[x]) continue;
    if (level_[x] == kSettled) continue;
    level_[x] = kSettled;
    settled_.push_back(x);
    maxd = std::max(maxd, d);
    if (ex_[x] < 0) {
      sink_reached = true;
      if (!full) break;
    }
    const std::uint32_t v = x >= n_ ? x - n_ : x;
    work_ += g_.adj_start[v + 1] - g_.adj_start[v] + 1;
    for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
      const Arc a = arc(x, i);
      if (a.residual <= 0) continue;
      const std::int64_t nd = d + a.cost + pot_[x] - pot_[a.head];
      if (nd < dist_[a.head]) {
        if (dist_[a.head] == kInf) touched_.push_back(a.head);
        dist_[a.head] = nd;
        buckets[nd].push_back(a.head);
      }
    }
  }
  if (sink_reached) {
    if (full) {
      for (std::uint32_t x = 0; x < nn; ++x) pot_[x] += std::min(dist_[x], maxd);
    } else {
      for (std::uint32_t x : settled_) pot_[x] -= maxd - dist_[x];
    }
  }
  for (std::uint32_t x : touched_) {
    dist_[x] = kInf;
    level_[x] = kUnset;
  }
  return sink_reached;
}

// Dinic on the zero-reduced-cost residual arcs, from the nodes with excess to the nodes with a
// deficit (levels up to the nearest deficit), until no such path remains. Iterative: paths
// may be long. Touches only the nodes its searches reach.
void DoubleCoverFlow::blocking_flow() {
  std::vector<std::uint32_t>& q = touched_;
  std::vector<std::uint32_t> path_nodes, path_arcs;
  auto under = [&](std::uint32_t x) { return x >= n_ ? x - n_ : x; };
  auto visit = [&](std::uint32_t x, std::uint32_t lev) {
    level_[x] = lev;
    it_[x] = g_.adj_start[under(x)];
    q.push_back(x);
  };
  for (;;) {
    refresh_sources();
    q.clear();
    for (std::uint32_t x : sources_) visit(x, 0);
    std::uint32_t sink_level = kUnset;
    for (std::size_t h = 0; h < q.size(); ++h) {
      const std::uint32_t x = q[h];
      if (level_[x] >= sink_level) break;
      if (ex_[x] < 0) {
        sink_level = level_[x];
        continue;
      }
      const std::uint32_t v = under(x);
      work_ += 2 * (g_.adj_start[v + 1] - g_.adj_start[v]) + 1;  // this search and the paths' scans
      for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
        const Arc a = arc(x, i);
        if (a.residual > 0 && level_[a.head] == kUnset && a.cost + pot_[x] - pot_[a.head] == 0) visit(a.head, level_[x] + 1);
      }
    }
    std::int64_t progress = 0;
    if (sink_level != kUnset) {
      for (std::uint32_t s : sources_) {
        while (ex_[s] > 0 && level_[s] == 0) {
          path_nodes.assign(1, s);
          path_arcs.clear();
          std::int64_t sent = 0;
          while (!path_nodes.empty()) {
            const std::uint32_t x = path_nodes.back();
            if (x != s && ex_[x] < 0) {
              std::int64_t f = std::min(ex_[s], -ex_[x]);
              for (std::size_t k = 0; k < path_arcs.size(); ++k) f = std::min(f, arc(path_nodes[k], path_arcs[k]).residual);
              for (std::size_t k = 0; k < path_arcs.size(); ++k) push(path_nodes[k], path_arcs[k], f);
              sent = f;
              break;
            }
            bool advanced = false;
            if (level_[x] < sink_level) {
              const std::uint32_t end = g_.adj_start[under(x) + 1];
              for (; it_[x] < end; ++it_[x]) {
                const Arc a = arc(x, it_[x]);
                if (a.residual > 0 && level_[a.head] == level_[x] + 1 && a.cost + pot_[x] - pot_[a.head] == 0) {
                  path_arcs.push_back(it_[x]);
                  path_nodes.push_back(a.head);
                  advanced = true;
                  break;
                }
              }
            }
            if (advanced) continue;
            level_[x] = kDead;  // dead end for this round
            path_nodes.pop_back();
            if (path_nodes.empty()) break;
            path_arcs.pop_back();
            ++it_[path_nodes.back()];
          }
          if (sent == 0) break;
          progress += sent;
        }
      }
    }
    for (std::uint32_t x : q) level_[x] = kUnset;
    q.clear();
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
