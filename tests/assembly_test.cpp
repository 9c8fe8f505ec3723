// Assemblies (core/assembly.h, surface/assembly_refine.h, pipeline/assembly.h): regions from
// face groups, the checks of bad assemblies, refinements that keep interfaces identical, and
// one conforming hex mesh glued from the regions' meshes.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include "assembly_meshes.h"
#include "core/assembly.h"
#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "io/hex_io.h"
#include "io/job.h"
#include "io/model.h"
#include "io/run_job.h"
#include "io/surface_io.h"
#include "pipeline/assembly.h"
#include "surface/assembly_refine.h"

using namespace hexcycle;

namespace {

// Independent of check_glued: each hex face counted by its point set; outer faces in one hex,
// interface faces in two hexes of their two regions, every other face in two hexes.
void check_conforming(const Assembly& a, const hex::HexMesh& m) {
  static constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::map<std::set<std::uint32_t>, std::vector<int>> groups_of;  // face -> hex groups of its hexes
  for (std::size_t h = 0; h < m.hexes.size(); ++h) {
    for (const auto& f : kFaces) {
      groups_of[{m.hexes[h][f[0]], m.hexes[h][f[1]], m.hexes[h][f[2]], m.hexes[h][f[3]]}].push_back(m.hex_group[h]);
    }
  }
  std::size_t boundary = 0;
  for (const auto& [face, groups] : groups_of) {
    CHECK(groups.size() <= 2);
    boundary += groups.size() == 1;
  }
  std::size_t outer = 0;
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    const auto it = groups_of.find(std::set<std::uint32_t>(fv.begin(), fv.end()));
    REQUIRE(it != groups_of.end());
    if (a.face_side[f][1] < 0) {
      ++outer;
      CHECK(it->second.size() == 1);
      CHECK(it->second[0] == a.regions[static_cast<std::size_t>(a.face_side[f][0])].tag);
    } else {
      REQUIRE(it->second.size() == 2);
      CHECK(it->second[0] != it->second[1]);
    }
  }
  CHECK(boundary == outer);
}

}  // namespace

TEST_CASE("two cubes sharing a side: two regions, one interface, branching edges around it") {
  const PolyMesh poly = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 2);
  CHECK(poly.num_faces() == 48);
  Assembly a = test::oriented(poly);
  REQUIRE(a.regions.size() == 2);
  CHECK(a.mesh.num_faces() == 44);  // the shared side's 4 quads once
  CHECK(a.interface_faces() == 4);
  CHECK(branching_edges(a).size() == 8);  // the shared side's boundary, each edge in three faces
  CHECK(a.regions[0].name == "m#1");
  for (std::size_t r = 0; r < 2; ++r) {
    const RegionSurface s = region_surface(a, r);
    CHECK(s.mesh.num_faces() == 24);
    CHECK(check_topology(s.mesh).euler == 2);
    // Outward: positive volume.
    CHECK(signed_volume(s.mesh.to_poly()) > 0.99);
  }
}

TEST_CASE("apart or as patches of one surface, groups are no assembly") {
  CHECK_FALSE(assembly_from_groups(test::cube_assembly({{0, 0, 0}, {2, 0, 0}}, 1), "m").has_value());
  PolyMesh one = test::cube_assembly({{0, 0, 0}}, 2);
  for (std::size_t f = 0; f < one.num_faces(); ++f) one.face_group[f] = static_cast<int>(f / 4);  // a group per side
  CHECK_FALSE(assembly_from_groups(one, "m").has_value());
  // Touching along an edge only: an assembly without interface faces.
  const std::optional<Assembly> edge = assembly_from_groups(test::cube_assembly({{0, 0, 0}, {1, 1, 0}}, 1), "m");
  REQUIRE(edge.has_value());
  CHECK(edge->interface_faces() == 0);
}

