// flow::max_flow (declared in maxflow.h): push-relabel.
#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "flow/maxflow.h"

namespace hexcycle::flow {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// A residual arc; arcs[k].rev is its reverse. The residual arcs out of v are
// arcs[first[v] .. first[v + 1]), in input order.
struct ResidualArc {
  std::uint32_t head, rev;
  std::int64_t cap;
};

// Goldberg–Tarjan push-relabel. Labels are lower bounds on the residual distance to the sink;
// label n means "cannot reach the sink" (the node waits for the second phase). Phase 1 keeps
// the active nodes (excess > 0, label < n) in one list per label and discharges a highest one;
// every node with label 1 … n-1 is also in a doubly linked list per label, so that an emptied
// label (a gap) lifts every node above it to n at once.
class PushRelabel {
 public:
  explicit PushRelabel(const FlowProblem& p)
      : n_(p.num_nodes), s_(p.source), t_(p.sink), first_(n_ + 1, 0), pos_(p.arcs.size(), kNone), excess_(n_, 0) {
    // An arc followed by its reverse (an undirected edge written as two arcs) shares one
    // residual pair: pair_[i] marks arc i as the first of such a pair.
    const std::size_t m = p.arcs.size();
    pair_.assign(m, 0);
    for (std::size_t i = 0; i < m; ++i) {
      const Arc& a = p.arcs[i];
      if (a.from == a.to) continue;
      ++first_[a.from + 1];
      ++first_[a.to + 1];
      if (i + 1 < m && p.arcs[i + 1].from == a.to && p.arcs[i + 1].to == a.from) pair_[i] = 1, ++i;
    }
    for (std::uint32_t v = 0; v < n_; ++v) first_[v + 1] += first_[v];
    arcs_.reset(new ResidualArc[first_[n_]]);  // every entry is written below
    std::vector<std::uint32_t> fill(first_.begin(), first_.end() - 1);
    for (std::size_t i = 0; i < m; ++i) {
      const Arc& a = p.arcs[i];
      if (a.from == a.to) continue;
      const std::uint32_t k = fill[a.from]++, r = fill[a.to]++;
      arcs_[k] = {a.to, r, a.capacity};
      arcs_[r] = {a.from, k, pair_[i] ? p.arcs[i + 1].capacity : 0};
      pos_[i] = k;
      if (pair_[i]) pos_[++i] = r;
    }
    label_.assign(n_, n_);
    current_.assign(first_.begin(), first_.end() - 1);
    active_.assign(n_, kNone);
    next_active_.assign(n_, kNone);
    all_.assign(n_, kNone);
    next_.assign(n_, kNone);
    prev_.assign(n_, kNone);
  }

  FlowResult run(const FlowProblem& p) {
    FlowResult r;
    for (std::uint32_t k = first_[s_]; k < first_[s_ + 1]; ++k) {
      ResidualArc& a = arcs_[k];
      if (a.cap == 0) continue;
      excess_[a.head] += a.cap;
      excess_[s_] -= a.cap;
      arcs_[a.rev].cap += a.cap;
      a.cap = 0;
    }
    first_phase();
    r.value = excess_[t_];
    second_phase();
    r.flow.resize(p.arcs.size(), 0);
    for (std::size_t i = 0; i < p.arcs.size(); ++i) {
      if (pos_[i] == kNone) continue;
      if (!pair_[i]) {
        r.flow[i] = arcs_[arcs_[pos_[i]].rev].cap;
        continue;
      }
      // Net flow along arc i; the pair's two residual capacities always sum to both capacities.
      const std::int64_t net = p.arcs[i].capacity - arcs_[pos_[i]].cap;
      r.flow[i] = std::max<std::int64_t>(net, 0);
      r.flow[i + 1] = std::max<std::int64_t>(-net, 0);
      ++i;
    }
    r.source_side.assign(n_, 0);
    std::vector<std::uint32_t> queue{s_};
    r.source_side[s_] = 1;
    for (std::size_t qh = 0; qh < queue.size(); ++qh) {
      const std::uint32_t v = queue[qh];
      for (std::uint32_t k = first_[v]; k < first_[v + 1]; ++k) {
        const ResidualArc& a = arcs_[k];
        if (a.cap > 0 && !r.source_side[a.head]) r.source_side[a.head] = 1, queue.push_back(a.head);
      }
    }
    r.stats = stats_;
    return r;
  }

