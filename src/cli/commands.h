#pragma once
// Subcommands of the hexcycle executable. Each add_*_command registers its CLI11 subcommand
// and the action main() runs when that subcommand was given; the action returns the exit code.
#include <functional>
#include <optional>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/limits.h"

namespace hexcycle::cli {

struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// --max-quads / --max-hexes of `run` and `mesh`: the job's limits (pipeline/limits.h) raised or lowered.
struct LimitFlags {
  std::optional<double> max_quads, max_hexes;

  void add(CLI::App* app) {
    app->add_option("--max-quads", max_quads, "Largest final surface a component may ask for, in quads (default 1e7)")
        ->check(CLI::Range(1.0, 1e15));
    app->add_option("--max-hexes", max_hexes, "Largest hex mesh a component may ask for, in hexes (default 2e7)")
        ->check(CLI::Range(1.0, 1e15));
  }
  void apply(pipeline::Limits& limits) const {
    if (max_quads) limits.max_quads = *max_quads;
    if (max_hexes) limits.max_hexes = *max_hexes;
  }
};

void add_chords_command(CLI::App& root, std::vector<Command>& out);
void add_bmatch_command(CLI::App& root, std::vector<Command>& out);
void add_run_command(CLI::App& root, std::vector<Command>& out);
void add_mesh_command(CLI::App& root, std::vector<Command>& out);
void add_shape_command(CLI::App& root, std::vector<Command>& out);
void add_quality_command(CLI::App& root, std::vector<Command>& out);
void add_maxflow_command(CLI::App& root, std::vector<Command>& out);
void add_render_command(CLI::App& root, std::vector<Command>& out);

}  // namespace hexcycle::cli
