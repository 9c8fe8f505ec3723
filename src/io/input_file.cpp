#include "io/input_file.h"

#include <filesystem>

#include "core/errors.h"

namespace hexcycle::io {

std::uintmax_t check_input_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, 0, "cannot open " + what + " for reading: it does not exist");
  if (fs::is_directory(st)) throw InputError(path, 0, "cannot read " + what + ": it is a directory");
  if (!fs::is_regular_file(st)) {
    throw InputError(path, 0, "cannot read " + what + ": not a regular file (a FIFO, device or socket)");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, 0, "cannot read " + what + ": " + ec.message());
  if (size > kMaxInputBytes) {
    throw InputError(path, 0,
                     what + " of " + std::to_string(size) + " bytes: larger than the " + std::to_string(kMaxInputBytes) +
                         " bytes a reader takes");
  }
  return size;
}

}  // namespace hexcycle::io
