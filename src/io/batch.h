#pragma once
// `hexcycle batch`: many model files, each meshed as `hexcycle mesh` would (with a base job's
// stages and outputs) into a folder of its own, in a fixed sorted order, optionally one shard
// of the list, written as each model finishes with a record that `--resume` checks
// (docs/batch.md). Each model runs in a forked child process, so a time limit, a crash or an
// out-of-memory kill fails that model only, and its peak memory is measured.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/job.h"

namespace hexcycle::io {

struct BatchModel {
  std::string file;  // the file to read: its INPUT joined with its relative path
  std::string name;  // its folder under OUT: the path relative to its INPUT directory, without extension
};

// The models of `inputs`: a surface file is one model (named after its stem); a directory is
// searched recursively for the surface formats read_surface takes (`skip`, the output folder,
// is left out); a pattern with * ? [ ] is matched component by component (a match that is a
// directory is searched; names are relative to the pattern's directory before its first
// wildcard). Sorted by name. Throws InputError for an input that does not exist, a directory
// that cannot be read, two models of the same name, or no model at all. O(entries log entries).
std::vector<BatchModel> find_models(const std::vector<std::string>& inputs, const std::string& skip = "");

// One of N interleaved parts of the sorted model list (1-based).
struct Shard {
  int index = 1, count = 1;
};

// "K/N" with 1 ≤ K ≤ N. Throws std::invalid_argument naming the text. O(length).
Shard parse_shard(const std::string& text);

// The shard a SLURM array task stands for: K = (SLURM_ARRAY_TASK_ID − MIN) / STEP + 1 (MIN
// SLURM_ARRAY_TASK_MIN, default 1; STEP SLURM_ARRAY_TASK_STEP, default 1), N =
// SLURM_ARRAY_TASK_COUNT, else (MAX − MIN) / STEP + 1 from SLURM_ARRAY_TASK_MAX; nullopt when
// SLURM_ARRAY_TASK_ID is not set. Throws std::invalid_argument for values that give no shard. O(1).
std::optional<Shard> shard_from_environment();

// Every count-th model from the index-th (1-based). O(n).
std::vector<BatchModel> shard_models(const std::vector<BatchModel>& models, Shard shard);

// FNV-1a (64 bits) of a file's bytes / of a text, as 16 hex digits. Throws InputError if the
// file cannot be read. O(size).
std::string hash_file(const std::string& path);
std::string hash_text(const std::string& text);

// What a batch is running, for a progress line.
struct BatchProgress {
  struct Running {
    std::size_t number = 0;  // 1-based position in the shard's list
    std::string model;
    std::string stage;  // the child's last progress::step
    double seconds = 0;
  };
  std::size_t total = 0, finished = 0, failed = 0, skipped = 0;
  std::vector<Running> running;  // by position
  double seconds = 0;            // since the batch started
  // Set once per model when it finishes or is kept (--resume): its number and its record.
  struct Done {
    std::size_t number = 0;
    nlohmann::json record;
    bool kept = false;
  };
  std::optional<Done> done;
};

struct BatchOptions {
  std::vector<BatchModel> models;  // the shard's models, in order
  std::size_t total_models = 0;    // before sharding
  std::string out;                 // OUT
  Job base;                        // density, stages, outputs of every model (components and directory ignored)
  std::string options_hash;        // of everything that changes a model's outputs (recorded, checked by resume)
  std::optional<Shard> shard;      // the summary is then batch-K-of-N.json
  int jobs = 1;                    // models meshed at once, ≥ 1
  bool resume = false;             // skip models whose record matches
  double time_limit = 0;           // seconds per model; 0: none
  std::function<void(const BatchProgress&)> progress;  // called about every 0.2 s and per finished model
};

struct BatchResult {
  nlohmann::json summary;  // what batch.json / batch-K-of-N.json holds
  std::string summary_path;
  std::size_t meshed = 0, failed = 0, skipped = 0;
};

// Runs the models, -j at once in child processes, each into OUT/NAME/ (outputs by run_job, then
// OUT/NAME/record.json: input and options hashes, version, status, reason, figures, measured
// seconds and peak memory), rewriting the summary as they finish. A model that fails, crashes or
// runs past the time limit is recorded and the others go on. Removes temporaries of killed runs
// under OUT. Throws InputError if OUT cannot be written. O(the models' costs).
BatchResult run_batch(const BatchOptions& options);

// Joins OUT/batch-K-of-N.json for K = 1..N into OUT/batch.json (the same content as an unsharded
// run's). Throws InputError for no shard summaries, a shard missing, or summaries of different
// runs (N, options hash or version differ). O(models log models).
BatchResult merge_batch(const std::string& out);

// A job file as a batch's base: its density, stages, output formats and limits; its components
// (if any) are ignored with a warning. Throws InputError / JobError as load_job does. O(size).
Job load_base_job(const std::string& path);

// The key holding what is measured (seconds, peak memory) in records and summaries: the only
// part that differs between two runs of the same batch.
inline constexpr const char* kMeasuredKey = "measured";

}  // namespace hexcycle::io
