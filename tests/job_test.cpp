#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include "core/errors.h"
#include "core/shapes.h"
#include "io/hex_io.h"
#include "io/job.h"
#include "io/obj.h"
#include "io/run_job.h"
#include "io/surface_io.h"
#include "job_helpers.h"
#include "test_meshes.h"

using namespace hexcycle;
using namespace hexcycle::test;

TEST_CASE("job errors name their JSON path") {
  CHECK(job_error_path("{}") == "/");
  CHECK(job_error_path("[1]") == "/");
  CHECK(job_error_path("{\"components\": []}") == "/components");
  CHECK(job_error_path("{\"components\": [{\"file\": \"a.obj\"}], \"colour\": 1}") == "/colour");
  CHECK(job_error_path("{\"components\": [{\"file\": 3}]}") == "/components/0/file");
  CHECK(job_error_path("{\"components\": [{\"file\": \"a.obj\", \"shape\": {\"type\": \"box\"}}]}") == "/components/0");
  CHECK(job_error_path("{\"components\": [{\"shape\": {\"type\": \"teapot\"}}]}") == "/components/0/shape/type");
  CHECK(job_error_path("{\"components\": [{\"shape\": {\"type\": \"box\", \"cells\": [1, 0, 2]}}]}") ==
        "/components/0/shape/cells/1");
  CHECK(job_error_path("{\"components\": [{\"shape\": {\"type\": \"box\", \"cells\": [1, 2]}}]}") == "/components/0/shape/cells");
  CHECK(job_error_path("{\"components\": [{\"file\": \"a.obj\"}], \"density\": {\"type\": \"uniform\"}}") == "/density");
  CHECK(job_error_path("{\"components\": [{\"file\": \"a.obj\"}], \"density\": {\"type\": \"uniform\", \"size\": -1}}") ==
        "/density/size");
  CHECK(job_error_path("{\"components\": [{\"file\": \"a.obj\"}], \"output\": {\"surface\": [\"stl\"]}}") == "/output/surface/0");
  CHECK(job_error_path("{\"components\": [{\"file\": \"a.obj\"}], \"output\": {\"report\": \"yes\"}}") == "/output/report");
  CHECK(job_error_path("{\"components\": [{\"name\": \"a\", \"file\": \"a.obj\"}, {\"name\": \"a\", \"file\": \"b.obj\"}]}") ==
        "/components/1/name");
  CHECK(job_error_path("{\"components\": [{\"file\": \"a.obj\"}], \"stages\": {\"load\": {\"fix\": true}}}") ==
        "/stages/load/fix");
  CHECK(job_error_path("{not json") == "/");
}

TEST_CASE("relative component files resolve against the job's folder") {
  const io::Job job = io::parse_job("{\"components\": [{\"file\": \"m/a.obj\"}, {\"file\": \"/abs/b.obj\"}]}", "/x/y/job.json");
  CHECK(job.components[0].file == "/x/y/m/a.obj");
  CHECK(job.components[1].file == "/abs/b.obj");
  CHECK(job.components[0].name == "component0");
}

TEST_CASE("run_job writes surfaces and a report, byte-identical on a second run") {
  const fs::path dir = fresh_dir("determinism");
  io::write_obj((dir / "cyl.obj").string(), o_grid_cylinder(2, 1, 3));
  const std::string text =
      "{\"name\": \"t\", \"components\": [{\"name\": \"c\", \"file\": \"cyl.obj\"},"
      " {\"name\": \"s\", \"shape\": {\"type\": \"sphere\", \"cells\": [3]}}],"
      " \"output\": {\"directory\": \"" +
      (dir / "out").string() + "\", \"surface\": [\"obj\"]}}";
  const io::Job job = io::parse_job(text, (dir / "job.json").string());
  const io::RunResult a = io::run_job(job);
  CHECK(a.components == 2);
  CHECK(a.failed == 0);
  REQUIRE(a.written.size() == 12);  // 2 surfaces, 2 hex meshes, 2 surface and 4 hex pictures, report.json, report.html
  std::vector<std::string> first;
  for (const std::string& f : a.written) first.push_back(slurp(f));
  const io::RunResult b = io::run_job(job);
  REQUIRE(b.written == a.written);
  for (std::size_t i = 0; i < first.size(); ++i) CHECK(slurp(b.written[i]) == first[i]);
  CHECK(a.report["components"][0]["chords"]["self_intersecting"] == 0);
  CHECK(a.report["components"][1]["quads"] == 54);
  for (const auto& e : fs::directory_iterator(dir / "out")) CHECK(e.path().string().find(".tmp") == std::string::npos);
}

