#include "io/batch.h"

#include <fcntl.h>
#include <fnmatch.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/progress.h"
#include "core/version.h"
#include "io/atomic_file.h"
#include "io/report_json.h"
#include "io/run_job.h"
#include "io/surface_io.h"

namespace hexcycle::io {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double elapsed(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool is_surface_file(const fs::path& p) { return reads_surface_extension(extension(p.string())); }

bool has_wildcard(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

// A model's name: `file` relative to `base`, without extension, with '/' between folders.
std::string model_name(const fs::path& file, const fs::path& base) {
  fs::path rel = base.empty() ? file.filename() : file.lexically_relative(base);
  if (rel.empty() || *rel.begin() == "..") rel = file.filename();
  rel.replace_extension();
  return rel.generic_string();
}

struct Found {
  BatchModel model;
  fs::path canonical;
};

// Every surface file under `dir` (recursively), named relative to `base`; `skip` (canonical) is not entered.
void search_directory(const fs::path& dir, const fs::path& base, const fs::path& skip, std::vector<Found>& out) {
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec);
  if (ec) throw InputError(dir.string(), 0, "cannot read directory: " + ec.message());
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) throw InputError(it->path().string(), 0, "cannot read directory: " + ec.message());
    std::error_code e2;
    if (it->is_directory(e2)) {
      if (!skip.empty() && fs::equivalent(it->path(), skip, e2)) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(e2) || !is_surface_file(it->path())) continue;
    out.push_back({{it->path().string(), model_name(it->path(), base)}, fs::weakly_canonical(it->path(), e2)});
  }
  if (ec) throw InputError(dir.string(), 0, "cannot read directory: " + ec.message());
}

// The paths matching `parts[k..]` under `dir` (fnmatch per component, hidden names only when the
// pattern starts with a dot), in sorted order.
void match_glob(const fs::path& dir, const std::vector<std::string>& parts, std::size_t k, std::vector<fs::path>& out) {
  if (k == parts.size()) {
    out.push_back(dir);
    return;
  }
  if (!has_wildcard(parts[k])) {
    std::error_code ec;
    const fs::path next = dir / parts[k];
    if (fs::exists(next, ec)) match_glob(next, parts, k + 1, out);
    return;
  }
  std::error_code ec;
  fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec);
  if (ec) {
    if (ec == std::errc::not_a_directory || ec == std::errc::no_such_file_or_directory) return;
    throw InputError(dir.string(), 0, "cannot read directory: " + ec.message());
  }
  std::vector<std::string> names;
  for (; it != fs::directory_iterator(); it.increment(ec)) names.push_back(it->path().filename().string());
  if (ec) throw InputError(dir.string(), 0, "cannot read directory: " + ec.message());
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    if (::fnmatch(parts[k].c_str(), name.c_str(), FNM_PERIOD) == 0) match_glob(dir / name, parts, k + 1, out);
  }
}

// FNV-1a, 64 bits.
struct Fnv {
  std::uint64_t h = 14695981039346656037ull;
  void add(const char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(p[i]);
      h *= 1099511628211ull;
    }
  }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
  }
};

long parse_env_integer(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v, &end, 10);
  if (errno != 0 || *end != '\0') throw std::invalid_argument(std::string(name) + "='" + v + "' is not an integer");
  return x;
}

// ---- records -----------------------------------------------------------------------------

const char* const kRecordFile = "record.json";

// Statuses of a model that finished (a rerun gives the same); "timed out" and "crashed" are redone on resume.
bool finished_status(const std::string& s) { return s == "meshed" || s == "surface ok" || s == "failed" || s == "bad input"; }
bool ok_status(const std::string& s) { return s == "meshed" || s == "surface ok"; }

