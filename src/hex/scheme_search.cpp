#include "hex/scheme_search.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <numeric>
#include <random>
#include <unordered_set>

#include "core/chords.h"
#include "hex/elimination.h"

namespace hexcycle::hex {

namespace {

std::uint64_t zobrist(std::uint32_t chord) {
  std::uint64_t z = (static_cast<std::uint64_t>(chord) + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A combinatorial state: the current surface and, per face, the original quad it copies (same
// side order), so every current chord descends from one original chord.
struct State : ContractedSurface {
  std::uint64_t key = 0;  // Zobrist hash of the set of original chords eliminated
};

State root_state(const SurfaceMesh& surface) {
  PeelSurface ps = make_peel_surface(surface);
  State s;
  s.mesh = std::move(ps.mesh);
  s.origin_face = std::move(ps.origin_face);
  return s;
}

std::uint32_t origin_of(const State& s, const ChordSet& original, const Chord& c) {
  return origin_chord(s.mesh, s.origin_face, original, c);
}

// The contracted graph does not depend on the side, so when the left side fails (iii) (or
// makes a face degenerate) the right side fails it too; only (ii) and a ∩ b differ by side.
bool feasible_either(const SurfaceMesh& m, const Chord& c, SearchStats& st) {
  ++st.feasibility_checks;
  const Feasibility left = check_elimination(m, c, Side::left);
  if (left.feasible()) return true;
  if (left.blocker != Blocker::side_not_connected && left.blocker != Blocker::sides_touch) return false;
  ++st.feasibility_checks;
  return check_elimination(m, c, Side::right).feasible();
}

State eliminate_state(const State& s, const Chord& c, std::uint32_t origin) {
  State out;
  static_cast<ContractedSurface&>(out) = contract_with_origins(s.mesh, s.origin_face, c);
  out.key = s.key ^ zobrist(origin);
  return out;
}

struct Candidate {
  std::uint32_t chord = 0;   // index in the state's ChordSet
  std::uint32_t origin = 0;  // original chord
  int rank = 0;              // position in the hint (0 without one)
  long lookahead = 0;        // feasible chords after eliminating it (more is better)
  std::uint64_t noise = 0;   // restart tie-breaker
};

struct Frame {
  State state;
  std::uint32_t eliminated = UINT32_MAX;  // original chord eliminated to reach this state
  ChordSet chords;
  std::vector<Candidate> cands;
  std::size_t next = 0;
  bool expanded = false;
  bool complete = true;  // every child was explored to the end (so a failure proves the set dead)
};

}  // namespace

Lookahead lookahead(const SurfaceMesh& m, const ChordSet& cs, SearchStats& stats) {
  // Parent chords are identified in a child through the faces it keeps: faces that copy
  // themselves, so the child's origin_face names parent faces.
  std::vector<std::uint32_t> self(m.num_faces());
  std::iota(self.begin(), self.end(), 0u);
  const std::size_t nc = cs.chords.size();
  Lookahead out;
  out.feasible.assign(nc, 0);
  out.after.assign(nc, -1);
  for (std::uint32_t c = 0; c < nc; ++c) out.feasible[c] = feasible_either(m, cs.chords[c], stats);
  // Feasibility is local (check_elimination reads the strip, the faces at its vertices and
  // their vertices' faces), so a chord whose strip stays three face rings away from the
  // eliminated strip keeps its status and is not re-checked.
  std::vector<std::uint32_t> mark(m.num_vertices(), 0), touched(nc, 0);
  std::uint32_t stamp = 0;
  for (std::uint32_t c = 0; c < nc; ++c) {
    if (!out.feasible[c]) continue;
    const Chord& ch = cs.chords[c];
    ++stamp;
    std::vector<VertexId> frontier;
    for (FaceId q : ch.quads) {
      for (VertexId v : m.face_vertices(q)) {
        if (mark[v.idx()] != stamp) mark[v.idx()] = stamp, frontier.push_back(v);
      }
    }
    for (int ring = 0; ring < 3; ++ring) {
      std::vector<VertexId> grown;
      for (VertexId v : frontier) {
        const HalfedgeId h0 = m.halfedge(v);
        HalfedgeId h = h0;
        do {
          for (VertexId w : m.face_vertices(m.face(h))) {
            if (mark[w.idx()] != stamp) mark[w.idx()] = stamp, grown.push_back(w);
          }
          h = m.rotate(h);
        } while (h != h0);
      }
      frontier = std::move(grown);
    }
    for (std::uint32_t d = 0; d < nc; ++d) {
      bool near = false;
      for (FaceId q : cs.chords[d].quads) {
        for (VertexId v : m.face_vertices(q)) near = near || mark[v.idx()] == stamp;
        if (near) break;
      }
      touched[d] = near ? stamp : 0;
    }
    const ContractedSurface child = contract_with_origins(m, self, ch);
    if (child.mesh.num_faces() == 6) {
      out.after[c] = 1L << 30;
      continue;
    }
    long count = 0;
    for (const Chord& c2 : compute_chords(child.mesh).chords) {
      const std::uint32_t d = origin_chord(child.mesh, child.origin_face, cs, c2);
      count += (touched[d] == stamp ? feasible_either(child.mesh, c2, stats) : out.feasible[d] != 0) ? 1 : 0;
    }
    out.after[c] = count;
  }
  return out;
}

namespace {

class Searcher {
 public:
  Searcher(const SurfaceMesh& surface, const ChordSet& original, const SearchOptions& opt, const std::vector<int>& rank,
           SearchResult& out)
      : surface_(surface), opt_(opt), rank_(rank), out_(out), original_(original) {}

  // One depth-first descent with a state budget; returns the scheme's original chords, or
  // nullopt when the budget ran out or the root is dead (root_dead() says which).
  std::optional<std::vector<std::uint32_t>> descend(std::size_t budget, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<Frame> stack(1);
    stack[0].state = root_state(surface_);
    std::size_t spent = 0;
    while (!stack.empty()) {
      Frame& F = stack.back();
      if (!F.expanded) {
        F.expanded = true;
        if (F.state.mesh.num_faces() == 6) {
          std::vector<std::uint32_t> order;
          for (const Frame& f : stack) {
            if (f.eliminated != UINT32_MAX) order.push_back(f.eliminated);
          }
          return order;
        }
        if (spent >= budget || out_.stats.feasibility_checks >= opt_.max_checks) {
          // Out of budget: unwind without declaring anything dead.
          return std::nullopt;
        }
        ++spent;
        ++out_.stats.states;
        expand(F, rng, seed != 0);
      }
      if (F.next >= F.cands.size()) {
        const bool complete = F.complete;
        if (complete) {
          dead_.insert(F.state.key);
          ++out_.stats.dead_states;
        }
        stack.pop_back();
        if (stack.empty()) {
          root_dead_ = complete;
        } else if (!complete) {
          stack.back().complete = false;
        }
        continue;
      }
      const Candidate cd = F.cands[F.next++];
      const std::uint64_t key = F.state.key ^ zobrist(cd.origin);
      if (dead_.count(key) != 0) {
        ++out_.stats.memo_hits;
        continue;
      }
      Frame child;
      child.state = eliminate_state(F.state, F.chords.chords[cd.chord], cd.origin);
      child.eliminated = cd.origin;
      stack.push_back(std::move(child));
    }
    return std::nullopt;
  }

  bool root_dead() const { return root_dead_; }

 private:
  // Lists the feasible chords of a state with their one-step lookahead (lookahead()).
  void expand(Frame& F, std::mt19937_64& rng, bool noisy) {
    F.chords = compute_chords(F.state.mesh);
    if (F.chords.chords.size() <= 3) return;
    const Lookahead la = lookahead(F.state.mesh, F.chords, out_.stats);
    for (std::uint32_t c = 0; c < F.chords.chords.size(); ++c) {
      if (!la.feasible[c]) continue;
      Candidate cd;
      cd.chord = c;
      cd.origin = origin_of(F.state, original_, F.chords.chords[c]);
      cd.rank = rank_.empty() ? 0 : rank_[cd.origin];
      if (noisy) cd.noise = rng();
      cd.lookahead = dead_.count(F.state.key ^ zobrist(cd.origin)) != 0 ? -1 : la.after[c];
      F.cands.push_back(cd);
    }
    std::sort(F.cands.begin(), F.cands.end(), [](const Candidate& a, const Candidate& b) {
      if (a.rank != b.rank) return a.rank < b.rank;
      if (a.lookahead != b.lookahead) return a.lookahead > b.lookahead;
      if (a.noise != b.noise) return a.noise < b.noise;
      return a.origin < b.origin;
    });
  }

  const SurfaceMesh& surface_;
  const SearchOptions& opt_;
  const std::vector<int>& rank_;
  SearchResult& out_;
  const ChordSet& original_;
  std::unordered_set<std::uint64_t> dead_;
  bool root_dead_ = false;
};

}  // namespace

SearchResult search_scheme(const SurfaceMesh& surface, const SearchOptions& options, const std::optional<Scheme>& hint) {
  const auto t0 = std::chrono::steady_clock::now();
  SearchResult out;
  const ChordSet original = compute_chords(surface);
  const std::vector<int> rank = hint ? scheme_rank(surface, original, *hint) : std::vector<int>{};
  Searcher s(surface, original, options, rank, out);
  // Restarts: the first descent follows the heuristic exactly; later ones break ties between
  // equally scored candidates at random (seeded, so runs repeat) with growing budgets. Dead
  // sets proved in any descent stay dead for all.
  const std::size_t k = original.chords.size();
  std::size_t budget = std::max<std::size_t>(2 * k, 16);
  for (std::size_t restart = 0; restart <= options.restarts; ++restart) {
    const auto order = s.descend(budget, restart == 0 ? 0 : 0x5eed0000 + restart);
    ++out.stats.restarts;
    if (order) {
      Scheme sc;
      for (std::uint32_t c : *order) sc.order.push_back(chord_ref(surface, original.chords[c]));
      out.scheme = std::move(sc);
      break;
    }
    if (s.root_dead()) {
      out.failure = "every elimination order was tried: the surface has no perfect cycle elimination scheme";
      break;
    }
    if (out.stats.states >= options.max_states || out.stats.feasibility_checks >= options.max_checks) {
      out.failure = "search budget exhausted (" + std::to_string(out.stats.states) + " states, " +
                    std::to_string(out.stats.feasibility_checks) + " feasibility checks, " + std::to_string(out.stats.restarts) +
                    " descents)";
      break;
    }
    budget = std::min(budget * 2, options.max_states - out.stats.states);
  }
  if (!out.scheme && out.failure.empty()) {
    out.failure = "no perfect cycle elimination scheme found in " + std::to_string(out.stats.restarts) + " descents (" +
                  std::to_string(out.stats.states) + " states)";
  }
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::optional<std::string> check_scheme(const SurfaceMesh& surface, const Scheme& scheme) {
  const ChordSet original = compute_chords(surface);
  if (original.self_intersecting() > 0) return "the surface has self-intersecting chords";
  State s = root_state(surface);
  SearchStats st;
  for (std::size_t k = 0; k < scheme.order.size(); ++k) {
    if (s.mesh.num_faces() == 6) return std::nullopt;
    const ChordRef ref = scheme.order[k];
    const auto target = chord_of_edge(surface, original, ref);
    if (!target)
      return "entry " + std::to_string(k) + " (" + std::to_string(ref.u) + "," + std::to_string(ref.v) + ") is not an edge";
    const ChordSet cs = compute_chords(s.mesh);
    const Chord* found = nullptr;
    for (const Chord& c : cs.chords) {
      if (origin_of(s, original, c) == *target) found = &c;
    }
    if (!found) return "entry " + std::to_string(k) + " names a chord already eliminated";
    if (cs.chords.size() <= 3)
      return "entry " + std::to_string(k) + ": only three chords remain but the surface is not a hexahedron's";
    if (!feasible_either(s.mesh, *found, st)) {
      return "entry " + std::to_string(k) + " (" + std::to_string(ref.u) + "," + std::to_string(ref.v) +
             "): the chord cannot be eliminated after the entries before it (neither side is feasible)";
    }
    s = eliminate_state(s, *found, *target);
  }
  if (s.mesh.num_faces() != 6) {
    return "after all " + std::to_string(scheme.order.size()) + " entries " + std::to_string(s.mesh.num_faces()) +
           " quads remain, not a single hexahedron's 6";
  }
  return std::nullopt;
}

}  // namespace hexcycle::hex