TEST_CASE("bad input stops the job before anything is written") {
  const fs::path dir = fresh_dir("bad");
  io::write_obj((dir / "good.obj").string(), box_surface(1, 1, 1));
  std::ofstream(dir / "open.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4\n";
  const std::string text =
      "{\"components\": [{\"file\": \"good.obj\"}, {\"file\": \"open.obj\"}],"
      " \"output\": {\"directory\": \"" +
      (dir / "out").string() + "\"}}";
  const io::Job job = io::parse_job(text, (dir / "job.json").string());
  CHECK_THROWS_WITH_AS(io::run_job(job), doctest::Contains("open.obj"), InputError);
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("a prescribed surface (stages.surface.modify false) must already be hex-meshable") {
  const fs::path dir = fresh_dir("refused");
  std::ofstream(dir / "tet.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  auto job_for = [&](const std::string& file, bool modify) {
    return io::parse_job(
        "{\"components\": [{\"file\": \"" + file + "\"}], \"stages\": {\"surface\": {\"modify\": " + (modify ? "true" : "false") +
            "}, \"hex\": {\"enabled\": false}}, \"output\": {\"directory\": \"" + (dir / "out").string() + "\"}}",
        (dir / "job.json").string());
  };
  CHECK_THROWS_WITH_AS(io::run_job(job_for("tet.obj", false)), doctest::Contains("quads are required"), InputError);
  // With the surface stage allowed to change it, the triangles become 12 quads.
  const io::RunResult r = io::run_job(job_for("tet.obj", true));
  CHECK(r.report["components"][0]["quads"] == 12);
  CHECK(r.report["components"][0]["chords"]["self_intersecting"] == 0);
  // An odd number of quads with simple chords cannot exist; odd counts come with self-intersections.
  io::write_obj((dir / "radial.obj").string(), test::radial_of_polygon(3));
  CHECK_THROWS_WITH_AS(io::run_job(job_for("radial.obj", false)), doctest::Contains("odd number of quads"), InputError);
}

TEST_CASE("density fields in the job: groups and attractors, with their JSON paths in errors") {
  const std::string head = "{\"components\": [{\"file\": \"a.obj\"}], \"density\": ";
  const io::Job ok = io::parse_job(head +
                                       "{\"type\": \"uniform\", \"size\": 0.5, \"groups\": {\"3\": 0.25},"
                                       " \"attractors\": [{\"type\": \"point\", \"center\": [0, 0, 1], \"radius\": 0.1,"
                                       " \"size\": 0.05, \"growth\": 1.3}, {\"type\": \"box\", \"min\": [0, 0, 0],"
                                       " \"max\": [1, 1, 1], \"size\": 0.1}]}}",
                                   "");
  CHECK(ok.options.density.group_size.at(3) == 0.25);
  REQUIRE(ok.options.density.attractors.size() == 2);
  CHECK(ok.options.density.attractors[0].growth == 1.3);
  CHECK(ok.options.density.attractors[1].kind == surface::Attractor::Kind::box);
  CHECK(job_error_path(head + "{\"type\": \"uniform\", \"size\": 1, \"groups\": {\"x\": 1}}}") == "/density/groups/x");
  CHECK(job_error_path(head + "{\"type\": \"uniform\", \"size\": 1, \"attractors\": [{\"type\": \"point\", \"size\": 1}]}}") ==
        "/density/attractors/0");
  CHECK(job_error_path(head + "{\"type\": \"uniform\", \"size\": 1, \"attractors\": [{\"type\": \"box\", \"min\": [0, 0, 0],"
                              " \"max\": [1, 1], \"size\": 1}]}}") == "/density/attractors/0/max");
  CHECK(job_error_path(head + "{\"type\": \"uniform\", \"size\": 1, \"attractors\": [{\"type\": \"point\", \"center\": [0, 0, 0],"
                              " \"size\": 1, \"growth\": 0.5}]}}") == "/density/attractors/0/growth");
  CHECK(job_error_path(head + "{\"type\": \"keep\", \"size\": 1}}") == "/density");
}

TEST_CASE("the executable maps errors to exit codes and messages") {
  const fs::path dir = fresh_dir("cli");
  std::ofstream(dir / "bad.json") << "{\"components\": [{\"file\": \"x.obj\"}], \"extra\": 1}";
  Cmd r = run_binary("run " + (dir / "bad.json").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("/extra") != std::string::npos);
  CHECK(r.err.find("bad.json") != std::string::npos);

  std::ofstream(dir / "nan.obj") << "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n";
  r = run_binary("chords " + (dir / "nan.obj").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("nan.obj:2") != std::string::npos);

  std::ofstream(dir / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  r = run_binary("chords " + (dir / "tri.obj").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("tri.obj:5") != std::string::npos);
  CHECK(r.err.find("quad") != std::string::npos);

  r = run_binary("chords " + (dir / "missing.obj").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("does not exist") != std::string::npos);

  r = run_binary("frobnicate");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("unknown command 'frobnicate'; the commands are run, mesh") != std::string::npos);
  r = run_binary("mseh x.obj");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("(did you mean 'mesh'?)") != std::string::npos);
  CHECK(run_binary("help").exit_code == 0);
  r = run_binary("help render");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("--worst") != std::string::npos);  // render's own options, not the command list
  r = run_binary("help rendr");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("unknown command 'rendr' (did you mean 'render'?)") != std::string::npos);
  // Values that used to be taken silently: two cell counts for a box (it made 3×3×3), a .jpg picture (a PNG).
  r = run_binary("shape box -n 3 2 -o " + (dir / "b.obj").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("box takes 1 or 3 values of -n, not 2") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "b.obj"));
  r = run_binary("render " + std::string(HEXCYCLE_SOURCE_DIR) + "/models/block.obj -o " + (dir / "b.jpg").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("unknown picture format '.jpg' (known: .png)") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "b.jpg"));
}

TEST_CASE(
    "stages.hex pillow, pillow_retry_sj, split, valence_weight and sharp_angle reach the hex options; bad values name their "
    "path") {
  const std::string head = R"({"components": [{"file": "a.obj"}], "stages": {"hex": )";
  const io::Job dflt = io::parse_job(head + "{}}}", "job.json");
  CHECK(dflt.options.hex.mesh.pillow == hex::PillowMode::automatic);
  CHECK(dflt.options.hex.mesh.split == hex::SplitMode::automatic);
  CHECK(dflt.options.hex.mesh.scheme.valence_weight == 1);
  const io::Job j = io::parse_job(head + R"({"pillow": "always", "split": "never", "valence_weight": 2.5}}})", "job.json");
  const hex::HexOptions o = j.options.hex.mesh;
  CHECK(o.pillow == hex::PillowMode::always);
  CHECK(o.split == hex::SplitMode::never);
  CHECK(o.scheme.valence_weight == 2.5);
  CHECK(io::parse_job(head + R"({"pillow": "never"}}})", "j").options.hex.mesh.pillow == hex::PillowMode::never);
  CHECK(dflt.options.hex.mesh.pillow == hex::PillowMode::automatic);
  CHECK(dflt.options.hex.mesh.split == hex::SplitMode::automatic);
  // The sharp angle decides both the scheme's sharp edges and the §4 split's edge costs.
  CHECK(dflt.options.hex.mesh.split_options.sharp_angle_deg == 30);
  const hex::HexOptions sharp = io::parse_job(head + R"({"sharp_angle": 40}}})", "j").options.hex.mesh;
  CHECK(sharp.scheme.sharp_angle_deg == 40);
  CHECK(sharp.split_options.sharp_angle_deg == 40);
  CHECK(job_error_path(head + R"({"pillow": "sometimes"}}})") == "/stages/hex/pillow");
  CHECK(job_error_path(head + R"({"split": true}}})") == "/stages/hex/split");
  CHECK(job_error_path(head + R"({"split": "always"}}})") == "/stages/hex/split");
  CHECK(dflt.options.hex.mesh.split_options.balance == hex::SplitBalance::grow);
  CHECK(io::parse_job(head + R"({"split_balance": "both"}}})", "j").options.hex.mesh.split_options.balance ==
        hex::SplitBalance::both);
  CHECK(job_error_path(head + R"({"split_balance": "bfs"}}})") == "/stages/hex/split_balance");
  CHECK(job_error_path(head + R"({"valence_weight": -1}}})") == "/stages/hex/valence_weight");
  CHECK(dflt.options.hex.mesh.pillow_retry_sj == 0.1);
  CHECK(io::parse_job(head + R"({"pillow_retry_sj": 0.25}}})", "j").options.hex.mesh.pillow_retry_sj == 0.25);
  CHECK(job_error_path(head + R"({"pillow_retry_sj": 1.5}}})") == "/stages/hex/pillow_retry_sj");
  CHECK(job_error_path(head + R"({"pillow_retry_sj": "high"}}})") == "/stages/hex/pillow_retry_sj");
}

