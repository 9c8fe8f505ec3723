// hexcycle: all-hexahedral meshing by cycle elimination. main() parses the command line,
// sets up logging, runs one subcommand and maps exceptions to exit codes:
// 0 ok, 1 a component failed to mesh, 2 bad input or usage, 3 internal error (our bug).
#include <iostream>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/errors.h"
#include "core/progress.h"
#include "core/version.h"

int main(int argc, char** argv) {
  using namespace hexcycle;
  CLI::App app{"hexcycle: all-hexahedral meshes for prescribed quadrilateral surfaces, by cycle elimination"};
  app.require_subcommand(1);
  app.fallthrough();  // -v / -q also after the subcommand
  int verbosity = 0;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbosity, "More log output (-vv for trace)");
  app.add_flag("-q,--quiet", quiet, "Only errors on stderr");
  app.set_version_flag("--version", std::string("hexcycle ") + kVersion);

  std::vector<cli::Command> commands;
  cli::add_run_command(app, commands);
  cli::add_mesh_command(app, commands);
  cli::add_chords_command(app, commands);
  cli::add_shape_command(app, commands);
  cli::add_quality_command(app, commands);
  cli::add_maxflow_command(app, commands);
  cli::add_render_command(app, commands);
  cli::add_bmatch_command(app, commands);
  cli::add_defaults_command(app, commands);
  app.footer(
      "Exit codes: 0 ok; 1 a component failed to mesh (the others are still processed and reported); 2 bad input or "
      "usage; 3 an internal check failed (a bug in hexcycle, please report it). Manual: man hexcycle.");
  cli::add_batch_command(app, commands);
  cli::add_compare_command(app, commands);

  // The command word (the first argument that is no flag of the root): `help` prints the help, an
  // unknown word is named with the closest command (CLI11 would only say a subcommand is required).
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (!word.empty() && word[0] == '-') continue;
    if (word == "help") {  // `help CMD` prints the command's help
      for (int j = i + 1; j < argc; ++j) {
        if (argv[j][0] == '-') continue;
        for (const cli::Command& c : commands) {
          if (c.app->get_name() == argv[j]) {
            std::cout << c.app->help();
            return 0;
          }
        }
        word = argv[j];  // not a command: named below with the closest one
        break;
      }
      if (word == "help") {
        std::cout << app.help();
        return 0;
      }
    }
    std::string known, closest;
    std::size_t best = SIZE_MAX;
    for (const cli::Command& c : commands) {
      known += (known.empty() ? "" : ", ") + c.app->get_name();
      const std::size_t d = cli::edit_distance(word, c.app->get_name());
      if (d < best) best = d, closest = c.app->get_name();
    }
    if (best > 0) {
      std::cerr << "[error] unknown command '" << word << "'"
                << (best <= 2 ? " (did you mean '" + closest + "'?)" : std::string()) << "; the commands are " << known
                << " (hexcycle --help)\n";
      return 2;
    }
    break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  auto logger = spdlog::stderr_color_mt("hexcycle");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%l] %v");
  spdlog::set_level(quiet            ? spdlog::level::err
                    : verbosity >= 2 ? spdlog::level::trace
                    : verbosity == 1 ? spdlog::level::debug
                                     : spdlog::level::info);
  // Long stages (mesh, run) show where they are; a batch shows its models instead (cmd_batch.cpp).
  cli::ProgressLine progress_line(spdlog::get_level() <= spdlog::level::info);
  if (progress_line.on_terminal()) spdlog::set_pattern("\033[K[%l] %v");
  progress::set_sink([&progress_line](std::string_view what) {
    progress_line.update(std::string(what) + ", " + std::to_string(static_cast<long>(progress_line.seconds())) + " s");
  });
  try {
    for (const cli::Command& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    return 2;
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const JobError& e) {
    spdlog::error("job {}", e.what());
    return 2;
  } catch (const FormatError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const MeshingError& e) {
    spdlog::error("{}", e.what());
    return 1;
  } catch (const nlohmann::json::exception& e) {
    spdlog::error("JSON: {}", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::logic_error& e) {
    spdlog::critical("internal error (a bug in hexcycle, please report): {}", e.what());
    return 3;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
