#pragma once
// The two solver phases on the piece graph (internal).
#include <cstdint>
#include <string>
#include <vector>

#include "matching/graph.h"

namespace hexcycle::matching::detail {

// Primal-dual state handed from the jump-start to the blossom phase: integral x per piece,
// node duals pi (units of 2 * slope; the blossom phase doubles them), deficiency b(v) - deg_x(v) >= 0, and
// complementary slackness: rc = 2 slope - pi_u - pi_v >= 0 if x < cap, <= 0 if x > 0.
struct StartState {
  bool feasible = true;
  std::string reason;
  std::vector<std::int64_t> x, pi, def;
  std::uint32_t phases = 0;      // min-cost flow phases of the jump-start
  bool budget_exceeded = false;  // jump-start gave up (work budget); use cold_start instead
};

// Optimal half-integral solution of the relaxation without odd-set constraints (min-cost flow on
// the bipartite double cover), rounded so that every odd cycle leaves one unit of deficiency at
// one node. O(min-cost flow).
StartState jump_start(const PieceGraph&);

// Trivial start: x = 0, every pi even and dual feasible, def = b.
StartState cold_start(const PieceGraph&);

struct BlossomResult {
  bool feasible = true;
  std::string reason;
  std::vector<BlossomDual> blossoms;  // z > 0, nodes sorted, f as piece ids in PieceRef::edge
  std::size_t blossoms_formed = 0, dual_updates = 0, augmentations = 0, expanded = 0, restarts = 0;
  std::size_t events = 0, stale_events = 0;  // heap pushes; pops that were outdated
  std::size_t max_depth = 0;                 // deepest blossom nesting an augmentation walked through
};

// Repairs all deficiencies keeping dual feasibility and complementary slackness (see
// blossom.cpp). Modifies st.x, st.pi, st.def.
BlossomResult blossom_phase(const PieceGraph&, StartState& st, bool check_invariants);

}  // namespace hexcycle::matching::detail