TEST_CASE("--set STAGE.KEY=VALUE overrides stage options as the job file's stages object would") {
  io::Job job = io::parse_job(R"({"components": [{"file": "a.obj"}], "stages": {"hex": {"pillow": "never"}}})", "job.json");
  io::apply_stage_settings(job, {"surface.sparsify=always", "stages.hex.untangle_rounds=200", "hex.pillow=always",
                                 "surface.sparsify_tolerance=0.4", "hex.smooth=false", "surface.sparsify=\"never\""});
  CHECK(job.options.surface.sparsify == pipeline::SparsifyMode::never);  // the later setting wins; a quoted string is JSON
  CHECK(job.options.hex.mesh.embed.smoothing.max_untangle_rounds == 200);
  CHECK(job.options.hex.mesh.pillow == hex::PillowMode::always);
  CHECK(job.options.surface.sparsify_tolerance == doctest::Approx(0.4));
  CHECK(!job.options.hex.mesh.embed.smooth);
  CHECK(job.options.hex.mesh.scheme.max_backtracks == io::Job{}.options.hex.mesh.scheme.max_backtracks);  // untouched
  io::apply_stage_settings(job, {});
  CHECK(job.options.hex.mesh.pillow == hex::PillowMode::always);
  const auto error_of = [](const std::string& setting) {
    return set_error(io::parse_job(R"({"components": [{"file": "a.obj"}]})", "j.json"), setting);
  };
  CHECK(error_of("hex.pillow=sometimes").find("--set stages/hex/pillow") == 0);
  CHECK(error_of("surface.cancel=both")
            .find("--set stages/surface/cancel: must be \"collapse\", \"collapse_split\" or \"split\"") == 0);
  CHECK(io::Job{}.options.surface.cancel == pipeline::CancelMode::collapse);
  io::apply_stage_settings(job, {"surface.cancel=split"});
  CHECK(job.options.surface.cancel == pipeline::CancelMode::split);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"cancel": 1}}})") ==
        "/stages/surface/cancel");
  CHECK(error_of("surface.coarse=triple").find("--set stages/surface/coarse: must be \"auto\", \"split\" or \"pair\"") == 0);
  CHECK(io::Job{}.options.surface.coarse == pipeline::CoarseMode::automatic);
  io::apply_stage_settings(job, {"surface.coarse=pair"});
  CHECK(job.options.surface.coarse == pipeline::CoarseMode::pair);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"coarse": "both"}}})") ==
        "/stages/surface/coarse");
  CHECK(error_of("surface.merge=yes").find("--set stages/surface/merge: expected true or false") == 0);
  CHECK(io::Job{}.options.surface.merge);
  io::apply_stage_settings(job, {"surface.merge=false"});
  CHECK_FALSE(job.options.surface.merge);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"merge": 0}}})") == "/stages/surface/merge");
  CHECK(error_of("surface.uniform=maybe").find("--set stages/surface/uniform: expected true or false") == 0);
  CHECK(io::Job{}.options.surface.uniform);
  io::apply_stage_settings(job, {"surface.uniform=false"});
  CHECK_FALSE(job.options.surface.uniform);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"uniform": "no"}}})") ==
        "/stages/surface/uniform");
  CHECK(io::Job{}.options.surface.coarsen);
  io::apply_stage_settings(job, {"surface.coarsen=false"});
  CHECK_FALSE(job.options.surface.coarsen);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"coarsen": 1}}})") ==
        "/stages/surface/coarsen");
  CHECK(error_of("hex.untangle_rounds=abc").find("expected an integer") != std::string::npos);
  CHECK(error_of("surface.nope=1").find("--set stages/surface/nope: unknown key") == 0);
  CHECK(error_of("mesh.x=1").find("--set stages/mesh: unknown key") == 0);
  CHECK(error_of("surface.sparsify").find("expected KEY=VALUE") != std::string::npos);
  CHECK(error_of("=1").find("expected KEY=VALUE") != std::string::npos);
  CHECK(error_of("hex..pillow=1").find("empty key") != std::string::npos);
  // The binary: a bad setting is a usage error (2) naming it; a good one runs.
  const fs::path dir = fresh_dir("set");
  Cmd r = run_binary("mesh " + std::string(HEXCYCLE_SOURCE_DIR) + "/models/cylinder.obj --set hex.pillow=sometimes");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--set stages/hex/pillow") != std::string::npos);
  // --set before the file: one value per --set, the file stays the positional.
  r = run_binary("mesh --set hex.pillow=always --set hex.smooth=true " + std::string(HEXCYCLE_SOURCE_DIR) +
                 "/models/cylinder.obj -o " + (dir / "c.vtk").string());
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir / "c.vtk"));
}

