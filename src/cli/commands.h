#pragma once
// Subcommands of the hexcycle executable. Each add_*_command registers its CLI11 subcommand
// and the action main() runs when that subcommand was given; the action returns the exit code.
#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/limits.h"

namespace hexcycle::cli {

struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// Levenshtein distance of two words, for "did you mean". O(|a| · |b|).
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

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
void add_defaults_command(CLI::App& root, std::vector<Command>& out);

// The bundled default job: ./configs/default.json, else next to the build tree or the install
// prefix of the executable, else in the source tree it was built from. Throws InputError. O(1).
std::string default_job_path();
void add_batch_command(CLI::App& root, std::vector<Command>& out);
void add_compare_command(CLI::App& root, std::vector<Command>& out);

}  // namespace hexcycle::cli
