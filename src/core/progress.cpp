#include "core/progress.h"

#include <utility>

namespace hexcycle::progress {

namespace {
thread_local Sink current;
}  // namespace

Sink set_sink(Sink sink) { return std::exchange(current, std::move(sink)); }

void step(std::string_view what) {
  if (current) current(what);
}

bool active() { return static_cast<bool>(current); }

}  // namespace hexcycle::progress