TEST_CASE("stages.hex.untangle_rounds reaches the smoother; bad values name their path") {
  const std::string head = R"({"components": [{"file": "a.obj"}], "stages": {"hex": )";
  CHECK(io::parse_job(head + "{}}}", "j").options.hex.mesh.embed.smoothing.max_untangle_rounds == 60);
  const io::Job j = io::parse_job(head + R"({"untangle_rounds": 250}}})", "j");
  CHECK(j.options.hex.mesh.embed.smoothing.max_untangle_rounds == 250);
  CHECK(job_error_path(head + R"({"untangle_rounds": -1}}})") == "/stages/hex/untangle_rounds");
  CHECK(job_error_path(head + R"({"untangle_rounds": 2.5}}})") == "/stages/hex/untangle_rounds");
  CHECK(job_error_path(head + R"({"untangle_round": 5}}})") == "/stages/hex/untangle_round");
}

TEST_CASE("stages.hex.lookahead_checks bounds the lookahead retry; 0 turns it off") {
  const std::string head = R"({"components": [{"file": "a.obj"}], "stages": {"hex": )";
  const hex::HexOptions dflt = io::parse_job(head + "{}}}", "j").options.hex.mesh;
  CHECK(dflt.scheme.lookahead_max_checks == hex::SchemeOptions{}.lookahead_max_checks);
  CHECK(dflt.scheme.lookahead_max_faces == hex::SchemeOptions{}.lookahead_max_faces);
  const hex::HexOptions some = io::parse_job(head + R"({"lookahead_checks": 500}}})", "j").options.hex.mesh;
  CHECK(some.scheme.lookahead_max_checks == 500);
  CHECK(some.scheme.lookahead_max_faces == hex::SchemeOptions{}.lookahead_max_faces);
  CHECK(io::parse_job(head + R"({"lookahead_checks": 0}}})", "j").options.hex.mesh.scheme.lookahead_max_faces == 0);
  CHECK(job_error_path(head + R"({"lookahead_checks": -3}}})") == "/stages/hex/lookahead_checks");
  CHECK(job_error_path(head + R"({"lookahead_checks": "many"}}})") == "/stages/hex/lookahead_checks");
}

TEST_CASE("stages.hex.valence_retry (the retry's weight) and valence_retry_sj (below it, the retry for quality)") {
  const std::string head = R"({"components": [{"file": "a.obj"}], "stages": {"hex": )";
  const auto options = [&](const std::string& hex) { return io::parse_job(head + hex + "}}", "j").options.hex; };
  CHECK(options("{}").valence_retry == 5);
  CHECK(options(R"({"valence_retry": 8})").valence_retry == 8);
  CHECK(options(R"({"valence_retry": 0})").valence_retry == 0);
  CHECK(options("{}").valence_retry_sj == 0.1);
  CHECK(options(R"({"valence_retry_sj": 0.2})").valence_retry_sj == 0.2);
  CHECK(options(R"({"valence_retry_sj": 0})").valence_retry_sj == 0);
  for (const std::string bad : {"-1", "1000", R"("yes")"}) {
    CHECK(job_error_path(head + R"({"valence_retry": )" + bad + "}}}") == "/stages/hex/valence_retry");
  }
  for (const std::string bad : {"-0.1", "1.5", R"("low")"}) {
    CHECK(job_error_path(head + R"({"valence_retry_sj": )" + bad + "}}}") == "/stages/hex/valence_retry_sj");
  }
}

