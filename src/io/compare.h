#pragma once
// `hexcycle compare A B`: two output folders (compared file by file, recursively), two reports
// or summaries (JSON), two hex meshes or two surfaces. Counts, connectivity, groups and strings
// must be equal; coordinates and other non-integer numbers may differ by atol + rtol·max(|a|, |b|).
// Ignored: run times and measured figures (JSON keys "seconds" and "measured", at any depth),
// the hexcycle version, the folders in paths (keys "source", "input", "file", "outputs" are
// compared by their last component, since two runs write to different folders), and pictures
// and report.html, which are drawn from the files compared.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hexcycle::io {

struct CompareOptions {
  double rtol = 1e-6;
  double atol = 1e-9;
  std::size_t max_per_file = 20;  // differences listed per file (the rest are counted)
};

struct Difference {
  std::string file;   // relative to the compared folders ("" when two files were given)
  std::string where;  // JSON path, "point 12", "hex 3", "face 7", "file"
  std::string what;   // "3 vs 4", "only in A"
};

// The differences between A and B, in a fixed order (files sorted). Throws InputError for bad
// input: a path that does not exist, a folder against a file, a file no reader takes or two
// files of different kinds. O(total size).
std::vector<Difference> compare_paths(const std::string& a, const std::string& b, const CompareOptions& options);

// The differences between two JSON documents, at JSON paths under `where` (rules above).
// O(size).
void compare_json(const nlohmann::json& a, const nlohmann::json& b, const CompareOptions& options, const std::string& file,
                  const std::string& where, std::vector<Difference>& out);

}  // namespace hexcycle::io