 private:
  void add_active(std::uint32_t v) {
    const std::uint32_t d = label_[v];
    next_active_[v] = active_[d];
    active_[d] = v;
    max_active_ = std::max(max_active_, d);
  }
  void add_label(std::uint32_t v) {
    const std::uint32_t d = label_[v];
    prev_[v] = kNone;
    next_[v] = all_[d];
    if (all_[d] != kNone) prev_[all_[d]] = v;
    all_[d] = v;
    max_label_ = std::max(max_label_, d);
  }
  void remove_label(std::uint32_t v) {
    const std::uint32_t d = label_[v];
    if (prev_[v] != kNone) next_[prev_[v]] = next_[v];
    else all_[d] = next_[v];
    if (next_[v] != kNone) prev_[next_[v]] = prev_[v];
  }

  // Exact labels: residual distance to t by backward breadth-first search; the rest get n.
  void global_relabel() {
    ++stats_.global_relabels;
    std::fill(label_.begin(), label_.end(), n_);
    std::fill(active_.begin(), active_.begin() + max_label_ + 1, kNone);
    std::fill(all_.begin(), all_.begin() + max_label_ + 1, kNone);
    max_label_ = max_active_ = 0;
    queue_.clear();
    queue_.push_back(t_);
    label_[t_] = 0;
    for (std::size_t qh = 0; qh < queue_.size(); ++qh) {
      const std::uint32_t w = queue_[qh];
      const std::uint32_t d = label_[w] + 1;
      for (std::uint32_t k = first_[w]; k < first_[w + 1]; ++k) {
        const ResidualArc& a = arcs_[k];
        const std::uint32_t u = a.head;
        if (label_[u] != n_ || u == s_ || arcs_[a.rev].cap == 0) continue;
        label_[u] = d;
        current_[u] = first_[u];
        add_label(u);
        if (excess_[u] > 0) add_active(u);
        queue_.push_back(u);
      }
    }
  }

  // Every node with a label above `gap` can no longer reach t.
  void lift_above(std::uint32_t gap) {
    ++stats_.gaps;
    for (std::uint32_t d = gap + 1; d <= max_label_; ++d) {
      for (std::uint32_t v = all_[d]; v != kNone; v = next_[v]) label_[v] = n_;
      all_[d] = kNone;
      active_[d] = kNone;
    }
    max_label_ = gap == 0 ? 0 : gap - 1;
  }

  void discharge(std::uint32_t v) {
    for (;;) {
      const std::uint32_t d = label_[v];
      const std::uint32_t end = first_[v + 1];
      for (std::uint32_t k = current_[v]; k < end; ++k) {
        ResidualArc& a = arcs_[k];
        if (a.cap == 0 || label_[a.head] + 1 != d) continue;
        const std::uint32_t w = a.head;
        const std::int64_t delta = std::min(excess_[v], a.cap);
        if (w != t_ && excess_[w] == 0) add_active(w);
        a.cap -= delta;
        arcs_[a.rev].cap += delta;
        excess_[v] -= delta;
        excess_[w] += delta;
        ++stats_.pushes;
        if (excess_[v] == 0) {
          current_[v] = k;
          return;
        }
      }
      ++stats_.relabels;
      std::uint32_t best = n_, best_arc = first_[v];
      for (std::uint32_t k = first_[v]; k < end; ++k) {
        const ResidualArc& a = arcs_[k];
        if (a.cap > 0 && label_[a.head] < best) best = label_[a.head], best_arc = k;
      }
      work_ += 12 + (end - first_[v]);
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
      current_[v] = best_arc;
      add_label(v);
    }
  }