TEST_CASE("stages.surface.sparsify merges coplanar faces of a refined quad input with self-intersecting chords") {
  const std::string head = R"({"components": [{"file": "a.obj"}], "stages": {"surface": )";
  const io::Job dflt = io::parse_job(head + "{}}}", "j");
  CHECK(dflt.options.surface.sparsify == pipeline::SparsifyMode::automatic);
  CHECK(dflt.options.surface.plane_angle == 0.01);
  CHECK(dflt.options.surface.sparsify_min_angle == 20);
  const io::Job j = io::parse_job(head + R"({"sparsify": "never", "plane_angle": 0.5, "sparsify_min_angle": 10}}})", "j");
  CHECK(j.options.surface.sparsify == pipeline::SparsifyMode::never);
  CHECK(j.options.surface.plane_angle == 0.5);
  CHECK(j.options.surface.sparsify_min_angle == 10);
  CHECK(job_error_path(head + R"({"sparsify": true}}})") == "/stages/surface/sparsify");
  CHECK(job_error_path(head + R"({"sparsify": "sometimes"}}})") == "/stages/surface/sparsify");
  CHECK(job_error_path(head + R"({"plane_angle": -1}}})") == "/stages/surface/plane_angle");
  CHECK(job_error_path(head + R"({"sparsify_min_angle": 50}}})") == "/stages/surface/sparsify_min_angle");
  CHECK(dflt.options.surface.sparsify_tolerance == 0.25);
  CHECK(dflt.options.surface.sparsify_max_edge == 3);
  CHECK(dflt.options.surface.sharp_angle == 30);
  const io::Job t = io::parse_job(head + R"({"sparsify_tolerance": 0, "sparsify_max_edge": 2, "sharp_angle": 45}}})", "j");
  CHECK(t.options.surface.sparsify_tolerance == 0);
  CHECK(t.options.surface.sparsify_max_edge == 2);
  CHECK(t.options.surface.sharp_angle == 45);
  CHECK(job_error_path(head + R"({"sparsify_tolerance": -0.1}}})") == "/stages/surface/sparsify_tolerance");
  CHECK(job_error_path(head + R"({"sparsify_tolerance": 2}}})") == "/stages/surface/sparsify_tolerance");
  CHECK(job_error_path(head + R"({"sparsify_max_edge": 0.5}}})") == "/stages/surface/sparsify_max_edge");
  CHECK(job_error_path(head + R"({"sharp_angle": 0}}})") == "/stages/surface/sharp_angle");
  CHECK(job_error_path(head + R"({"sharp_angle": "x"}}})") == "/stages/surface/sharp_angle");

  // The Gmsh boss (556 quads, 202 self-crossings): "auto" sparsifies it before refining, "never"
  // cancels the crossings of the whole input; "keep" leaves the surface alone.
  const fs::path dir = fresh_dir("sparsify");
  const std::string boss = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/boss_quad.obj";
  auto run = [&](const std::string& density, const std::string& mode) {
    return io::run_job(io::parse_job("{\"components\": [{\"file\": \"" + boss + "\"}], \"density\": " + density +
                                         ", \"stages\": {\"surface\": {\"sparsify\": \"" + mode +
                                         "\"}, \"hex\": {\"enabled\": false}}, \"output\": {\"directory\": \"" +
                                         (dir / "out").string() + "\", \"pictures\": false}}",
                                     (dir / "job.json").string()));
  };
  const std::string uniform = R"({"type": "uniform", "size": 0.3})";
  const nlohmann::json a = run(uniform, "auto").report["components"][0];
  CHECK(a["surface"]["sparsify"]["used"] == true);
  CHECK(a["surface"]["sparsify"]["vertices"].get<std::size_t>() * 3 < 558);
  CHECK(a["surface"]["sparsify"]["coarse_quads"] < a["surface"]["sparsify"]["coarse_quads_without"]);
  CHECK(a["surface"]["refine"]["coarse_quads"] == a["surface"]["sparsify"]["coarse_quads"]);
  CHECK(a["surface"]["cancel"]["crossings_cancelled"] == 0);
  CHECK(a["chords"]["self_intersecting"] == 0);
  const nlohmann::json n = run(uniform, "never").report["components"][0];
  CHECK_FALSE(n["surface"].contains("sparsify"));
  CHECK(n["surface"]["cancel"]["crossings_cancelled"] == 202);
  CHECK(a["quads"] < n["quads"]);
  const nlohmann::json k = run(R"({"type": "keep"})", "always").report["components"][0];
  CHECK_FALSE(k["surface"].contains("sparsify"));
  // A triangle input: "auto" sparsifies when that gives fewer coarse quads than quadrangulating
  // it (3 per triangle); the Gmsh ball's triangles are all curved, so at 0.1 (max edge 0.3)
  // none goes and it is quadrangulated as it is.
  auto run_tri = [&](const std::string& file, double size) {
    return io::run_job(io::parse_job("{\"components\": [{\"file\": \"" + std::string(HEXCYCLE_SOURCE_DIR) +
                                         "/tests/data/surface/" + file +
                                         "\"}], \"density\": {\"type\": \"uniform\", \"size\": " + std::to_string(size) +
                                         "}, \"stages\": {\"hex\": {\"enabled\": false}}, \"output\": " + "{\"directory\": \"" +
                                         (dir / "tri").string() + "\", \"pictures\": false}}",
                                     (dir / "job.json").string()))
        .report["components"][0];
  };
  const nlohmann::json bt = run_tri("boss_tri.obj", 0.2);
  CHECK(bt["surface"]["sparsify"]["used"] == true);
  CHECK(bt["surface"]["sparsify"]["coarse_quads_without"] == 3 * bt["surface"]["sparsify"]["faces_before"].get<std::size_t>());
  CHECK(bt["surface"]["quadrangulate"]["triangles"] == bt["surface"]["sparsify"]["triangles"]);
  const nlohmann::json ball = run_tri("ball_tri.obj", 0.1);
  CHECK(ball["surface"]["sparsify"]["used"] == false);
  CHECK(ball["surface"]["quadrangulate"]["triangles"] == ball["surface"]["sparsify"]["faces_before"]);
}

