// `hexcycle defaults [JOB.json]`: the job (default: the bundled configs/default.json) as a
// complete job file, every key at its value or default; run as a job, it gives the same result.
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "io/job.h"

namespace hexcycle::cli {

void add_defaults_command(CLI::App& root, std::vector<Command>& out) {
  auto job_path = std::make_shared<std::string>();
  CLI::App* app = root.add_subcommand(
      "defaults", "Print a job (default: the bundled configs/default.json) with every key, defaults included");
  app->add_option("JOB", *job_path, "Job file (.json)");
  out.push_back({app, [job_path]() {
                   io::Job job = io::load_job(job_path->empty() ? default_job_path() : *job_path);
                   // Absolute files, so that the printed job runs from any folder.
                   for (io::ComponentSpec& c : job.components) {
                     if (!c.file.empty()) c.file = std::filesystem::absolute(c.file).lexically_normal().string();
                   }
                   std::cout << io::job_to_json(job).dump(2) << '\n';
                   return 0;
                 }});
}

}  // namespace hexcycle::cli
