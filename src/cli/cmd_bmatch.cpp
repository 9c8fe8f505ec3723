// `hexcycle bmatch INSTANCE.json`: minimum-cost capacitated perfect b-matching (DESIGN.md).
#include <iostream>
#include <memory>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "io/bmatch_json.h"

namespace hexcycle::cli {

void add_bmatch_command(CLI::App& root, std::vector<Command>& out) {
  auto path = std::make_shared<std::string>();
  CLI::App* app = root.add_subcommand("bmatch", "Minimum-cost capacitated perfect b-matching of a JSON instance");
  app->add_option("INSTANCE", *path, "instance JSON file, - for stdin")->required();
  out.push_back({app, [path]() {
                   const io::BmatchInstance inst = io::read_bmatch(*path);
                   const matching::Solution s = matching::solve_bmatching(inst.problem);
                   const matching::Stats& st = s.stats;
                   if (s.status == matching::Status::Infeasible) spdlog::info("bmatch: infeasible: {}", s.infeasibility_reason);
                   spdlog::debug(
                       "bmatch: {} pieces, deficiency {} after jump-start, {} blossoms, {} dual updates, "
                       "{} augmentations, {:.3f} s (jump-start {:.3f} s, blossom {:.3f} s)",
                       st.pieces, st.deficient_after_jumpstart, st.blossoms_formed, st.dual_updates, st.augmentations,
                       st.seconds_total, st.seconds_jumpstart, st.seconds_blossom);
                   if (inst.cost_scale != 1) spdlog::debug("bmatch: non-integer costs scaled by {} and rounded", inst.cost_scale);
                   std::cout << io::bmatch_solution_json(inst, s).dump() << '\n';
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