TEST_CASE("sparsify moves curved regions within the tolerance; refined points go back on the input; folds fall back") {
  // The Gmsh boss: its cylinder is curved, so only the approximation coarsens it. Size 0.2: the
  // approximation is used and its refined points are put back on the input (none folds).
  const fs::path dir = fresh_dir("approximate");
  const std::string boss = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/boss_quad.obj";
  auto run = [&](double size, const std::string& surface) {
    return io::run_job(io::parse_job("{\"components\": [{\"file\": \"" + boss +
                                         "\"}], \"density\": {\"type\": \"uniform\", \"size\": " + std::to_string(size) +
                                         "}, \"stages\": {\"surface\": " + surface +
                                         ", \"hex\": {\"enabled\": false}}, \"output\": {\"directory\": \"" +
                                         (dir / "out").string() + "\", \"pictures\": false}}",
                                     (dir / "job.json").string()))
        .report["components"][0];
  };
  const nlohmann::json a = run(0.2, R"({"sparsify_tolerance_alt": 0, "sparsify_min_angle_alt": 0, "remesh_alt": []})");
  const nlohmann::json e = run(0.2, R"({"sparsify_tolerance": 0})");
  CHECK(a["surface"]["sparsify"]["approximated"].get<std::size_t>() > 0);
  CHECK(a["surface"]["sparsify"]["max_deviation"].get<double>() <= 0.25 * 0.2);
  CHECK(a["surface"]["project"]["folded_quads"] == 0);
  CHECK(a["surface"]["project"]["on_features"].get<std::size_t>() > 0);
  CHECK(e["surface"]["sparsify"]["approximated"] == 0);
  CHECK_FALSE(e["surface"].contains("project"));
  CHECK(a["surface"]["sparsify"]["triangles"] < e["surface"]["sparsify"]["triangles"]);
  CHECK(a["surface"]["edge_length_over_target"]["median"].get<double>() >
        e["surface"]["edge_length_over_target"]["median"].get<double>());
  CHECK(a["chords"]["self_intersecting"] == 0);
  CHECK_FALSE(a["surface"].contains("tolerance_alt"));
  // With sparsify_tolerance_alt 0.4 (the default since session 20) the stage runs once more with
  // that tolerance, and that fits the boss at 0.2 more than 5 % better with the same smallest
  // corner sine: it is used, within its own tolerance.
  CHECK(io::Job{}.options.surface.sparsify_tolerance_alt == 0.4);
  const nlohmann::json t2 = run(0.2, R"({"sparsify_tolerance_alt": 0.4, "sparsify_min_angle_alt": 0, "remesh_alt": []})");
  const nlohmann::json& alt = t2["surface"]["tolerance_alt"];
  INFO(alt.dump());
  CHECK(alt["used"] == true);
  CHECK(alt["first_mean_abs_log"] == a["surface"]["edge_length_over_target"]["mean_abs_log"]);
  CHECK(alt["mean_abs_log"].get<double>() < 0.95 * alt["first_mean_abs_log"].get<double>());
  CHECK(alt["min_corner_sine"].get<double>() >= 0.8 * alt["first_min_corner_sine"].get<double>());
  CHECK(t2["surface"]["edge_length_over_target"]["mean_abs_log"] == alt["mean_abs_log"]);
  CHECK(t2["surface"]["sparsify"]["max_deviation"].get<double>() <= 0.4 * 0.2);
  CHECK(t2["surface"]["sparsify"]["max_deviation"].get<double>() > a["surface"]["sparsify"]["max_deviation"].get<double>());
  CHECK(t2["chords"]["self_intersecting"] == 0);
  CHECK(t2["quads"] != a["quads"]);
  // With sparsify_min_angle_alt 15 (the default since session 21) the stage runs once more from
  // there with sparse triangles of angles down to 15 degrees: fewer, larger triangles, a fit more
  // than 5 % better again and a median in the band.
  CHECK(io::Job{}.options.surface.sparsify_min_angle_alt == 15);
  const nlohmann::json t3 = run(0.2, "{}");
  const nlohmann::json& angle = t3["surface"]["min_angle_alt"];
  INFO(angle.dump());
  CHECK(angle["used"] == true);
  CHECK(angle["min_angle"] == 15);
  CHECK(t3["surface"]["tolerance_alt"] == alt);  // the pass before, reported as it was
  CHECK(angle["first_mean_abs_log"] == t2["surface"]["edge_length_over_target"]["mean_abs_log"]);
  CHECK(angle["mean_abs_log"].get<double>() < 0.95 * angle["first_mean_abs_log"].get<double>());
  CHECK(angle["min_corner_sine"].get<double>() >= 0.8 * angle["first_min_corner_sine"].get<double>());
  CHECK(t3["surface"]["edge_length_over_target"]["mean_abs_log"] == angle["mean_abs_log"]);
  const double median = t3["surface"]["edge_length_over_target"]["median"].get<double>();
  CHECK(median >= 0.8);
  CHECK(median <= 1.25);
  CHECK(t3["surface"]["sparsify"]["min_angle"].get<double>() >= 15 - 1e-9);
  CHECK(t3["surface"]["sparsify"]["min_angle"].get<double>() < 20);
  CHECK(t3["surface"]["sparsify"]["max_deviation"].get<double>() <= 0.4 * 0.2);  // with the tolerance before
  CHECK(t3["chords"]["self_intersecting"] == 0);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"sparsify_min_angle_alt": 50}}})") ==
        "/stages/surface/sparsify_min_angle_alt");
  // The remeshing passes: lengths as a list, each in (0, 8]; a sharp angle in [1, 90].
  CHECK(io::Job{}.options.surface.remesh_alt == std::vector<double>{2.5, 3});
  CHECK(io::Job{}.options.surface.remesh_sharp_angle == 55);
  CHECK(io::Job{}.options.surface.remesh == 0);
  CHECK(io::parse_job(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"remesh_alt": [2], "remesh": 1.5}}})", "j")
            .options.surface.remesh_alt == std::vector<double>{2});
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"remesh_alt": [2, 0]}}})") ==
        "/stages/surface/remesh_alt/1");
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"remesh_alt": 2}}})") ==
        "/stages/surface/remesh_alt");
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"remesh_sharp_angle": 100}}})") ==
        "/stages/surface/remesh_sharp_angle");
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"remesh": -1}}})") ==
        "/stages/surface/remesh");
  // An exact sparsification has nothing to try again.
  CHECK_FALSE(e["surface"].contains("tolerance_alt"));
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"sparsify_tolerance_alt": 2}}})") ==
        "/stages/surface/sparsify_tolerance_alt");
  // Size 0.1 with tolerance 0.5: without smoothing, one refined quad folds when put back on the
  // input, so the stage runs again with the exact sparsification and says why; the smoothing
  // on the input (10 sweeps by default) unfolds it, and the approximation is kept.
  const nlohmann::json g = run(0.1, R"({"sparsify_tolerance": 0.5, "sparsify_tolerance_alt": 0, "remesh_alt": []})");
  CHECK(g["surface"]["sparsify"]["approximated"].get<std::size_t>() > 0);
  CHECK(g["surface"]["project"]["folded_quads"] == 0);
  CHECK(g["surface"]["project"]["min_corner_sine_before"].get<double>() <= 0);
  CHECK(g["surface"]["project"]["min_corner_sine"].get<double>() > 0);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"surface": {"smooth_sweeps": 1.5}}})") ==
        "/stages/surface/smooth_sweeps");
  const nlohmann::json f =
      run(0.1, R"({"sparsify_tolerance": 0.5, "smooth_sweeps": 0, "sparsify_tolerance_alt": 0, "remesh_alt": []})");
  CHECK(f["surface"]["sparsify"]["approximated"] == 0);
  CHECK(f["surface"]["sparsify"]["approximation_refused"].get<std::string>().find("folded") != std::string::npos);
  CHECK_FALSE(f["surface"].contains("project"));
  CHECK(f["status"] == "surface ok");
}

