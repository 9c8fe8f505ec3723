// Primal-dual blossom phase for capacitated perfect b-matching, on the piece graph as it is.
//
// Formulation (Pulleyblank's capacitated b-matching blossoms, Edmonds & Johnson 1970; the
// design follows Müller-Hannemann & Schwartz, JEA 1999): minimise c x subject to deg_x = b,
// 0 <= x <= u and, for every node set S and F subset of delta(S) with b(S) + u(F) odd,
//   x(E(S)) + x(F) <= floor((b(S) + u(F)) / 2),
// equivalently  kappa(S, F) := x(delta(S) \ F) + (u - x)(F) >= 1.
// Reduced cost rc_e = c_e - pi_u - pi_v + sum{z_B : e in E(B) or e in F_B}. Complementary
// slackness: x_e < u_e => rc_e >= 0, x_e > 0 => rc_e <= 0, z_B > 0 => kappa(B) = 1.
//
// Representation invariants.
//  * Changes are +-1 steps on edges. At an original node the local sign of a step is the step;
//    at a blossom B it is sigma_B(e) * step with sigma_B(e) = -1 iff e in F_B. A tight blossom
//    (kappa = 1, def 0) behaves like a node of demand 1: its one "matched unit" sits on its stem.
//  * A labelled surface node N has a departure sign d_N (+1 outer, -1 inner); it is reached
//    through pedge[N] whose step ps[N] arrives at N with local sign -d_N. Outer duals rise,
//    inner duals fall: pi += d * delta, z_B += 2 d delta.
//  * A blossom is a cycle parts[0..k] (parts[0] the base part), edges[i] joining parts[i] and
//    parts[i+1 mod k+1] with step sign[i], stored as cyc[i] = {part, edge, sign} (feasible:
//    residual >= 1 in that direction, and an edge listed twice with the same sign has residual
//    >= 2). At an original non-base part the two cycle steps have opposite signs; at a blossom
//    part one of them is the part's stem entry (stem, stem_s); at an original base both have
//    sign d0. Every part is reachable from the base with either parity, so routes exist to any
//    node with the required parity.
//  * A blossom formed in a search is closed before any dual change: boundary edges strictly
//    inside their bounds are absorbed (detour part) and a stem with residual >= 2 absorbs the
//    parent (wrap); after closure kappa = 1 - def(B), so z_B may grow. A closed blossom stays
//    tight, so F_B is read off the state (sigma()); its piece list exists only while z_B > 0.
//  * Every deficient node roots an alternating tree; all trees grow against one dual clock Delta
//    (lazy duals: a labelled surface's change is d * (Delta - tlab)). An event queue holds edge
//    events keyed by the Delta at which their slack reaches 0 (lower bounds, re-checked when
//    popped; at most one queued per piece unless a sooner one is needed) and inner-blossom
//    expansion times: events at the current Delta in stacks, later ones in buckets by key.
//    Tight edges between two trees augment; within a tree they form blossoms. After an
//    augmentation the two trees dissolve (their blossoms with z = 0 too) and regrow from their
//    roots if still deficient; an inner blossom whose dual reaches 0 is dissolved and its tree
//    regrows. Augmentations walk nested blossoms with an explicit stack (blossom_augment.cpp).
//    Internal costs are 4 * slope so that, all duals starting even, every event time is an
//    integer.
//  * Small-to-large: forming a blossom keeps the id of its largest labelled blossom part (whose
//    content moves to a fresh child id) and dissolving hands the id to the largest part;
//    node duals are pi_[v] + off_[top] so that only the nodes of the smaller parts move.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "matching/blossom_phase.h"

