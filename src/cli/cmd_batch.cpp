// `hexcycle batch INPUT... -o OUT [--size H | --input-density] [--job BASE.json] [--set K=V]
// [--shard K/N] [-j N] [--resume] [--time-limit S]` and `hexcycle batch --merge OUT`: many
// models, each as `hexcycle mesh` would, into OUT/NAME/ (io/batch.h, docs/batch.md). Exit 0
// every model meshed, 1 a model failed (recorded, the others went on), 2 bad input or usage
// (nothing written).
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/errors.h"
#include "io/batch.h"
#include "io/job.h"

namespace hexcycle::cli {

namespace {

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, s < 10 ? "%.1f s" : "%.0f s", s);
  return buf;
}

// "model 4/20 sub/box: hex: smoothing round 3, 2.1 s" for each running model, then the counts.
std::string progress_text(const io::BatchProgress& p) {
  std::string s;
  for (const io::BatchProgress::Running& r : p.running) {
    // A one-component model's steps begin with its component's name, the model's own last part.
    const std::string stem = r.model.substr(r.model.rfind('/') + 1) + ": ";
    const std::string stage = r.stage.rfind(stem, 0) == 0 ? r.stage.substr(stem.size()) : r.stage;
    s += (s.empty() ? "" : "; ") + std::string("model ") + std::to_string(r.number) + "/" + std::to_string(p.total) + " " +
         r.model + ": " + stage + ", " + seconds_text(r.seconds);
  }
  s += " (" + std::to_string(p.finished) + " done";
  if (p.failed) s += ", " + std::to_string(p.failed) + " failed";
  return s + "; " + seconds_text(p.seconds) + ")";
}

void log_finished(std::size_t number, std::size_t total, const nlohmann::json& r, bool skipped) {
  const std::string status = r.value("status", "");
  const std::string head = std::to_string(number) + "/" + std::to_string(total) + " " + r.value("model", "");
  if (status == "meshed" || status == "surface ok") {
    spdlog::info("{}: {}{}, {} quads, {} hexes", head, status, skipped ? " (kept, --resume)" : "", r.value("quads", 0),
                 r.value("hexes", 0));
  } else {
    const std::string stage = r.value("stage", "");
    spdlog::warn("{}: {}{}{}: {}", head, status, stage.empty() ? "" : " in " + stage, skipped ? " (kept, --resume)" : "",
                 r.value("reason", ""));
  }
}

}  // namespace

void add_batch_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    std::vector<std::string> inputs;
    std::string output;
    std::optional<double> size;
    bool input_density = false;
    std::string job;
    std::vector<std::string> settings;
    std::string shard;
    int jobs = 1;
    bool resume = false;
    double time_limit = 0;
    std::string merge;
    LimitFlags limits;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app =
      root.add_subcommand("batch", "Mesh every model of files, directories (recursively) and quoted globs into OUT/NAME/");
  app->add_option("INPUT", args->inputs, "Surface files, directories, quoted globs ('models/*.obj')");
  app->add_option("-o,--output-dir", args->output, "Output folder OUT (one folder per model, batch.json)");
  CLI::Option* size = app->add_option("--size", args->size, "Uniform target edge length (omitted: keep the input density)");
  app->add_flag("--input-density", args->input_density, "Refine to the input's own local edge length")->excludes(size);
  app->add_option("--job", args->job, "Base job: its density, stages and outputs (its components are ignored)");
  app->add_option("--set", args->settings, "A stage option, STAGE.KEY=VALUE; repeatable")->allow_extra_args(false);
  app->add_option("--shard", args->shard, "Mesh the K-th of N interleaved parts, K/N (default: from SLURM_ARRAY_TASK_*)");
  app->add_option("-j,--jobs", args->jobs, "Models meshed at once (processes)")->check(CLI::Range(1, 1024));
  app->add_flag("--resume", args->resume, "Skip models whose record matches their input, the options and the version");
  app->add_option("--time-limit", args->time_limit, "Seconds a model may take; a longer one is failed (0: none)")
      ->check(CLI::Range(0.0, 1e9));
  args->limits.add(app);
  app->add_option("--merge", args->merge, "Join OUT's shard summaries (batch-K-of-N.json) into OUT/batch.json");
  out.push_back({app, [args]() {
                   if (!args->merge.empty()) {
                     if (!args->inputs.empty() || !args->output.empty())
                       throw std::invalid_argument("--merge OUT takes no INPUT and no -o");
                     const io::BatchResult r = io::merge_batch(args->merge);
                     spdlog::info("wrote {}: {} models, {} failed", r.summary_path, r.summary["models"].size(), r.failed);
                     return r.failed > 0 ? 1 : 0;
                   }
                   if (args->inputs.empty()) throw std::invalid_argument("batch: give at least one INPUT (or --merge OUT)");
                   if (args->output.empty()) throw std::invalid_argument("batch: give the output folder, -o OUT");
                   if (args->size && !(*args->size > 0)) throw std::invalid_argument("--size must be a positive length");
                   // Everything is checked before the first file is written.
                   io::BatchOptions o;
                   o.shard = args->shard.empty() ? io::shard_from_environment() : io::parse_shard(args->shard);
                   const std::vector<io::BatchModel> all = io::find_models(args->inputs, args->output);
                   o.total_models = all.size();
                   o.models = o.shard ? io::shard_models(all, *o.shard) : all;
                   o.base = args->job.empty() ? io::Job{} : io::load_base_job(args->job);
                   if (args->size) {
                     o.base.options.density.type = pipeline::DensityType::uniform;
                     o.base.options.density.size = *args->size;
                   }
                   if (args->input_density) o.base.options.density.type = pipeline::DensityType::input;
                   io::apply_stage_settings(o.base, args->settings);
                   args->limits.apply(o.base.options.limits);
                   // What decides a model's outputs besides its input (the version is recorded beside it).
                   nlohmann::json described = {{"job", args->job.empty() ? std::string() : io::hash_file(args->job)},
                                               {"size", args->size ? *args->size : 0.0},
                                               {"input_density", args->input_density},
                                               {"set", args->settings},
                                               {"max_quads", args->limits.max_quads.value_or(0.0)},
                                               {"max_hexes", args->limits.max_hexes.value_or(0.0)}};
                   o.options_hash = io::hash_text(described.dump());
                   o.out = args->output;
                   o.jobs = args->jobs;
                   o.resume = args->resume;
                   o.time_limit = args->time_limit;
                   spdlog::info("{} models{}, -j {} -> {}", o.models.size(),
                                o.shard ? " (shard " + std::to_string(o.shard->index) + "/" + std::to_string(o.shard->count) +
                                              " of " + std::to_string(all.size()) + ")"
                                        : std::string(),
                                o.jobs, o.out);
                   auto line = std::make_shared<ProgressLine>(spdlog::get_level() <= spdlog::level::info);
                   o.progress = [line](const io::BatchProgress& p) {
                     if (p.done) {
                       line->clear();
                       log_finished(p.done->number, p.total, p.done->record, p.done->kept);
                       return;
                     }
                     if (!p.running.empty()) line->update(progress_text(p));
                   };
                   const io::BatchResult r = io::run_batch(o);
                   line->clear();
                   spdlog::info("wrote {}: {} models, {} meshed, {} failed{}", r.summary_path, o.models.size(), r.meshed,
                                r.failed,
                                r.skipped ? ", " + std::to_string(r.skipped) + " kept from an earlier run" : std::string());
                   return r.failed > 0 ? 1 : 0;
                 }});
}

}  // namespace hexcycle::cli
