// flow::max_flow and flow::min_cut (declared in maxflow.h): push-relabel.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "flow/maxflow.h"

namespace hexcycle::flow {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// A residual arc; arcs[k].rev is its reverse. The residual arcs out of v are
// arcs[first[v] .. first[v + 1]), in input order. Cap is std::int32_t when every residual
// capacity fits (12 bytes an arc instead of 16: less memory to fill and to scan).
//
// The top bit of `to` says whether the reverse arc has residual capacity: pushes keep it up to
// date at no cost (they write both arcs anyway), and the backward breadth-first searches of the
// global relabelling read it from the arc they scan instead of fetching the reverse from
// elsewhere in memory. Node ids therefore stay below 2^31 (validate_flow_problem).
constexpr std::uint32_t kOpen = 1u << 31;

template <class Cap>
struct ResidualArc {
  std::uint32_t to, rev;  // to: head | kOpen when arcs[rev].cap > 0
  Cap cap;
  std::uint32_t head() const { return to & ~kOpen; }
  bool reverse_open() const { return (to & kOpen) != 0; }
};

// Input arc i and i + 1 share one residual pair when i + 1 is i's reverse (an undirected edge
// written as two arcs); loops get no residual arcs.
bool pairs_with_next(const FlowProblem& p, std::size_t i) {
  const Arc& a = p.arcs[i];
  return i + 1 < p.arcs.size() && p.arcs[i + 1].from == a.to && p.arcs[i + 1].to == a.from;
}

// Goldberg–Tarjan push-relabel. Labels are lower bounds on the residual distance to the sink;
// label n means "cannot reach the sink" (the node waits for the second phase). Phase 1 keeps
// the active nodes (excess > 0, label < n) in one list per label and discharges a highest one;
// every node with label 1 … n-1 is also in a doubly linked list per label, so that an emptied
// label (a gap) lifts every node above it to n at once. The per-label lists grow with the
// highest label met (labels stay far below n on most graphs).
//
// reversed: the residual graph of the reversed problem (every arc turned round, source and
// sink swapped), whose maximum preflow is min_cut's phase 1.
template <class Cap>
class PushRelabel {
 public:
  PushRelabel(const FlowProblem& p, bool reversed) : n_(p.num_nodes), node_(n_ + 1) {
    const std::size_t m = p.arcs.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Arc& a = p.arcs[i];
      if (a.from == a.to) continue;
      ++node_[a.from + 1].first;
      ++node_[a.to + 1].first;
      if (pairs_with_next(p, i)) ++i;
    }
    for (std::uint32_t v = 0; v < n_; ++v) node_[v + 1].first += node_[v].first;
    arcs_.reset(new ResidualArc<Cap>[node_[n_].first]);  // every entry is written by load
    load(p, reversed);
  }