TEST_CASE("bad assemblies are refused, naming the group, region or face") {
  const auto message = [](const PolyMesh& p) -> std::string {
    try {
      std::optional<Assembly> a = assembly_from_groups(p, "m");
      if (a) orient_assembly(*a, true);
    } catch (const FormatError& e) {
      return e.what();
    }
    return "";
  };
  SUBCASE("an open region") {
    PolyMesh p = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 1);
    PolyMesh q;
    q.points = p.points;
    for (std::size_t f = 0; f < p.num_faces(); ++f) {
      if (f != 7) q.add_face(p.face(f), p.face_group[f]);  // a side of the second cube that is not shared
    }
    CHECK(message(q).find("group 2 does not close") != std::string::npos);
  }
  SUBCASE("a face in three groups") {
    PolyMesh p = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 1);
    p.add_face(p.face(1), 3);  // the first cube's +x side, shared already
    CHECK(message(p).find("is in three groups (1, 2, 3)") != std::string::npos);
  }
  SUBCASE("a face twice in one group") {
    PolyMesh p = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 1);
    p.add_face(p.face(2), 1);
    CHECK(message(p).find("in group 1 (a duplicated face)") != std::string::npos);
  }
  SUBCASE("two regions on the same side of their faces") {
    PolyMesh p = test::cube_assembly({{0, 0, 0}}, 1);
    // The same cube twice: every face in both groups, outward for both.
    PolyMesh same;
    same.points = p.points;
    for (std::size_t f = 0; f < p.num_faces(); ++f) same.add_face(p.face(f), 1);
    for (std::size_t f = 0; f < p.num_faces(); ++f) same.add_face(p.face(f), 2);
    CHECK(message(same).find("from the same side (outward for both)") != std::string::npos);
  }
  SUBCASE("a region of two surfaces") {
    PolyMesh p = test::cube_assembly({{0, 0, 0}, {1, 0, 0}, {3, 0, 0}}, 1);
    for (std::size_t f = 0; f < p.num_faces(); ++f) {
      if (p.face_group[f] == 3) p.face_group[f] = 2;
    }
    CHECK(message(p).find("region 'm#2': has 2 separate surfaces") != std::string::npos);
  }
}

TEST_CASE("refinements keep both sides of every interface and simple chords") {
  const Assembly a = test::oriented(test::cube_assembly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 1));
  CHECK(branching_edges(a).size() == 7);  // two shared sides' boundaries (4 edges each) meet at one edge in four faces
  for (int k : {1, 2, 3}) {
    const surface::ChordClasses classes = surface::chord_classes(a);
    const Assembly r = surface::subdivide_classes(a, classes, std::vector<int>(classes.count, k));
    CHECK(r.mesh.num_faces() == a.mesh.num_faces() * static_cast<std::size_t>(k * k));
    CHECK(r.interface_faces() == a.interface_faces() * static_cast<std::size_t>(k * k));
    for (std::size_t reg = 0; reg < a.regions.size(); ++reg) {
      const RegionSurface s = region_surface(r, reg);
      CHECK(check_topology(s.mesh).euler == 2);
      CHECK(compute_chords(s.mesh).self_intersecting() == 0);
      CHECK(compute_chords(s.mesh).chords.size() == 3 * static_cast<std::size_t>(k));
    }
  }
  const Assembly p = surface::split_polygons(a);
  CHECK(p.mesh.num_faces() == 4 * a.mesh.num_faces());
  for (std::size_t reg = 0; reg < a.regions.size(); ++reg) {
    CHECK(compute_chords(region_surface(p, reg).mesh).self_intersecting() == 0);
  }
}

TEST_CASE("random counts per chord class: every region even, chords simple, interfaces shared") {
  const Assembly a = test::oriented(test::cube_assembly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 1, 1}}, 2));
  const surface::ChordClasses classes = surface::chord_classes(a);
  // Chords joined across the interfaces: far fewer classes than the regions' chords together.
  std::size_t region_chords = 0;
  for (std::size_t r = 0; r < a.regions.size(); ++r) region_chords += compute_chords(region_surface(a, r).mesh).chords.size();
  CHECK(classes.count < region_chords);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<int> counts(classes.count);
    for (int& k : counts) k = 1 + static_cast<int>(rng() % 4);
    const Assembly r = surface::subdivide_classes(a, classes, counts);
    std::size_t expected = 0;
    for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
      const auto fv = a.mesh.face(f);
      expected += static_cast<std::size_t>(counts[classes.of(fv[0], fv[1])] * counts[classes.of(fv[1], fv[2])]);
    }
    CHECK(r.mesh.num_faces() == expected);
    for (std::size_t reg = 0; reg < a.regions.size(); ++reg) {
      const RegionSurface s = region_surface(r, reg);
      CHECK(s.mesh.num_faces() % 2 == 0);
      CHECK(check_topology(s.mesh).euler == 2);
      CHECK(compute_chords(s.mesh).self_intersecting() == 0);
    }
    // Both sides of an interface are the same faces: each interface face is in two regions' lists.
    std::vector<int> uses(r.mesh.num_faces(), 0);
    for (const AssemblyRegion& reg : r.regions) {
      for (std::uint32_t f : reg.faces) ++uses[f];
    }
    for (std::size_t f = 0; f < uses.size(); ++f) CHECK(uses[f] == (r.face_side[f][1] >= 0 ? 2 : 1));
  }
}