  // Maximum preflow: afterwards excess_[t_] is the maximum flow's value.
  void first_phase() {
    // A global relabelling after about as much relabelling work as one costs (hi_pr's measure).
    const std::size_t period = 6 * static_cast<std::size_t>(n_) + first_[n_] / 2;
    global_relabel();
    for (;;) {
      if (work_ > period) {
        work_ = 0;
        global_relabel();
      }
      while (max_active_ > 0 && active_[max_active_] == kNone) --max_active_;
      const std::uint32_t v = active_[max_active_];
      if (v == kNone) return;
      active_[max_active_] = next_active_[v];
      discharge(v);
    }
  }

  // The excess left at nodes that cannot reach t goes back to s: push-relabel towards s in
  // first-in first-out order, labels starting as the residual distances to s. No push reaches
  // t (a node with excess cannot reach t), so the value stays.
  void second_phase() {
    std::fill(label_.begin(), label_.end(), kNone);
    queue_.clear();
    queue_.push_back(s_);
    label_[s_] = 0;
    for (std::size_t qh = 0; qh < queue_.size(); ++qh) {
      const std::uint32_t w = queue_[qh];
      for (std::uint32_t k = first_[w]; k < first_[w + 1]; ++k) {
        const ResidualArc& a = arcs_[k];
        if (label_[a.head] != kNone || arcs_[a.rev].cap == 0) continue;
        label_[a.head] = label_[w] + 1;
        queue_.push_back(a.head);
      }
    }
    queue_.clear();
    for (std::uint32_t v = 0; v < n_; ++v) {
      current_[v] = first_[v];
      if (v != s_ && v != t_ && excess_[v] > 0) queue_.push_back(v);
    }
    for (std::size_t qh = 0; qh < queue_.size(); ++qh) {
      const std::uint32_t v = queue_[qh];
      while (excess_[v] > 0) {
        const std::uint32_t end = first_[v + 1];
        std::uint32_t k = current_[v];
        for (; k < end && excess_[v] > 0; ++k) {
          ResidualArc& a = arcs_[k];
          if (a.cap == 0 || label_[a.head] + 1 != label_[v]) continue;
          const std::uint32_t w = a.head;
          const std::int64_t delta = std::min(excess_[v], a.cap);
          if (w != s_ && excess_[w] == 0) queue_.push_back(w);
          a.cap -= delta;
          arcs_[a.rev].cap += delta;
          excess_[v] -= delta;
          excess_[w] += delta;
          ++stats_.pushes;
          if (excess_[v] == 0) break;
        }
        current_[v] = std::min(k, end - 1);
        if (excess_[v] == 0) break;
        ++stats_.relabels;
        std::uint32_t best = kNone;
        for (k = first_[v]; k < end; ++k) {
          const ResidualArc& a = arcs_[k];
          if (a.cap > 0 && label_[a.head] < best) best = label_[a.head], current_[v] = k;
        }
        if (best == kNone) throw std::logic_error("push-relabel: excess at node " + std::to_string(v) + " cannot return to s");
        label_[v] = best + 1;
      }
    }
  }

  std::uint32_t n_, s_, t_;
  std::vector<std::uint32_t> first_, pos_;
  std::vector<char> pair_;
  std::unique_ptr<ResidualArc[]> arcs_;
  std::vector<std::int64_t> excess_;
  std::vector<std::uint32_t> label_, current_, active_, next_active_, all_, next_, prev_, queue_;
  std::uint32_t max_active_ = 0, max_label_ = 0;
  std::size_t work_ = 0;
  FlowStats stats_;
};

}  // namespace

FlowResult max_flow(const FlowProblem& p) {
  validate_flow_problem(p);
  const auto t0 = std::chrono::steady_clock::now();
  PushRelabel solver(p);
  FlowResult r = solver.run(p);
  r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexcycle::flow