  // The residual graph of p (reversed: of the reversed problem) with no flow, every node at
  // rest: a fresh start in the same memory.
  void load(const FlowProblem& p, bool reversed) {
    s_ = reversed ? p.sink : p.source;
    t_ = reversed ? p.source : p.sink;
    reversed_ = reversed;
    for (Node& v : node_) v = {0, v.first, v.first, kNone, kNone, kNone};  // current: the fill position, first
    const std::size_t m = p.arcs.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Arc& a = p.arcs[i];
      if (a.from == a.to) continue;
      const std::uint32_t k = node_[a.from].current++, r = node_[a.to].current++;
      const bool paired = pairs_with_next(p, i);
      const auto forward = static_cast<Cap>(a.capacity), backward = static_cast<Cap>(paired ? p.arcs[i + 1].capacity : 0);
      const Cap cap_k = reversed ? backward : forward, cap_r = reversed ? forward : backward;
      arcs_[k] = {a.to | (cap_r > 0 ? kOpen : 0), r, cap_k};
      arcs_[r] = {a.from | (cap_k > 0 ? kOpen : 0), k, cap_r};
      if (paired) ++i;
    }
    for (Node& v : node_) v.current = v.first;
    label_.assign(n_, n_);
    active_.clear();
    all_.clear();
    max_active_ = max_label_ = 0;
    work_ = 0;
  }

  // Maximum preflow: afterwards node_[t_].excess is the maximum flow's value. With a budget,
  // gives up (false) once its work (pushes, relabel scans, global relabellings) passes it.
  bool first_phase(std::size_t budget = std::numeric_limits<std::size_t>::max()) {
    const std::size_t pushes_before = stats_.pushes;
    for (std::uint32_t k = node_[s_].first; k < node_[s_ + 1].first; ++k) {
      ResidualArc<Cap>& a = arcs_[k];
      if (a.cap == 0) continue;
      node_[a.head()].excess += a.cap;
      node_[s_].excess -= a.cap;
      push(a, a.cap);
    }
    // A global relabelling after about as much relabelling work as one costs (hi_pr's measure).
    const std::size_t period = 6 * static_cast<std::size_t>(n_) + node_[n_].first / 2;
    const std::size_t relabelling = n_ + node_[n_].first;
    std::size_t spent = relabelling;
    global_relabel();
    for (;;) {
      if (work_ > period) {
        spent += work_ + relabelling;
        work_ = 0;
        global_relabel();
      }
      spent_ = spent + work_ + stats_.pushes - pushes_before;
      if (spent_ > budget) return false;
      while (max_active_ > 0 && active_[max_active_] == kNone) --max_active_;
      const std::uint32_t v = active_[max_active_];
      if (v == kNone) return true;
      active_[max_active_] = node_[v].next_active;
      discharge(v);
    }
  }

  // The excess left at nodes that cannot reach t goes back to s: push-relabel towards s in
  // first-in first-out order, labels starting as the residual distances to s. No push reaches
  // t (a node with excess cannot reach t), so the value stays. With a budget, gives up (false)
  // once its work (pushes and relabel scans) passes it.
  bool second_phase(std::size_t budget = std::numeric_limits<std::size_t>::max()) {
    std::size_t spent = 0;
    std::fill(label_.begin(), label_.end(), kNone);
    queue_.clear();
    queue_.push_back(s_);
    label_[s_] = 0;
    for (std::size_t qh = 0; qh < queue_.size(); ++qh) {
      const std::uint32_t w = queue_[qh];
      for (std::uint32_t k = node_[w].first; k < node_[w + 1].first; ++k) {
        const ResidualArc<Cap>& a = arcs_[k];
        if (!a.reverse_open() || label_[a.head()] != kNone) continue;
        label_[a.head()] = label_[w] + 1;
        queue_.push_back(a.head());
      }
    }
    // A node is queued when its excess becomes positive and leaves the queue with none, so a
    // ring of n entries holds the queue.
    queue_.assign(n_, 0);
    std::size_t head = 0, tail = 0;
    auto enqueue = [&](std::uint32_t v) {
      queue_[tail] = v;
      tail = tail + 1 == n_ ? 0 : tail + 1;
    };
    std::size_t queued = 0;
    for (std::uint32_t v = 0; v < n_; ++v) {
      node_[v].current = node_[v].first;
      if (v != s_ && v != t_ && node_[v].excess > 0) enqueue(v), ++queued;
    }
    for (; queued > 0; --queued) {
      const std::uint32_t v = queue_[head];
      head = head + 1 == n_ ? 0 : head + 1;
      while (node_[v].excess > 0) {
        const std::uint32_t end = node_[v + 1].first;
        std::uint32_t k = node_[v].current;
        for (; k < end && node_[v].excess > 0; ++k) {
          ResidualArc<Cap>& a = arcs_[k];
          if (a.cap == 0 || label_[a.head()] + 1 != label_[v]) continue;
          const std::uint32_t w = a.head();
          const auto delta = static_cast<Cap>(std::min<std::int64_t>(node_[v].excess, a.cap));
          if (w != s_ && node_[w].excess == 0) enqueue(w), ++queued;
          push(a, delta);
          node_[v].excess -= delta;
          node_[w].excess += delta;
          ++stats_.pushes;
          ++spent;
          if (node_[v].excess == 0) break;
        }
        node_[v].current = std::min(k, end - 1);
        if (node_[v].excess == 0) break;
        ++stats_.relabels;
        std::uint32_t best = kNone;
        for (k = node_[v].first; k < end; ++k) {
          const ResidualArc<Cap>& a = arcs_[k];
          if (a.cap > 0 && label_[a.head()] < best) best = label_[a.head()], node_[v].current = k;
        }
        if (best == kNone) throw std::logic_error("push-relabel: excess at node " + std::to_string(v) + " cannot return to s");
        label_[v] = best + 1;
        spent += end - node_[v].first;
        if (spent > budget) return false;
      }
    }
    return true;
  }

  std::int64_t sink_excess() const { return node_[t_].excess; }

  // Per node: 1 if it can reach the sink in the residual graph (backward search from t).
  std::vector<char> reaches_sink() { return residual_search(t_, true); }

  // Per node: 1 if the source reaches it in the residual graph.
  std::vector<char> reached_from_source() { return residual_search(s_, false); }

  // Breadth-first search of the residual graph from `from`: along open arcs, or (backward) along
  // arcs whose reverse is open, which finds the nodes that reach `from`.
  std::vector<char> residual_search(std::uint32_t from, bool backward) {
    std::vector<char> in(n_, 0);
    queue_.assign(1, from);
    in[from] = 1;
    for (std::size_t qh = 0; qh < queue_.size(); ++qh) {
      const std::uint32_t v = queue_[qh];
      for (std::uint32_t k = node_[v].first; k < node_[v + 1].first; ++k) {
        const ResidualArc<Cap>& a = arcs_[k];
        if ((backward ? a.reverse_open() : a.cap > 0) && !in[a.head()]) in[a.head()] = 1, queue_.push_back(a.head());
      }
    }
    return in;
  }

  // The flow on every input arc (in the input's direction, also when reversed), read back from
  // the residual capacities: input arcs are met in the order the constructor filled them.
  std::vector<std::int64_t> arc_flows(const FlowProblem& p) {
    const std::size_t m = p.arcs.size();
    std::vector<std::int64_t> flow(m, 0);
    for (Node& v : node_) v.current = v.first;
    for (std::size_t i = 0; i < m; ++i) {
      const Arc& a = p.arcs[i];
      if (a.from == a.to) continue;
      const std::uint32_t k = node_[a.from].current++, r = node_[a.to].current++;
      if (!pairs_with_next(p, i)) {
        flow[i] = arcs_[reversed_ ? k : r].cap;
        continue;
      }
      // Net flow along arc i; the pair's two residual capacities always sum to both capacities.
      const std::int64_t net = a.capacity - arcs_[reversed_ ? r : k].cap;
      flow[i] = std::max<std::int64_t>(net, 0);
      flow[i + 1] = std::max<std::int64_t>(-net, 0);
      ++i;
    }
    return flow;
  }

  const FlowStats& stats() const { return stats_; }
  std::size_t spent() const { return spent_; }  // the work of the last first_phase

 private:
  // delta > 0 units along a, and the reverse_open bits of a and its reverse.
  void push(ResidualArc<Cap>& a, Cap delta) {
    ResidualArc<Cap>& b = arcs_[a.rev];
    a.cap -= delta;
    a.to |= kOpen;
    b.cap += delta;
    if (a.cap == 0) b.to &= ~kOpen;
  }
  void grow_labels(std::uint32_t d) {
    if (d < active_.size()) return;
    const std::size_t size = std::min<std::size_t>(n_, std::max<std::size_t>(2 * active_.size(), d + 16));
    active_.resize(size, kNone);
    all_.resize(size, kNone);
  }
  void add_active(std::uint32_t v) {
    const std::uint32_t d = label_[v];
    node_[v].next_active = active_[d];
    active_[d] = v;
    max_active_ = std::max(max_active_, d);
  }
  void add_label(std::uint32_t v) {
    const std::uint32_t d = label_[v];
    grow_labels(d);
    node_[v].prev = kNone;
    node_[v].next = all_[d];
    if (all_[d] != kNone) node_[all_[d]].prev = v;
    all_[d] = v;
    max_label_ = std::max(max_label_, d);
  }
  void remove_label(std::uint32_t v) {
    const std::uint32_t d = label_[v];
    if (node_[v].prev != kNone) node_[node_[v].prev].next = node_[v].next;
    else all_[d] = node_[v].next;
    if (node_[v].next != kNone) node_[node_[v].next].prev = node_[v].prev;
  }

  // Exact labels: residual distance to t by backward breadth-first search; the rest get n.
  void global_relabel() {
    ++stats_.global_relabels;
    std::fill(label_.begin(), label_.end(), n_);
    grow_labels(0);
    std::fill(active_.begin(), active_.begin() + max_label_ + 1, kNone);
    std::fill(all_.begin(), all_.begin() + max_label_ + 1, kNone);
    max_label_ = max_active_ = 0;
    queue_.clear();
    queue_.push_back(t_);
    label_[t_] = 0;
    for (std::size_t qh = 0; qh < queue_.size(); ++qh) {
      const std::uint32_t w = queue_[qh];
      const std::uint32_t d = label_[w] + 1;
      for (std::uint32_t k = node_[w].first; k < node_[w + 1].first; ++k) {
        const ResidualArc<Cap>& a = arcs_[k];
        const std::uint32_t u = a.head();
        if (!a.reverse_open() || label_[u] != n_ || u == s_) continue;
        label_[u] = d;
        node_[u].current = node_[u].first;
        add_label(u);
        if (node_[u].excess > 0) add_active(u);
        queue_.push_back(u);
      }
    }
  }

  // Every node with a label above `gap` can no longer reach t.
  void lift_above(std::uint32_t gap) {
    ++stats_.gaps;
    for (std::uint32_t d = gap + 1; d <= max_label_; ++d) {
      for (std::uint32_t v = all_[d]; v != kNone; v = node_[v].next) label_[v] = n_;
      all_[d] = kNone;
      active_[d] = kNone;
    }
    max_label_ = gap == 0 ? 0 : gap - 1;
  }

  void discharge(std::uint32_t v) {
    for (;;) {
      const std::uint32_t d = label_[v];
      const std::uint32_t end = node_[v + 1].first;
      for (std::uint32_t k = node_[v].current; k < end; ++k) {
        ResidualArc<Cap>& a = arcs_[k];
        if (a.cap == 0 || label_[a.head()] + 1 != d) continue;
        const std::uint32_t w = a.head();
        const auto delta = static_cast<Cap>(std::min<std::int64_t>(node_[v].excess, a.cap));
        if (w != t_ && node_[w].excess == 0) add_active(w);
        push(a, delta);
        node_[v].excess -= delta;
        node_[w].excess += delta;
        ++stats_.pushes;
        if (node_[v].excess == 0) {
          node_[v].current = k;
          return;
        }
      }
      ++stats_.relabels;
      std::uint32_t best = n_, best_arc = node_[v].first;
      for (std::uint32_t k = node_[v].first; k < end; ++k) {
        const ResidualArc<Cap>& a = arcs_[k];
        if (a.cap > 0 && label_[a.head()] < best) best = label_[a.head()], best_arc = k;
      }
      work_ += 12 + (end - node_[v].first);
      remove_label(v);
      if (all_[d] == kNone) {
        lift_above(d);
        label_[v] = n_;
        return;
      }
      if (best + 1 >= n_) {
        label_[v] = n_;
        return;
      }
      label_[v] = best + 1;
      node_[v].current = best_arc;
      add_label(v);
    }
  }

  std::uint32_t n_, s_ = 0, t_ = 0;
  bool reversed_ = false;
  // Per node (one more: node_[n_].first ends the last node's arcs), in one record so that
  // handling a node touches one cache line; labels apart, read for every arc scanned.
  struct Node {
    std::int64_t excess = 0;
    std::uint32_t first = 0, current = 0, next_active = kNone, next = kNone, prev = kNone;
  };
  std::vector<Node> node_;
  std::unique_ptr<ResidualArc<Cap>[]> arcs_;
  std::vector<std::uint32_t> label_, active_, all_, queue_;
  std::uint32_t max_active_ = 0, max_label_ = 0;
  std::size_t work_ = 0, spent_ = 0;
  FlowStats stats_;
};

