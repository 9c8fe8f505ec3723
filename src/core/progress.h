#pragma once
// Where long work is, for a person watching: stages call progress::step("hex: smoothing round
// 12") at their milestones and whoever runs them (the CLI's progress line, a batch's child process)
// may install a sink that shows it. Only an observer: nothing a stage computes depends on it, and
// without a sink a step costs one test. The sink is per thread.
#include <functional>
#include <string>
#include <string_view>

namespace hexcycle::progress {

using Sink = std::function<void(std::string_view what)>;

// Installs `sink` for this thread (an empty one removes it) and returns the one it replaces. O(1).
Sink set_sink(Sink sink);

// Tells this thread's sink (if any) what the work is doing now. O(1) plus the sink's cost.
void step(std::string_view what);

// While it lives, this thread's steps reach the sink as "PREFIX: step" (the component a
// library stage works on, which does not know its name). Nests. O(1).
class Prefix {
 public:
  explicit Prefix(std::string prefix);
  ~Prefix();
  Prefix(const Prefix&) = delete;
  Prefix& operator=(const Prefix&) = delete;

 private:
  Sink outer_;
};

// Whether this thread has a sink, so a caller can skip formatting a step nobody sees. O(1).
bool active();

}  // namespace hexcycle::progress
