// `hexcycle shape NAME -o FILE`: writes a built-in closed quad surface (box, sphere, cylinder, torus, plate).
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "core/shapes.h"
#include "io/surface_io.h"

namespace hexcycle::cli {

void add_shape_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    ShapeParams params;
    std::vector<int> n;
    std::vector<double> size;
    std::string output;
    double max_quads = pipeline::Limits{}.max_quads;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "shape", "Write a built-in quad surface: box, sphere (cubed sphere), cylinder (O-grid), torus, plate (with holes)");
  app->add_option("NAME", args->params.name, "box | sphere | cylinder | torus | plate")->required();
  app->add_option("-n,--cells", args->n,
                  "Resolution: box NX NY NZ; sphere N; cylinder N RINGS LAYERS; torus N M; plate HOLES SPLITS")
      ->expected(1, 3);
  app->add_option("-s,--size", args->size, "Sizes: box SX SY SZ; sphere RADIUS; cylinder RADIUS HEIGHT; torus RADIUS TUBE")
      ->expected(1, 3);
  app->add_option("-o,--output", args->output, "Output surface (.obj .vtk)")->required();
  app->add_option("--max-quads", args->max_quads, "Largest surface made, in quads (default 1e7)")->check(CLI::Range(1.0, 1e15));
  out.push_back({app, [args]() {
                   ShapeParams& p = args->params;
                   const auto& n = args->n;
                   const auto& s = args->size;
                   // How many values each shape takes (one value stands for all three of a box).
                   const auto takes = [&](const char* flag, std::size_t given, std::initializer_list<std::size_t> counts) {
                     if (given == 0) return;
                     for (std::size_t k : counts) {
                       if (given == k) return;
                     }
                     std::string list;
                     for (std::size_t k : counts) list += (list.empty() ? "" : " or ") + std::to_string(k);
                     throw std::invalid_argument(p.name + " takes " + list + (list == "1" ? " value" : " values") + " of " +
                                                 flag + ", not " + std::to_string(given));
                   };
                   const bool box = p.name == "box", sphere = p.name == "sphere";
                   const bool torus = p.name == "torus", plate = p.name == "plate";
                   takes("-n", n.size(),
                         box              ? std::initializer_list<std::size_t>{1, 3}
                         : sphere         ? std::initializer_list<std::size_t>{1}
                         : torus || plate ? std::initializer_list<std::size_t>{1, 2}
                                          : std::initializer_list<std::size_t>{1, 2, 3});
                   takes("-s", s.size(),
                         box      ? std::initializer_list<std::size_t>{1, 3}
                         : sphere ? std::initializer_list<std::size_t>{1}
                         : plate  ? std::initializer_list<std::size_t>{}
                                  : std::initializer_list<std::size_t>{1, 2});
                   if (torus || plate) {
                     p = shape_defaults(p.name);
                     if (!n.empty()) p.nx = n[0];
                     if (n.size() > 1) p.ny = n[1];
                     if (!s.empty()) p.sx = s[0];
                     if (s.size() > 1) p.sy = s[1];
                   } else if (p.name == "cylinder") {
                     if (!n.empty()) p.nx = n[0];
                     p.ny = n.size() > 1 ? n[1] : 1;
                     p.nz = n.size() > 2 ? n[2] : 2;
                     if (!s.empty()) p.sx = s[0];
                     p.sz = s.size() > 1 ? s[1] : 2 * p.sx;
                   } else {
                     if (!n.empty()) p.nx = p.ny = p.nz = n[0];
                     if (n.size() == 3) {
                       p.ny = n[1];
                       p.nz = n[2];
                     }
                     if (!s.empty()) p.sx = p.sy = p.sz = s[0];
                     if (s.size() == 3) {
                       p.sy = s[1];
                       p.sz = s[2];
                     }
                   }
                   if (!(shape_quads(p) <= args->max_quads)) {
                     throw std::invalid_argument(
                         fmt::format("the shape has {:.3g} quads: more than the limit of {:.3g} (--max-quads)", shape_quads(p),
                                     args->max_quads));
                   }
                   const PolyMesh mesh = make_shape(p);
                   io::write_surface(args->output, mesh);
                   spdlog::info("wrote {} ({} vertices, {} quads)", args->output, mesh.points.size(), mesh.num_faces());
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
