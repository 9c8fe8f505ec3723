// `hexcycle mesh SURFACE [--size H | --input-density] [-o OUT] [--surface-out S] [--json] [--set K=V ...]`: the one-shot form of
// a job for one model file (DESIGN.md), run by io::run_job as `hexcycle run` runs a job: the hex meshes of every closed component
// go to OUT (.vtk .vtu .msh .mesh), the final quad surfaces to S
// (.obj .vtk), a JSON summary to stdout with --json. Exit 0 ok, 1 a component failed to mesh
// (nothing is written then), 2 bad input or usage.
#include <iostream>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/errors.h"
#include "io/job.h"
#include "io/run_job.h"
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
    LimitFlags limits;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand("mesh", "Hexahedral mesh of every closed component of one surface file");
  app->add_option("SURFACE", args->path, "Surface file (.obj .off .stl .ply .msh .vtk .vtu)")->required();
  CLI::Option* size = app->add_option(
      "--size", args->size, "Uniform target edge length (omitted: keep the input density, only remove self-intersections)");
  app->add_flag("--input-density", args->input_density,
                "Refine to the input's own local edge length (sparsified first, so a Lemma 5 scheme exists)")
      ->excludes(size);
  app->add_option("-o,--output", args->output, "Hex mesh file (.vtk .vtu .msh .mesh)");
  app->add_option("--surface-out", args->surface_out, "Final quad surface (.obj .vtk)");
  app->add_flag("--json", args->json, "JSON summary on stdout");
  args->limits.add(app);
  app->add_option("--set", args->settings,
                  "A job key, KEY=VALUE (e.g. surface.sparsify=always, output.timings=false); repeatable")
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
                       throw InputError(
                           p, 0,
                           "unknown extension '" + ext + "' (known: " + (hex_out ? ".vtk .vtu .msh .mesh" : ".obj .vtk") + ")");
                     }
                   }
                   // A job of one component file: its closed components meshed as `run` does, all
                   // written into OUT and S (nothing per component, no report).
                   io::Job job;
                   job.name = args->path;
                   job.components.push_back({args->path, args->path, std::nullopt, {}});
                   if (args->size) {
                     job.options.density.type = pipeline::DensityType::uniform;
                     job.options.density.size = *args->size;
                   }
                   if (args->input_density) job.options.density.type = pipeline::DensityType::input;
                   job.output.surface_formats.clear();
                   job.output.hex_formats.clear();
                   job.output.report = false;
                   job.output.pictures = false;
                   job.output.timings = true;
                   job.output.hex_file = args->output;
                   job.output.surface_file = args->surface_out;
                   io::apply_settings(job, args->settings);
                   args->limits.apply(job.options.limits);
                   const io::RunResult r = io::run_job(job);
                   if (args->json) std::cout << io::mesh_summary(r, args->path).dump() << '\n';
                   if (r.failed > 0) {
                     spdlog::error("{} of {} components failed to mesh; nothing written", r.failed, r.components);
                     return 1;
                   }
                   spdlog::info("{} quads -> {} hexes", r.quads, r.hexes);
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