TEST_CASE("a size gives each chord class its own count") {
  PolyMesh poly = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 2);
  for (Vec3& p : poly.points) p.x *= 3;  // edges along x three times as long
  pipeline::Options options;
  options.density.type = pipeline::DensityType::uniform;
  options.density.size = 0.25;
  const pipeline::AssemblyResult r = pipeline::mesh_assembly(test::oriented(poly), "t", options);
  CHECK(r.steps.min_count == 2);
  CHECK(r.steps.max_count == 6);
  REQUIRE(r.mesh.has_value());
  CHECK(r.quality->inverted == 0);
  check_conforming(r.final, *r.mesh);
  // Every final edge is 0.25 long.
  for (std::size_t f = 0; f < r.final.mesh.num_faces(); ++f) {
    const auto fv = r.final.mesh.face(f);
    for (std::size_t i = 0; i < 4; ++i)
      CHECK(norm(r.final.mesh.points[fv[i]] - r.final.mesh.points[fv[(i + 1) % 4]]) == doctest::Approx(0.25));
  }
}

TEST_CASE("an assembly of cubes meshes into one conforming hex mesh") {
  pipeline::Options options;
  SUBCASE("two cubes, at the input density") {
    const pipeline::AssemblyResult r =
        pipeline::mesh_assembly(test::oriented(test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 2)), "t", options);
    REQUIRE(r.mesh.has_value());
    CHECK(r.failed == 0);
    CHECK(r.steps.max_count == 1);
    CHECK(r.mesh->hexes.size() == 16);
    CHECK(r.quality->inverted == 0);
    check_conforming(r.final, *r.mesh);
  }
  SUBCASE("three cubes along a branching edge, with a size") {
    options.density.type = pipeline::DensityType::uniform;
    options.density.size = 0.25;
    const pipeline::AssemblyResult r =
        pipeline::mesh_assembly(test::oriented(test::cube_assembly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 2)), "t", options);
    REQUIRE(r.mesh.has_value());
    CHECK(r.steps.min_count == 2);
    CHECK(r.steps.max_count == 2);
    CHECK(r.steps.branching_edges == 2 * 16 - 4);
    CHECK(r.quality->inverted == 0);
    check_conforming(r.final, *r.mesh);
  }
}

namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hexcycle_assembly_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("run: a file whose groups are regions gives one glued mesh, named groups and an assembly report") {
  const std::filesystem::path dir = fresh_dir("file");
  PolyMesh poly = test::cube_assembly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 2);
  poly.group_names = {{1, "steel"}, {2, "rubber"}, {3, "glass"}};
  io::write_surface((dir / "parts.obj").string(), poly);
  io::Job job = io::parse_job(R"({"components": [{"name": "parts", "file": "parts.obj"}],
      "output": {"hex": ["msh", "vtu"], "surface": ["obj"], "pictures": false}})",
                              (dir / "job.json").string());
  job.output.directory = (dir / "out").string();
  job.output.hex_file = (dir / "all.msh").string();
  job.output.surface_file = (dir / "all.obj").string();
  const io::RunResult r = io::run_job(job);
  CHECK(r.failed == 0);
  CHECK(r.components == 3);
  CHECK(r.quads == 3 * 24 - 2 * 4);  // interfaces once
  REQUIRE(r.report.contains("assemblies"));
  const nlohmann::json& a = r.report["assemblies"][0];
  CHECK(a["regions"] == nlohmann::json::array({"parts#steel", "parts#rubber", "parts#glass"}));
  CHECK(a["interface_quads"] == 8);
  CHECK(a["hexes"] == 24);
  CHECK(a["quality"]["inverted"] == 0);
  for (const std::string file : {"out/parts.hex.msh", "all.msh"}) {
    io::HexBoundary boundary;
    const hex::HexMesh m = io::read_hex_mesh((dir / file).string(), &boundary);
    CHECK(m.hexes.size() == 24);
    CHECK(m.points.size() == 3 * 27 - 2 * 9);  // shared points once
    CHECK(std::count(m.hex_group.begin(), m.hex_group.end(), 2) == 8);
    CHECK(std::find(m.group_names.begin(), m.group_names.end(), std::make_pair(2, std::string("rubber"))) != m.group_names.end());
    // Every quad of the assembly once, the interfaces in groups of their own.
    CHECK(boundary.quads.size() == 64);
    CHECK(std::find(boundary.group_names.begin(), boundary.group_names.end(), std::make_pair(4, std::string("steel|rubber"))) !=
          boundary.group_names.end());
    CHECK(std::count(boundary.quad_group.begin(), boundary.quad_group.end(), 4) == 4);
  }
  const PolyMesh surface = io::read_surface((dir / "all.obj").string());
  CHECK(surface.num_faces() == 64);
}

