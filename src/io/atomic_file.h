#pragma once
// Writes a file under a temporary name and renames it into place on commit(), so a crash or
// an exception never leaves a half-written file under the final name.
#include <fstream>
#include <string>

namespace hexcycle::io {

class AtomicFile {
 public:
  // Opens "<path>.tmp.<pid>" for writing. Throws InputError if it cannot be created.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, checks the stream, renames to the final name. Throws InputError on failure.
  void commit();

 private:
  std::string path_;
  std::string tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace hexcycle::io
