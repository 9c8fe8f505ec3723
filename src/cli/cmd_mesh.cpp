// `hexcycle mesh SURFACE [--size H | --input-density] [-o OUT] [--surface-out S] [--json] [--set K=V ...]`: the one-shot form of a
// job for one model file (DESIGN.md): every closed component goes through the stages of
// io/pipeline.h; the hex meshes go to OUT (.vtk .vtu .msh .mesh), the final quad surfaces to S
// (.obj .vtk), a JSON summary to stdout with --json. Exit 0 ok, 1 a component failed to mesh
// (nothing is written then), 2 bad input or usage.
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "core/errors.h"
#include "hex/quality.h"
#include "io/hex_io.h"
#include "io/job.h"
#include "io/model.h"
#include "io/pipeline.h"
#include "io/surface_io.h"

namespace hexcycle::cli {

void add_mesh_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    std::string path;
    std::optional<double> size;
    bool input_density = false;
    std::string output;
    std::string surface_out;
    bool json = false;
    std::vector<std::string> settings;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand("mesh", "Hexahedral mesh of every closed component of one surface file");
  app->add_option("SURFACE", args->path, "Surface file (.obj .off .msh .vtk)")->required();
  CLI::Option* size = app->add_option("--size", args->size,
                                      "Uniform target edge length (omitted: keep the input density, only remove self-intersections)");
  app->add_flag("--input-density", args->input_density,
                "Refine to the input's own local edge length (sparsified first, so a Lemma 5 scheme exists)")
      ->excludes(size);
  app->add_option("-o,--output", args->output, "Hex mesh file (.vtk .vtu .msh .mesh)");
  app->add_option("--surface-out", args->surface_out, "Final quad surface (.obj .vtk)");
  app->add_flag("--json", args->json, "JSON summary on stdout");
  app->add_option("--set", args->settings, "A stage option as in a job file, STAGE.KEY=VALUE (e.g. surface.sparsify=always); repeatable")
      ->allow_extra_args(false);  // one setting per --set, so a file after it stays the positional
  out.push_back({app, [args]() {
                   if (args->size && !(*args->size > 0)) throw std::invalid_argument("--size must be a positive length");
                   for (int which = 0; which < 2; ++which) {
                     const bool hex_out = which == 0;
                     const std::string& p = hex_out ? args->output : args->surface_out;
                     if (p.empty()) continue;
                     const std::string ext = io::extension(p);
                     const bool ok = hex_out ? (ext == ".vtk" || ext == ".vtu" || ext == ".msh" || ext == ".mesh")
                                             : (ext == ".obj" || ext == ".vtk");
                     if (!ok) {
                       throw InputError(p, 0, "unknown extension '" + ext + "' (known: " +
                                                  (hex_out ? ".vtk .vtu .msh .mesh" : ".obj .vtk") + ")");
                     }
                   }
                   io::Job job;
                   job.name = args->path;
                   if (args->size) {
                     job.density.type = "uniform";
                     job.density.size = *args->size;
                   }
                   if (args->input_density) job.density.type = "input";
                   job.output.timings = true;
                   io::apply_stage_settings(job, args->settings);
                   using Clock = std::chrono::steady_clock;
                   const auto t0 = Clock::now();
                   const io::LoadedModel model = io::load_model_file(args->path, args->path, {});
                   const double load_s = std::chrono::duration<double>(Clock::now() - t0).count();

                   hex::HexMesh all;
                   PolyMesh surface;
                   nlohmann::json comps = nlohmann::json::array();
                   std::size_t failed = 0, quads = 0;
                   double search = 0, build = 0, check = 0, smooth = 0;
                   const auto ts = Clock::now();
                   for (std::size_t k = 0; k < model.components.size(); ++k) {
                     io::ComponentOutcome r =
                         io::process_component(model.components[k], model.source, job, static_cast<int>(k) + 1);
                     failed += r.failed ? 1 : 0;
                     quads += r.surface.num_faces();
                     if (r.hex) {
                       search += r.hex->stats.search_seconds;
                       build += r.hex->stats.build_seconds;
                       check += r.hex->stats.check_seconds;
                       smooth += r.hex->stats.smooth_seconds;
                       const auto offset = static_cast<std::uint32_t>(all.points.size());
                       all.points.insert(all.points.end(), r.hex->mesh.points.begin(), r.hex->mesh.points.end());
                       for (auto hx : r.hex->mesh.hexes) {
                         for (std::uint32_t& v : hx) v += offset;
                         all.hexes.push_back(hx);
                       }
                       all.hex_group.insert(all.hex_group.end(), r.hex->mesh.hex_group.begin(), r.hex->mesh.hex_group.end());
                     }
                     surface.append(r.surface.to_poly(), static_cast<int>(k) + 1);
                     comps.push_back(std::move(r.json));
                   }
                   const double stages_s = std::chrono::duration<double>(Clock::now() - ts).count();
                   const auto tw = Clock::now();
                   if (failed == 0) {
                     if (!args->output.empty()) io::write_hex_mesh(args->output, all);
                     if (!args->surface_out.empty()) io::write_surface(args->surface_out, surface);
                   }
                   const double write_s = std::chrono::duration<double>(Clock::now() - tw).count();
                   if (args->json) {
                     nlohmann::json j;
                     j["file"] = args->path;
                     j["quads"] = quads;
                     j["hexes"] = all.hexes.size();
                     j["failed"] = failed;
                     if (failed == 0 && !all.hexes.empty()) {  // no hexes (hex stage off): no quality to report
                       j["quality"] = io::quality_json(hex::mesh_quality(all));
                     }
                     j["components"] = std::move(comps);
                     const double hex_s = search + build + check + smooth;
                     j["seconds"] = {{"load", load_s}, {"surface", std::max(0.0, stages_s - hex_s)}, {"search", search},
                                     {"build", build}, {"check", check}, {"smooth", smooth}, {"write", write_s}};
                     std::cout << j.dump() << '\n';
                   }
                   if (failed > 0) {
                     spdlog::error("{} of {} components failed to mesh; nothing written", failed, model.components.size());
                     return 1;
                   }
                   spdlog::info("{} quads -> {} hexes", quads, all.hexes.size());
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