namespace hexcycle::matching::detail {
namespace bp {

Phase::Cls Phase::classify(std::uint32_t e) const {
  Cls c;
  const std::uint32_t u = g_.eu[e], v = g_.ev[e];
  const std::uint32_t tu = top_[u], tv = top_[v];
  if (u == v) {
    if (is_blossom(tu) || label_[tu] == 0) return c;
    const int s = label_[tu];
    if (!feasible(e, s)) return c;
    c.rate = 2;
    c.s = s;
    c.slack = s * rc(e);
    return c;
  }
  if (tu == tv) return c;
  const int du = label_[tu], dv = label_[tv];
  if (du == 0 && dv == 0) return c;
  // rc(e) inlined, each surface's sign and lazy change looked up once (hot path)
  const int gu = du ? sigma(tu, e) : 1, gv = dv ? sigma(tv, e) : 1;
  const int su = du * gu, sv = dv * gv;
  for (int s : {su, sv}) {
    if (s == 0 || !feasible(e, s)) continue;
    int rate;
    if (du == 0 || dv == 0) rate = 1;
    else if (su == sv) rate = 2;
    else continue;
    const std::int64_t lu = du ? du * (delta_ - tlab_[tu]) : 0, lv = dv ? dv * (delta_ - tlab_[tv]) : 0;
    const bool bu = is_blossom(tu), bv = is_blossom(tv);
    std::int64_t r = 4 * g_.slope[e] - (pi_[u] + (bu ? off_[tu] : 0) + lu) - (pi_[v] + (bv ? off_[tv] : 0) + lv) + fz_[e];
    if (bu && gu < 0) r += 2 * lu;
    if (bv && gv < 0) r += 2 * lv;
    if (check_ && r != rc(e)) throw std::logic_error("blossom: inlined reduced cost differs on piece " + std::to_string(e));
    c.rate = rate;
    c.s = s;
    c.slack = s * r;
    return c;
  }
  return c;
}

// All deficient nodes grow alternating trees at once against one dual clock (Delta).
bool Phase::solve_all() {
  std::int64_t left = 0;
  for (std::uint32_t r = 0; r < g_.n; ++r)
    if (def_[r] > 0) {
      left += def_[r];
      new_tree(r);
    }
  while (left > 0) {
    if (queue_empty()) {
      std::uint32_t r = 0;
      while (def_[r] == 0) ++r;
      res_.feasible = false;
      res_.reason = "node " + std::to_string(r) + " keeps deficiency " + std::to_string(def_[r]) + " (" + std::to_string(left) +
                    " units left in total): no augmenting path remains, so an odd set "
                    "or a cut around its alternating tree is deficient";
      return false;
    }
    const Event ev = pop_event();
    if (ev.id & kBlossomEvent) {
      const std::uint32_t b = ev.id & ~kBlossomEvent;
      if (!B(b).alive || bparent_[b] != kNone || label_[b] != -1) continue;
      const std::int64_t key = tlab_[b] + B(b).z / 2;
      if (key != ev.key) continue;
      if (key > delta_) {
        delta_ = key;
        ++res_.dual_updates;
      }
      // inner blossom dual reached 0: dissolve it and regrow its tree (duals kept)
      ++res_.expanded;
      ++res_.restarts;
      dissolve_tree(tree_[b], b);
      continue;
    }
    const std::uint32_t e = ev.id;
    pending_[e] = kNoEvent;
    const Cls c = classify(e);
    if (c.rate == 0) {
      ++res_.stale_events;
      continue;
    }
    const std::int64_t key = delta_ + c.slack / c.rate;
    if (key > ev.key) {
      ++res_.stale_events;
      pending_[e] = key;
      push_event({key, e}, event_class(e, c.rate));
      continue;
    }
    if (key < delta_ || c.slack < 0) throw std::logic_error("blossom: event in the past");
    if (c.slack % c.rate != 0) throw std::logic_error("blossom: odd slack between tree nodes");
    Cls now = c;  // the slack falls at the rate per unit of Delta: it is 0 at key
    now.slack -= c.rate * (key - delta_);
    if (key > delta_) {
      delta_ = key;
      ++res_.dual_updates;
    }
    if (check_) {
      const Cls again = classify(e);
      if (again.rate != now.rate || again.s != now.s || again.slack != now.slack)
        throw std::logic_error("blossom: slack not linear in Delta on piece " + std::to_string(e));
    }
    if (on_edge(e, now) == Outcome::Augmented) {
      ++res_.augmentations;
      left -= 2;
      std::vector<std::uint32_t>& roots = scratch_roots_;  // swapped, so both buffers are reused
      roots.clear();
      roots.swap(touched_);
      std::sort(roots.begin(), roots.end());
      roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
      for (std::uint32_t r : roots) dissolve_tree(r, kNone);
      if (check_) check_state();
    }
  }
  return true;
}

// Unlabels the tree of root r (committing its duals), dissolves its blossoms with z = 0 (and
// `expand`), rescans the freed nodes and regrows the tree if r is still deficient. Keeping
// blossoms with z = 0 as free blossoms instead (Blossom V style, expanding them in place when
// they become inner) was measured slower: on mesh instances most of them are entered as inner
// blossoms later and need an expansion, whose cost grows with the blossom.
void Phase::dissolve_tree(std::uint32_t r, std::uint32_t expand) {
  std::vector<std::uint32_t>& mem = scratch_mem_;  // swapped, so buffers are reused, not freed
  mem.clear();
  mem.swap(members_[r]);
  std::vector<std::uint32_t>& freed = scratch_freed_;
  std::vector<std::uint32_t>& tops = scratch_tops_;
  freed.clear();
  tops.clear();
  for (std::uint32_t s : mem) {
    if (label_[s] == 0 || tree_[s] != r) continue;
    if (is_blossom(s) && (!B(s).alive || bparent_[s] != kNone)) continue;
    commit(s);
    label_[s] = 0;
    tree_[s] = kNone;
    for_nodes(s, [&](std::uint32_t v) { freed.push_back(v); });
    if (is_blossom(s)) tops.push_back(s);
  }
  new_nodes_.clear();
  new_full_.clear();
  open_nodes_.clear();
  if (expand != kNone) {
    if (B(expand).z != 0) throw std::logic_error("blossom: expanding blossom with z != 0");
    dissolve(expand);
  }
  for (std::uint32_t t : tops)
    if (t != expand && B(t).alive && bparent_[t] == kNone && B(t).z == 0) dissolve(t);
  // only pieces to labelled surfaces (other trees) can have events now
  for (std::uint32_t v : freed)
    for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
      const std::uint32_t e = g_.adj[i];
      if (label_[top_[g_.other(e, v)]] != 0) push_edge(e);
    }
  if (def_[r] > 0) new_tree(r);
}

Outcome Phase::on_edge(std::uint32_t e, const Cls& c) {
  if (c.rate == 0 || c.slack != 0) return Outcome::Continue;
  const std::uint32_t u = g_.eu[e], v = g_.ev[e];
  const std::uint32_t tu = top_[u], tv = top_[v];
  const int s = c.s;
  if (c.rate == 1) {
    const bool u_tree = label_[tu] != 0;
    const std::uint32_t t = u_tree ? tu : tv, m = u_tree ? tv : tu;
    const std::uint32_t w = u_tree ? u : v;  // attach in the tree node
    const int a = sigma(m, e) * s;           // arrival sign at m
    if (!is_blossom(m) && def_[m] > 0 && a > 0) {
      x_[e] += s;
      --def_[m];
      augment_up(t, w, s, e);
      return Outcome::Augmented;
    }
    if (is_blossom(m) && a < 0 && (B(m).stem != e || B(m).stem_s != s))
      throw std::logic_error("blossom: free blossom entered by a non-stem decrease");
    label(m, -a, e, s, tree_[t]);
    return Outcome::Continue;
  }
  // rate 2: both ends labelled and consistent (or a loop).
  if (tree_[tu] != tree_[tv]) {  // an augmenting path between two trees
    x_[e] += s;
    augment_up(tu, u, s, e);
    augment_up(tv, v, s, e);
    return Outcome::Augmented;
  }
  if (u == v) {
    if (u == tree_[tu] && def_[u] >= 2 && s > 0) {
      x_[e] += 1;
      def_[u] -= 2;
      touched_.push_back(u);
      return Outcome::Augmented;
    }
    std::uint32_t out;
    return form_blossom(tu, tu, e, s, &out);
  }
  // a deficient outer original endpoint reached with +1 ends an augmenting path
  for (int side = 0; side < 2; ++side) {
    const std::uint32_t nt = side ? tv : tu, ot = side ? tu : tv, ow = side ? u : v;
    if (is_blossom(nt) || def_[nt] == 0 || label_[nt] != 1) continue;
    if (nt == tree_[nt] && def_[nt] < 2) continue;
    x_[e] += s;
    --def_[nt];
    augment_up(ot, ow, s, e);
    return Outcome::Augmented;
  }
  std::uint32_t out;
  return form_blossom(tu, tv, e, s, &out);
}

// Builds the blossom of the tree cycle closed by edge e (step s) between tree nodes n1, n2.
Outcome Phase::form_blossom(std::uint32_t n1, std::uint32_t n2, std::uint32_t e, int s, std::uint32_t* out) {
  // LCA by alternating steps from both ends: O(distance to the LCA).
  ++stamp_;
  std::uint32_t a1 = n1, a2 = n2, lca = kNone;
  mark_[a1] = stamp_;
  if (mark_[a2] == stamp_) lca = a2;
  else mark_[a2] = stamp_;
  while (lca == kNone) {
    if (pedge_[a1] != kNone) {
      a1 = parent_surf(a1);
      if (mark_[a1] == stamp_) {
        lca = a1;
        break;
      }
      mark_[a1] = stamp_;
    }
    if (pedge_[a2] != kNone) {
      a2 = parent_surf(a2);
      if (mark_[a2] == stamp_) {
        lca = a2;
        break;
      }
      mark_[a2] = stamp_;
    }
  }
  std::vector<std::uint32_t>& p1 = scratch_p1_;
  std::vector<std::uint32_t>& p2 = scratch_p2_;
  p1.clear();
  p2.clear();
  for (std::uint32_t a = n1; a != lca; a = parent_surf(a)) p1.push_back(a);
  for (std::uint32_t a = n2; a != lca; a = parent_surf(a)) p2.push_back(a);
  // parts: lca, p1 from the top down, p2 upwards; edges: p1's parent edges, e, p2's parent edges
  std::vector<CycleStep> cyc(p1.size() + p2.size() + 1);
  std::size_t k = 0;
  cyc[k++].part = lca;
  for (auto it = p1.rbegin(); it != p1.rend(); ++it) cyc[k++].part = *it;
  for (std::uint32_t a : p2) cyc[k++].part = a;
  k = 0;
  for (auto it = p1.rbegin(); it != p1.rend(); ++it, ++k) {
    cyc[k].edge = pedge_[*it];
    cyc[k].sign = ps_[*it];
  }
  cyc[k].edge = e;
  cyc[k++].sign = static_cast<std::int8_t>(s);
  for (std::uint32_t a : p2) {
    cyc[k].edge = pedge_[a];
    cyc[k++].sign = ps_[a];
  }
  const std::uint32_t b = make_blossom(std::move(cyc), lca);
  if (check_deficient(b) == Outcome::Augmented) return Outcome::Augmented;
  return close(b, out);
}

// Creates an outer blossom from a cycle whose base part takes over the tree position of
// base_surf. The largest labelled blossom part keeps its id (its content moves to a fresh child
// id), so forming costs O(parts + nodes of the other parts) (small-to-large).
std::uint32_t Phase::make_blossom(std::vector<CycleStep> cyc, std::uint32_t base_surf) {
  for (const CycleStep& c : cyc) commit(c.part);
  const std::uint32_t pe = pedge_[base_surf];
  const int pes = ps_[base_surf];
  const std::uint32_t p0 = cyc[0].part;
  const int d0 = is_blossom(p0) ? 0 : label_[p0] != 0 ? label_[p0] : 1;
  std::uint32_t keep = kNone;
  for (const CycleStep& c : cyc)
    if (is_blossom(c.part) && label_[c.part] != 0 && (keep == kNone || nsize_[c.part] > nsize_[keep])) keep = c.part;
  std::uint32_t b;
  std::uint32_t total = 0;
  for (const CycleStep& c : cyc) total += nsize_[c.part];
  // A part that is absorbed keeps its F only while z > 0 (see Blossom::f).
  for (const CycleStep& c : cyc)
    if (c.part != keep && is_blossom(c.part) && B(c.part).z == 0) std::vector<std::uint32_t>().swap(B(c.part).f);
  if (keep == kNone) {
    b = new_blossom();
    for (const CycleStep& c : cyc) adopt(c.part, b, true);
  } else {
    b = keep;
    const bool was_inner = label_[keep] < 0;
    const std::uint32_t moved = new_blossom();
    Blossom& kb = B(b);
    Blossom& mb = B(moved);
    mb.cyc = std::move(kb.cyc);
    // the moved content keeps its F only if its dual is positive; b starts with z = 0, no F
    if (kb.z > 0) mb.f = std::move(kb.f);
    mb.stem = kb.stem;
    mb.stem_s = kb.stem_s;
    mb.d0 = kb.d0;
    mb.z = kb.z;
    nsize_[moved] = nsize_[b];
    for (const CycleStep& c : mb.cyc) bparent_[c.part] = moved;
    kb = Blossom{};
    kb.alive = true;
    if (was_inner)
      for_nodes(moved, [&](std::uint32_t v) {
        new_nodes_.push_back(v);
        new_full_.push_back(1);
      });
    for (CycleStep& c : cyc) {
      if (c.part == b) c.part = moved;
      else adopt(c.part, b, true);
    }
  }
  Blossom& nb = B(b);
  nb.cyc = std::move(cyc);
  nb.stem = pe;
  nb.stem_s = static_cast<std::int8_t>(pes);
  nb.d0 = static_cast<std::int8_t>(d0);
  nb.z = 0;
  for (const CycleStep& c : nb.cyc) {
    bparent_[c.part] = b;
    label_[c.part] = 0;
  }
  nsize_[b] = total;
  bparent_[b] = kNone;
  ++res_.blossoms_formed;
  const std::uint32_t tr = tree_[base_surf];
  label_[b] = 1;
  tlab_[b] = delta_;
  pedge_[b] = pe;
  ps_[b] = static_cast<std::int8_t>(pes);
  tree_[b] = tr;
  members_[tr].push_back(b);
  return b;
}

// A deficient node other than the root inside a new blossom (or the root with def >= 2 as an
// outer base) is reachable with arrival +1: augment.
Outcome Phase::check_deficient(std::uint32_t b) {
  const Blossom& nb = B(b);
  for (std::size_t i = 0; i < nb.cyc.size(); ++i) {
    const std::uint32_t p = nb.cyc[i].part;
    if (is_blossom(p) || def_[p] == 0) continue;
    if (p == tree_[b]) {
      if (def_[p] < 2 || i != 0 || nb.d0 != 1) continue;
      augment_blossom(b, p, -1, kNone);  // full cycle: +2 at the root
      def_[p] -= 2;
      touched_.push_back(p);
      return Outcome::Augmented;
    }
    augment_up(b, p, -1, kNone);
    --def_[p];
    return Outcome::Augmented;
  }
  return Outcome::Continue;
}

// Closure: absorbs the parent over a stem of residual >= 2 and the far ends of boundary edges
// strictly inside their bounds, until kappa(B) = 1 - def(B). Only original nodes can have such
// pieces (a blossom part is tight: its boundary is at its bounds but for its stem, a cycle piece
// or B's stem), and a node checked once stays clean (absorptions only make pieces internal), so
// the scan of open_nodes_ resumes where it stopped. Then pushes the pieces that change class:
// all pieces of nodes that were inner or free; for nodes that were outer (their duals keep their
// rate) only those whose F membership can change, at capacity or B's stem.
Outcome Phase::close(std::uint32_t b, std::uint32_t* out) {
  std::size_t scanned = 0;
  for (;;) {
    Blossom& cb = B(b);
    if (cb.stem != kNone && !is_blossom(cb.cyc[0].part) && residual(cb.stem, cb.stem_s) >= 2) {
      const std::uint32_t p = parent_surf(b);
      const std::uint32_t st = cb.stem;
      const auto ss = cb.stem_s;
      const std::uint32_t nb = make_blossom({{p, st, ss}, {b, st, ss}}, p);
      if (check_deficient(nb) == Outcome::Augmented) return Outcome::Augmented;
      b = nb;
      continue;
    }
    bool changed = false;
    std::uint32_t found_e = kNone, found_w = kNone;
    for (; scanned < open_nodes_.size(); ++scanned) {
      const std::uint32_t v = open_nodes_[scanned];
      for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
        const std::uint32_t e = g_.adj[i];
        if (e == cb.stem || g_.eu[e] == g_.ev[e]) continue;
        const std::uint32_t o = g_.other(e, v);
        if (top_[o] == b) continue;
        if (x_[e] > 0 && x_[e] < g_.cap[e]) {
          found_e = e;
          found_w = v;
          break;
        }
      }
      if (found_e != kNone) break;
    }
    if (found_e != kNone) {
      const std::uint32_t e = found_e, w = found_w;
      const std::uint32_t m = top_[g_.other(e, w)];
      changed = true;
      if (label_[m] != 0 && tree_[m] != tree_[b]) {
        const int c = label_[m] * sigma(m, e);
        const std::uint32_t wm = g_.other(e, w);
        x_[e] += c;
        augment_up(b, w, c, e);
        augment_up(m, wm, c, e);
        return Outcome::Augmented;
      }
      if (label_[m] != 0) {
        const int c = label_[m] * sigma(m, e);
        std::uint32_t nb;
        // The far end is in the tree: e closes a cycle through the both-parity blossom b.
        const Outcome o = form_blossom(b, m, e, c, &nb);
        if (o == Outcome::Augmented) return o;
        *out = nb;
        return Outcome::Continue;  // form_blossom closed the new blossom
      }
      if (!is_blossom(m) && def_[m] > 0) {
        x_[e] += 1;
        --def_[m];
        augment_up(b, w, 1, e);
        return Outcome::Augmented;
      }
      int c1 = 1;
      if (is_blossom(m) && B(m).stem == e) c1 = B(m).stem_s;
      const std::uint32_t nb = make_blossom({{b, e, static_cast<std::int8_t>(c1)}, {m, e, static_cast<std::int8_t>(-c1)}}, b);
      b = nb;
    }
    if (!changed) break;
  }
  const std::uint32_t stem = B(b).stem;
  for (std::size_t k = 0; k < new_nodes_.size(); ++k) {
    const std::uint32_t v = new_nodes_[k];
    for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
      const std::uint32_t e = g_.adj[i];
      if (top_[g_.other(e, v)] == b) continue;  // inside (loops too): no event
      if (new_full_[k] || x_[e] == g_.cap[e] || e == stem) push_edge(e);
    }
  }
  if (stem != kNone) push_edge(stem);
  new_nodes_.clear();
  new_full_.clear();
  open_nodes_.clear();
  *out = b;
  return Outcome::Continue;
}

