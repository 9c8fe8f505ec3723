// The job schema, the complete job of `hexcycle defaults`, `--set` on any key (issue "Fit the
// tools people use", item 4).
#include <doctest/doctest.h>

#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "core/shapes.h"
#include "io/job.h"
#include "job_helpers.h"

using namespace hexcycle;
using namespace hexcycle::test;

namespace {

// Every object of a JSON Schema with "properties", by the path parse_job's key table uses
// ("/stages/hex"; "*" for an array's items), with its keys. O(schema size).
void schema_objects(const nlohmann::json& s, const std::string& path, std::map<std::string, std::set<std::string>>& out) {
  if (s.contains("properties")) {
    CHECK_MESSAGE(s.value("additionalProperties", true) == false, path << ": additionalProperties must be false");
    std::set<std::string>& keys = out[path];
    for (auto it = s["properties"].begin(); it != s["properties"].end(); ++it) {
      keys.insert(it.key());
      schema_objects(it.value(), path + "/" + it.key(), out);
    }
  }
  if (s.contains("items") && s["items"].is_object()) schema_objects(s["items"], path + "/*", out);
}

// The schema's "default" of each leaf, by JSON pointer ("/stages/hex/sweeps").
void schema_defaults(const nlohmann::json& s, const std::string& path, std::map<std::string, nlohmann::json>& out) {
  if (s.contains("default")) out[path] = s["default"];
  if (!s.contains("properties")) return;
  for (auto it = s["properties"].begin(); it != s["properties"].end(); ++it)
    schema_defaults(it.value(), path + "/" + it.key(), out);
}

}  // namespace

TEST_CASE("configs/job.schema.json holds exactly the keys the job parser accepts, with its defaults") {
  const nlohmann::json schema = nlohmann::json::parse(slurp(fs::path(HEXCYCLE_SOURCE_DIR) / "configs/job.schema.json"));
  std::map<std::string, std::set<std::string>> in_schema;
  schema_objects(schema, "", in_schema);
  std::map<std::string, std::set<std::string>> in_parser;
  for (const io::JobObject& o : io::job_objects()) in_parser[o.path] = std::set<std::string>(o.keys.begin(), o.keys.end());
  CHECK(in_schema == in_parser);
  // Each key the table lists is one parse_job takes, and one beside them is refused (the table is the parser's).
  for (const auto& [path, keys] : in_parser) {
    const std::string obj = path == "/components/*/shape" ? "/components/0/shape" : path;
    if (obj == "" || obj == "/components/*" || obj == "/density/attractors/*") continue;  // set below by their own jobs
    nlohmann::json component = {{"file", "a.obj"}};
    if (obj == "/components/0/shape") component = {{"shape", {{"type", "box"}}}};
    nlohmann::json doc;
    doc["components"] = nlohmann::json::array({component});
    doc[nlohmann::json::json_pointer(obj + "/unknown_key")] = 1;
    CHECK(job_error_path(doc.dump()) == obj + "/unknown_key");
  }
  // The defaults the schema documents are the parser's.
  const io::Job dflt = io::parse_job(R"({"components": [{"file": "a.obj"}]})", "");
  const nlohmann::json full = io::job_to_json(dflt);
  std::map<std::string, nlohmann::json> defaults;
  schema_defaults(schema, "", defaults);
  CHECK(defaults.size() > 40);
  for (const auto& [pointer, value] : defaults) {
    if (pointer.rfind("/components", 0) == 0 || pointer.rfind("/density/", 0) == 0) continue;  // not in a default job's document
    INFO(pointer);
    REQUIRE(full.contains(nlohmann::json::json_pointer(pointer)));
    const nlohmann::json& got = full[nlohmann::json::json_pointer(pointer)];
    CHECK((got == value || (got.is_number() && value.is_number() && got.get<double>() == value.get<double>())));
  }
}