TEST_CASE("density type input: the input's own edge lengths times a scale; a quad input is sparsified and refined") {
  const std::string head = R"({"components": [{"file": "a.obj"}], "density": )";
  const io::Job j = io::parse_job(head + R"({"type": "input", "scale": 0.5}})", "j");
  CHECK(j.options.density.type == pipeline::DensityType::input);
  CHECK(j.options.density.scale == 0.5);
  CHECK(io::parse_job(head + R"({"type": "input"}})", "j").options.density.scale == 1);
  CHECK(job_error_path(head + R"({"type": "input", "scale": 0}})") == "/density/scale");
  CHECK(job_error_path(head + R"({"type": "input", "size": 1}})") == "/density/size");
  CHECK(job_error_path(head + R"({"type": "uniform", "size": 1, "scale": 2}})") == "/density/scale");
  CHECK(job_error_path(head + R"({"type": "keep", "scale": 2}})") == "/density");

  const fs::path dir = fresh_dir("input_density");
  const std::string boss = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/boss_quad.obj";
  const io::RunResult r = io::run_job(io::parse_job("{\"components\": [{\"file\": \"" + boss +
                                                        "\"}], \"density\": {\"type\": \"input\"}, \"stages\": "
                                                        "{\"hex\": {\"enabled\": false}}, \"output\": {\"directory\": \"" +
                                                        (dir / "out").string() + "\", \"pictures\": false}}",
                                                    (dir / "job.json").string()));
  const nlohmann::json c = r.report["components"][0];
  CHECK(c["surface"]["sparsify"]["used"] == true);
  CHECK(c["chords"]["self_intersecting"] == 0);
  // More quads than the input's 556 (curved parts end up finer than the input: the coarse mesh of
  // triangles halves their edges, and a refinement splits every edge of a chord it refines), but
  // fewer than cancelling the input's crossings gives (3840).
  CHECK(c["quads"] > 556);
  CHECK(c["quads"] < 3840);
  CHECK(c["surface"]["edge_length_over_target"]["median"] > 0.4);
  CHECK(c["surface"]["edge_length_over_target"]["median"] < 1.25);

  const Cmd both = run_binary("mesh " + boss + " --size 0.1 --input-density");
  CHECK(both.exit_code == 2);
  CHECK(both.err.find("excludes") != std::string::npos);
}

TEST_CASE("a cancelled surface kept at its density that fails to mesh gets a hint towards a refinement") {
  // A random radial sphere (self-intersecting chords, so §3.1 splits it) with the scheme search
  // starved: it fails in the hex stage, and the failure names the way that has a Lemma 5 scheme.
  const fs::path dir = fresh_dir("hint");
  io::write_obj((dir / "radial.obj").string(), test::random_radial_sphere(2, 1));
  const std::string common =
      "\"stages\": {\"hex\": {\"max_backtracks\": 0, \"search_checks\": 0, \"lookahead_checks\": 0,"
      " \"split\": \"never\", \"pillow\": \"never\"}}, \"output\": {\"directory\": \"" +
      (dir / "out").string() + "\", \"pictures\": false}}";
  const io::RunResult r =
      io::run_job(io::parse_job("{\"components\": [{\"file\": \"radial.obj\"}], " + common, (dir / "job.json").string()));
  const nlohmann::json c = r.report["components"][0];
  REQUIRE(c["status"] == "failed");
  CHECK(c["surface"]["cancel"]["crossings_cancelled"].get<int>() > 0);
  CHECK(c["failure"]["hint"].get<std::string>().find("--input-density") != std::string::npos);
  // Every attempt fails: the collapses with the chords left doubled, then §3.1 on the collapsed
  // surface, then §3.1 alone (the report's surface); the first two are listed.
  REQUIRE(c.contains("cancel_attempts"));
  REQUIRE(c["cancel_attempts"].size() == 2);
  CHECK(c["cancel_attempts"][0]["cancel"] == "collapse");
  CHECK(c["cancel_attempts"][1]["cancel"] == "collapse_split");
  CHECK(c["cancel_attempts"][0]["surface"]["collapses"].get<int>() > 0);
  CHECK_FALSE(c["surface"].contains("collapse"));
  CHECK(c["surface"]["cancel"]["only_self_intersecting"] == false);
  // A surface that was not split gets no hint.
  io::write_obj((dir / "box.obj").string(), box_surface(1, 1, 1));
  const io::RunResult b =
      io::run_job(io::parse_job("{\"components\": [{\"file\": \"box.obj\"}], " + common, (dir / "job.json").string()));
  CHECK_FALSE(b.report["components"][0].contains("failure"));
}

TEST_CASE("job values that used to be truncated or crash: integers past int's range, deep nesting, number overflow") {
  // cells 4294967297 became 1 (get<int> wraps); now the path names it.
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "box", "cells": [4294967297, 1, 1]}}]})") ==
        "/components/0/shape/cells/0");
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "stages": {"hex": {"sweeps": -4294967297}}})") ==
        "/stages/hex/sweeps");
  io::Job j = io::parse_job(R"({"components": [{"file": "a.obj"}]})", "j.json");
  CHECK_THROWS_WITH_AS(io::apply_stage_settings(j, {"hex.sweeps=4294967297"}), doctest::Contains("is out of range"), JobError);
  CHECK(job_error_path(R"({"components": [{"file": "a.obj"}], "name": )" + std::string(100000, '[') + std::string(100000, ']') +
                       "}") == "/");
  CHECK_THROWS_WITH_AS(io::parse_job(R"({"components": [{"file": "a.obj"}], "density": {"type": "uniform", "size": 1e309}})", ""),
                       doctest::Contains("number overflow"), JobError);
  // A job "file" that is a directory or a FIFO is refused before it is opened.
  const fs::path dir = fresh_dir("special_job");
  fs::create_directories(dir / "d.json");
  CHECK_THROWS_WITH_AS(io::load_job((dir / "d.json").string()), doctest::Contains("it is a directory"), InputError);
  REQUIRE(::mkfifo((dir / "f.json").c_str(), 0600) == 0);
  const Cmd r = run_binary("run " + (dir / "f.json").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("not a regular file") != std::string::npos);
}

