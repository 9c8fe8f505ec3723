// `hexcycle render FILE -o PICTURE.png`: a picture of a surface (optionally with its chords) or
// of a hex mesh (a cut view coloured by scaled Jacobian, or its worst hexes in place).
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "core/errors.h"
#include "io/hex_io.h"
#include "io/hex_pictures.h"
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
    std::size_t worst = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app =
      root.add_subcommand("render",
                          "Render a surface to PNG (with --chords: its dual cycles, self-intersecting ones in red), or a hex "
                          "mesh as a cut view coloured by scaled Jacobian (with --worst N: its N worst hexes in place)");
  app->add_option("FILE", args->input, "Surface file (.obj .off .stl .ply .msh .vtk .vtu) or hex mesh (.vtk .vtu .msh .mesh)")
      ->required();
  app->add_option("-o,--output", args->output, "Output picture (.png)")->required();
  app->add_flag("--chords", args->options.chords, "Draw the chords (and, for a solid with handles, its cutting cycles in blue)");
  app->add_option("--view", args->view, "Azimuth and elevation of the view, degrees")->expected(2);
  app->add_option("--size", args->size, "Width and height in pixels")->expected(2);
  app->add_flag("!--no-edges", args->options.render.edges, "Do not draw the mesh edges");
  app->add_option("--worst", args->worst, "Hex mesh: draw its N worst hexes through the faint boundary instead of the cut")
      ->check(CLI::Range(1, 1000000));
  out.push_back(
      {app, [args]() {
         if (io::extension(args->output) != ".png") {
           throw InputError(args->output, 0, "unknown picture format '" + io::extension(args->output) + "' (known: .png)");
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
         // A file with hexahedra is drawn as a hex mesh; anything else as a surface.
         std::string as_hex;
         const std::string ext = io::extension(args->input);
         if (ext == ".vtk" || ext == ".vtu" || ext == ".msh" || ext == ".mesh") {
           try {
             const hex::HexMesh mesh = io::read_hex_mesh(args->input);
             if (!mesh.hexes.empty()) {
               const std::vector<double> sj = io::scaled_jacobians(mesh);
               io::write_png(args->output, args->worst > 0 ? io::worst_hexes_image(mesh, sj, io::worst_hexes(sj, args->worst),
                                                                                   args->options.render)
                                                           : io::hex_cut_image(mesh, sj, args->options.render));
               spdlog::info("wrote {} ({} of {} hexes)", args->output, args->worst > 0 ? "the worst" : "a cut view",
                            mesh.hexes.size());
               return 0;
             }
             as_hex = "it has no hexahedra";
           } catch (const InputError& e) {
             as_hex = e.what();
           }
         }
         if (args->worst > 0) throw InputError(args->input, 0, "--worst needs a hex mesh; read as one: " + as_hex);
         const io::LoadedModel model = io::load_model_file(args->input, args->input, {});
         // All components in one picture.
         PolyMesh all;
         for (const io::SurfaceComponent& c : model.components) {
           all.append(c.mesh.to_poly());
           if (!args->options.chords) continue;
           // A solid with handles: the cycles it is cut along into a ball, in blue.
           std::vector<io::Polyline> cycles = io::cutting_cycle_polylines(c.mesh);
           args->options.extra_lines.insert(args->options.extra_lines.end(), cycles.begin(), cycles.end());
         }
         io::write_surface_picture(args->output, SurfaceMesh::from_poly(all), args->options);
         spdlog::info("wrote {}", args->output);
         return 0;
       }});
}

}  // namespace hexcycle::cli
