#pragma once
// The progress line of long commands on stderr: on a terminal one line rewritten in place (cut to
// the terminal's width, the cursor left at its start so that the next log line, which begins by
// clearing the line, replaces it), else plain lines; either way at most about once a second, and
// nothing in the first second (short runs print no progress at all).
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace hexcycle::cli {

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled), tty_(::isatty(STDERR_FILENO) == 1) {}
  ~ProgressLine() { clear(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Seconds since the line was made.
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  // Shows `text` when a second has passed since the last one shown (and since the start). O(length).
  void update(const std::string& text) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (now - start_ < std::chrono::seconds(1) || now - last_ < std::chrono::milliseconds(950)) return;
    last_ = now;
    if (tty_) {
      winsize ws{};
      const std::size_t width = ::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 1 ? ws.ws_col - 1u : 79u;
      std::fprintf(stderr, "\033[K%s\r", text.substr(0, width).c_str());
      shown_ = true;
    } else {
      std::fprintf(stderr, "[progress] %s\n", text.c_str());
    }
    std::fflush(stderr);
  }

  // Whether stderr is a terminal (log lines then begin by clearing the line). O(1).
  bool on_terminal() const { return tty_; }

  // Removes the line from a terminal (before other output, and at the end). O(1).
  void clear() {
    if (!shown_) return;
    std::fputs("\033[K", stderr);
    std::fflush(stderr);
    shown_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  bool tty_;
  bool shown_ = false;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = start_ - std::chrono::hours(1);
};

}  // namespace hexcycle::cli
