// `hexcycle maxflow FILE.max`: maximum flow of a DIMACS problem and its minimum cut.
#include <iostream>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "io/dimacs.h"

namespace hexcycle::cli {

void add_maxflow_command(CLI::App& root, std::vector<Command>& out) {
  auto path = std::make_shared<std::string>();
  CLI::App* app = root.add_subcommand("maxflow", "Maximum flow and minimum cut of a DIMACS max-flow file, as JSON");
  app->add_option("FILE", *path, "DIMACS file (p max, n ID s, n ID t, a U V CAP)")->required();
  out.push_back({app, [path]() {
                   const flow::FlowProblem p = io::read_dimacs_max(*path);
                   // The value and the cut only: push-relabel's first phase (flow::min_cut), its
                   // preflow kept for the certificate check.
                   const flow::CutResult r = flow::min_cut(p, true);
                   const std::string bad = flow::verify_cut(p, r);
                   if (!bad.empty()) throw std::logic_error("max-flow certificate check failed: " + bad);
                   spdlog::debug("{} pushes, {} relabels, {} global relabels, {} gaps, {:.3f} s", r.stats.pushes,
                                 r.stats.relabels, r.stats.global_relabels, r.stats.gaps, r.stats.seconds);
                   nlohmann::json j;
                   j["flow"] = r.value;
                   nlohmann::json side = nlohmann::json::array();
                   for (std::uint32_t v = 0; v < p.num_nodes; ++v) {
                     if (r.source_side[v]) side.push_back(v + 1);
                   }
                   j["source_side"] = std::move(side);
                   std::cout << j.dump() << '\n';
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
