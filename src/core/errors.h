#pragma once
// Error types a user can act on. A broken invariant is std::logic_error instead.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace hexcycle {

// Bad input in a file: names the file, the line (0 when not line-based) and the problem.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, const std::string& what)
      : std::runtime_error(format(file, line, what)), file_(std::move(file)), line_(line), problem_(what) {}
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& problem() const { return problem_; }

 private:
  static std::string format(const std::string& file, std::size_t line, const std::string& what) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) s += ":" + std::to_string(line);
    return s + ": " + what;
  }
  std::string file_;
  std::size_t line_;
  std::string problem_;
};

// A problem found in data without a file position yet (low-level parsers and builders throw
// this; the reader that knows the file and line rethrows it as InputError).
class FormatError : public std::runtime_error {
 public:
  explicit FormatError(const std::string& what, std::size_t line = 0) : std::runtime_error(what), line_(line) {}
  std::size_t line() const { return line_; }

 private:
  std::size_t line_;
};

// Bad job file: names the JSON path (for example "/components/0/size").
class JobError : public std::runtime_error {
 public:
  JobError(std::string path, const std::string& what) : std::runtime_error(path + ": " + what), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The stage of a meshing failure (MeshingError::stage), in pipeline order.
enum class Stage : std::uint8_t {
  quadrangulate,
  sparsify,
  remesh,
  collapse,
  cancel,
  refine,
  coarsen,
  hex_handles,
  hex_scheme,
  hex_complex,
  hex_smoothing,
};

// The stage's name as reports and messages write it ("hex scheme"). O(1).
inline const char* to_string(Stage s) {
  switch (s) {
    case Stage::quadrangulate: return "quadrangulate";
    case Stage::sparsify: return "sparsify";
    case Stage::remesh: return "remesh";
    case Stage::collapse: return "collapse";
    case Stage::cancel: return "cancel";
    case Stage::refine: return "refine";
    case Stage::coarsen: return "coarsen";
    case Stage::hex_handles: return "hex handles";
    case Stage::hex_scheme: return "hex scheme";
    case Stage::hex_complex: return "hex complex";
    case Stage::hex_smoothing: return "hex smoothing";
  }
  return "?";
}

// A component failed to mesh: names the component, the stage and why.
class MeshingError : public std::runtime_error {
 public:
  MeshingError(std::string component, Stage stage, const std::string& why)
      : std::runtime_error("component '" + component + "', stage " + to_string(stage) + ": " + why),
        component_(std::move(component)),
        stage_(stage),
        why_(why) {}
  const std::string& component() const { return component_; }
  Stage stage() const { return stage_; }
  const char* stage_name() const { return to_string(stage_); }
  const std::string& why() const { return why_; }  // what() without the component and stage

 private:
  std::string component_;
  Stage stage_;
  std::string why_;
};

}  // namespace hexcycle