TEST_CASE("run: components of different files that share faces are regions of one assembly") {
  const std::filesystem::path dir = fresh_dir("files");
  const PolyMesh poly = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 2);
  for (int g : {1, 2}) {
    std::vector<std::uint32_t> other(poly.num_faces());
    for (std::size_t f = 0; f < poly.num_faces(); ++f) other[f] = poly.face_group[f] == g ? 0 : 1;
    io::write_surface((dir / ("c" + std::to_string(g) + ".obj")).string(), extract_faces(poly, other, 0));
  }
  const std::string text =
      R"({"name": "pair", "components": [{"name": "left", "file": "c1.obj"}, {"name": "right", "file": "c2.obj"},
      {"name": "apart", "shape": {"type": "box", "cells": [1, 1, 1], "size": [1, 1, 1]}}],
      "output": {"hex": ["vtk"], "surface": [], "pictures": false}})";
  io::Job job = io::parse_job(text, (dir / "job.json").string());
  job.output.directory = (dir / "out").string();
  // The box at the origin shares no face with the others: it stays a component of its own.
  const io::RunResult r = io::run_job(job);
  CHECK(r.failed == 0);
  REQUIRE(r.report["assemblies"].size() == 1);
  CHECK(r.report["assemblies"][0]["regions"] == nlohmann::json::array({"left", "right"}));
  CHECK(r.report["assemblies"][0]["interface_quads"] == 4);
  CHECK(std::filesystem::exists(dir / "out/pair.hex.vtk"));
  CHECK(std::filesystem::exists(dir / "out/apart.hex.vtk"));
  const hex::HexMesh glued = io::read_hex_mesh((dir / "out/pair.hex.vtk").string());
  CHECK(glued.points.size() == 2 * 27 - 9);
}

TEST_CASE("run: a bad assembly is refused naming the file, and nothing is written") {
  const std::filesystem::path dir = fresh_dir("bad");
  PolyMesh poly = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 1);
  PolyMesh open;
  open.points = poly.points;
  for (std::size_t f = 0; f < poly.num_faces(); ++f) {
    if (f != 7) open.add_face(poly.face(f), poly.face_group[f]);
  }
  io::write_surface((dir / "open.obj").string(), open);
  io::Job job = io::parse_job(R"({"components": [{"file": "open.obj"}]})", (dir / "job.json").string());
  job.output.directory = (dir / "out").string();
  CHECK_THROWS_WITH_AS(io::run_job(job), doctest::Contains("open.obj:"), InputError);
  CHECK_THROWS_WITH_AS(io::run_job(job), doctest::Contains("does not close"), InputError);
  CHECK_FALSE(std::filesystem::exists(dir / "out"));
}

TEST_CASE("a region name with a quote or a line break stays one MSH physical name") {
  const std::filesystem::path dir = fresh_dir("names");
  hex::HexMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  m.hexes = {{0, 1, 2, 3, 4, 5, 6, 7}};
  m.hex_group = {1};
  m.group_names = {{1, "st\"eel\nplate"}};
  io::write_hex_mesh((dir / "q.msh").string(), m);
  const hex::HexMesh back = io::read_hex_mesh((dir / "q.msh").string());
  REQUIRE(back.group_names.size() == 1);
  CHECK(back.group_names[0].second == "st'eel plate");
}

