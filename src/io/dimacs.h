#pragma once
// DIMACS max-flow files: `c` comments, `p max N M`, `n ID s`, `n ID t`, `a U V CAP` (ids 1-based).
#include <string>

#include "flow/maxflow.h"
#include "io/limits.h"

namespace hexcycle::io {

// Reads a DIMACS max-flow problem into 0-based ids. Throws InputError (file, line, problem):
// missing or repeated problem line, unknown line type, ids out of range, negative or
// non-integer capacity, arc count differing from M, more nodes than kMaxFlowNodes, more arcs
// than the file has room for, missing source or sink. O(file size).
flow::FlowProblem read_dimacs_max(const std::string& path);

}  // namespace hexcycle::io
