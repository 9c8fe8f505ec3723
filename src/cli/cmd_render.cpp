// `hexcycle render SURFACE -o PICTURE.png`: a picture of a surface, optionally with its chords.
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "core/errors.h"
#include "io/model.h"
#include "io/pictures.h"
#include "io/surface_io.h"

namespace hexcycle::cli {

void add_render_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    std::string input, output;
    io::PictureOptions options;
    std::vector<double> view;
    std::vector<int> size;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app =
      root.add_subcommand("render", "Render a surface to PNG (with --chords: its dual cycles, self-intersecting ones in red)");
  app->add_option("SURFACE", args->input, "Surface file (.obj .off .msh .vtk)")->required();
  app->add_option("-o,--output", args->output, "Output picture (.png)")->required();
  app->add_flag("--chords", args->options.chords, "Draw the chords");
  app->add_option("--view", args->view, "Azimuth and elevation of the view, degrees")->expected(2);
  app->add_option("--size", args->size, "Width and height in pixels")->expected(2);
  app->add_flag("!--no-edges", args->options.render.edges, "Do not draw the mesh edges");
  out.push_back({app, [args]() {
                   if (io::extension(args->output) != ".png") {
                     throw InputError(args->output, 0,
                                      "unknown picture format '" + io::extension(args->output) + "' (known: .png)");
                   }
                   if (args->view.size() == 2) {
                     args->options.render.azimuth_deg = args->view[0];
                     args->options.render.elevation_deg = args->view[1];
                   }
                   if (args->size.size() == 2) {
                     if (args->size[0] < 16 || args->size[1] < 16 || args->size[0] > 8192 || args->size[1] > 8192) {
                       throw std::invalid_argument("--size must be between 16 and 8192 pixels each way");
                     }
                     args->options.render.width = args->size[0];
                     args->options.render.height = args->size[1];
                   }
                   const io::LoadedModel model = io::load_model_file(args->input, args->input, {});
                   // All components in one picture.
                   PolyMesh all;
                   for (const io::SurfaceComponent& c : model.components) all.append(c.mesh.to_poly());
                   io::write_surface_picture(args->output, SurfaceMesh::from_poly(all), args->options);
                   spdlog::info("wrote {}", args->output);
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