// 32-bit residual capacities suffice when no residual arc can exceed 2^31 - 1: one holds at
// most its own capacity plus its pair's.
bool fits_32_bits(const FlowProblem& p) {
  std::int64_t top = 0;
  for (const Arc& a : p.arcs) top = std::max(top, a.capacity);
  return top <= std::numeric_limits<std::int32_t>::max() / 2;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

template <class Cap>
FlowResult run_max_flow(const FlowProblem& p) {
  const double c0 = cpu_seconds();
  PushRelabel<Cap> solver(p, false);
  const double build = cpu_seconds() - c0;
  solver.first_phase();
  FlowResult r;
  r.value = solver.sink_excess();
  solver.second_phase();
  r.flow = solver.arc_flows(p);
  r.source_side = solver.reached_from_source();
  r.stats = solver.stats();
  r.stats.build_seconds = build;
  return r;
}

// Two ways to the same result, whose speeds differ by orders of magnitude on some graphs (either
// one): phase 1 on the reversed problem (a maximum preflow from t to s; a node reaches s in its
// residual graph exactly when s reaches it in the residual graph of the original problem's
// maximum flows: residual arcs turn round with the problem, and returning a preflow's excess
// changes no residual arc into the nodes that reach the sink), or both phases on the problem
// itself. They take turns in the same memory with a doubling work budget, forward first, so
// that the slower one costs at most about twice the faster. The outputs do not depend on which
// finishes (the value and that node set are unique); the counters (restarts) do, deterministically.
template <class Cap>
CutResult run_min_cut(const FlowProblem& p, bool with_preflow) {
  const double c0 = cpu_seconds();
  PushRelabel<Cap> solver(p, false);
  const double build = cpu_seconds() - c0;
  std::size_t budget = 4 * (static_cast<std::size_t>(p.num_nodes) + 2 * p.arcs.size()), restarts = 0;
  bool reversed = false;
  for (;;) {
    // Forward, phase 2 shares phase 1's budget.
    if (solver.first_phase(budget) && (reversed || solver.second_phase(budget - solver.spent()))) break;
    reversed = !reversed;
    solver.load(p, reversed);
    budget *= 2;
    ++restarts;
  }
  CutResult r;
  r.value = solver.sink_excess();
  r.source_side = reversed ? solver.reaches_sink() : solver.reached_from_source();
  if (with_preflow) r.preflow = solver.arc_flows(p);
  r.stats = solver.stats();
  r.stats.build_seconds = build;
  r.stats.restarts = restarts;
  r.stats.reversed = reversed;
  return r;
}

}  // namespace

FlowResult max_flow(const FlowProblem& p) {
  validate_flow_problem(p);
  const auto t0 = std::chrono::steady_clock::now();
  FlowResult r = fits_32_bits(p) ? run_max_flow<std::int32_t>(p) : run_max_flow<std::int64_t>(p);
  r.stats.seconds = seconds_since(t0);
  return r;
}

CutResult min_cut(const FlowProblem& p, bool with_preflow) {
  validate_flow_problem(p);
  const auto t0 = std::chrono::steady_clock::now();
  CutResult r = fits_32_bits(p) ? run_min_cut<std::int32_t>(p, with_preflow) : run_min_cut<std::int64_t>(p, with_preflow);
  r.stats.seconds = seconds_since(t0);
  return r;
}

}  // namespace hexcycle::flow
