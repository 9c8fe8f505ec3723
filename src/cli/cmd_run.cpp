// `hexcycle run [JOB.json]`: runs a job file; without one, the bundled configs/default.json.
#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "core/errors.h"
#include "io/job.h"
#include "io/run_job.h"

#ifndef HEXCYCLE_SOURCE_DIR
#define HEXCYCLE_SOURCE_DIR "."
#endif

namespace hexcycle::cli {

std::string default_job_path() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates{fs::path("configs/default.json")};
  std::error_code ec;
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "configs/default.json");
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share/hexcycle/configs/default.json");  // installed
  candidates.push_back(fs::path(HEXCYCLE_SOURCE_DIR) / "configs/default.json");
  for (const fs::path& p : candidates) {
    if (fs::exists(p)) return p.string();
  }
  throw InputError("configs/default.json", 0, "no job given and the default job was not found");
}

void add_run_command(CLI::App& root, std::vector<Command>& out) {
  struct Args {
    std::string job;
    std::string output;
    std::vector<std::string> settings;
    LimitFlags limits;
  };
  auto args = std::make_shared<Args>();
  CLI::App* app = root.add_subcommand("run", "Run a JSON job (default: the bundled configs/default.json)");
  app->add_option("JOB", args->job, "Job file (.json)");
  app->add_option("-o,--output-dir", args->output, "Override the job's output directory");
  args->limits.add(app);
  app->add_option("--set", args->settings, "Override a job key, KEY=VALUE (e.g. density.size=0.2, hex.pillow=always); repeatable")
      ->allow_extra_args(false);  // one setting per --set, so a job file after it stays the positional
  out.push_back({app, [args]() {
                   const std::string path = args->job.empty() ? default_job_path() : args->job;
                   spdlog::info("job {}", path);
                   io::Job job = io::load_job(path);
                   if (!args->output.empty()) job.output.directory = args->output;
                   io::apply_settings(job, args->settings);
                   args->limits.apply(job.options.limits);
                   const io::RunResult r = io::run_job(job);
                   for (const std::string& f : r.written) spdlog::info("wrote {}", f);
                   spdlog::info("{} components, {} failed", r.components, r.failed);
                   return r.failed > 0 ? 1 : 0;
                 }});
}

}  // namespace hexcycle::cli