// The figures a summary gives of a mesh's quality (quality_json has them all).
nlohmann::json quality_figures(const hex::QualitySummary& q) {
  const nlohmann::json all = quality_json(q);
  nlohmann::json j;
  for (const char* k : {"hexes", "inverted", "min_scaled_jacobian", "avg_scaled_jacobian", "avg_condition", "max_condition"})
    j[k] = all[k];
  return j;
}

// What a child sends back: status, reason and stage of the first failure, counts, quality, outputs.
nlohmann::json outcome_json(const RunResult& r, const fs::path& dir) {
  nlohmann::json j;
  j["status"] = r.failed > 0 ? "failed" : r.hexes > 0 ? "meshed" : "surface ok";
  const auto first_failure = [&](const nlohmann::json& list, const char* what) {
    if (j.contains("reason") || !list.is_array()) return;
    for (const nlohmann::json& c : list) {
      if (!c.contains("failure")) continue;
      const nlohmann::json& f = c["failure"];
      j["reason"] = std::string(what) + " " + c.value("name", "?") + ": " + f.value("reason", "");
      j["stage"] = f.value("stage", "");
      return;
    }
  };
  if (r.report.contains("assemblies")) first_failure(r.report["assemblies"], "assembly");
  if (r.report.contains("components")) first_failure(r.report["components"], "component");
  j["components"] = r.components;
  j["quads"] = r.quads;
  j["hexes"] = r.hexes;
  if (r.quality) j["quality"] = quality_figures(*r.quality);
  std::set<std::string> files;
  for (const std::string& f : r.written) files.insert(fs::path(f).lexically_relative(dir).generic_string());
  j["outputs"] = files;
  return j;
}

// Removes from a model's folder what run_job writes there and the temporaries of killed writers
// (a failed, crashed or timed-out model keeps only its record). O(entries).
void clear_model_outputs(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    const bool ours = n == "report.json" || n == "report.html" || n.find(".surface.") != std::string::npos ||
                      n.find(".hex.") != std::string::npos || n.find(".tmp.") != std::string::npos;
    std::error_code e2;
    if (ours && e.is_regular_file(e2)) fs::remove(e.path(), e2);
  }
}

// Removes the temporaries ("NAME.tmp.PID", AtomicFile's) of killed writers from `dir`, those of
// `of` only when given. Run on a model's folder before it is run or kept (every model belongs to
// one batch at a time, so none of its writers can still be at work, even with a process id that
// is alive again or on another node of a cluster) and on OUT for the summary. O(entries).
void remove_temporaries(const fs::path& dir, const std::string& of = "") {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    const std::size_t at = n.rfind(".tmp.");
    if (at == std::string::npos || (!of.empty() && n.compare(0, at, of) != 0)) continue;
    if (n.find_first_not_of("0123456789", at + 5) != std::string::npos || at + 5 == n.size()) continue;
    std::error_code e2;
    if (e.is_regular_file(e2)) fs::remove(e.path(), e2);
  }
}

void write_json(const fs::path& path, const nlohmann::json& j) {
  AtomicFile f(path.string());
  f.stream() << j.dump(2) << '\n';
  f.commit();
}