// Materialises F of surface blossom b (z == 0, about to become positive) from the state (see
// sigma()): O(sum of the degrees of its nodes). Done once per blossom while z stays positive.
void Phase::materialize_f(std::uint32_t b) {
  std::vector<std::uint32_t>& f = B(b).f;
  f.clear();
  for_nodes(b, [&](std::uint32_t v) {
    for (std::uint32_t i = g_.adj_start[v]; i < g_.adj_start[v + 1]; ++i) {
      const std::uint32_t e = g_.adj[i];
      if (g_.eu[e] == g_.ev[e] || top_[g_.other(e, v)] == b) continue;
      if (e != B(b).stem && x_[e] != 0 && x_[e] != g_.cap[e])
        throw std::logic_error("blossom: boundary piece strictly inside its bounds on piece " + std::to_string(e));
      if (sigma(b, e) < 0) f.push_back(e);
    }
  });
}

BlossomResult Phase::run() {
  for (std::int64_t& p : pi_) p *= 2;  // internal costs are 4 * slope in this phase
  if (!solve_all()) return res_;
  for (std::uint32_t v = 0; v < g_.n; ++v)
    if (is_blossom(top_[v])) pi_[v] += off_[top_[v]];
  // certificate: all live blossoms with z > 0
  for (std::size_t i = 0; i < bl_.size(); ++i) {
    const Blossom& cb = bl_[i];
    if (!cb.alive || cb.z <= 0) continue;
    BlossomDual d;
    for_nodes(g_.n + static_cast<std::uint32_t>(i), [&](std::uint32_t v) { d.nodes.push_back(v); });
    std::sort(d.nodes.begin(), d.nodes.end());
    std::vector<std::uint32_t> pieces = cb.f;
    std::sort(pieces.begin(), pieces.end());
    for (std::uint32_t e : pieces) d.f.push_back({e, 0});
    d.z = cb.z;
    res_.blossoms.push_back(std::move(d));
  }
  return res_;
}

}  // namespace bp

BlossomResult blossom_phase(const PieceGraph& g, StartState& st, bool check_invariants) {
  if (std::all_of(st.def.begin(), st.def.end(), [](std::int64_t d) { return d == 0; })) {
    for (std::int64_t& p : st.pi) p *= 2;  // nothing to repair; duals in this phase's units
    return {};
  }
  bp::Phase ph(g, st, check_invariants);
  return ph.run();
}

}  // namespace hexcycle::matching::detail
