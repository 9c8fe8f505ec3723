#pragma once
// Internal: state of the primal-dual blossom phase (see blossom.cpp for the formulation and the
// representation invariants). Split over blossom.cpp (trees, events, blossom formation and
// closure) and blossom_augment.cpp (augmentation through blossoms, dissolution, checks).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "matching/huge_pages.h"
#include "matching/phases.h"

namespace hexcycle::matching::detail::bp {

// One step of a blossom's cycle: part, the edge to the next part and its step sign (see the
// representation invariants in blossom.cpp); one vector per blossom, so one allocation.
struct CycleStep {
  std::uint32_t part, edge;
  std::int8_t sign;
};

struct Blossom {
  std::vector<CycleStep> cyc;
  // F (pieces leaving the blossom that are in F), unsorted, materialised only while z > 0: it is
  // needed to commit dual changes into fz_ and for the certificate. Membership is read off the
  // state instead (see sigma()), which needs no per-piece index.
  std::vector<std::uint32_t> f;
  std::uint32_t stem = kNone;
  std::int8_t stem_s = 0;
  std::int8_t d0 = 0;  // departure sign at an original base part
  std::int64_t z = 0;
  bool alive = false;
};

struct Event {
  std::int64_t key;
  std::uint32_t id;  // edge id, or kBlossomEvent | surface id
  bool operator>(const Event& o) const { return key != o.key ? key > o.key : id > o.id; }
};
constexpr std::uint32_t kBlossomEvent = 0x80000000u;

enum class Outcome { Continue, Augmented };

class Phase {
 public:
  Phase(const PieceGraph& g, StartState& st, bool check) : g_(g), x_(st.x), pi_(st.pi), def_(st.def), check_(check) {
    const std::uint32_t n = g.n;
    assign_huge(top_, n, 0u);
    for (std::uint32_t v = 0; v < n; ++v) top_[v] = v;
    // Reserved, not touched: a laminar family has fewer than n blossoms, and regrowing these
    // arrays by doubling would fault fresh pages in on every copy.
    bl_.reserve(n);
    for (auto* a : {&bparent_, &pedge_, &mark_, &nsize_, &tree_}) reserve_huge(*a, 2 * static_cast<std::size_t>(n));
    for (auto* a : {&label_, &ps_}) reserve_huge(*a, 2 * static_cast<std::size_t>(n));
    for (auto* a : {&tlab_, &off_}) reserve_huge(*a, 2 * static_cast<std::size_t>(n));
    grow_ids(n);
    assign_huge(fz_, g.m(), std::int64_t{0});
    assign_huge(pending_, g.m(), kNoEvent);
    members_.resize(n);
  }

  BlossomResult run();

