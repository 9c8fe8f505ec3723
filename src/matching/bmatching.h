#pragma once
// Minimum-cost capacitated perfect b-matching with convex piecewise-linear edge costs and loops
// (§3.2.1 of the paper). Generic: knows nothing of meshes.
//
// Problem: integral x_e, lower_e <= x_e <= upper_e, for every node v
//   sum of x_e over non-loop edges at v + 2 * x_loop(v) = b(v),
// minimising sum C_e(x_e), C_e convex piecewise linear through the given points.
//
// Method (see blossom.cpp for the invariants): lower bounds are pre-assigned, every linear
// piece becomes a parallel edge with a linear cost; a fractional jump-start (min-cost flow on the
// bipartite double cover = the relaxation without odd-set constraints, half-integral) is
// rounded, leaving one unit of deficiency per odd cycle; then a primal-dual blossom algorithm for
// capacitated b-matching (Pulleyblank's (S, F) blossoms; Edmonds & Johnson 1970; as implemented
// for this mesh-refinement use by Müller-Hannemann & Schwartz, "Implementing weighted
// b-matching algorithms", JEA 1999/2000) repairs the deficiencies on the graph as it is: no node
// is expanded into b(v) copies and no edge into unit gadgets.
//
// Costs are integers. Piece slopes (cost difference / x difference) need not be integers: all
// slopes are multiplied internally by the least common multiple of the x differences of the
// pieces with a non-integer slope, which keeps the optimum exact (Solution::cost_scale reports
// the factor; if it would exceed 2^20 the slopes are rounded at scale 2^20 and
// Stats::exact is false).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hexcycle::matching {

struct CostPoint {
  std::int64_t x;
  std::int64_t cost;
};

// u == v is a loop: its value counts twice at u. Empty cost means C_e == 0.
struct Edge {
  std::uint32_t u = 0, v = 0;
  std::int64_t lower = 0, upper = 0;
  std::vector<CostPoint> cost;
};

struct Problem {
  std::uint32_t num_nodes = 0;
  std::vector<std::int64_t> b;
  std::vector<Edge> edges;
};

enum class Status { Optimal, Infeasible };

struct Stats {
  double seconds_total = 0, seconds_jumpstart = 0, seconds_blossom = 0;
  std::size_t blossoms_formed = 0, dual_updates = 0, augmentations = 0;
  std::size_t pieces = 0;                     // internal edges (one per linear piece of capacity > 0)
  std::size_t deficient_after_jumpstart = 0;  // total deficiency left by rounding
  std::size_t blossoms_expanded = 0;          // blossoms dissolved (dual reached 0)
  std::size_t search_restarts = 0;            // searches restarted after an inner blossom expansion
  std::size_t final_blossoms = 0;             // blossoms with positive dual in the certificate
  std::size_t events = 0, stale_events = 0;   // event queue pushes; popped events found outdated
  std::size_t max_nesting = 0;                // deepest blossom nesting an augmentation walked through
  std::size_t jumpstart_phases = 0;           // min-cost flow phases (shortest-path computations)
  bool exact = true;                          // false if slopes had to be rounded (see header comment)
  bool jumpstart_abandoned = false;           // the min-cost flow exceeded its work budget (cold start)
};

// Dual certificate, in internal units: every piece slope is multiplied by 4 * cost_scale.
// Piece k of input edge e is the k-th linear piece of capacity > 0 of C_e, in order of x.
// Reduced cost of piece p = (u, v): rc_p = slope_p * 4 * cost_scale - pi_u - pi_v
//   + sum of z over blossoms B with (u and v in B) or (p in B.f).
// Optimality: rc_p > 0 => piece empty, rc_p < 0 => piece full, and z_B > 0 =>
//   x(E(B)) + x(F) = floor((b'(B) + u(F)) / 2), where b' is b minus the lower bounds.
struct PieceRef {
  std::uint32_t edge;
  std::uint32_t piece;
};
struct BlossomDual {
  std::vector<std::uint32_t> nodes;  // sorted
  std::vector<PieceRef> f;           // pieces leaving the node set that are in F
  std::int64_t z = 0;
};

struct Solution {
  Status status = Status::Infeasible;
  std::int64_t cost = 0;                // sum C_e(x_e), rounded to an integer if slopes are fractional
  double cost_value = 0;                // sum C_e(x_e) as a double (exact value when representable)
  std::vector<std::int64_t> x;          // per input edge (empty if infeasible)
  std::string infeasibility_reason;     // empty if optimal
  std::int64_t cost_scale = 1;          // see the header comment
  std::vector<std::int64_t> node_dual;  // pi_v, internal units
  std::vector<BlossomDual> blossoms;    // z_B > 0 only; laminar family
  Stats stats;
};

struct Options {
  bool jumpstart = true;          // false: start the blossom phase from x = 0 with all nodes deficient
  bool check_invariants = false;  // debug: validate primal/dual invariants after every search
};

// Solves the problem. Precondition: validate_problem passes (it is called; throws
// std::invalid_argument otherwise). O(n m log n) worst case, far less on refinement instances
// (their growth: docs/benchmarks.md, "b-matching").
Solution solve_bmatching(const Problem&, const Options& = {});

struct VerifyResult {
  bool ok = false;
  std::string message;
};

// Checks primal feasibility and the cost of an Optimal solution, and optimality through the dual
// certificate (reduced costs, complementary slackness, blossom tightness). O(n + m + sum |B|).
VerifyResult verify(const Problem&, const Solution&);

// Throws std::invalid_argument naming the edge or node index: lower > upper, negative lower or
// b, cost points not convex, not spanning [lower, upper] or x not strictly increasing, node out of
// range, b.size() != num_nodes. O(n + m + points).
void validate_problem(const Problem&);

// C_e(x) for a valid edge and lower <= x <= upper (linear interpolation). O(points).
double edge_cost(const Edge&, std::int64_t x);

}  // namespace hexcycle::matching