std::optional<nlohmann::json> read_json(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

// The record of a model run earlier, when resume may keep it: the same input, options and
// version, a finished status and every listed output present.
std::optional<nlohmann::json> matching_record(const fs::path& dir, const std::string& input_hash,
                                              const std::string& options_hash) {
  std::optional<nlohmann::json> r = read_json(dir / kRecordFile);
  if (!r) return std::nullopt;
  if (r->value("input_hash", "") != input_hash || r->value("options_hash", "") != options_hash ||
      r->value("hexcycle_version", "") != kVersion || !finished_status(r->value("status", "")))
    return std::nullopt;
  if (r->contains("outputs") && (*r)["outputs"].is_array()) {
    for (const nlohmann::json& f : (*r)["outputs"]) {
      std::error_code ec;
      if (!f.is_string() || !fs::is_regular_file(dir / f.get<std::string>(), ec)) return std::nullopt;
    }
  }
  return r;
}

// ---- children ----------------------------------------------------------------------------

// Shared with a child: its last progress step.
struct StageSlot {
  char text[256];
};

struct Child {
  pid_t pid = -1;
  int fd = -1;
  std::size_t index = 0;
  Clock::time_point start;
  StageSlot* slot = nullptr;
  std::string data;
  bool timed_out = false;
  std::string input_hash;
};

std::string slot_text(const StageSlot* s) {
  char buf[sizeof s->text];
  std::memcpy(buf, s->text, sizeof buf);
  buf[sizeof buf - 1] = '\0';
  return buf;
}

// The child's side: runs the model's job and writes its outcome to `fd`. Never returns.
[[noreturn]] void child_main(const Job& job, int fd, StageSlot* slot, pid_t parent) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // a killed batch takes its models with it
  if (::getppid() != parent) ::_exit(1);
  if (spdlog::get_level() == spdlog::level::info) spdlog::set_level(spdlog::level::warn);  // the parent shows progress
  progress::set_sink([slot](std::string_view what) {
    const std::size_t n = std::min(what.size(), sizeof slot->text - 1);
    std::memcpy(slot->text, what.data(), n);
    slot->text[n] = '\0';
  });
  nlohmann::json j;
  try {
    const RunResult r = run_job(job);
    j = outcome_json(r, job.output.directory);
  } catch (const InputError& e) {
    j = {{"status", "bad input"}, {"reason", e.what()}};
  } catch (const JobError& e) {
    j = {{"status", "bad input"}, {"reason", std::string("job ") + e.what()}};
  } catch (const FormatError& e) {
    j = {{"status", "bad input"}, {"reason", e.what()}};
  } catch (const MeshingError& e) {
    j = {{"status", "failed"}, {"reason", e.what()}};
  } catch (const std::logic_error& e) {
    j = {{"status", "failed"}, {"reason", std::string("internal error (a bug in hexcycle, please report): ") + e.what()}};
  } catch (const std::exception& e) {
    j = {{"status", "failed"}, {"reason", e.what()}};
  }
  if (!j.contains("stage") && j["status"] != "meshed" && j["status"] != "surface ok") j["stage"] = slot_text(slot);
  const std::string text = j.dump();
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) break;
    done += static_cast<std::size_t>(w);
  }
  std::fflush(stderr);
  ::_exit(0);
}

std::string signal_name(int sig) {
  const char* d = ::strsignal(sig);
  return std::to_string(sig) + (d ? std::string(" (") + d + ")" : std::string());
}

Job model_job(const Job& base, const BatchModel& m, const fs::path& out) {
  Job job = base;
  job.name = m.name;
  job.components = {{fs::path(m.file).stem().string(), m.file, std::nullopt, {}}};
  job.output.directory = (out / m.name).string();
  job.output.hex_file.clear();
  job.output.surface_file.clear();
  return job;
}

// Forks the child of model k (its folder made, its old record removed). Throws InputError if the
// folder cannot be made, std::runtime_error if the system refuses a process. O(1) plus the fork.
Child start_child(const BatchOptions& o, std::size_t k, std::string input_hash, pid_t self) {
  const BatchModel& m = o.models[k];
  const fs::path dir = fs::path(o.out) / m.name;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), 0, "cannot create the model's folder: " + ec.message());
  fs::remove(dir / kRecordFile, ec);
  remove_temporaries(dir);
  const Job job = model_job(o.base, m, o.out);
  void* mem = ::mmap(nullptr, sizeof(StageSlot), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) throw std::runtime_error(std::string("mmap: ") + std::strerror(errno));
  auto* slot = static_cast<StageSlot*>(mem);
  std::snprintf(slot->text, sizeof slot->text, "load");
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(fds[0]);
    child_main(job, fds[1], slot, self);
  }
  ::close(fds[1]);
  Child c;
  c.pid = pid;
  c.fd = fds[0];
  c.index = k;
  c.start = Clock::now();
  c.slot = slot;
  c.input_hash = std::move(input_hash);
  return c;
}

