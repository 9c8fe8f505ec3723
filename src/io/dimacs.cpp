#include "io/dimacs.h"

#include <limits>

#include "io/input_file.h"
#include "io/line_reader.h"

namespace hexcycle::io {

flow::FlowProblem read_dimacs_max(const std::string& path) {
  LineReader in(path);
  // An arc line takes at least 8 bytes ("a 1 2 0\n"): a declared count beyond that is refused
  // before anything is allocated for it.
  const long long room = static_cast<long long>(check_input_file(path) / 8);
  flow::FlowProblem p;
  bool have_problem = false, have_s = false, have_t = false;
  long long declared_arcs = 0, total_capacity = 0;
  auto read_id = [&](std::string_view tok) {
    long long id = 0;
    if (!parse_int(tok, id)) in.fail("node id '" + std::string(tok) + "' is not an integer");
    if (id < 1 || id > static_cast<long long>(p.num_nodes)) {
      in.fail("node id " + std::to_string(id) + " out of range 1.." + std::to_string(p.num_nodes));
    }
    return static_cast<std::uint32_t>(id - 1);
  };
  while (in.next()) {
    const auto tok = split_ws(in.line());
    if (tok.empty() || tok[0] == "c") continue;
    if (tok[0] == "p") {
      if (have_problem) in.fail("second problem line");
      if (tok.size() != 4 || tok[1] != "max") in.fail("expected 'p max NODES ARCS'");
      long long n = 0;
      if (!parse_int(tok[2], n) || n < 2) in.fail("node count must be an integer ≥ 2");
      if (n > kMaxFlowNodes)
        in.fail("node count " + std::to_string(n) + " is above the limit of " + std::to_string(kMaxFlowNodes));
      if (!parse_int(tok[3], declared_arcs) || declared_arcs < 0) in.fail("arc count must be a non-negative integer");
      if (declared_arcs > room) {
        in.fail("the problem line declares " + std::to_string(declared_arcs) + " arcs; a file of this size holds at most " +
                std::to_string(room));
      }
      p.num_nodes = static_cast<std::uint32_t>(n);
      p.arcs.reserve(static_cast<std::size_t>(declared_arcs));
      have_problem = true;
    } else if (!have_problem) {
      in.fail("expected the problem line 'p max NODES ARCS' first");
    } else if (tok[0] == "n") {
      if (tok.size() != 3 || (tok[2] != "s" && tok[2] != "t")) in.fail("expected 'n ID s' or 'n ID t'");
      const std::uint32_t id = read_id(tok[1]);
      if (tok[2] == "s") {
        if (have_s) in.fail("second source line");
        p.source = id;
        have_s = true;
      } else {
        if (have_t) in.fail("second sink line");
        p.sink = id;
        have_t = true;
      }
    } else if (tok[0] == "a") {
      if (tok.size() != 4) in.fail("expected 'a FROM TO CAPACITY'");
      flow::Arc a;
      a.from = read_id(tok[1]);
      a.to = read_id(tok[2]);
      long long cap = 0;
      if (!parse_int(tok[3], cap) || cap < 0) in.fail("capacity '" + std::string(tok[3]) + "' is not a non-negative integer");
      // The solver needs the total to fit: say so at the arc that passes it.
      if (cap > std::numeric_limits<long long>::max() - total_capacity) in.fail("capacities sum past the 64-bit range");
      total_capacity += cap;
      a.capacity = cap;
      p.arcs.push_back(a);
      if (static_cast<long long>(p.arcs.size()) > declared_arcs) {
        in.fail("more arcs than the " + std::to_string(declared_arcs) + " declared");
      }
    } else {
      in.fail("unknown line type '" + std::string(tok[0]) + "'");
    }
  }
  if (!have_problem) throw InputError(path, 0, "no problem line 'p max NODES ARCS'");
  if (!have_s) throw InputError(path, 0, "no source line 'n ID s'");
  if (!have_t) throw InputError(path, 0, "no sink line 'n ID t'");
  if (p.source == p.sink) throw InputError(path, 0, "source and sink are the same node");
  if (static_cast<long long>(p.arcs.size()) != declared_arcs) {
    throw InputError(
        path, 0,
        "the problem line declares " + std::to_string(declared_arcs) + " arcs, the file has " + std::to_string(p.arcs.size()));
  }
  return p;
}

}  // namespace hexcycle::io
