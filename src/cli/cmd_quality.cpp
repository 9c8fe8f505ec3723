// `hexcycle quality HEXMESH`: the quality metrics of §5 / Table 1 (and, labelled, the
// Verdict-compatible values) of any hex mesh file we read, as JSON on stdout.
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "hex/quality.h"
#include "io/hex_io.h"
#include "io/report_json.h"

namespace hexcycle::cli {

namespace {

nlohmann::json quality_json(const hex::QualitySummary& s) {
  nlohmann::json j = io::quality_json(s);
  j["definitions"] = {{"scaled_jacobian",
                       "paper Table 1: per corner det of the 3 unit edge vectors (right-handed, VTK order); hex = min over "
                       "its 8 corners; inverted iff <= 0; a degenerate corner counts as -1"},
                      {"condition",
                       "paper Table 1: per corner |A|_F |A^-1|_F (cube = 3); hex = max over its 8 corners; "
                       "avg over hexes without an inverted or degenerate corner"},
                      {"infinite_condition", "hexes with an inverted or degenerate corner; their condition is reported as 1e30"},
                      {"histogram",
                       "counts[b] holds values in (edges[b], edges[b+1]]; the first bin includes edges[0]; the "
                       "condition histogram leaves out the infinite ones"},
                      {"verdict",
                       "Verdict / HexaLab: scaled Jacobian = min over the 8 corners and the centre (principal "
                       "axes); condition = max corner condition / 3 (cube = 1)"}};
  return j;
}

}  // namespace

void add_quality_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    std::string path;
    std::size_t worst = 10;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand("quality", "Hex mesh quality (scaled Jacobian, condition number) as JSON");
  app->add_option("HEXMESH", args->path, "Hex mesh file (.vtk .vtu .msh .mesh)")->required();
  app->add_option("--worst", args->worst, "How many worst hexes (lowest scaled Jacobian) to list")->capture_default_str();
  out.push_back({app, [args]() {
                   const hex::HexMesh mesh = io::read_hex_mesh(args->path);
                   nlohmann::json j = quality_json(hex::mesh_quality(mesh, args->worst));
                   j["file"] = args->path;
                   std::cout << j.dump() << '\n';
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