 private:
  // ---- ids and structure
  bool is_blossom(std::uint32_t id) const { return id >= g_.n; }
  Blossom& B(std::uint32_t id) { return bl_[id - g_.n]; }
  const Blossom& B(std::uint32_t id) const { return bl_[id - g_.n]; }
  void grow_ids(std::size_t total) {
    bparent_.resize(total, kNone);
    label_.resize(total, 0);
    tlab_.resize(total, 0);
    pedge_.resize(total, kNone);
    ps_.resize(total, 0);
    mark_.resize(total, 0);
    off_.resize(total, 0);
    nsize_.resize(total, 1);
    tree_.resize(total, kNone);
  }
  std::uint32_t new_blossom() {
    std::uint32_t id;
    if (!free_ids_.empty()) {
      id = free_ids_.back();
      free_ids_.pop_back();
    } else {
      id = g_.n + static_cast<std::uint32_t>(bl_.size());
      bl_.emplace_back();
      grow_ids(g_.n + bl_.size());
    }
    B(id) = Blossom{};
    B(id).alive = true;
    bparent_[id] = kNone;
    label_[id] = 0;
    pedge_[id] = kNone;
    off_[id] = 0;
    nsize_[id] = 0;
    return id;
  }
  // Calls f on every original node of id. Reentrant: nested calls use the stack above `base`.
  template <class F>
  void for_nodes(std::uint32_t id, F&& f) const {
    if (!is_blossom(id)) {
      f(id);
      return;
    }
    const std::size_t base = walk_.size();
    walk_.push_back(id);
    while (walk_.size() > base) {
      const std::uint32_t b = walk_.back();
      walk_.pop_back();
      for (const CycleStep& c : B(b).cyc) {
        if (is_blossom(c.part)) walk_.push_back(c.part);
        else f(c.part);
      }
    }
  }
  // Endpoint of e inside part p (an original node or a blossom): both endpoints climb their
  // blossom chains in lockstep, so the cost is the depth of the inner endpoint below p, not the
  // depth of the outer one below the surface.
  std::uint32_t attach(std::uint32_t p, std::uint32_t e) const {
    if (!is_blossom(p)) return p;
    for (std::uint32_t a = g_.eu[e], c = g_.ev[e];;) {
      if (a == p) return g_.eu[e];
      if (c == p) return g_.ev[e];
      if (a == kNone && c == kNone) throw std::logic_error("blossom: piece does not touch the part");
      if (a != kNone) a = bparent_[a];
      if (c != kNone) c = bparent_[c];
    }
  }
  // Local sign of piece e at surface surf: -1 iff e is in F of the surface blossom surf. A closed
  // blossom is tight: its boundary pieces other than the stem are at a bound and F is the set of
  // those at capacity, plus the stem iff its entry step is +1 (kappa(B, F) = 1 - def(B)). F stays
  // fixed under augmentations (they change boundary pieces only at the stem's entry and exit), so
  // the state gives membership in O(1).
  std::int8_t sigma(std::uint32_t surf, std::uint32_t e) const {
    if (!is_blossom(surf)) return 1;
    const Blossom& cb = B(surf);
    if (e == cb.stem) return cb.stem_s > 0 ? -1 : 1;
    return x_[e] == g_.cap[e] ? -1 : 1;
  }
  bool feasible(std::uint32_t e, int s) const { return s > 0 ? x_[e] < g_.cap[e] : x_[e] > 0; }
  std::int64_t residual(std::uint32_t e, int s) const { return s > 0 ? g_.cap[e] - x_[e] : x_[e]; }

  // ---- lazy duals
  std::int64_t lazy(std::uint32_t surf) const { return label_[surf] == 0 ? 0 : label_[surf] * (delta_ - tlab_[surf]); }
  // Node duals: pi_[v] + off_[top] (committed changes of the surface blossom) + its lazy change.
  std::int64_t pi_now(std::uint32_t v) const {
    const std::uint32_t t = top_[v];
    return pi_[v] + (is_blossom(t) ? off_[t] : 0) + lazy(t);
  }
  std::int64_t z_now(std::uint32_t b) const { return B(b).z + 2 * lazy(b); }
  std::int64_t rc(std::uint32_t e) const {
    const std::uint32_t u = g_.eu[e], v = g_.ev[e];
    std::int64_t r = 4 * g_.slope[e] - pi_now(u) - pi_now(v) + fz_[e];
    const std::uint32_t tu = top_[u], tv = top_[v];
    if (tu != tv) {
      if (is_blossom(tu) && label_[tu] != 0 && sigma(tu, e) < 0) r += 2 * lazy(tu);
      if (is_blossom(tv) && label_[tv] != 0 && sigma(tv, e) < 0) r += 2 * lazy(tv);
    }
    return r;
  }
  void commit(std::uint32_t surf) {
    if (label_[surf] == 0) return;
    const std::int64_t d = lazy(surf);
    if (d != 0) {
      if (is_blossom(surf)) {
        if (B(surf).z == 0) materialize_f(surf);
        off_[surf] += d;
        B(surf).z += 2 * d;
        for (std::uint32_t e : B(surf).f) fz_[e] += 2 * d;
      } else {
        pi_[surf] += d;
      }
    }
    tlab_[surf] = delta_;
  }
  // Moves the nodes of former part `part` (its offset already pushed into pi) under surface `surf`.
  // With record, notes them for the scans after closure (see close()): all their pieces change
  // class unless the part was outer, and an original node is checked for pieces strictly inside
  // their bounds.
  void adopt(std::uint32_t part, std::uint32_t surf, bool record) {
    const std::int64_t delta = (is_blossom(part) ? off_[part] : 0) - (is_blossom(surf) ? off_[surf] : 0);
    const std::uint8_t full = label_[part] == 1 ? 0 : 1;
    for_nodes(part, [&](std::uint32_t v) {
      pi_[v] += delta;
      top_[v] = surf;
      if (record) {
        new_nodes_.push_back(v);
        new_full_.push_back(full);
      }
    });
    if (record && !is_blossom(part)) open_nodes_.push_back(part);
    if (is_blossom(part)) off_[part] = 0;
  }
  std::uint32_t parent_surf(std::uint32_t surf) const {
    const std::uint32_t e = pedge_[surf];
    return top_[g_.eu[e]] == surf ? top_[g_.ev[e]] : top_[g_.eu[e]];
  }

