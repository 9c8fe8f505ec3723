#pragma once
// Combinatorial search for a perfect cycle elimination scheme (§2), without geometry.
//
// Eliminating a chord C contracts the primal edges C crosses and drops C's strip; the graph
// that results does not depend on which side gets the sheet, and feasibility (§2 (i)-(iii))
// only asks that one side qualifies. So the combinatorial state after any elimination sequence
// is determined by the *set* of chords eliminated, whatever their order: a depth-first search
// over sets, remembering every set from which no perfect scheme was found (a 64-bit Zobrist
// hash of the set), never explores a dead set twice. The scheme found is handed to the
// geometric peel (scheme.h) as its external order, which then chooses the sides.
//
// Order of the candidates at a state: chords the hint names come first, in the hint's order;
// then by a one-step lookahead, the most chords still feasible after the elimination first
// (the chord that blocks the fewest others); then by original chord id. Without the lookahead
// a depth-first search dies in dead ends decided long before, as on surfaces that went through
// §3.1 (docs/method.md, "The lookahead retry and the combinatorial search"). The first descent
// follows this order; later descents (restarts, with doubling budgets) break lookahead ties at
// random from a fixed seed, so results repeat run to run.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/surface_mesh.h"
#include "hex/scheme.h"

namespace hexcycle::hex {

struct SearchStats {
  std::size_t states = 0;       // states expanded
  std::size_t dead_states = 0;  // sets proved to have no perfect scheme (within the budget)
  std::size_t memo_hits = 0;    // dead sets met again and skipped
  std::size_t feasibility_checks = 0;
  std::size_t restarts = 0;  // descents run
  double seconds = 0;
};

struct SearchResult {
  std::optional<Scheme> scheme;  // all chords but the final three, earliest first
  SearchStats stats;
  std::string failure;  // when no scheme: budget exhausted or search space exhausted
};

// Depth-first search for a perfect elimination scheme of a closed all-quad genus-0 surface
// that is simple and 3-connected, with simple chords. `hint` orders the candidates (chords it
// names first, in its order). No throw for a well-formed surface; std::invalid_argument when a
// hint entry is not an edge. O(states · (n + feasible chords · (n + local check))).
SearchResult search_scheme(const SurfaceMesh& surface, const SearchOptions& options, const std::optional<Scheme>& hint);

// Feasibility of every chord of `cs` (one side qualifying) and, for each feasible one, how many
// chords are feasible after eliminating it (1 << 30 when a single hexahedron remains); -1 for
// infeasible chords. Only chords within three face rings of the eliminated strip are checked
// again. O(k · (n log n + checks near the strip)) for k chords.
struct Lookahead {
  std::vector<char> feasible;
  std::vector<long> after;
};
Lookahead lookahead(const SurfaceMesh& m, const ChordSet& cs, SearchStats& stats);

// Replays `scheme` combinatorially: every entry must name a chord still present and feasible
// (one side qualifying) after the entries before it, and the surface of a single hexahedron
// must remain at the end (entries after that are ignored). Returns what is wrong, or nullopt
// for a perfect scheme. O(entries · n log n).
std::optional<std::string> check_scheme(const SurfaceMesh& surface, const Scheme& scheme);

}  // namespace hexcycle::hex
