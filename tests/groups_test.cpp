// Face groups from input to output (issue "Fit the tools people use"): the input's group names
// on every surface file, the boundary quads in those groups and a volume per component in the
// hex files, and the group of every quad the surface stage makes.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/shapes.h"
#include "io/hex_io.h"
#include "io/job.h"
#include "io/obj.h"
#include "io/run_job.h"
#include "io/surface_io.h"
#include "job_helpers.h"

using namespace hexcycle;
using namespace hexcycle::test;

TEST_CASE("face groups end to end: named in the surfaces, boundary quads and volumes of every hex file") {
  const fs::path dir = fresh_dir("groups");
  PolyMesh box = box_surface(2, 2, 2);  // groups xmin … zmax
  io::write_obj((dir / "box.obj").string(), box);
  const std::string text =
      "{\"components\": [{\"name\": \"a\", \"file\": \"box.obj\"}, {\"name\": \"b\", \"shape\": {\"type\": "
      "\"box\", \"cells\": [1, 1, 1]}}], \"output\": {\"directory\": \"" +
      (dir / "out").string() + "\", \"surface\": [\"obj\"], \"hex\": [\"msh\", \"mesh\"], \"pictures\": false}}";
  io::Job job = io::parse_job(text, (dir / "job.json").string());
  job.output.hex_file = (dir / "all.msh").string();
  job.output.surface_file = (dir / "all.obj").string();
  const io::RunResult r = io::run_job(job);
  REQUIRE(r.failed == 0);
  const std::vector<std::pair<int, std::string>> sides = {{1, "xmin"}, {2, "xmax"}, {3, "ymin"},
                                                          {4, "ymax"}, {5, "zmin"}, {6, "zmax"}};
  // Per component: the input's groups on the surface and on the boundary quads (same tags), the
  // hexes one volume named after the component.
  const PolyMesh surface = io::read_surface((dir / "out" / "a.surface.obj").string());
  CHECK(surface.group_names == sides);
  for (const std::string ext : {"msh", "mesh"}) {
    io::HexBoundary boundary;
    const hex::HexMesh m = io::read_hex_mesh((dir / "out" / ("a.hex." + ext)).string(), &boundary);
    CHECK(boundary.quads.size() == surface.num_faces());
    for (int g = 1; g <= 6; ++g) {
      CHECK(std::count(boundary.quad_group.begin(), boundary.quad_group.end(), g) ==
            std::count(surface.face_group.begin(), surface.face_group.end(), g));
    }
    if (ext == "msh") {
      CHECK(boundary.group_names == sides);
      REQUIRE(m.group_names.size() == 1);
      CHECK(m.group_names[0].second == "a");
    }
  }
  // All components in one file: COMPONENT/GROUP names, one tag each, a volume per component.
  io::HexBoundary boundary;
  const hex::HexMesh all = io::read_hex_mesh((dir / "all.msh").string(), &boundary);
  CHECK(boundary.group_names.size() == 12);
  std::set<int> tags;
  for (const auto& [tag, name] : boundary.group_names) tags.insert(tag);
  CHECK(tags.size() == 12);
  CHECK(std::find(boundary.group_names.begin(), boundary.group_names.end(), std::make_pair(1, std::string("a/xmin"))) !=
        boundary.group_names.end());
  bool b_zmax = false;
  for (const auto& gn : boundary.group_names) b_zmax = b_zmax || gn.second == "b/zmax";
  CHECK(b_zmax);
  CHECK(all.group_names == std::vector<std::pair<int, std::string>>{{1, "a"}, {2, "b"}});
  const std::string obj = slurp(dir / "all.obj");  // (the two boxes overlap: not read back as one surface)
  CHECK(obj.find("\ng a/xmin\n") != std::string::npos);
  CHECK(obj.find("\ng b/zmax\n") != std::string::npos);
}

TEST_CASE("face groups end to end: a refined quad and a quadrangulated triangle keep the group of the face they lie on") {
  const fs::path dir = fresh_dir("groups_refined");
  // The box [0,1]³ with its sides as groups xmin … zmax, once as quads, once as triangles.
  const PolyMesh quads = box_surface(2, 2, 2);
  PolyMesh tris;
  tris.points = quads.points;
  tris.group_names = quads.group_names;
  for (std::size_t f = 0; f < quads.num_faces(); ++f) {
    const auto v = quads.face(f);
    tris.add_face({v[0], v[1], v[2]}, quads.face_group[f]);
    tris.add_face({v[0], v[2], v[3]}, quads.face_group[f]);
  }
  for (const auto& [name, input] : {std::make_pair("quads", quads), std::make_pair("tris", tris)}) {
    io::write_obj((dir / (std::string(name) + ".obj")).string(), input);
    const io::Job job = io::parse_job("{\"components\": [{\"name\": \"c\", \"file\": \"" + std::string(name) +
                                          ".obj\"}], \"density\": {\"type\": \"uniform\", \"size\": 0.2},"
                                          " \"stages\": {\"hex\": {\"enabled\": false}}, \"output\": {\"directory\": \"" +
                                          (dir / name).string() + "\", \"surface\": [\"obj\"], \"pictures\": false}}",
                                      (dir / "job.json").string());
    REQUIRE(io::run_job(job).failed == 0);
    const PolyMesh out = io::read_surface((dir / name / "c.surface.obj").string());
    CHECK(out.num_faces() > 4 * quads.num_faces());
    CHECK(out.group_names == quads.group_names);
    for (std::size_t f = 0; f < out.num_faces(); ++f) {
      const int g = out.face_group[f];  // 1 xmin, 2 xmax, 3 ymin, 4 ymax, 5 zmin, 6 zmax
      REQUIRE(g >= 1);
      REQUIRE(g <= 6);
      for (std::uint32_t p : out.face(f)) CHECK(std::abs(out.points[p][(g - 1) / 2] - ((g - 1) % 2)) < 1e-9);
    }
  }
}
