// `hexcycle compare A B [--rtol R] [--atol A]`: two output folders, reports or meshes (io/compare.h).
// Prints each difference on stdout; exit 0 equal, 1 different, 2 bad input.
#include <iostream>

#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "io/compare.h"

namespace hexcycle::cli {

void add_compare_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    std::string a, b;
    io::CompareOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand(
      "compare", "Compare two output folders, reports or meshes: counts and topology equal, numbers within tolerances");
  app->add_option("A", args->a, "Folder, report (.json) or mesh")->required();
  app->add_option("B", args->b, "Folder, report (.json) or mesh")->required();
  app->add_option("--rtol", args->options.rtol, "Relative tolerance of coordinates and figures (default 1e-6)")
      ->check(CLI::Range(0.0, 1.0));
  app->add_option("--atol", args->options.atol, "Absolute tolerance of coordinates and figures (default 1e-9)")
      ->check(CLI::Range(0.0, 1e300));
  out.push_back({app, [args]() {
                   const std::vector<io::Difference> diffs = io::compare_paths(args->a, args->b, args->options);
                   for (const io::Difference& d : diffs) {
                     std::cout << (d.file.empty() ? "" : d.file + ":") << d.where << ": " << d.what << '\n';
                   }
                   if (diffs.empty()) {
                     spdlog::info("{} and {} are equal (rtol {}, atol {})", args->a, args->b, args->options.rtol,
                                  args->options.atol);
                     return 0;
                   }
                   spdlog::info("{} differences", diffs.size());
                   return 1;
                 }});
}

}  // namespace hexcycle::cli