TEST_CASE("Gmsh assemblies with self-intersecting chords: collapses, then §3.1 across the regions, leave every region simple") {
  pipeline::Options options;
  options.hex.enabled = false;  // the surface steps only (the hex stage of a cancelled surface is slow)
  for (const std::string name : {"cylinder_box", "step_boxes"}) {
    CAPTURE(name);
    const std::string path = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/assembly/" + name + ".msh";
    const io::LoadedModel model = io::load_model_file(name, path, {});
    REQUIRE(model.assembly.has_value());
    const pipeline::AssemblyResult r = pipeline::mesh_assembly(*model.assembly, path, options);
    CHECK(r.steps.self_intersecting > 0);
    // Collapses away from the interfaces first, §3.1 across the regions for the rest.
    CHECK(r.steps.collapses > 0);
    CHECK(r.steps.self_intersecting_after_collapses < r.steps.self_intersecting);
    CHECK(r.steps.cancel_templates > 0);
    CHECK(r.failed == 0);
    REQUIRE(r.regions.size() == model.assembly->regions.size());
    for (std::size_t k = 0; k < r.regions.size(); ++k) {
      CHECK(r.regions[k].status == pipeline::ComponentStatus::surface_ok);
      CHECK(compute_chords(region_surface(r.final, k).mesh).self_intersecting() == 0);
    }
    // The interfaces were frozen for the collapses: each interface face split in four, or in
    // twelve where it got the template.
    const std::size_t before = model.assembly->interface_faces(), after = r.final.interface_faces();
    CHECK(after >= 4 * before);
    CHECK((after - 4 * before) % 8 == 0);
  }
}

TEST_CASE("the surface of an assembly reads back as the same assembly (interface groups A|B), strictly oriented") {
  const std::filesystem::path dir = fresh_dir("roundtrip");
  PolyMesh poly = test::cube_assembly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 2);
  poly.group_names = {{1, "a"}, {2, "b"}, {3, "c"}};
  // Flip some outer faces: the written surface must still face outward.
  for (std::size_t f = 0; f < poly.num_faces(); f += 7) poly.flip_face(f);
  io::write_surface((dir / "in.obj").string(), poly);
  io::Job job = io::parse_job(R"({"components": [{"name": "m", "file": "in.obj"}], "stages": {"hex": {"enabled": false}},
      "output": {"hex": [], "surface": [], "pictures": false, "report": false}})",
                              (dir / "job.json").string());
  job.output.directory = (dir / "out").string();
  job.output.surface_file = (dir / "all.obj").string();
  const io::RunResult r = io::run_job(job);
  REQUIRE(r.failed == 0);
  const PolyMesh back = io::read_surface((dir / "all.obj").string());
  CHECK(back.num_faces() == 64);
  std::optional<Assembly> a = assembly_from_groups(back, "m");
  REQUIRE(a.has_value());
  CHECK(a->regions.size() == 3);
  CHECK(a->interface_faces() == 8);
  CHECK_NOTHROW(orient_assembly(*a, false));  // every face as written is outward of its region (of A for A|B)
  const std::optional<Assembly> first = assembly_from_groups(poly, "m");
  REQUIRE(first.has_value());
  CHECK(branching_edges(*a).size() == branching_edges(*first).size());
}

