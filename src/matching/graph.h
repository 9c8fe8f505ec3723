#pragma once
// Internal piece graph shared by the solver phases and verify(): lower bounds subtracted, one
// edge per linear piece of capacity > 0, integer internal costs (slope * 2 * scale).
#include <cstdint>
#include <string>
#include <vector>

#include "matching/bmatching.h"

namespace hexcycle::matching::detail {

inline constexpr std::uint32_t kNone = 0xffffffffu;

struct PieceGraph {
  std::uint32_t n = 0;
  std::vector<std::int64_t> b;        // b(v) minus the lower bounds at v (may be negative)
  std::vector<std::uint32_t> eu, ev;  // endpoints per piece
  std::vector<std::int64_t> cap;      // > 0
  std::vector<std::int64_t> slope;    // scaled slope (flow cost)
  std::vector<std::uint32_t> src_edge, src_piece;
  std::vector<std::uint32_t> first_piece;     // per input edge, size edges + 1
  std::vector<std::uint32_t> adj_start, adj;  // CSR incidence, a loop listed once
  std::int64_t scale = 1;
  bool exact = true;
  std::uint32_t m() const { return static_cast<std::uint32_t>(eu.size()); }
  std::uint32_t other(std::uint32_t e, std::uint32_t v) const { return eu[e] == v ? ev[e] : eu[e]; }
};

// Builds the piece graph. Precondition: validate_problem passed. O(n + m + points).
PieceGraph build_piece_graph(const Problem&);

// Distributes x_e - lower over the pieces of edge e in order (convexity: cheaper pieces first).
void fill_pieces(const PieceGraph&, const Problem&, const std::vector<std::int64_t>& x, std::vector<std::int64_t>& piece_x);

}  // namespace hexcycle::matching::detail