TEST_CASE("component names: unique after a file's components are numbered, safe as file names") {
  const fs::path dir = fresh_dir("names");
  // Two closed tetrahedra in one file: components two#0 and two#1.
  std::ofstream(dir / "two.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 0 0\nv 6 0 0\nv 5 1 0\nv 5 0 1\n"
                                    "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\nf 5 7 6\nf 5 6 8\nf 6 7 8\nf 7 5 8\n";
  std::ofstream(dir / "one.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  const std::string job = R"({"components": [{"name": "two", "file": "two.obj"}, {"name": "two#1", "file": "one.obj"}],
                              "stages": {"hex": {"enabled": false}}, "output": {"directory": ")" +
                          (dir / "out").string() + "\"}}";
  CHECK_THROWS_WITH_AS(io::run_job(io::parse_job(job, (dir / "job.json").string())),
                       doctest::Contains("/components/1/name: the component name 'two#1' is also the name of a component of "
                                         "/components/0"),
                       JobError);
  CHECK_FALSE(fs::exists(dir / "out"));  // refused before anything is written
  CHECK(job_error_path(R"({"components": [{"name": "a\u0000b", "file": "a.obj"}]})") == "/components/0/name");
  CHECK(job_error_path(R"({"components": [{"name": "a\nb", "file": "a.obj"}]})") == "/components/0/name");
  CHECK(job_error_path(R"({"components": [{"name": "..", "file": "a.obj"}]})") == "/components/0/name");
}

TEST_CASE("a run into a folder of an earlier run leaves no file the new report does not list") {
  const fs::path dir = fresh_dir("stale");
  const fs::path out = dir / "out";
  const auto job = [&](const std::string& file, const std::string& hex_formats) {
    return io::parse_job(R"({"components": [{"name": "c", "file": ")" + file + R"("}], "output": {"directory": ")" +
                             out.string() + R"(", "hex": )" + hex_formats + "}}",
                         (dir / "job.json").string());
  };
  const std::string source = std::string(HEXCYCLE_SOURCE_DIR);
  io::RunResult r = io::run_job(job(source + "/models/block.obj", R"(["vtk", "msh"])"));
  REQUIRE(r.failed == 0);
  CHECK(fs::exists(out / "c.hex.vtk"));
  CHECK(fs::exists(out / "c.hex.msh"));
  // A temporary of a writer that was killed, and one of a live process (this one).
  std::ofstream(out / "c.hex.vtk.tmp.999999999") << "half";
  std::ofstream(out / ("other.vtk.tmp." + std::to_string(::getpid()))) << "busy";
  r = io::run_job(job(source + "/models/block.obj", R"(["vtk"])"));
  CHECK(fs::exists(out / "c.hex.vtk"));
  CHECK_FALSE(fs::exists(out / "c.hex.msh"));  // no longer asked for
  CHECK_FALSE(fs::exists(out / "c.hex.vtk.tmp.999999999"));
  CHECK(fs::exists(out / ("other.vtk.tmp." + std::to_string(::getpid()))));
  // The same component now fails to mesh: its old hex mesh goes, the report says why.
  r = io::run_job(job(source + "/tests/data/scheme/no_scheme.obj", R"(["vtk"])"));
  CHECK(r.failed == 1);
  CHECK(r.report["components"][0]["status"] == "failed");
  CHECK_FALSE(fs::exists(out / "c.hex.vtk"));
  CHECK(fs::exists(out / "c.surface.obj"));
}

TEST_CASE("sizes that would grow without bound are refused before meshing, naming the limit's key and flag") {
  const std::string block = std::string(HEXCYCLE_SOURCE_DIR) + "/models/block.obj";
  for (const std::string size : {"1e-9", "1e-6", "1e-3", "1e-300"}) {
    const Cmd r = run_binary("mesh " + block + " --size " + size);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("more than the limit of 1e+07 quads (job key limits.max_quads, flag --max-quads)") != std::string::npos);
  }
  CHECK(run_binary("mesh " + block + " --size 0.5 --max-hexes 10").exit_code == 2);
  // A vertex far out: the area, not the count of faces, sets the estimate.
  const fs::path dir = fresh_dir("far");
  std::ofstream(dir / "far.obj") << "v 0 0 0\nv 1e9 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  Cmd r = run_binary("mesh " + (dir / "far.obj").string() + " --size 0.3");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("the density asks for about") != std::string::npos);
  const std::string head =
      R"({"components": [{"file": ")" + block + R"("}], "output": {"directory": ")" + (dir / "out").string() + "\"}, ";
  CHECK_THROWS_WITH_AS(io::run_job(io::parse_job(head + R"("density": {"type": "input", "scale": 1e-9}})", "")),
                       doctest::Contains("limits.max_quads"), InputError);
  CHECK_FALSE(fs::exists(dir / "out"));
  CHECK(io::parse_job(head + R"("limits": {"max_quads": 1e9}})", "").options.limits.max_quads == 1e9);
  CHECK(job_error_path(head + R"("limits": {"max_quads": 0}})") == "/limits/max_quads");
  CHECK(job_error_path(head + R"("limits": {"quads": 5}})") == "/limits/quads");
  // Built-in shapes are counted before they are made.
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "box", "cells": [100000, 100000, 100000]}}]})") ==
        "/components/0/shape/cells");
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "sphere", "cells": [1000000]}}]})") == "/components/0/shape/cells");
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "box", "size": [1e308, 1, 1]}}]})") == "/components/0/shape/size/0");
  // The shapes with handles: two counts each, a torus's tube thinner than its radius.
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "torus", "cells": [16]}}]})") == "/components/0/shape/cells");
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "torus", "cells": [2, 8]}}]})") == "/components/0/shape/cells");
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "torus", "size": [1, 2]}}]})") == "/components/0/shape/size");
  CHECK(job_error_path(R"({"components": [{"shape": {"type": "plate", "size": [1]}}]})") == "/components/0/shape/size");
  r = run_binary("shape box -n 100000 100000 100000 -o " + (dir / "b.obj").string());
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--max-quads") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "b.obj"));
  // Counts of the hex stage have upper bounds.
  io::Job j;
  CHECK_THROWS_WITH_AS(io::apply_stage_settings(j, {"hex.sweeps=2147483647"}), doctest::Contains("must be in [0, 10000]"),
                       JobError);
}