namespace {

// `poly` with the quads whose point set hashes under `percent` (with `seed`) cut into two
// triangles along the diagonal through their smallest point, so that both copies of a shared
// side are cut alike.
PolyMesh with_triangles(const PolyMesh& poly, std::uint32_t seed, std::uint32_t percent) {
  PolyMesh out;
  out.points = poly.points;
  out.group_names = poly.group_names;
  for (std::size_t f = 0; f < poly.num_faces(); ++f) {
    const auto fv = poly.face(f);
    std::vector<std::uint32_t> sorted(fv.begin(), fv.end());
    std::sort(sorted.begin(), sorted.end());
    std::uint32_t h = seed * 2654435761u;
    for (std::uint32_t v : sorted) h = (h ^ v) * 16777619u;
    if (fv.size() != 4 || (h >> 8) % 100 >= percent) {
      out.add_face(fv, poly.face_group[f]);
      continue;
    }
    std::size_t k = 0;
    while (fv[k] != sorted[0]) ++k;
    out.add_face({fv[k], fv[(k + 1) % 4], fv[(k + 2) % 4]}, poly.face_group[f]);
    out.add_face({fv[k], fv[(k + 2) % 4], fv[(k + 3) % 4]}, poly.face_group[f]);
  }
  return out;
}

// Whether some parity of the unknown edges (sides of quads only) makes every face even, by
// trying them all.
bool parity_exists(const Assembly& a, const surface::EdgeParity& p) {
  std::vector<std::size_t> unknown;
  std::vector<char> forced(p.edges.size(), 0);
  const auto edge = [&](std::uint32_t u, std::uint32_t v) {
    return static_cast<std::size_t>(
        std::lower_bound(p.edges.begin(), p.edges.end(), std::make_pair(std::min(u, v), std::max(u, v))) - p.edges.begin());
  };
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    if (fv.size() == 4) continue;
    for (std::size_t i = 0; i < fv.size(); ++i) forced[edge(fv[i], fv[(i + 1) % fv.size()])] = 1;
  }
  for (std::size_t e = 0; e < p.edges.size(); ++e) {
    if (!forced[e]) unknown.push_back(e);
  }
  REQUIRE(unknown.size() <= 20);
  std::vector<char> split = forced;
  for (std::uint32_t mask = 0; mask < (1u << unknown.size()); ++mask) {
    for (std::size_t k = 0; k < unknown.size(); ++k) split[unknown[k]] = (mask >> k) & 1;
    bool even = true;
    for (std::size_t f = 0; f < a.mesh.num_faces() && even; ++f) {
      const auto fv = a.mesh.face(f);
      std::size_t points = fv.size();
      for (std::size_t i = 0; i < fv.size(); ++i) points += split[edge(fv[i], fv[(i + 1) % fv.size()])];
      even = points % 2 == 0;
    }
    if (even) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("§3.3's GF(2) phase: every face even, one parity per edge; the split keeps interfaces shared and regions closed") {
  std::size_t solved = 0, brute = 0, fewer = 0, evens = 0, as_four = 0;
  for (std::uint32_t trial = 0; trial < 60; ++trial) {
    const std::vector<std::vector<std::array<int, 3>>> layouts = {
        {{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 1, 1}}};
    const int n = trial < 20 ? 1 : 2;
    const Assembly a = test::oriented(with_triangles(test::cube_assembly(layouts[trial % 3], n), trial, 10 + trial % 40));
    const surface::EdgeParity p = surface::solve_edge_parity(a);
    if (n == 1 && trial % 3 == 0) {  // two cubes of one quad a side: few enough unknowns to try all
      CHECK(p.solved == parity_exists(a, p));
      ++brute;
    }
    if (!p.solved) continue;
    ++solved;
    // Every face even: its corners and its split sides.
    for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
      const auto fv = a.mesh.face(f);
      std::size_t points = fv.size();
      for (std::size_t i = 0; i < fv.size(); ++i) {
        const auto key = std::make_pair(std::min(fv[i], fv[(i + 1) % fv.size()]), std::max(fv[i], fv[(i + 1) % fv.size()]));
        points += p.split[static_cast<std::size_t>(std::lower_bound(p.edges.begin(), p.edges.end(), key) - p.edges.begin())];
      }
      CHECK(points % 2 == 0);
    }
    surface::ParitySplitStats st;
    const Assembly q = surface::split_by_parity(a, p, &st);
    for (std::size_t f = 0; f < q.mesh.num_faces(); ++f) CHECK(q.mesh.face(f).size() == 4);
    for (std::size_t r = 0; r < q.regions.size(); ++r) {
      const RegionSurface s = region_surface(q, r);
      s.mesh.validate();
      CHECK(check_topology(s.mesh).euler == 2);
    }
    std::vector<int> uses(q.mesh.num_faces(), 0);
    for (const AssemblyRegion& reg : q.regions) {
      for (std::uint32_t f : reg.faces) ++uses[f];
    }
    for (std::size_t f = 0; f < uses.size(); ++f) CHECK(uses[f] == (q.face_side[f][1] >= 0 ? 2 : 1));
    CHECK(q.interface_faces() <= surface::split_polygons(a).interface_faces());
    CHECK(q.mesh.num_faces() <= surface::split_polygons(a).mesh.num_faces());  // never more quads than splitting all
    fewer += q.mesh.num_faces() < surface::split_polygons(a).mesh.num_faces() ? 1 : 0;
    CHECK(st.quads_kept + st.quads_in_two + st.quads_in_three + st.quads_in_three_as_four + st.quads_in_four + st.polygons ==
          a.mesh.num_faces());
    bool even = true;
    for (const AssemblyRegion& reg : q.regions) even = even && reg.faces.size() % 2 == 0;
    evens += even ? 1 : 0;
    as_four += st.quads_in_three_as_four;
  }
  CHECK(brute >= 5);
  CHECK(solved >= 40);
  CHECK(fewer >= solved * 3 / 4);
  CHECK(evens == solved);  // the corner quads made every region even
  CHECK(as_four > 0);
  MESSAGE("parity solved " << solved << " of 60, fewer quads than splitting all in " << fewer << "; brute-force checked "
                           << brute);
}