// The record of a child that has ended: what it sent, or why it sent nothing (the time limit, a
// signal, an exit code) with its last stage; the files of a model that did not finish are removed.
nlohmann::json child_record(const BatchOptions& o, const Child& c, int wstatus, const rusage& usage, double seconds) {
  const BatchModel& m = o.models[c.index];
  nlohmann::json outcome = nlohmann::json::parse(c.data, nullptr, false);
  const std::string stage = slot_text(c.slot);
  const bool clean_exit = WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0 && outcome.is_object();
  if (c.timed_out) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", o.time_limit);
    outcome = {{"status", "timed out"}, {"reason", std::string("ran past the time limit of ") + limit + " s"}, {"stage", stage}};
  } else if (!clean_exit) {
    outcome = {{"status", "crashed"},
               {"reason", WIFSIGNALED(wstatus) ? "killed by signal " + signal_name(WTERMSIG(wstatus))
                                               : "exited with code " + std::to_string(WEXITSTATUS(wstatus))},
               {"stage", stage}};
  }
  const std::string status = outcome.value("status", "");
  if (!ok_status(status) && status != "failed") clear_model_outputs(fs::path(o.out) / m.name);
  nlohmann::json record = {{"model", m.name},
                           {"input", m.file},
                           {"input_hash", c.input_hash},
                           {"options_hash", o.options_hash},
                           {"hexcycle_version", kVersion}};
  for (auto& [key, value] : outcome.items()) record[key] = value;
  record[kMeasuredKey] = {{"seconds", std::round(seconds * 1000) / 1000}, {"peak_memory_kib", usage.ru_maxrss}};
  return record;
}

nlohmann::json summary_json(const BatchOptions& o, const std::vector<nlohmann::json>& entries) {
  nlohmann::json s;
  s["hexcycle_version"] = kVersion;
  s["options_hash"] = o.options_hash;
  s["models_total"] = o.total_models;
  if (o.shard) s["shard"] = {{"index", o.shard->index}, {"count", o.shard->count}};
  std::map<std::string, std::size_t> counts;
  for (const nlohmann::json& e : entries) ++counts[e.value("status", "pending")];
  s["counts"] = counts;
  s["models"] = entries;
  return s;
}

}  // namespace

// ---- finding models ----------------------------------------------------------------------

