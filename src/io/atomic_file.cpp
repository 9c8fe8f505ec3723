#include "io/atomic_file.h"

#include <unistd.h>
#include <cstdio>
#include <filesystem>

#include "core/errors.h"

namespace hexcycle::io {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp." + std::to_string(::getpid());
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError(path_, 0, "cannot create file for writing");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw InputError(path_, 0, "write failed (disk full or I/O error)");
  out_.close();
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError(path_, 0, "cannot rename temporary file into place: " + ec.message());
  committed_ = true;
}

}  // namespace hexcycle::io
