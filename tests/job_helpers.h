#pragma once
// Helpers of the job tests (job_test.cpp, job_schema_test.cpp, groups_test.cpp): a job's error path, files,
// fresh folders, running the executable.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/errors.h"
#include "io/job.h"

namespace fs = std::filesystem;

namespace hexcycle::test {

using namespace hexcycle;

inline std::string job_error_path(const std::string& text) {
  try {
    io::parse_job(text, "");
  } catch (const JobError& e) {
    return e.path();
  }
  return "<no error>";
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hexcycle_job_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct Cmd {
  int exit_code;
  std::string err, out;
};
inline Cmd run_binary(const std::string& args) {
  const fs::path errf = fs::temp_directory_path() / "hexcycle_job_test_stderr.txt";
  const fs::path outf = fs::temp_directory_path() / "hexcycle_job_test_stdout.txt";
  const std::string cmd = std::string(HEXCYCLE_BINARY) + " " + args + " > " + outf.string() + " 2> " + errf.string();
  const int status = std::system(cmd.c_str());
  return {WEXITSTATUS(status), slurp(errf), slurp(outf)};
}

// The message of the JobError that `--set setting` gives on `job`, or "<no error>".
inline std::string set_error(io::Job job, const std::string& setting) {
  try {
    io::apply_settings(job, {setting});
  } catch (const JobError& e) {
    return std::string(e.what());
  }
  return "<no error>";
}

}  // namespace hexcycle::test
