#pragma once
// Small helpers shared by the benchmarks: wall time, peak resident memory, one case per process.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

namespace hexcycle::bench {

class Stopwatch {
 public:
  Stopwatch() : t0_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  std::chrono::steady_clock::time_point t0_;
};

// Peak resident set size of this process so far, in MiB.
inline double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Runs fn() in a child process, so that each case's peak memory is its own. An exception is
// printed as "<label> failed: <what>", a crash as "<label> crashed (signal N)", the label padded
// to `width` columns like the table's first column. Returns when the child has ended.
template <class Fn>
void run_in_child(const std::string& label, int width, Fn&& fn) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      fn();
    } catch (const std::exception& e) {
      std::printf("%-*s failed: %s\n", width, label.c_str(), e.what());
      std::fflush(stdout);
      _exit(1);
    }
    std::fflush(stdout);
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status))
    std::printf("%-*s crashed (signal %d)\n", width, label.c_str(), WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace hexcycle::bench
