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

Prefix::Prefix(std::string prefix) : outer_(current) {
  if (!outer_) return;
  current = [outer = outer_, p = std::move(prefix)](std::string_view what) { outer(p + ": " + std::string(what)); };
}

Prefix::~Prefix() { current = std::move(outer_); }

bool active() { return static_cast<bool>(current); }

}  // namespace hexcycle::progress
