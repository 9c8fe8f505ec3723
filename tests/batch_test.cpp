// The batch's pieces that need no child process: shards, the SLURM variables, finding models,
// hashes, and compare's rules. The runs themselves are tested through the executable
// (tests/batch_test.py).
#include <doctest/doctest.h>

#include <unistd.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "io/batch.h"
#include "io/compare.h"

using namespace hexcycle;
using namespace hexcycle::io;
namespace fs = std::filesystem;

namespace {

struct EnvGuard {
  EnvGuard() { clear(); }
  ~EnvGuard() { clear(); }
  EnvGuard(const EnvGuard&) = delete;
  EnvGuard& operator=(const EnvGuard&) = delete;
  static void clear() {
    for (const char* v : {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX", "SLURM_ARRAY_TASK_STEP",
                          "SLURM_ARRAY_TASK_COUNT"})
      ::unsetenv(v);
  }
};

std::vector<BatchModel> numbered(int n) {
  std::vector<BatchModel> m;
  for (int k = 0; k < n; ++k) m.push_back({"f" + std::to_string(k), "m" + std::to_string(k)});
  return m;
}

}  // namespace

TEST_CASE("parse_shard takes K/N with 1 <= K <= N") {
  CHECK(parse_shard("2/3").index == 2);
  CHECK(parse_shard("2/3").count == 3);
  CHECK(parse_shard("1/1").count == 1);
  for (const char* bad : {"4/3", "0/3", "3", "a/3", "1/0", "-1/3", "1/3/4", "/3", "1/"}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(parse_shard(bad), std::invalid_argument);
  }
}

TEST_CASE("shards interleave and together hold every model once") {
  const std::vector<BatchModel> all = numbered(20);
  std::vector<std::string> seen;
  for (int k = 1; k <= 3; ++k) {
    for (const BatchModel& m : shard_models(all, {k, 3})) seen.push_back(m.name);
  }
  CHECK(seen.size() == 20);
  std::sort(seen.begin(), seen.end());
  CHECK(std::adjacent_find(seen.begin(), seen.end()) == seen.end());
  const std::vector<BatchModel> second = shard_models(all, {2, 3});
  REQUIRE(second.size() == 7);
  CHECK(second[0].name == "m1");
  CHECK(second[1].name == "m4");
  CHECK(shard_models(numbered(2), {3, 3}).empty());  // more shards than models: an empty shard
}

TEST_CASE("the SLURM array variables give the shard") {
  EnvGuard guard;
  CHECK_FALSE(shard_from_environment().has_value());
  ::setenv("SLURM_ARRAY_TASK_ID", "5", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "3", 1);
  ::setenv("SLURM_ARRAY_TASK_MAX", "7", 1);
  ::setenv("SLURM_ARRAY_TASK_STEP", "2", 1);
  std::optional<Shard> s = shard_from_environment();
  REQUIRE(s);
  CHECK(s->index == 2);
  CHECK(s->count == 3);  // 3, 5, 7
  ::setenv("SLURM_ARRAY_TASK_COUNT", "3", 1);
  CHECK(shard_from_environment()->count == 3);
  ::setenv("SLURM_ARRAY_TASK_ID", "4", 1);  // not a task of 3-7:2
  CHECK_THROWS_AS(shard_from_environment(), std::invalid_argument);
  EnvGuard::clear();
  ::setenv("SLURM_ARRAY_TASK_ID", "1", 1);
  CHECK_THROWS_AS(shard_from_environment(), std::invalid_argument);  // no count, no max
  ::setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  CHECK(shard_from_environment()->index == 1);
  ::setenv("SLURM_ARRAY_TASK_ID", "x", 1);
  CHECK_THROWS_AS(shard_from_environment(), std::invalid_argument);
}

TEST_CASE("find_models: directories recursively, files, globs; sorted; names relative to their INPUT") {
  const fs::path dir = fs::temp_directory_path() / ("hexcycle_find_models_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "a" / "deep");
  fs::create_directories(dir / "out");
  for (const char* f : {"z.obj", "a/b.off", "a/deep/c.msh", "a/deep/d.vtk", "notes.txt", "out/x.obj"})
    std::ofstream(dir / f) << "\n";
  const std::vector<BatchModel> m = find_models({dir.string()}, (dir / "out").string());
  REQUIRE(m.size() == 4);
  CHECK(m[0].name == "a/b");
  CHECK(m[1].name == "a/deep/c");
  CHECK(m[2].name == "a/deep/d");
  CHECK(m[3].name == "z");
  const std::vector<BatchModel> g = find_models({(dir / "a" / "*").string()});
  REQUIRE(g.size() == 3);  // b.off, and the folder deep searched
  CHECK(g[0].name == "b");
  CHECK(g[1].name == "deep/c");
  const std::vector<BatchModel> f = find_models({(dir / "a" / "deep" / "c.msh").string()});
  REQUIRE(f.size() == 1);
  CHECK(f[0].name == "c");
  std::ofstream(dir / "a" / "z.obj") << "\n";
  CHECK_THROWS_WITH_AS(find_models({(dir / "z.obj").string(), (dir / "a" / "z.obj").string()}),
                       doctest::Contains("would both be written"), InputError);
  CHECK(find_models({(dir / "z.obj").string(), (dir / "z.obj").string()}).size() == 1);  // one file given twice
  CHECK_THROWS_WITH_AS(find_models({(dir / "out" / "*.off").string()}), doctest::Contains("no surface file matches"), InputError);
  CHECK_THROWS_WITH_AS(find_models({(dir / "notes.txt").string()}), doctest::Contains("not a surface file"), InputError);
  CHECK_THROWS_WITH_AS(find_models({(dir / "missing").string()}), doctest::Contains("no such file"), InputError);
  fs::remove_all(dir);
}

TEST_CASE("hashes are FNV-1a 64") {
  CHECK(hash_text("") == "cbf29ce484222325");
  CHECK(hash_text("a") == "af63dc4c8601ec8c");
  CHECK(hash_text("a") != hash_text("b"));
}

TEST_CASE("compare_json: integers exact, other numbers within tolerance, timings and folders ignored") {
  const nlohmann::json a = {{"hexes", 10},
                            {"quality", {{"min_scaled_jacobian", 0.5}}},
                            {"seconds", {{"load", 1.0}}},
                            {"outputs", {"out1/x/box.hex.vtk"}},
                            {"hexcycle_version", "1"},
                            {"list", {1, 2, 3}}};
  nlohmann::json b = a;
  b["seconds"]["load"] = 7.0;
  b["outputs"] = {"elsewhere/box.hex.vtk"};
  b["hexcycle_version"] = "2";
  b["quality"]["min_scaled_jacobian"] = 0.5 + 1e-12;
  std::vector<Difference> d;
  compare_json(a, b, {}, "r.json", "", d);
  CHECK(d.empty());
  b["hexes"] = 11;
  b["quality"]["min_scaled_jacobian"] = 0.51;
  b["list"] = {1, 2};
  b["extra"] = true;
  compare_json(a, b, {}, "r.json", "", d);
  REQUIRE(d.size() == 4);
  CHECK(d[0].where == "/hexes");
  CHECK(d[0].what == "10 vs 11");
  CHECK(d[1].where == "/list");
  CHECK(d[2].where == "/quality/min_scaled_jacobian");
  CHECK(d[3].where == "/extra");
  CHECK(d[3].what == "only in B");
  d.clear();
  CompareOptions loose;
  loose.atol = 0.1;
  b = a;
  b["quality"]["min_scaled_jacobian"] = 0.55;
  compare_json(a, b, loose, "r.json", "", d);
  CHECK(d.empty());
}