std::vector<BatchModel> find_models(const std::vector<std::string>& inputs, const std::string& skip) {
  std::error_code ec;
  const fs::path skip_path = skip.empty() ? fs::path() : fs::weakly_canonical(skip, ec);
  std::vector<Found> found;
  for (const std::string& input : inputs) {
    if (has_wildcard(input)) {
      const fs::path pattern(input);
      fs::path base;
      std::vector<std::string> parts;
      bool wild = false;
      for (const fs::path& part : pattern) {
        wild = wild || has_wildcard(part.string());
        if (wild) parts.push_back(part.string());
        else base /= part;
      }
      std::vector<fs::path> matches;
      match_glob(base, parts, 0, matches);
      std::size_t before = found.size();
      for (const fs::path& p : matches) {
        if (fs::is_directory(p, ec)) {
          search_directory(p, base, skip_path, found);
        } else if (fs::is_regular_file(p, ec) && is_surface_file(p)) {
          found.push_back({{p.string(), model_name(p, base)}, fs::weakly_canonical(p, ec)});
        }
      }
      if (found.size() == before) throw InputError(input, 0, "no surface file matches this pattern");
      continue;
    }
    const fs::path p(input);
    const fs::file_status st = fs::status(p, ec);
    if (ec || !fs::exists(st)) throw InputError(input, 0, "no such file or directory");
    if (fs::is_directory(st)) {
      search_directory(p, p, skip_path, found);
    } else {
      if (!is_surface_file(p)) throw InputError(input, 0, std::string("not a surface file (known: ") + kSurfaceExtensions + ")");
      found.push_back({{p.string(), model_name(p, fs::path())}, fs::weakly_canonical(p, ec)});
    }
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
    return a.model.name != b.model.name ? a.model.name < b.model.name : a.model.file < b.model.file;
  });
  std::vector<BatchModel> models;
  for (std::size_t k = 0; k < found.size(); ++k) {
    if (k > 0 && found[k].model.name == found[k - 1].model.name) {
      if (found[k].canonical == found[k - 1].canonical) continue;  // the same file, given twice
      throw InputError(found[k].model.file, 0,
                       "this model and " + found[k - 1].model.file + " would both be written to OUT/" + found[k].model.name +
                           "/ (give them from different INPUT directories, or rename one)");
    }
    models.push_back(found[k].model);
  }
  if (models.empty()) {
    std::string all;
    for (const std::string& i : inputs) all += (all.empty() ? "" : " ") + i;
    throw InputError(all, 0, std::string("no models found (surface files: ") + kSurfaceExtensions + ")");
  }
  return models;
}

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("--shard " + text + ": expected K/N, two positive integers");
    return std::stoi(s);
  };
  if (slash == std::string::npos) throw std::invalid_argument("--shard " + text + ": expected K/N, two positive integers");
  Shard s{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  if (s.count < 1 || s.index < 1 || s.index > s.count)
    throw std::invalid_argument("shard " + text + ": K must be between 1 and N (" + std::to_string(s.count) + ")");
  return s;
}

std::optional<Shard> shard_from_environment() {
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (!task || !*task) return std::nullopt;
  const long id = parse_env_integer("SLURM_ARRAY_TASK_ID", -1);
  const long min = parse_env_integer("SLURM_ARRAY_TASK_MIN", 1);
  const long step = parse_env_integer("SLURM_ARRAY_TASK_STEP", 1);
  long count = parse_env_integer("SLURM_ARRAY_TASK_COUNT", -1);
  if (count < 0 && std::getenv("SLURM_ARRAY_TASK_MAX"))
    count = (parse_env_integer("SLURM_ARRAY_TASK_MAX", min) - min) / std::max(1L, step) + 1;
  if (count < 0)
    throw std::invalid_argument("SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor SLURM_ARRAY_TASK_MAX");
  if (step < 1 || id < min || (id - min) % step != 0 || count > 1000000000L)
    throw std::invalid_argument("SLURM_ARRAY_TASK_ID " + std::to_string(id) + " is no task of the array (min " +
                                std::to_string(min) + ", step " + std::to_string(step) + ")");
  return parse_shard(std::to_string((id - min) / step + 1) + "/" + std::to_string(count));
}

std::vector<BatchModel> shard_models(const std::vector<BatchModel>& models, Shard shard) {
  std::vector<BatchModel> out;
  for (std::size_t k = static_cast<std::size_t>(shard.index - 1); k < models.size(); k += static_cast<std::size_t>(shard.count))
    out.push_back(models[k]);
  return out;
}

std::string hash_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open file for reading");
  Fnv f;
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    f.add(buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw InputError(path, 0, "read failed");
  return f.hex();
}

std::string hash_text(const std::string& text) {
  Fnv f;
  f.add(text.data(), text.size());
  return f.hex();
}

// ---- running -----------------------------------------------------------------------------