  // ---- events
  struct Cls {
    int rate = 0;
    int s = 0;
    std::int64_t slack = 0;
  };
  Cls classify(std::uint32_t e) const;
  void push_edge(std::uint32_t e) {
    // keys are never below Delta: an event queued at Delta re-checks the piece when popped
    if (pending_[e] <= delta_) return;
    const Cls c = classify(e);
    if (c.rate == 0) return;
    if (c.slack < 0) throw std::logic_error("blossom: negative slack on piece " + std::to_string(e));
    const std::int64_t key = delta_ + c.slack / c.rate;
    if (pending_[e] <= key) return;  // an event at most as late is queued; it re-checks when popped
    pending_[e] = key;
    push_event({key, e}, event_class(e, c.rate));
  }
  int event_class(std::uint32_t e, int rate) const { return rate == 1 ? 0 : g_.eu[e] == g_.ev[e] ? 2 : 1; }
  // The queue: events at the current Delta in three stacks (most events on mesh instances, whose
  // costs take few distinct values): growth first, then other edges and expansions, loops last,
  // so that blossoms form from long cycles at once; later events in buckets by key. Keys are
  // never below Delta.
  void push_event(const Event& ev, int cls) {
    ++res_.events;
    if (ev.key == delta_) now_[cls].push_back(ev);
    else later({ev.key, (ev.id & kBlossomEvent) != 0}).push_back(ev);
  }
  // The bucket of (key k > Delta, expansion?) (created from a recycled vector if new).
  std::vector<Event>& later(std::pair<std::int64_t, bool> k) {
    auto it = buckets_.find(k);
    if (it != buckets_.end()) return it->second;
    std::vector<Event> v;
    if (!spare_.empty()) {
      v.swap(spare_.back());
      spare_.pop_back();
    }
    return buckets_.emplace(k, std::move(v)).first->second;
  }
  bool queue_empty() const { return now_[0].empty() && now_[1].empty() && now_[2].empty() && buckets_.empty(); }
  Event pop_event() {
    for (std::vector<Event>* s : {&now_[0], &now_[1], &now_[2]}) {
      if (s->empty()) continue;
      const Event ev = s->back();
      s->pop_back();
      return ev;
    }
    auto it = buckets_.begin();
    const Event ev = it->second.back();
    it->second.pop_back();
    if (it->second.empty()) {
      spare_.push_back(std::move(it->second));
      buckets_.erase(it);
    }
    return ev;
  }
  void scan(std::uint32_t surf) {
    for_nodes(surf, [&](std::uint32_t v) {
      for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
        const std::uint32_t e = g_.adj[i], o = g_.other(e, v);
        if (o != v && top_[o] == surf) continue;  // inside the blossom: no event
        push_edge(e);
      }
    });
  }
  void label(std::uint32_t surf, int d, std::uint32_t pe, int s, std::uint32_t tree) {
    tree_[surf] = tree;
    std::vector<std::uint32_t>& mv = members_[tree];
    if (mv.capacity() == 0) mv.reserve(16);  // trees regrow often: skip the smallest doublings
    mv.push_back(surf);
    label_[surf] = static_cast<std::int8_t>(d);
    tlab_[surf] = delta_;
    pedge_[surf] = pe;
    ps_[surf] = static_cast<std::int8_t>(s);
    if (is_blossom(surf) && d < 0) {
      // an inner blossom can only leave through its stem
      push_event({delta_ + B(surf).z / 2, kBlossomEvent | surf}, 1);
      if (B(surf).stem != kNone) push_edge(B(surf).stem);
      return;
    }
    scan(surf);
  }

