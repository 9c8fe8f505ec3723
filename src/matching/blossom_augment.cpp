// Augmentation through blossoms (routes along the cycles, re-basing), dissolution of blossoms
// and the debug invariant check of the blossom phase (see blossom.cpp).
#include <algorithm>
#include <stdexcept>
#include <string>

#include "matching/blossom_phase.h"

namespace hexcycle::matching::detail::bp {

// Walks from tree node t (path leaves it at original node w with step a on exit_e) to the root,
// applying parent steps and routing through blossoms; the root loses 1 deficiency.
void Phase::augment_up(std::uint32_t t, std::uint32_t w, int a, std::uint32_t exit_e) {
  for (;;) {
    const std::uint32_t pe = pedge_[t];
    if (is_blossom(t)) {
      if (label_[t] > 0) {
        augment_blossom(t, w, a, exit_e);
      } else {
        const std::uint32_t win = attach(t, pe);
        augment_blossom(t, win, ps_[t], pe);
        B(t).stem_s = static_cast<std::int8_t>(-ps_[t]);
      }
    }
    if (pe == kNone) {
      --def_[tree_[t]];
      touched_.push_back(tree_[t]);
      return;
    }
    const int s = ps_[t];
    x_[pe] += s;
    const std::uint32_t pw = top_[g_.eu[pe]] == t ? g_.ev[pe] : g_.eu[pe];
    w = pw;
    a = s;
    exit_e = pe;
    t = top_[pw];
  }
}

// Applies the internal walk of blossom b from its base to original node w arriving with local
// sign -a (so that an external step a at w balances it), then makes w's part the base and
// exit_e (step a) the stem. See the representation invariants above. Iterative (an explicit
// stack of per-blossom calls), so nesting depth costs no machine stack: each call reads only its
// own blossom and the stems of its parts, and the calls it issues touch disjoint sub-blossoms.
void Phase::augment_blossom(std::uint32_t b, std::uint32_t w, int a, std::uint32_t exit_e) {
  if (!aug_stack_.empty()) throw std::logic_error("blossom: augment_blossom is not reentrant");
  chain_.clear();
  aug_stack_.push_back({b, w, a, exit_e, kNone, 0});
  while (!aug_stack_.empty()) {
    const AugCall c = aug_stack_.back();
    aug_stack_.pop_back();
    res_.max_depth = std::max<std::size_t>(res_.max_depth, c.depth);
    augment_one(c);
  }
}

// One level of augment_blossom: b's own cycle; sub-blossoms are queued on aug_stack_. The part
// holding w comes from w's blossom chain, computed once per walk endpoint (a call for w's part
// reuses it one level down), so a walk through d nested levels costs O(d), not O(d^2).
void Phase::augment_one(const AugCall& c) {
  const std::uint32_t b = c.b, w = c.w, exit_e = c.exit_e, below = c.depth + 1;
  const int a = c.a;
  std::uint32_t pos = c.pos;
  if (pos == kNone) {
    const std::size_t start = chain_.size();
    for (std::uint32_t q = w; q != b; q = bparent_[q]) {
      if (q == kNone) throw std::logic_error("blossom: node not inside blossom");
      chain_.push_back(q);
    }
    if (chain_.size() == start) throw std::logic_error("blossom: walk endpoint is the blossom itself");
    chain_.push_back(b);
    pos = static_cast<std::uint32_t>(chain_.size() - 1);
  }
  Blossom& cb = B(b);
  const std::size_t m = cb.cyc.size();
  const std::uint32_t pj = chain_[pos - 1];
  std::size_t j = 0;
  while (cb.cyc[j].part != pj) ++j;
  auto step = [&](std::size_t i) {
    x_[cb.cyc[i].edge] += cb.cyc[i].sign;
    cb.cyc[i].sign = static_cast<std::int8_t>(-cb.cyc[i].sign);
  };
  if (j == 0) {
    if (is_blossom(pj)) {
      aug_stack_.push_back({pj, w, a, exit_e, pos - 1, below});
    } else if (a != cb.d0) {
      // full cycle: +2 d0 at the base
      for (std::size_t i = 0; i < m; ++i) {
        const std::uint32_t ein = i == 0 ? kNone : cb.cyc[i - 1].edge;
        if (i > 0) traverse_part(cb.cyc[i].part, ein, cb.cyc[i - 1].sign * -1, cb.cyc[i].edge, cb.cyc[i].sign, below);
        step(i);
      }
      cb.d0 = static_cast<std::int8_t>(a);
    }
  } else {
    bool forward;
    if (is_blossom(pj)) {
      const Blossom& pb = B(pj);
      forward = cb.cyc[j - 1].edge == pb.stem && cb.cyc[j - 1].sign == pb.stem_s;
    } else {
      forward = cb.cyc[j - 1].sign == -a;
    }
    // the cycle steps walked: 0 .. j-1 forward, m-1 down to j backward
    const std::size_t count = forward ? j : m - j;
    auto idx = [&](std::size_t t) { return forward ? t : m - 1 - t; };
    // base part exit
    if (is_blossom(cb.cyc[0].part)) {
      const std::uint32_t e0 = cb.cyc[idx(0)].edge;
      const std::uint32_t at = attach(cb.cyc[0].part, e0);
      aug_stack_.push_back({cb.cyc[0].part, at, cb.cyc[idx(0)].sign, e0, kNone, below});
    }
    // intermediate parts
    for (std::size_t t = 1; t < count; ++t) {
      const std::size_t ia = idx(t - 1), ib = idx(t);
      const std::uint32_t p = forward ? cb.cyc[ib].part : cb.cyc[ib + 1].part;
      traverse_part(p, cb.cyc[ia].edge, cb.cyc[ia].sign, cb.cyc[ib].edge, cb.cyc[ib].sign, below);
    }
    if (is_blossom(pj)) aug_stack_.push_back({pj, w, a, exit_e, pos - 1, below});
    for (std::size_t t = 0; t < count; ++t) step(idx(t));
    std::rotate(cb.cyc.begin(), cb.cyc.begin() + static_cast<std::ptrdiff_t>(j), cb.cyc.end());
    cb.d0 = is_blossom(pj) ? 0 : static_cast<std::int8_t>(a);
  }
  cb.stem = exit_e;
  cb.stem_s = static_cast<std::int8_t>(-a);
}

// A walk passes through part p over cycle steps (e_in, s_in) and (e_out, s_out) (steps as
// applied, before flipping). If p is a blossom, route inside it from the stem entry to the
// other step's endpoint and make that step p's stem.
void Phase::traverse_part(std::uint32_t p, std::uint32_t e_in, int s_in, std::uint32_t e_out, int s_out, std::uint32_t depth) {
  if (!is_blossom(p)) return;
  const Blossom& pb = B(p);
  const bool in_is_stem = e_in == pb.stem && s_in == pb.stem_s;
  const bool out_is_stem = e_out == pb.stem && s_out == pb.stem_s;
  if (!in_is_stem && !out_is_stem) throw std::logic_error("blossom: part traversed without its stem");
  const std::uint32_t ex = in_is_stem ? e_out : e_in;
  const int sx = in_is_stem ? s_out : s_in;
  aug_stack_.push_back({p, attach(p, ex), sx, ex, kNone, depth});
}

// Splits the top level of surface blossom b (z = 0, duals committed, unlabelled): its parts
// become unlabelled surfaces, blossom parts keep their structure. The largest blossom part takes
// over b's id so its nodes keep their top and offset (small-to-large); the others' nodes move.
// Returns the former id of the largest blossom part (now b), or kNone if b had no blossom part.
// O(parts + nodes of the parts other than the largest).
std::uint32_t Phase::split_top(std::uint32_t b) {
  const std::vector<CycleStep> cyc = std::move(B(b).cyc);
  std::uint32_t big = kNone;
  for (const CycleStep& c : cyc)
    if (is_blossom(c.part) && (big == kNone || nsize_[c.part] > nsize_[big])) big = c.part;
  const std::int64_t o = off_[b];
  for (const CycleStep& c : cyc) {
    const std::uint32_t p = c.part;
    if (p == big) continue;
    bparent_[p] = kNone;
    label_[p] = 0;
    for_nodes(p, [&](std::uint32_t v) {
      pi_[v] += o;
      top_[v] = p;
    });
    if (is_blossom(p)) off_[p] = 0;
  }
  if (big == kNone) {
    B(b) = Blossom{};
    free_ids_.push_back(b);
    return kNone;
  }
  // big's content moves into b's id; b's nodes keep their top and offset.
  B(b) = std::move(B(big));
  nsize_[b] = nsize_[big];
  for (const CycleStep& c : B(b).cyc) bparent_[c.part] = b;
  B(big) = Blossom{};
  free_ids_.push_back(big);
  bparent_[b] = kNone;
  label_[b] = 0;
  return big;
}

// Dissolves surface blossom b (z = 0, duals committed, unlabelled) and, level by level, every
// blossom part with z = 0 that surfaces (those are not tight in general: closure may have
// absorbed pieces strictly inside their bounds). Iterative.
void Phase::dissolve(std::uint32_t b) {
  std::vector<std::uint32_t>& work = scratch_work_;
  std::vector<std::uint32_t>& parts = scratch_parts_;
  work.assign(1, b);
  while (!work.empty()) {
    const std::uint32_t t = work.back();
    work.pop_back();
    parts.clear();
    for (const CycleStep& c : B(t).cyc) parts.push_back(c.part);
    const std::uint32_t big = split_top(t);
    for (std::uint32_t p : parts) {
      if (p == big) p = t;
      if (is_blossom(p) && B(p).z == 0) work.push_back(p);
    }
  }
}

void Phase::check_state() const {
  for (std::uint32_t e = 0; e < g_.m(); ++e) {
    if (x_[e] < 0 || x_[e] > g_.cap[e]) throw std::logic_error("blossom check: x out of bounds");
    if (top_[g_.eu[e]] != top_[g_.ev[e]] || g_.eu[e] == g_.ev[e]) {
      if (g_.eu[e] == g_.ev[e] && is_blossom(top_[g_.eu[e]])) continue;
      const std::int64_t r = rc(e);
      if ((x_[e] < g_.cap[e] && r < 0) || (x_[e] > 0 && r > 0))
        throw std::logic_error("blossom check: complementary slackness violated on piece " + std::to_string(e));
    }
  }
  std::vector<std::int64_t> deg(g_.n, 0);
  for (std::uint32_t e = 0; e < g_.m(); ++e) {
    deg[g_.eu[e]] += x_[e];
    deg[g_.ev[e]] += x_[e];
  }
  for (std::uint32_t v = 0; v < g_.n; ++v)
    if (deg[v] + def_[v] != g_.b[v]) throw std::logic_error("blossom check: deficiency bookkeeping");
}

}  // namespace hexcycle::matching::detail::bp
