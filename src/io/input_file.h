#pragma once
// The checks every reader makes before it opens a file: a regular file (not a directory, FIFO,
// device or socket, which would be read without end or block), of at most kMaxInputBytes.
#include <cstdint>
#include <string>

#include "io/limits.h"

namespace hexcycle::io {

// Throws InputError(path, 0, …) when `path` does not exist, is not a regular file (symbolic
// links followed) or is larger than kMaxInputBytes; returns its size. `what` names the file's
// role in the message ("file", "job file", "b-matching instance"). O(1).
std::uintmax_t check_input_file(const std::string& path, const std::string& what = "file");

}  // namespace hexcycle::io
