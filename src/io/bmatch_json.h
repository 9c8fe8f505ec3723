#pragma once
// The instance and solution JSON of `hexcycle bmatch` (DESIGN.md, fixed format):
//   {"nodes": N, "b": [...], "edges": [{"u", "v", "lower", "upper", "cost": [[x, c], ...]}]}
// `cost` may be omitted (C_e = 0); every other key is required and unknown keys are rejected.
// Cost values are JSON numbers. If every cost value of the instance is an integer it is used as
// is and the optimum is exact; otherwise all cost values are multiplied by 10^6 and rounded to
// the nearest integer (the optimum is exact for the rounded costs). The reported "cost" is
// always sum C_e(x_e) recomputed from the input numbers.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "matching/bmatching.h"

namespace hexcycle::io {

struct BmatchInstance {
  matching::Problem problem;                                              // integer costs, scaled by cost_scale
  std::vector<std::vector<std::pair<std::int64_t, double>>> cost_points;  // input numbers per edge
  std::int64_t cost_scale = 1;                                            // 1 or 1000000
};

// Parses an instance. Throws JobError naming the JSON path (e.g. "/edges/3/cost/1") and the
// problem. O(size).
BmatchInstance parse_bmatch(const nlohmann::json& j);

// Reads an instance from a file ("-" = stdin). Throws InputError (cannot open, not JSON) or
// JobError with path "FILE:/json/path". O(size).
BmatchInstance read_bmatch(const std::string& file);

// sum C_e(x_e) from the input numbers. O(m + points).
double bmatch_true_cost(const BmatchInstance&, const std::vector<std::int64_t>& x);

// {"status":"optimal","cost":C,"x":[...]} (keys in this order) or {"status":"infeasible"}. O(m).
nlohmann::ordered_json bmatch_solution_json(const BmatchInstance&, const matching::Solution&);

}  // namespace hexcycle::io
