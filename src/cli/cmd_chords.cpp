// `hexcycle chords SURFACE`: the dual cycles of a closed quad surface as JSON on stdout.
#include <iostream>

#include "cli/commands.h"
#include "core/errors.h"
#include "io/chords_json.h"
#include "io/model.h"

namespace hexcycle::cli {

void add_chords_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    std::string path;
    bool pairs = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand("chords", "Dual cycles (chords) of a closed quad surface, as JSON");
  app->add_option("SURFACE", args->path, "Surface file (.obj .off .stl .ply .msh .vtk .vtu)")->required();
  app->add_flag("--pairs", args->pairs, "Also list every crossing chord pair with its crossing count");
  out.push_back({app, [args]() {
                   const io::LoadedModel model = io::load_model_file(args->path, args->path, {});
                   std::vector<const SurfaceMesh*> meshes;
                   for (const io::SurfaceComponent& c : model.components) {
                     for (FaceId f : c.mesh.faces()) {
                       if (c.mesh.valence(f) != 4) {
                         throw InputError(args->path, c.face_line[f.idx()],
                                          "component " + c.name + ": a face has " + std::to_string(c.mesh.valence(f)) +
                                              " sides; chords need an all-quad surface (non-quad face)");
                       }
                     }
                     meshes.push_back(&c.mesh);
                   }
                   nlohmann::json j = io::chords_json(meshes, args->pairs);
                   j["components"] = model.components.size();
                   std::cout << j.dump() << '\n';
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