TEST_CASE("job_to_json holds every key, and parse_job reads it back to the same job") {
  const std::string rich =
      R"({"name": "j", "components": [{"name": "a", "file": "/m/a.obj", "groups": [1, 2]}, {"name": "b", "shape": {"type": "cylinder", "cells": [3, 2, 4], "size": [1, 2]}}, {"name": "t", "shape": {"type": "torus", "cells": [12, 6], "size": [3, 1]}}, {"name": "p", "shape": {"type": "plate", "cells": [2, 3]}}],
 "density": {"type": "uniform", "size": 0.2, "groups": {"3": 0.1}, "attractors": [{"type": "point", "center": [1, 1, 1], "radius": 0.15, "size": 0.05, "growth": 1.3}, {"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "size": 0.1}]},
 "stages": {"load": {"fix_orientation": false}, "surface": {"sparsify": "never", "remesh_alt": [2], "cancel": "split", "coarse": "pair"},
            "hex": {"pillow": "never", "search_checks": 0, "lookahead_checks": 0, "split": "never", "sharp_angle": 40}},
 "output": {"directory": "o", "surface": ["vtk"], "hex": ["vtu", "msh"], "timings": true}, "limits": {"max_quads": 1e5}})";
  for (const std::string& text :
       {rich, std::string(R"({"components": [{"file": "a.obj"}], "density": {"type": "input", "scale": 0.5}})")}) {
    const io::Job job = io::parse_job(text, "");
    const nlohmann::json doc = io::job_to_json(job);
    const io::Job again = io::parse_job(doc.dump(), "");
    CHECK(io::job_to_json(again) == doc);
    // Every object's every key is there (density: the keys its type takes).
    for (const io::JobObject& o : io::job_objects()) {
      if (std::string(o.path).find('*') != std::string::npos || std::string(o.path) == "/density") continue;
      for (const char* k : o.keys)
        CHECK_MESSAGE(doc[nlohmann::json::json_pointer(std::string(o.path) + "/" + k)] != nullptr, o.path << "/" << k);
    }
  }
  const io::Job j = io::parse_job(rich, "");
  CHECK(j.options.hex.mesh.scheme.sharp_angle_deg == 40);
  REQUIRE(j.components.size() == 4);
  CHECK(shape_quads(*j.components[2].shape) == 12 * 6);
  CHECK(make_shape(*j.components[3].shape).num_faces() == holed_plate(2, 3).num_faces());
  CHECK(io::parse_job(io::job_to_json(j).dump(), "").options.hex.mesh.split_options.sharp_angle_deg == 40);
}

TEST_CASE("--set takes any job key: density, output, limits, components by index") {
  io::Job job = io::parse_job(R"({"components": [{"file": "a.obj"}, {"shape": {"type": "box"}}]})", "dir/job.json");
  io::apply_settings(job, {"density.type=uniform", "density.size=0.3", "output.hex=[\"vtu\", \"msh\"]", "output.directory=o2",
                           "limits.max_hexes=1000", "components.1.shape.cells=[1, 2, 3]", "name=renamed", "hex.pillow=never"});
  CHECK(job.options.density.type == pipeline::DensityType::uniform);
  CHECK(job.options.density.size == 0.3);
  CHECK(job.output.hex_formats == std::vector<std::string>{"vtu", "msh"});
  CHECK(job.output.directory == "o2");
  CHECK(job.options.limits.max_hexes == 1000);
  CHECK(job.components[1].shape->nz == 3);
  CHECK(job.components[0].file == "dir/a.obj");  // resolved once, not again
  CHECK(job.name == "renamed");
  CHECK(job.path == "dir/job.json");
  CHECK(job.options.hex.mesh.pillow == hex::PillowMode::never);
  const auto error_of = [&](const std::string& setting) { return set_error(job, setting); };
  CHECK(error_of("density.size=-1").find("--set density/size: the target edge length must be positive") == 0);
  CHECK(error_of("output.hex=[\"stl\"]").find("--set output/hex/0: unknown format") == 0);
  CHECK(error_of("components.2.file=b.obj").find("is no index of the array") != std::string::npos);
  CHECK(error_of("output.colour=red").find("--set output/colour: unknown key") == 0);
}

TEST_CASE("hexcycle defaults prints a job that, run, gives the same outputs as the default job") {
  const fs::path dir = fresh_dir("defaults");
  const std::string src = HEXCYCLE_SOURCE_DIR;
  REQUIRE(std::system((std::string(HEXCYCLE_BINARY) + " -q defaults > " + (dir / "d.json").string()).c_str()) == 0);
  const nlohmann::json printed = nlohmann::json::parse(slurp(dir / "d.json"));
  CHECK(printed["stages"]["hex"]["sweeps"] == 40);  // every key, defaults included
  // Both into the same folder name, so that the reports' paths agree.
  REQUIRE(run_binary("-q run " + src + "/configs/default.json -o " + (dir / "out").string()).exit_code == 0);
  fs::rename(dir / "out", dir / "default");
  REQUIRE(run_binary("-q run " + (dir / "d.json").string() + " -o " + (dir / "out").string()).exit_code == 0);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir / "default")) {
    INFO(e.path().filename().string());
    CHECK(slurp(e.path()) == slurp(dir / "out" / e.path().filename()));
    ++files;
  }
  CHECK(files >= 7);  // per component a hex mesh, a surface and its picture; report.json, report.html
  const nlohmann::json report = nlohmann::json::parse(slurp(dir / "out" / "report.json"));
  CHECK(report["options"]["stages"] == printed["stages"]);  // the report records the effective options
}