BatchResult run_batch(const BatchOptions& o) {
  const fs::path out(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(o.out, 0, "cannot create the output folder: " + ec.message());
  BatchResult result;
  const std::string summary_name =
      o.shard ? "batch-" + std::to_string(o.shard->index) + "-of-" + std::to_string(o.shard->count) + ".json"
              : std::string("batch.json");
  result.summary_path = (out / summary_name).string();
  remove_temporaries(out, summary_name);  // only its own: other shards may be writing theirs

  const std::size_t n = o.models.size();
  std::vector<nlohmann::json> entries(n);
  for (std::size_t k = 0; k < n; ++k)
    entries[k] = {{"model", o.models[k].name}, {"input", o.models[k].file}, {"status", "pending"}};
  const auto t0 = Clock::now();
  auto last_summary = t0 - std::chrono::hours(1);
  const auto write_summary = [&](bool force) {
    if (!force && elapsed(last_summary) < 1.0) return;
    write_json(result.summary_path, summary_json(o, entries));
    last_summary = Clock::now();
  };

  BatchProgress progress;
  progress.total = n;
  const auto finish = [&](std::size_t k, nlohmann::json record, bool skipped) {
    const std::string status = record.value("status", "");
    if (skipped) ++result.skipped;
    if (ok_status(status)) ++result.meshed;
    else ++result.failed;
    ++progress.finished;
    progress.failed = result.failed;
    progress.skipped = result.skipped;
    entries[k] = std::move(record);
    if (o.progress) {
      progress.done = BatchProgress::Done{k + 1, entries[k], skipped};
      o.progress(progress);
      progress.done.reset();
    }
    write_summary(false);
  };

  std::vector<Child> running;
  const pid_t self = ::getpid();
  std::size_t next = 0;
  auto last_tick = t0;
  while (next < n || !running.empty()) {
    while (next < n && running.size() < static_cast<std::size_t>(std::max(1, o.jobs))) {
      const std::size_t k = next++;
      const BatchModel& m = o.models[k];
      const fs::path dir = out / m.name;
      std::string input_hash;
      try {
        input_hash = hash_file(m.file);
      } catch (const InputError& e) {
        finish(k, {{"model", m.name}, {"input", m.file}, {"status", "bad input"}, {"reason", e.what()}}, false);
        continue;
      }
      if (o.resume) {
        if (std::optional<nlohmann::json> r = matching_record(dir, input_hash, o.options_hash)) {
          remove_temporaries(dir);
          finish(k, std::move(*r), true);
          continue;
        }
      }
      running.push_back(start_child(o, k, std::move(input_hash), self));
    }
    if (running.empty()) continue;

    std::vector<pollfd> pfds;
    for (const Child& c : running) pfds.push_back({c.fd, POLLIN, 0});
    const int pr = ::poll(pfds.data(), pfds.size(), 200);
    if (pr < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    for (std::size_t i = running.size(); i-- > 0;) {
      Child& c = running[i];
      bool eof = false;
      if (pr > 0 && (pfds[i].revents & (POLLIN | POLLHUP | POLLERR))) {
        char buf[4096];
        const ssize_t r = ::read(c.fd, buf, sizeof buf);
        if (r > 0) c.data.append(buf, static_cast<std::size_t>(r));
        else if (r == 0 || errno != EINTR) eof = true;
      }
      const double secs = elapsed(c.start);
      if (!eof && !c.timed_out && o.time_limit > 0 && secs > o.time_limit) {
        c.timed_out = true;
        ::kill(c.pid, SIGKILL);
      }
      if (!eof) continue;
      int wstatus = 0;
      rusage usage{};
      while (::wait4(c.pid, &wstatus, 0, &usage) < 0 && errno == EINTR) {
      }
      ::close(c.fd);
      nlohmann::json record = child_record(o, c, wstatus, usage, secs);
      ::munmap(c.slot, sizeof(StageSlot));
      write_json(fs::path(o.out) / o.models[c.index].name / kRecordFile, record);
      const std::size_t k = c.index;
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      finish(k, std::move(record), false);
    }
    if (o.progress && elapsed(last_tick) >= 0.2) {
      last_tick = Clock::now();
      progress.running.clear();
      for (const Child& c : running)
        progress.running.push_back({c.index + 1, o.models[c.index].name, slot_text(c.slot), elapsed(c.start)});
      std::sort(progress.running.begin(), progress.running.end(),
                [](const BatchProgress::Running& a, const BatchProgress::Running& b) { return a.number < b.number; });
      progress.seconds = elapsed(t0);
      o.progress(progress);
    }
  }
  write_summary(true);
  result.summary = summary_json(o, entries);
  return result;
}

BatchResult merge_batch(const std::string& out_dir) {
  const fs::path out(out_dir);
  std::error_code ec;
  if (!fs::is_directory(out, ec)) throw InputError(out_dir, 0, "no such directory");
  std::map<int, nlohmann::json> shards;
  int count = 0;
  for (const auto& e : fs::directory_iterator(out, ec)) {
    const std::string name = e.path().filename().string();
    int k = 0, n = 0;
    char tail = 0;
    if (std::sscanf(name.c_str(), "batch-%d-of-%d.jso%c", &k, &n, &tail) != 3 || tail != 'n' ||
        name != "batch-" + std::to_string(k) + "-of-" + std::to_string(n) + ".json")
      continue;
    std::optional<nlohmann::json> j = read_json(e.path());
    if (!j || !j->contains("models") || !(*j)["models"].is_array())
      throw InputError(e.path().string(), 0, "not a batch summary (no \"models\" array)");
    if (count != 0 && n != count)
      throw InputError(e.path().string(), 0,
                       "a summary of " + std::to_string(n) + " shards beside one of " + std::to_string(count));
    count = n;
    shards[k] = std::move(*j);
  }
  if (ec) throw InputError(out_dir, 0, "cannot read directory: " + ec.message());
  if (shards.empty()) throw InputError(out_dir, 0, "no shard summaries (batch-K-of-N.json) to merge");
  std::string missing;
  for (int k = 1; k <= count; ++k) {
    if (!shards.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  }
  if (!missing.empty())
    throw InputError(out_dir, 0,
                     "shard summaries missing: " + missing + " of " + std::to_string(count) + " (run those shards first)");
  const nlohmann::json& first = shards.begin()->second;
  std::vector<nlohmann::json> entries;
  for (auto& [k, j] : shards) {
    for (const char* key : {"options_hash", "hexcycle_version", "models_total"}) {
      if (j.value(key, nlohmann::json()) != first.value(key, nlohmann::json()))
        throw InputError((out / ("batch-" + std::to_string(k) + "-of-" + std::to_string(count) + ".json")).string(), 0,
                         std::string("its \"") + key + "\" differs from shard " + std::to_string(shards.begin()->first) +
                             "'s: the summaries are of different runs");
    }
    for (nlohmann::json& e : j["models"]) entries.push_back(std::move(e));
  }
  std::sort(entries.begin(), entries.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    const std::string ma = a.value("model", ""), mb = b.value("model", "");
    return ma != mb ? ma < mb : a.value("input", "") < b.value("input", "");
  });
  BatchOptions o;
  o.options_hash = first.value("options_hash", "");
  o.total_models = first.value("models_total", std::size_t{0});
  BatchResult result;
  result.summary = summary_json(o, entries);
  result.summary["hexcycle_version"] = first.value("hexcycle_version", "");
  result.summary_path = (out / "batch.json").string();
  for (const nlohmann::json& e : entries) {
    if (ok_status(e.value("status", ""))) ++result.meshed;
    else ++result.failed;
  }
  write_json(result.summary_path, result.summary);
  return result;
}

Job load_base_job(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the job file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return parse_job(text, path);  // its message names the problem
  if (doc.contains("components")) {
    spdlog::warn("{}: its components are ignored: a batch meshes its INPUTs with the job's density, stages and outputs", path);
  }
  doc["components"] = nlohmann::json::array({{{"shape", {{"type", "box"}}}}});
  Job job = parse_job(doc.dump(), path);
  job.components.clear();
  return job;
}

}  // namespace hexcycle::io