  // ---- search
  bool solve_all();
  void new_tree(std::uint32_t r) { label(top_[r], 1, kNone, 0, r); }
  void dissolve_tree(std::uint32_t r, std::uint32_t expand);
  Outcome on_edge(std::uint32_t e, const Cls& c);
  Outcome form_blossom(std::uint32_t n1, std::uint32_t n2, std::uint32_t e, int s, std::uint32_t* out);
  std::uint32_t make_blossom(std::vector<CycleStep> cyc, std::uint32_t base_surf);
  Outcome check_deficient(std::uint32_t b);
  Outcome close(std::uint32_t b, std::uint32_t* out);
  void materialize_f(std::uint32_t b);
  void augment_up(std::uint32_t t, std::uint32_t w, int a, std::uint32_t exit_e);
  void augment_blossom(std::uint32_t b, std::uint32_t w, int a, std::uint32_t exit_e);
  struct AugCall;
  void augment_one(const AugCall& c);
  void traverse_part(std::uint32_t p, std::uint32_t e_in, int s_in, std::uint32_t e_out, int s_out, std::uint32_t depth);
  std::uint32_t split_top(std::uint32_t b);
  void dissolve(std::uint32_t b);
  void check_state() const;

  const PieceGraph& g_;
  std::vector<std::int64_t>& x_;
  std::vector<std::int64_t>& pi_;
  std::vector<std::int64_t>& def_;
  bool check_;
  std::vector<std::uint32_t> top_, bparent_, pedge_, free_ids_;
  std::vector<std::int8_t> label_, ps_;
  std::vector<std::int64_t> tlab_, fz_, off_;
  std::vector<std::uint32_t> nsize_, new_nodes_;  // sizes; nodes added to the blossom being formed
  std::vector<std::uint8_t> new_full_;            // per new node: all its pieces change class
  std::vector<std::uint32_t> open_nodes_;         // new original nodes, for the closure scan
  struct AugCall {
    std::uint32_t b, w;
    int a;
    std::uint32_t exit_e;
    std::uint32_t pos;    // chain_[pos] == b and chain_[pos - 1] is b's part holding w, or kNone
    std::uint32_t depth;  // nesting level below the blossom augment_blossom started at
  };
  std::vector<AugCall> aug_stack_;           // pending augment_one calls (augment_blossom is iterative)
  std::vector<std::uint32_t> chain_;         // blossom chains of the walk's nodes: w, its parent, ...
  mutable std::vector<std::uint32_t> walk_;  // for_nodes stack
  std::vector<std::uint32_t> scratch_p1_, scratch_p2_, scratch_tops_, scratch_freed_, scratch_work_, scratch_parts_;
  std::vector<std::uint32_t> mark_;
  std::uint32_t stamp_ = 0;
  std::vector<Blossom> bl_;
  // Events after Delta by key (a monotone bucket queue: keys never fall below Delta, and on mesh
  // instances they take few distinct values, so this beats a binary heap's cache misses); at
  // equal keys blossom expansions come after edges (an augmentation first can spare the
  // expansion's tree restart); emptied buckets' vectors are kept for reuse.
  std::map<std::pair<std::int64_t, bool>, std::vector<Event>> buckets_;
  std::vector<std::vector<Event>> spare_;
  std::vector<Event> now_[3];  // growth, other edges and blossom expansions, loops
  static constexpr std::int64_t kNoEvent = std::numeric_limits<std::int64_t>::max();
  std::vector<std::int64_t> pending_;  // per piece: key of its queued event (kNoEvent if none)
  std::int64_t delta_ = 0;
  std::vector<std::uint32_t> tree_;                  // root node of the tree of a labelled surface
  std::vector<std::vector<std::uint32_t>> members_;  // per root: surfaces labelled in its tree
  std::vector<std::uint32_t> scratch_mem_;           // dissolve_tree swaps buffers with members_
  std::vector<std::uint32_t> touched_;               // roots of the last augmentation
  std::vector<std::uint32_t> scratch_roots_;
  BlossomResult res_;
};

}  // namespace hexcycle::matching::detail::bp
