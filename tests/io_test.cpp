#include <doctest/doctest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "io/hex_io.h"
#include "io/model.h"
#include "io/msh.h"
#include "io/obj.h"
#include "io/off.h"
#include "io/ply.h"
#include "io/stl.h"
#include "io/surface_io.h"
#include "io/vtk_legacy.h"

using namespace hexcycle;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/io/";

// A fresh directory for the files of one test, removed afterwards.
struct TempDir {
  fs::path dir;
  TempDir() {
    static int counter = 0;
    dir = fs::temp_directory_path() / ("hexcycle_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Golden files are compared byte for byte; HEXCYCLE_UPDATE_GOLDEN=1 rewrites them (then check
// them by eye and commit).
void check_golden(const std::string& written, const std::string& golden) {
  if (std::getenv("HEXCYCLE_UPDATE_GOLDEN")) fs::copy_file(written, golden, fs::copy_options::overwrite_existing);
  CHECK(read_file(written) == read_file(golden));
}

// Runs f, which must throw InputError naming `file`, `line` (when line != SIZE_MAX) and a
// problem containing `problem`.
void expect_input_error(const std::function<void()>& f, const std::string& file, std::size_t line, const std::string& problem) {
  bool thrown = false;
  try {
    f();
  } catch (const InputError& e) {
    thrown = true;
    const std::string msg = e.what();
    INFO("message: " << msg);
    CHECK(e.file() == file);
    if (line != SIZE_MAX) CHECK(e.line() == line);
    CHECK(e.problem().find(problem) != std::string::npos);
    CHECK(std::string(e.what()).find(file) == 0);
  }
  CHECK_MESSAGE(thrown, "expected an InputError about: " << problem);
}

void expect_surface_error(const std::string& file, std::size_t line, const std::string& problem) {
  expect_input_error([&] { (void)io::read_surface(file); }, file, line, problem);
}

void check_same(const PolyMesh& a, const PolyMesh& b, bool groups) {
  REQUIRE(a.points.size() == b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) CHECK(a.points[i] == b.points[i]);
  CHECK(a.face_start == b.face_start);
  CHECK(a.face_verts == b.face_verts);
  if (groups) CHECK(a.face_group == b.face_group);
}

// Box with groups plus a mixed mesh: a cube whose top is split into a triangle fan around a
// new centre vertex and whose bottom is a single pentagon-free quad; coordinates with
// awkward decimals.
PolyMesh mixed_mesh() {
  PolyMesh m = box_surface(1, 1, 1, 0.1, 1.0 / 3.0, 1e-7);
  // Replace the +z face (group 6) by 4 triangles around its centre.
  PolyMesh out;
  out.points = m.points;
  out.group_names = m.group_names;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto fv = m.face(f);
    if (m.face_group[f] != 6) {
      out.add_face(fv, m.face_group[f]);
      continue;
    }
    Vec3 c{};
    for (std::uint32_t v : fv) c += m.points[v] * 0.25;
    const auto ci = static_cast<std::uint32_t>(out.points.size());
    out.points.push_back(c);
    for (std::size_t i = 0; i < 4; ++i) out.add_face({fv[i], fv[(i + 1) % 4], ci}, 6);
  }
  return out;
}

// A hexagonal prism surface: two hexagons and six quads (polygons of 6 sides).
PolyMesh hex_prism() {
  PolyMesh m;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 6; ++i) m.points.push_back({std::cos(i * M_PI / 3), std::sin(i * M_PI / 3), static_cast<double>(k)});
  m.add_face({5, 4, 3, 2, 1, 0}, 1);
  m.add_face({6, 7, 8, 9, 10, 11}, 2);
  for (std::uint32_t i = 0; i < 6; ++i) m.add_face({i, (i + 1) % 6, 6 + (i + 1) % 6, 6 + i}, 3);
  return m;
}

}  // namespace

TEST_CASE("surface round trips: write -> read gives the same points, faces and groups") {
  TempDir tmp;
  const PolyMesh box = box_surface(2, 3, 1, 2.5, 1.0 / 7.0, 3);
  const PolyMesh cyl = o_grid_cylinder(2, 1, 3);
  const PolyMesh mixed = mixed_mesh();
  const PolyMesh prism = hex_prism();
  for (const std::string ext : {".obj", ".vtk", ".off", ".msh"}) {
    CAPTURE(ext);
    for (const PolyMesh* m : {&box, &cyl, &mixed, &prism}) {
      if (ext == ".msh" && m == &prism) continue;  // MSH has no hexagons (tested below)
      const std::string p = tmp.path("m" + ext);
      io::write_surface(p, *m);
      const PolyMesh back = io::read_surface(p);
      check_same(*m, back, ext != ".off");
      if (ext == ".off") {
        for (int g : back.face_group) CHECK(g == 0);
      }
      if (ext == ".msh") CHECK(back.group_names == m->group_names);
      // The written file loads as a closed model.
      const io::LoadedModel model = io::load_model_file("m", p, {});
      CHECK(model.components.size() == 1);
      CHECK(model.stats.faces == m->num_faces());
    }
  }
  expect_input_error([&] { io::write_surface(tmp.path("p.msh"), prism); }, tmp.path("p.msh"), 0, "6 sides");
  expect_input_error([&] { io::write_surface(tmp.path("p.stl"), prism); }, tmp.path("p.stl"), 0, "unknown surface output format");
  CHECK(!fs::exists(tmp.path("p.msh")));
}

TEST_CASE("surface golden files: our writers' output is stable and reads back") {
  TempDir tmp;
  PolyMesh box = box_surface(1, 1, 1);
  for (const std::string ext : {".vtk", ".off", ".msh", ".obj"}) {
    CAPTURE(ext);
    const std::string golden = kData + "box_1x1x1" + ext;
    const std::string p = tmp.path("box" + ext);
    io::write_surface(p, box);
    check_golden(p, golden);
    check_same(io::read_surface(golden), box, ext != ".off");
  }
}

TEST_CASE("OFF reader: header variants, comments, colours") {
  TempDir tmp;
  const std::string off = tmp.write("a.off",
                                    "# a comment\nCOFF 4 4 6\n"
                                    "0 0 0 255 0 0 255\n1 0 0 0 255 0 255 # colour\n0 1 0 1 1 1 1\n0 0 1 1 1 1 1\n"
                                    "\n3 0 2 1\n3 0 1 3 0.5 0.5 0.5\n3 0 3 2\n3 1 2 3\n");
  const PolyMesh m = io::read_surface(off);
  CHECK(m.points.size() == 4);
  CHECK(m.num_faces() == 4);
  CHECK(m.face_line[0] == 8);
  CHECK(m.points[1] == Vec3{1, 0, 0});
  const io::LoadedModel model = io::load_model_file("t", off, {});
  CHECK(model.components.size() == 1);
  // Counts on their own line.
  const std::string off2 = tmp.write("b.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  CHECK(io::read_surface(off2).num_faces() == 4);
}

TEST_CASE("OFF reader: bad input names the file, the line and the problem") {
  TempDir tmp;
  const std::string tet = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_surface_error(tmp.write("h.off", "PLY\n"), 1, "not an OFF file");
  expect_surface_error(tmp.write("b.off", "OFF BINARY\n"), 1, "binary OFF");
  expect_surface_error(tmp.write("4.off", "4OFF\n"), 1, "homogeneous");
  expect_surface_error(tmp.write("t.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1"), 8,
                       "unexpected end of file (expected face vertex index)");
  expect_surface_error(tmp.write("t2.off", "OFF\n4 5 0\n" + tet), 10, "file ends after 4 of the 5 faces");
  expect_surface_error(tmp.write("t3.off", "OFF\n5 4 0\n" + tet), 10, "file ends after 3 of the 4 faces");
  expect_surface_error(tmp.write("c.off", "OFF\n4 3 0\n" + tet), 10, "unexpected data after the 3 faces");
  expect_surface_error(tmp.write("i.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 4\n3 0 3 2\n3 1 2 3\n"), 8,
                       "refers to vertex 4");
  expect_surface_error(tmp.write("n.off", "OFF\n4 4 0\n0 0 0\nnan 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"), 4,
                       "NaN or infinite");
  expect_surface_error(tmp.write("x.off", "OFF\n4 4 0\n0 0 0\n1 0 zero\n"), 4, "expected vertex z coordinate, found 'zero'");
  expect_surface_error(tmp.write("k.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n2 0 2\n"), 7, "a face needs at least 3");
  expect_surface_error(tmp.write("e.off", ""), 1, "empty file");
}

TEST_CASE("MSH 2.2 reader: physical tags, names, elements repeated per physical group, sparse node tags") {
  TempDir tmp;
  // A tetrahedron surface: 4 triangles, physical 10 ("bottom") on one, 20 on the others; the
  // bottom triangle also in physical 30 (so Gmsh writes it twice, here reversed as Gmsh writes
  // the copy of a group with a negative tag); line and point elements.
  const std::string msh = tmp.write("t.msh",
                                    "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
                                    "$PhysicalNames\n2\n2 10 \"bottom face\"\n2 20 \"sides\"\n$EndPhysicalNames\n"
                                    "$Comments\nanything here\n$EndComments\n"
                                    "$Nodes\n4\n7 0 0 0\n3 1 0 0\n100 0 1 0\n5 0 0 1\n$EndNodes\n"
                                    "$Elements\n7\n"
                                    "1 15 2 0 1 7\n"
                                    "2 1 2 0 1 7 3\n"
                                    "3 2 2 10 1 7 100 3\n"
                                    "4 2 2 30 1 7 3 100\n"
                                    "5 2 2 20 2 7 3 5\n"
                                    "6 2 2 20 2 7 5 100\n"
                                    "7 2 2 20 2 3 100 5\n"
                                    "$EndElements\n");
  const PolyMesh m = io::read_surface(msh);
  CHECK(m.points.size() == 4);
  // The repeated element is a face in each of its groups, as written (an assembly's shared face).
  REQUIRE(m.num_faces() == 5);
  CHECK(m.face_group == std::vector<int>{10, 30, 20, 20, 20});
  CHECK(m.face_line == std::vector<std::uint32_t>{23, 24, 25, 26, 27});
  CHECK(std::vector<std::uint32_t>(m.face(0).begin(), m.face(0).end()) == std::vector<std::uint32_t>{0, 2, 1});
  CHECK(std::vector<std::uint32_t>(m.face(1).begin(), m.face(1).end()) == std::vector<std::uint32_t>{0, 1, 2});
  REQUIRE(m.group_names.size() == 2);
  CHECK(m.group_names[0] == std::pair<int, std::string>{10, "bottom face"});
  CHECK(m.group_names[1] == std::pair<int, std::string>{20, "sides"});
  // Without physical groups the elementary entity is the group.
  const std::string e =
      tmp.write("e.msh",
                "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n"
                "$Elements\n4\n1 2 2 0 4 1 3 2\n2 2 2 0 5 1 2 4\n3 2 2 0 5 1 4 3\n4 2 2 0 5 2 3 4\n$EndElements\n");
  CHECK(io::read_surface(e).face_group == std::vector<int>{4, 5, 5, 5});
  CHECK(io::load_model_file("t", e, {}).components.size() == 1);
}

TEST_CASE("MSH 4.1 reader: entities map to physical tags, one face per tag; entity tags when there are none") {
  TempDir tmp;
  const std::string head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::string nodes = "$Nodes\n2 4 1 40\n2 1 0 2\n10\n20\n0 0 0\n1 0 0\n2 2 1 2\n30\n40\n0 1 0 0 0\n0 0 1 0 0\n$EndNodes\n";
  const std::string elements =
      "$Elements\n3 5 1 5\n1 1 1 1\n1 10 20\n2 1 2 1\n2 10 30 20\n2 2 2 3\n3 10 20 40\n4 10 40 30\n5 20 30 40\n$EndElements\n";
  const std::string ent = "$Entities\n0 1 2 0\n1 0 0 0 1 0 0 1 5 0\n1 0 0 0 1 1 0 1 7 0\n2 0 0 0 1 1 1 2 8 9 0\n$EndEntities\n";
  const std::string names = "$PhysicalNames\n1\n2 8 \"eight\"\n$EndPhysicalNames\n";
  const std::string with = tmp.write("w.msh", head + names + ent + nodes + elements);
  const PolyMesh m = io::read_surface(with);
  CHECK(m.points.size() == 4);
  // Surface 2 is in physicals 8 and 9: each of its elements is a face of each, on the same line.
  CHECK(m.face_group == std::vector<int>{7, 8, 9, 8, 9, 8, 9});
  CHECK(m.face_line == std::vector<std::uint32_t>{32, 34, 34, 35, 35, 36, 36});
  for (std::size_t f = 1; f < 7; f += 2) CHECK(std::ranges::equal(m.face(f), m.face(f + 1)));
  CHECK(m.group_names == std::vector<std::pair<int, std::string>>{{8, "eight"}});
  // A negative physical tag: the group of the reversed surface (its first vertex kept).
  std::string flipped_ent = ent;
  flipped_ent.replace(flipped_ent.find(" 2 8 9 0"), 8, " 2 8 -9 0");
  const PolyMesh r = io::read_surface(tmp.write("r.msh", head + names + flipped_ent + nodes + elements));
  CHECK(r.face_group == m.face_group);
  CHECK(r.face_line == m.face_line);
  for (std::size_t f = 1; f < 7; f += 2) {
    CHECK(std::ranges::equal(r.face(f), m.face(f)));
    CHECK(std::vector<std::uint32_t>(r.face(f + 1).begin(), r.face(f + 1).end()) ==
          std::vector<std::uint32_t>{m.face(f)[0], m.face(f)[2], m.face(f)[1]});
  }
  const std::string without = tmp.write("wo.msh", head + nodes + elements);
  CHECK(io::read_surface(without).face_group == std::vector<int>{1, 2, 2, 2});
  CHECK(io::load_model_file("t", without, {}).components.size() == 1);
}

TEST_CASE("MSH reader: bad input names the file, the line and the problem") {
  TempDir tmp;
  const std::string head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::string nodes = "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n";
  const std::string tris = "1 1 3 2\n2 1 2 4\n3 1 4 3\n4 2 3 4\n";
  auto elements = [&](const std::string& body, int n = 4) {
    return "$Elements\n1 " + std::to_string(n) + " 1 " + std::to_string(n) + "\n2 1 2 " + std::to_string(n) + "\n" + body +
           "$EndElements\n";
  };
  // Binary, real Gmsh layout: the format line then a binary int; errors in binary data name the byte.
  std::string bin = "$MeshFormat\n4.1 1 8\n";
  bin += std::string("\x01\x00\x00\x00", 4) + "\n$EndMeshFormat\n$Nodes\n" + std::string("\x01\x00", 2);
  expect_surface_error(tmp.write("bin.msh", bin), 0, "at byte 47: file ends inside the number of node blocks");
  expect_surface_error(
      tmp.write("bin1.msh", "$MeshFormat\n4.1 1 8\n" + std::string("\x02\x00\x00\x00", 4) + "\n$EndMeshFormat\n"), 0,
      "at byte 20: expected the integer 1 (the byte order)");
  expect_surface_error(tmp.write("v40.msh", "$MeshFormat\n4 0 8\n$EndMeshFormat\n"), 2, "MSH version 4 is not supported");
  expect_surface_error(tmp.write("v1.msh", "$NOD\n1\n1 0 0 0\n$ENDNOD\n"), 1, "MSH version 1");
  expect_surface_error(tmp.write("no.msh", "hello\n"), 1, "not a Gmsh MSH file");
  expect_surface_error(tmp.write("trunc.msh", head + "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n"), 12,
                       "file ends inside a node block");
  expect_surface_error(
      tmp.write("count.msh", head + "$Nodes\n1 5 1 5\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n"), 15,
      "hold 4 nodes but the $Nodes header announced 5");
  expect_surface_error(tmp.write("ecount.msh", head + nodes + elements(tris, 5)), 23,
                       "expected an element tag, found '$EndElements' (wrong element count?)");
  expect_surface_error(tmp.write("ecount2.msh", head + nodes + "$Elements\n1 3 1 3\n2 1 2 3\n" + tris + "$EndElements\n"), 22,
                       "expected $EndElements, found '4 2 3 4' (wrong element count?)");
  expect_surface_error(tmp.write("idx.msh", head + nodes + elements("1 1 3 2\n2 1 2 9\n3 1 4 3\n4 2 3 4\n")), 20,
                       "refers to node 9, which is not in $Nodes");
  expect_surface_error(
      tmp.write("nan.msh",
                head + "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 inf 0\n0 1 0\n0 0 1\n$EndNodes\n" + elements(tris)),
      12, "NaN or infinite");
  expect_surface_error(tmp.write("short.msh", head + nodes + elements("1 1 3 2\n2 1 2\n3 1 4 3\n4 2 3 4\n")), 20,
                       "line ends early");
  expect_surface_error(tmp.write("long.msh", head + nodes + elements("1 1 3 2 4\n2 1 2 4\n3 1 4 3\n4 2 3 4\n")), 19,
                       "too many nodes");
  expect_surface_error(
      tmp.write("dup.msh",
                head + "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n2\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n" + elements(tris)),
      13, "node tag 2 is defined twice");
  const std::string vol = "$Elements\n2 5 1 5\n2 1 2 4\n" + tris + "3 1 4 1\n5 1 2 3 4\n$EndElements\n";
  expect_surface_error(tmp.write("vol.msh", head + nodes + vol), 24,
                       "1 volume elements; a surface file may only hold triangles and quads");
  expect_surface_error(tmp.write("q.msh", head + nodes + "$Elements\n1 1 1 1\n2 1 9 1\n1 1 2 3 4 1 2\n$EndElements\n"), 19,
                       "6-node triangle) is not supported in a surface");
  expect_surface_error(tmp.write("none.msh", head + nodes + "$Elements\n0 0 0 0\n$EndElements\n"), 0, "no surface elements");
  expect_surface_error(
      tmp.write("unused.msh", head + "$Nodes\n1 5 1 5\n2 1 0 5\n1\n2\n3\n4\n5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n5 5 5\n$EndNodes\n" +
                                  elements(tris)),
      16, "node 5 is used by no triangle or quad (unused vertex)");
  expect_surface_error(tmp.write("noend.msh", head + "$Comments\nblah\n"), 4, "has no $EndComments");
  expect_surface_error(tmp.write("order.msh", head + elements(tris) + nodes), 4, "$Elements comes before $Nodes");
}

TEST_CASE("VTK reader: POLYDATA classic and 5.1 layouts, UNSTRUCTURED_GRID, strips, pixels, attributes") {
  TempDir tmp;
  const std::string pts = "POINTS 4 float\n0 0 0 1 0 0\n0 1 0\n0 0 1\n";
  const std::string classic = tmp.write("c.vtk", "# vtk DataFile Version 4.2\ntet\nASCII\nDATASET POLYDATA\n" + pts +
                                                     "VERTICES 1 2\n1 0\nPOLYGONS 4 16\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"
                                                     "POINT_DATA 4\nNORMALS n float\n0 0 1 0 0 1 0 0 1 0 0 1\n"
                                                     "CELL_DATA 5\nSCALARS q float 1\nLOOKUP_TABLE default\n9 9 9 9 9\n"
                                                     "FIELD FieldData 1\ngmsh:physical 1 5 int\n0 4 4 4 5\n");
  PolyMesh m = io::read_surface(classic);
  CHECK(m.num_faces() == 4);
  CHECK(m.face_group == std::vector<int>{4, 4, 4, 5});
  CHECK(m.face_line == std::vector<std::uint32_t>{12, 13, 14, 15});
  CHECK(io::load_model_file("t", classic, {}).components.size() == 1);
  const std::string v51 = tmp.write(
      "n.vtk", "# vtk DataFile Version 5.1\ntet\nASCII\nDATASET POLYDATA\n" + pts +
                   "METADATA\nINFORMATION 0\n\n"
                   "POLYGONS 5 12\nOFFSETS vtktypeint64\n0 3 6 9 12\nCONNECTIVITY vtktypeint64\n0 2 1\n0 1 3\n0 3 2\n1 2 3\n"
                   "CELL_DATA 4\nSCALARS group int\nLOOKUP_TABLE default\n1 2 3 4\n");
  m = io::read_surface(v51);
  CHECK(m.face_group == std::vector<int>{1, 2, 3, 4});
  CHECK(m.face_line == std::vector<std::uint32_t>{16, 17, 18, 19});
  CHECK(std::vector<std::uint32_t>(m.face(3).begin(), m.face(3).end()) == std::vector<std::uint32_t>{1, 2, 3});
  // UNSTRUCTURED_GRID: a cube as 4 quads, 1 pixel and 2 triangles (the top split), plus a line.
  const std::string ug = tmp.write("u.vtk",
                                   "# vtk DataFile Version 3.0\ncube\nASCII\n\nDATASET UNSTRUCTURED_GRID\n"
                                   "POINTS 8 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                   "CELLS 8 36\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n4 0 3 1 2\n3 4 5 6\n3 4 6 7\n2 0 6\n"
                                   "CELL_TYPES 8\n9 9 9 9 8 5 5 3\n");
  m = io::read_surface(ug);
  REQUIRE(m.num_faces() == 7);
  CHECK(std::vector<std::uint32_t>(m.face(4).begin(), m.face(4).end()) == std::vector<std::uint32_t>{0, 3, 2, 1});
  CHECK(io::load_model_file("t", ug, {}).components.size() == 1);
  // Triangle strip: the cube's sides as one strip, top and bottom as quads.
  const std::string strip = tmp.write("s.vtk",
                                      "# vtk DataFile Version 3.0\ncube\nASCII\nDATASET POLYDATA\n"
                                      "POINTS 8 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                      "POLYGONS 2 10\n4 0 3 2 1\n4 4 5 6 7\nTRIANGLE_STRIPS 1 11\n10 4 0 5 1 6 2 7 3 4 0\n");
  m = io::read_surface(strip);
  CHECK(m.num_faces() == 10);
  const io::LoadedModel sm = io::load_model_file("t", strip, {.fix_orientation = false, .groups = {}});
  CHECK(sm.stats.faces_flipped_for_consistency == 0);
  CHECK(sm.stats.components_flipped_outward == 0);
}

TEST_CASE("VTK reader: bad input names the file, the line and the problem") {
  TempDir tmp;
  const std::string head = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n";
  const std::string pts = "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string polys = "POLYGONS 4 16\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_surface_error(
      tmp.write("bin.vtk", "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 2 float\n" + std::string(9, '\0')), 0,
      "at byte 76: file ends inside a point coordinate");
  expect_surface_error(tmp.write("not.vtk", "hello\n"), 1, "not a legacy VTK file");
  expect_surface_error(tmp.write("sg.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_GRID\n"), 4,
                       "STRUCTURED_GRID is not supported");
  expect_surface_error(tmp.write("trunc.vtk", head + pts + "POLYGONS 4 16\n3 0 2 1\n3 0 1 3\n"), 12,
                       "file ends after 2 of the 4 cells");
  expect_surface_error(tmp.write("size.vtk", head + pts + "POLYGONS 4 17\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"), 14,
                       "announced a list size of 17 but its cells hold 16");
  expect_surface_error(tmp.write("ptrunc.vtk", head + "POINTS 5 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + polys), 10,
                       "expected a point coordinate, found 'POLYGONS'");
  expect_surface_error(tmp.write("idx.vtk", head + pts + "POLYGONS 4 16\n3 0 2 1\n3 0 1 3\n3 0 4 2\n3 1 2 3\n"), 13,
                       "point index 4 is out of range: there are 4 points");
  expect_surface_error(tmp.write("nan.vtk", head + "POINTS 4 double\n0 0 0\n1 0 0\n0 nan 0\n0 0 1\n" + polys), 8,
                       "NaN or infinite");
  expect_surface_error(tmp.write("kw.vtk", head + pts + polys + "COLORS 4\n"), 15, "unknown or unsupported VTK keyword 'COLORS'");
  expect_surface_error(tmp.write("cd.vtk", head + pts + polys + "CELL_DATA 3\n"), 15,
                       "CELL_DATA announces 3 values but there are 4 cells");
  const std::string ug = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n" + pts;
  expect_surface_error(tmp.write("vol.vtk", ug + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"), 11,
                       "is a tetrahedron (10), a volume cell");
  expect_surface_error(tmp.write("q.vtk", ug + "CELLS 1 7\n6 0 1 2 3 0 1\nCELL_TYPES 1\n22\n"), 11,
                       "quadratic triangle (22), which is not supported");
  expect_surface_error(tmp.write("n.vtk", ug + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n5\n"), 11,
                       "cell 0 has 4 points but a triangle (5) has 3");
  expect_surface_error(tmp.write("ct.vtk", ug + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 2\n9 9\n"), 12,
                       "CELL_TYPES announces 2 cells but CELLS has 1");
  expect_surface_error(
      tmp.write("off.vtk", "# vtk DataFile Version 5.1\nt\nASCII\nDATASET POLYDATA\n" + pts +
                               "POLYGONS 3 6\nOFFSETS vtktypeint64\n0 4 3\nCONNECTIVITY vtktypeint64\n0 1 2 0 1 3\n"),
      12, "offset 3 is invalid");
}

TEST_CASE("bad surfaces of DESIGN.md's list are reported with file, line and problem, in every format") {
  TempDir tmp;
  // Each bad surface is written as OBJ, VTK and MSH (OFF cannot hold groups, else the same).
  struct Case {
    std::string name;
    PolyMesh mesh;
    std::string problem;
    bool strict = false;  // needs fix_orientation = false
  };
  std::vector<Case> cases;
  {
    PolyMesh open = box_surface(1, 1, 1);
    PolyMesh m;
    m.points = open.points;
    for (std::size_t f = 0; f + 1 < open.num_faces(); ++f) m.add_face(open.face(f), open.face_group[f]);
    // Drop the unused points? All 8 corners are still used by the 5 remaining faces.
    cases.push_back({"open", m, "the surface is open"});
  }
  {
    PolyMesh m = box_surface(1, 1, 1);
    // A fin: an extra quad on the edge between two box faces makes it non-manifold.
    const auto f0 = m.face(0);
    const std::uint32_t a = f0[0], b = f0[1];
    const auto n = static_cast<std::uint32_t>(m.points.size());
    m.points.push_back(m.points[a] * 0.5 + m.points[b] * 0.5 + Vec3{-3, -3, -3});
    m.points.push_back(m.points[a] * 0.5 + m.points[b] * 0.5 + Vec3{-3, -4, -3});
    m.add_face({a, b, n, n + 1}, 1);
    cases.push_back({"fin", m, "non-manifold edge"});
  }
  {
    PolyMesh m = box_surface(1, 1, 1);
    m.flip_face(2);
    cases.push_back({"flipped", m, "inconsistent orientation", true});
  }
  {
    PolyMesh m = box_surface(1, 1, 1);
    m.points.push_back({5, 5, 5});
    cases.push_back({"unused", m, "unused vertex"});
  }
  {
    PolyMesh m = box_surface(1, 1, 1);
    m.points.push_back(m.points[0]);
    m.add_face({static_cast<std::uint32_t>(m.points.size() - 1), 1, 2}, 0);  // uses the copy so it is not unused
    cases.push_back({"duplicate", m, "duplicated vertex"});
  }
  for (const Case& c : cases) {
    for (const std::string ext : {".obj", ".vtk", ".msh", ".off"}) {
      CAPTURE(c.name);
      CAPTURE(ext);
      const std::string p = tmp.path(c.name + ext);
      io::write_surface(p, c.mesh);
      io::LoadOptions opt;
      opt.fix_orientation = !c.strict;
      expect_input_error([&] { (void)io::load_model_file("m", p, opt); }, p, SIZE_MAX, c.problem);
    }
  }
  // The line of a face-level problem is the face's line in the file.
  const std::string p = tmp.path("flipped.vtk");
  try {
    io::LoadOptions opt;
    opt.fix_orientation = false;
    (void)io::load_model_file("m", p, opt);
  } catch (const InputError& e) {
    CHECK(e.line() >= 14);  // a POLYGONS line: points end at line 13
    CHECK(e.line() <= 19);
  }
}

TEST_CASE("the hexcycle binary exits with 2 and names the file and line on bad surfaces") {
  TempDir tmp;
  struct Run {
    std::string file;
    std::string expect;
  };
  const std::string nan_off =
      tmp.write("nan.off", "OFF\n4 4 0\n0 0 0\n1 nan 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  const std::string bin_msh =
      tmp.write("bin.msh", "$MeshFormat\n4.1 1 8\n" + std::string("\x01\x00\x00\x00", 4) + "\n$EndMeshFormat\n$Nodes\n");
  PolyMesh tri;
  tri.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tri.add_face({0, 2, 1}, 1);
  tri.add_face({0, 1, 3}, 1);
  tri.add_face({0, 3, 2}, 1);
  tri.add_face({1, 2, 3}, 1);
  const std::string tri_vtk = tmp.path("tri.vtk");
  io::write_surface(tri_vtk, tri);
  PolyMesh open = box_surface(1, 1, 1);
  PolyMesh o;
  o.points = open.points;
  for (std::size_t f = 0; f + 1 < open.num_faces(); ++f) o.add_face(open.face(f), open.face_group[f]);
  const std::string open_msh = tmp.path("open.msh");
  io::write_surface(open_msh, o);
  const std::vector<Run> runs = {
      {nan_off, nan_off + ":4: vertex 1 has a coordinate that is NaN or infinite"},
      {bin_msh, bin_msh + ": at byte 47: file ends inside the number of node blocks"},
      {tri_vtk, tri_vtk + ":"},  // the non-quad message comes from the chords command
      {open_msh, open_msh + ":"},
  };
  for (const Run& r : runs) {
    CAPTURE(r.file);
    const std::string err = tmp.path("stderr.txt");
    const std::string cmd = std::string(HEXCYCLE_BINARY) + " chords '" + r.file + "' > /dev/null 2> '" + err + "'";
    const int status = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 2);
    const std::string text = read_file(err);
    INFO("stderr: " << text);
    CHECK(text.find(r.expect) != std::string::npos);
  }
  CHECK(read_file(tmp.path("stderr.txt")).find("free boundary edge") != std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Hex mesh formats.

namespace {

// An nx×ny×nz block of hexes in VTK order (positively oriented), groups by layer when asked.
hex::HexMesh hex_grid(int nx, int ny, int nz, bool groups) {
  hex::HexMesh m;
  auto id = [&](int i, int j, int k) { return static_cast<std::uint32_t>((k * (ny + 1) + j) * (nx + 1) + i); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.points.push_back({i * 0.1, j / 3.0, k * 1e-3 + 0.5});
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        m.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                           id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
        if (groups) m.hex_group.push_back(k + 1);
      }
  return m;
}

// The boundary quads of a hex grid, outward, group 1 on the bottom (z = min) and 2 elsewhere.
io::HexBoundary grid_boundary(const hex::HexMesh& m) {
  // Faces of a VTK hex, outward for positive orientation.
  static const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::map<std::array<std::uint32_t, 4>, std::pair<std::array<std::uint32_t, 4>, int>> count;
  std::map<std::array<std::uint32_t, 4>, int> seen;
  std::vector<std::array<std::uint32_t, 4>> order;
  for (const auto& h : m.hexes) {
    for (int f = 0; f < 6; ++f) {
      std::array<std::uint32_t, 4> q{h[faces[f][0]], h[faces[f][1]], h[faces[f][2]], h[faces[f][3]]};
      auto key = q;
      std::sort(key.begin(), key.end());
      if (++seen[key] == 1) {
        count[key] = {q, f == 0 ? 1 : 2};
        order.push_back(key);
      }
    }
  }
  io::HexBoundary b;
  for (const auto& key : order) {
    if (seen[key] != 1) continue;
    b.quads.push_back(count[key].first);
    b.quad_group.push_back(count[key].second);
  }
  return b;
}

void check_same_hex(const hex::HexMesh& a, const hex::HexMesh& b) {
  REQUIRE(a.points.size() == b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) CHECK(a.points[i] == b.points[i]);
  CHECK(a.hexes == b.hexes);
  CHECK(a.hex_group == b.hex_group);
}

// Every hex is positively oriented at corner 0 with edges (1-0), (3-0), (4-0).
bool positively_oriented(const hex::HexMesh& m) {
  for (const auto& h : m.hexes) {
    const Vec3 p = m.points[h[0]];
    if (dot(cross(m.points[h[1]] - p, m.points[h[3]] - p), m.points[h[4]] - p) <= 0) return false;
  }
  return true;
}

void expect_hex_error(const std::string& file, std::size_t line, const std::string& problem) {
  expect_input_error([&] { (void)io::read_hex_mesh(file); }, file, line, problem);
}

}  // namespace

TEST_CASE("hex round trips: write -> read gives the same points, hexes, groups and boundary") {
  TempDir tmp;
  const hex::HexMesh grouped = hex_grid(3, 2, 2, true);
  const hex::HexMesh plain = hex_grid(2, 1, 1, false);
  const io::HexBoundary boundary = grid_boundary(grouped);
  REQUIRE(boundary.quads.size() == 2 * (3 * 2 + 2 * 2 + 3 * 2));
  for (const std::string ext : {".vtk", ".vtu", ".msh", ".mesh"}) {
    CAPTURE(ext);
    for (const hex::HexMesh* m : {&grouped, &plain}) {
      const std::string p = tmp.path("h" + ext);
      io::write_hex_mesh(p, *m);
      const hex::HexMesh back = io::read_hex_mesh(p);
      check_same_hex(*m, back);
      CHECK(positively_oriented(back));
    }
    // With boundary quads: stored by .msh and .mesh, ignored by the others.
    const std::string p = tmp.path("b" + ext);
    io::write_hex_mesh(p, grouped, &boundary);
    io::HexBoundary got;
    check_same_hex(grouped, io::read_hex_mesh(p, &got));
    if (ext == ".msh" || ext == ".mesh") {
      CHECK(got.quads == boundary.quads);
      CHECK(got.quad_group == boundary.quad_group);
    } else {
      CHECK(got.quads.empty());
    }
  }
  expect_input_error([&] { io::write_hex_mesh(tmp.path("h.stl"), plain); }, tmp.path("h.stl"), 0,
                     "unknown hex mesh output format");
  hex::HexMesh bad = plain;
  bad.hexes[0][3] = 99;
  CHECK_THROWS_AS(io::write_hex_mesh(tmp.path("bad.vtk"), bad), std::logic_error);
  CHECK(!fs::exists(tmp.path("bad.vtk")));
}

TEST_CASE("hex golden files: our writers' output is stable and reads back positively oriented") {
  TempDir tmp;
  const hex::HexMesh m = hex_grid(2, 1, 1, true);
  const io::HexBoundary b = grid_boundary(m);
  for (const std::string ext : {".vtk", ".vtu", ".msh", ".mesh"}) {
    CAPTURE(ext);
    const std::string golden = kData + "hex_2x1x1" + ext;
    const std::string p = tmp.path("h" + ext);
    io::write_hex_mesh(p, m, &b);
    check_golden(p, golden);
    const hex::HexMesh back = io::read_hex_mesh(golden);
    check_same_hex(m, back);
    CHECK(positively_oriented(back));
  }
}

TEST_CASE("hex golden files with named regions (tests/external_tools_test.py loads them in Gmsh and meshio)") {
  TempDir tmp;
  hex::HexMesh m = hex_grid(2, 1, 2, true);  // regions 1 and 2, two hexes each
  m.group_names = {{1, "lower"}, {2, "upper"}};
  io::HexBoundary b = grid_boundary(m);
  b.group_names = {{1, "bottom"}};
  for (const std::string ext : {".vtk", ".vtu", ".msh", ".mesh"}) {
    CAPTURE(ext);
    const std::string golden = kData + "hex_regions" + ext;
    const std::string p = tmp.path("h" + ext);
    io::write_hex_mesh(p, m, &b);
    check_golden(p, golden);
    io::HexBoundary got;
    const hex::HexMesh back = io::read_hex_mesh(golden, &got);
    check_same_hex(m, back);
    CHECK(back.group_names == (ext == ".msh" ? m.group_names : std::vector<std::pair<int, std::string>>{}));
  }
}

TEST_CASE("hex readers: Gmsh-made hexahedra (transfinite box) are positively oriented in VTK order") {
  // Made by Gmsh 4.8 (tools/gmsh_quad_surface.py --hex-box): a 2×2×2 transfinite, recombined box.
  for (const std::string name : {"gmsh_hex_box41.msh", "gmsh_hex_box22.msh"}) {
    CAPTURE(name);
    const hex::HexMesh m = io::read_hex_mesh(kData + name);
    CHECK(m.hexes.size() == 8);
    CHECK(positively_oriented(m));
  }
}

TEST_CASE("hex readers accept other producers' layouts") {
  TempDir tmp;
  // VTK 5.1 layout with a voxel, boundary quads to skip and a CellEntityIds field.
  const std::string pts =
      "POINTS 12 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n2 0 0\n2 1 0\n2 0 1\n2 1 1\n";
  const std::string v =
      tmp.write("a.vtk", "# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n" + pts +
                             "CELLS 4 20\nOFFSETS vtktypeint64\n0 8 16 20\nCONNECTIVITY vtktypeint64\n"
                             "0 1 2 3 4 5 6 7\n1 8 2 9 5 10 6 11\n0 3 2 1\n"
                             "CELL_TYPES 3\n12\n11\n9\nCELL_DATA 3\nFIELD FieldData 1\nCellEntityIds 1 3 int\n4 5 6\n");
  hex::HexMesh m = io::read_hex_mesh(v);
  REQUIRE(m.hexes.size() == 2);
  CHECK(m.hexes[1] == std::array<std::uint32_t, 8>{1, 8, 9, 2, 5, 10, 11, 6});
  CHECK(m.hex_group == std::vector<int>{4, 5});
  CHECK(positively_oriented(m));
  // MEDIT with comments, other sections and Dimension on its own line.
  const std::string mesh =
      tmp.write("a.mesh",
                "MeshVersionFormatted 1\n# comment\nDimension\n3\nVertices\n8\n0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n"
                "0 0 1 1\n1 0 1 1\n1 1 1 1\n0 1 1 1\nCorners\n1\n1\nEdges\n1\n1 2 0\nTetrahedra\n0\n"
                "Hexahedra\n1\n1 2 3 4 5 6 7 8 0\nEnd\n");
  m = io::read_hex_mesh(mesh);
  CHECK(m.hexes.size() == 1);
  CHECK(m.hex_group.empty());
  // VTU with self-closing and skipped arrays, comments and single quotes.
  const std::string vtu =
      tmp.write("a.vtu",
                "<?xml version='1.0'?>\n<!-- made by hand -->\n<VTKFile type='UnstructuredGrid' version='1.0'>\n"
                "<UnstructuredGrid><FieldData/><Piece NumberOfPoints='8' NumberOfCells='1'>\n"
                "<PointData><DataArray type='Float32' Name='t' format='binary'>AAAA</DataArray></PointData>\n"
                "<Points><DataArray type='Float32' NumberOfComponents='3' format='ascii'>0 0 0 1 0 0 1 1 0 0 1 0\n"
                "0 0 1 1 0 1 1 1 1 0 1 1</DataArray></Points>\n"
                "<Cells><DataArray type='Int32' Name='offsets' format='ascii'>8</DataArray>\n"
                "<DataArray type='Int32' Name='connectivity' format='ascii'>0 1 2 3 4 5 6 7</DataArray>\n"
                "<DataArray type='UInt8' Name='types' format='ascii'>12</DataArray></Cells>\n"
                "</Piece></UnstructuredGrid></VTKFile>\n");
  m = io::read_hex_mesh(vtu);
  CHECK(m.hexes.size() == 1);
  CHECK(positively_oriented(m));
}

TEST_CASE("hex readers: bad input names the file, the line and the problem") {
  TempDir tmp;
  // VTK legacy.
  const std::string vh = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  const std::string pts = "POINTS 8 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n";
  expect_hex_error(tmp.write("tet.vtk", vh + pts + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"), 15,
                   "is a tetrahedron (10); a hex mesh may only hold hexahedra");
  expect_hex_error(tmp.write("idx.vtk", vh + pts + "CELLS 1 9\n8 0 1 2 3 4 5 6 8\nCELL_TYPES 1\n12\n"), 15,
                   "point index 8 is out of range");
  expect_hex_error(tmp.write("cnt.vtk", vh + pts + "CELLS 1 9\n7 0 1 2 3 4 5 6\nCELL_TYPES 1\n12\n"), 15,
                   "announced a list size of 9 but its cells hold 8");
  expect_hex_error(tmp.write("nan.vtk", vh + "POINTS 8 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 nan\n0 1 1\n"), 12,
                   "NaN or infinite");
  expect_hex_error(tmp.write("trunc.vtk", vh + pts + "CELLS 2 18\n8 0 1 2 3 4 5 6 7\n"), 15, "file ends after 1 of the 2 cells");
  expect_hex_error(tmp.write("poly.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n" + pts), 4,
                   "holds no hexahedra");
  expect_hex_error(tmp.write("bin.vtk", "# vtk DataFile Version 3.0\nx\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 double\n"), 0,
                   "at byte 78: file ends inside a point coordinate");
  expect_hex_error(tmp.write("none.vtk", vh + pts + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n9\n"), 0, "no hexahedra in the file");
  // VTU.
  auto vtu = [](const std::string& points, const std::string& conn, const std::string& offsets, const std::string& types,
                const std::string& extra = "") {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"8\" "
           "NumberOfCells=\"1\">\n"
           "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n" +
           points + "\n</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n" +
           conn + "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n" + offsets +
           "\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n" + types + "\n</DataArray>\n</Cells>\n" +
           extra + "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  };
  const std::string p8 = "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1";
  CHECK(io::read_hex_mesh(tmp.write("ok.vtu", vtu(p8, "0 1 2 3 4 5 6 7", "8", "12"))).hexes.size() == 1);
  expect_hex_error(tmp.write("tet.vtu", vtu(p8, "0 1 2 3", "4", "10")), 17, "is a tetrahedron (10)");
  expect_hex_error(tmp.write("idx.vtu", vtu(p8, "0 1 2 3 4 5 6 9", "8", "12")), 17, "refers to point 9 but there are 8 points");
  expect_hex_error(tmp.write("cnt.vtu", vtu("0 0 0 1 0 0", "0 1 2 3 4 5 6 7", "8", "12")), 4,
                   "holds 6 numbers but NumberOfPoints=8 needs 24");
  expect_hex_error(tmp.write("nan.vtu", vtu("0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 nan 1", "0 1 2 3 4 5 6 7", "8", "12")),
                   4, "NaN or infinite");
  expect_hex_error(tmp.write("txt.vtu", vtu(p8, "0 1 2 three 4 5 6 7", "8", "12")), 12, "expected a number, found 'three'");
  const std::string whole = vtu(p8, "0 1 2 3 4 5 6 7", "8", "12");
  expect_hex_error(tmp.write("trunc.vtu", whole.substr(0, whole.find("0 1 2 3 4 5 6 7") + 15)), 11,
                   "file ends inside DataArray connectivity");
  std::string bin = vtu(p8, "0 1 2 3 4 5 6 7", "8", "12");
  bin.replace(bin.find("format=\"ascii\""), 14, "format=\"binary\"");
  expect_hex_error(tmp.write("bin.vtu", bin), 0, "DataArray Points: the base64 data ends early");
  std::string b64 = bin;
  b64.replace(b64.find("0 0 0 1"), 7, "AA*A");
  expect_hex_error(tmp.write("b64.vtu", b64), 0, "DataArray Points: '*' is not base64");
  std::string app = vtu(p8, "", "8", "12", "<AppendedData encoding=\"raw\">_\x01\x02</AppendedData>\n");
  const std::string conn_ascii = "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n\n</DataArray>";
  app.replace(app.find(conn_ascii), conn_ascii.size(),
              "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"0\"/>");
  expect_hex_error(tmp.write("app.vtu", app), 0, "DataArray connectivity: the data ends after");
  expect_hex_error(tmp.write("mis.vtu", vtu(p8, "0 1 2 3 4 5 6 7", "8", "12", "</Cells>\n")), 21,
                   "closing tag </Cells> does not match");
  // MSH.
  const std::string mh = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::string nodes =
      "$Nodes\n1 8 1 8\n3 1 0 8\n1\n2\n3\n4\n5\n6\n7\n8\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n$EndNodes\n";
  expect_hex_error(tmp.write("tet.msh", mh + nodes + "$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 5\n$EndElements\n"), 27,
                   "element type 4 (4-node tetrahedron) is not a first-order hexahedron");
  expect_hex_error(tmp.write("idx.msh", mh + nodes + "$Elements\n1 1 1 1\n3 1 5 1\n1 1 2 3 4 5 6 7 9\n$EndElements\n"), 27,
                   "refers to node 9");
  expect_hex_error(tmp.write("cnt.msh", mh + nodes + "$Elements\n1 2 1 2\n3 1 5 2\n1 1 2 3 4 5 6 7 8\n$EndElements\n"), 28,
                   "expected an element tag, found '$EndElements'");
  expect_hex_error(tmp.write("bin.msh", "$MeshFormat\n4.1 1 8\n"), 0, "at byte 20: file ends inside the integer 1");
  expect_hex_error(tmp.write("quad.msh", mh + nodes + "$Elements\n1 1 1 1\n2 1 3 1\n1 1 2 3 4\n$EndElements\n"), 0,
                   "no hexahedra in the file");
  // MEDIT.
  const std::string md =
      "MeshVersionFormatted 2\nDimension 3\nVertices\n8\n0 0 0 0\n1 0 0 0\n1 1 0 0\n0 1 0 0\n0 0 1 0\n1 0 1 0\n1 1 1 0\n0 1 1 "
      "0\n";
  expect_hex_error(tmp.write("tet.mesh", md + "Tetrahedra\n1\n1 2 3 5 0\nEnd\n"), 13,
                   "1 Tetrahedra: a hex mesh may only hold Hexahedra");
  expect_hex_error(tmp.write("idx.mesh", md + "Hexahedra\n1\n1 2 3 4 5 6 7 0 0\nEnd\n"), 15,
                   "vertex index 0 is out of range: the vertices are numbered 1..8");
  expect_hex_error(tmp.write("cnt.mesh", md + "Hexahedra\n2\n1 2 3 4 5 6 7 8 0\nEnd\n"), 16,
                   "expected a hexahedron vertex index, found 'End'");
  expect_hex_error(tmp.write("trunc.mesh", md + "Hexahedra\n2\n1 2 3 4 5 6 7 8 0\n"), 15, "file ends after 1 of the 2 Hexahedra");
  expect_hex_error(tmp.write("nan.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 nan 0 0\n"), 5, "NaN or infinite");
  expect_hex_error(tmp.write("dim.mesh", "MeshVersionFormatted 2\nDimension 2\n"), 2, "a hex mesh needs Dimension 3");
  expect_hex_error(tmp.write("kw.mesh", md + "Foo\n1\n"), 13, "unknown or unsupported MEDIT keyword 'Foo'");
  expect_hex_error(tmp.write("not.mesh", "hello\n"), 1, "not a MEDIT .mesh file");
  expect_hex_error(tmp.write("b.meshb", "x"), 0, "binary MEDIT");
}

TEST_CASE("Gmsh-made quad surfaces of CAD-like parts (tools/gmsh_quad_surface.py) load, and their chords cover 2Q") {
  TempDir tmp;
  for (const std::string name : {"gmsh_cylinder41.msh", "gmsh_boss22.msh", "gmsh_lbracket41.msh"}) {
    CAPTURE(name);
    const std::string path = kData + name;
    const PolyMesh poly = io::read_surface(path);
    std::vector<int> groups(poly.face_group);
    std::sort(groups.begin(), groups.end());
    groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
    CHECK(groups.size() >= 3);
    CHECK(poly.group_names.size() == groups.size());
    for (const auto& [tag, nm] : poly.group_names) CHECK(nm == "face" + std::to_string(tag));
    const io::LoadedModel model = io::load_model_file("part", path, {});
    REQUIRE(model.components.size() == 1);
    const SurfaceMesh& m = model.components[0].mesh;
    CHECK(m.euler_characteristic() == 2);
    for (FaceId f : m.faces()) REQUIRE(m.valence(f) == 4);
    const ChordSet chords = compute_chords(m);
    std::size_t total = 0;
    for (const Chord& c : chords.chords) total += c.length();
    CHECK(total == 2 * m.num_faces());
    // The binary agrees.
    const std::string out = tmp.path("chords.json");
    const std::string cmd = std::string(HEXCYCLE_BINARY) + " chords '" + path + "' > '" + out + "' 2>/dev/null";
    const int status = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
    const std::string text = read_file(out);
    CHECK(text.find("\"quads\":" + std::to_string(m.num_faces())) != std::string::npos);
    std::size_t sum = 0, pos = 0;
    while ((pos = text.find("\"length\":", pos)) != std::string::npos) {
      pos += 9;
      sum += std::stoul(text.substr(pos, 12));
    }
    CHECK(sum == 2 * m.num_faces());
    // And the surface survives our writers.
    for (const std::string ext : {".obj", ".vtk", ".msh", ".off"}) {
      const std::string p = tmp.path("part" + ext);
      io::write_surface(p, poly);
      check_same(poly, io::read_surface(p), ext != ".off");
    }
  }
}

TEST_CASE("truncated or corrupted files give InputError, never a crash or another exception") {
  TempDir tmp;
  std::uint64_t seed = 12345;
  auto next = [&] {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return seed >> 33;
  };
  const char junk[] = {'\0', '\n', ' ', '-', '9', 'e', '$', '<', '"', 'x'};
  std::size_t rejected = 0, accepted = 0;
  for (const std::string name : {"box_1x1x1.obj", "box_1x1x1.vtk", "box_1x1x1.off", "box_1x1x1.msh", "hex_2x1x1.vtk",
                                 "hex_2x1x1.vtu", "hex_2x1x1.msh", "hex_2x1x1.mesh"}) {
    CAPTURE(name);
    const std::string text = read_file(kData + name);
    const bool hex = name.rfind("hex", 0) == 0;
    const std::string p = tmp.path("f" + name.substr(name.find('.')));
    auto attempt = [&](const std::string& content) {
      std::ofstream(p, std::ios::binary | std::ios::trunc) << content;
      try {
        if (hex) {
          io::HexBoundary b;
          (void)io::read_hex_mesh(p, &b);
        } else {
          (void)io::read_surface(p);
        }
        ++accepted;
      } catch (const InputError&) {
        ++rejected;
      } catch (const std::exception& e) {
        FAIL("unexpected exception " << e.what());
      }
    };
    for (std::size_t n = 0; n < text.size(); n += 1 + n / 64) attempt(text.substr(0, n));
    for (int k = 0; k < 300; ++k) {
      std::string s = text;
      s[next() % s.size()] = junk[next() % sizeof junk];
      attempt(s);
    }
  }
  CHECK(rejected > 1000);
  CHECK(accepted > 0);  // some corruptions are harmless (a digit in a coordinate)
}

TEST_CASE("readers refuse what is not a regular file: directories, FIFOs, devices, symbolic links to them") {
  TempDir tmp;
  const std::string fifo = tmp.path("fifo.obj");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string device = tmp.path("zero.off");
  fs::create_symlink("/dev/zero", device);
  for (const std::string ext : {".obj", ".off", ".msh", ".vtk"}) {
    const std::string dir = tmp.path("d" + ext);
    fs::create_directories(dir);
    expect_surface_error(dir, 0, "it is a directory");
  }
  for (const std::string ext : {".vtk", ".vtu", ".msh", ".mesh"}) {
    const std::string dir = tmp.path("h" + ext);
    fs::create_directories(dir);
    expect_hex_error(dir, 0, "it is a directory");
  }
  expect_surface_error(fifo, 0, "not a regular file");    // would block in open()
  expect_surface_error(device, 0, "not a regular file");  // would be read without end
  expect_hex_error(tmp.path("gone.vtk"), 0, "does not exist");
}

TEST_CASE("VTK readers: CELL_TYPES twice, or before CELLS, is refused (it read past the cell arrays)") {
  TempDir tmp;
  const std::string ug = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  const std::string tet = "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nCELLS 4 16\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string types = "CELL_TYPES 4\n5\n5\n5\n5\n";
  expect_surface_error(tmp.write("twice.vtk", ug + tet + types + types), 20, "a second CELL_TYPES section");
  expect_surface_error(tmp.write("before.vtk", ug + "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nCELL_TYPES 0\n" +
                                                   "CELLS 4 16\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"),
                       15, "CELL_TYPES gives 0 types for the 4 cells of CELLS");
  const std::string cube =
      "POINTS 8 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
      "CELLS 1 9\n8 0 1 2 3 4 5 6 7\n";
  expect_hex_error(tmp.write("hex_twice.vtk", ug + cube + "CELL_TYPES 1\n12\nCELL_TYPES 1\n12\n"), 18,
                   "a second CELL_TYPES section");
}

TEST_CASE("unused and duplicated vertices are named with their lines, in every format") {
  TempDir tmp;
  const std::string tet_faces_obj = "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  expect_surface_error(tmp.write("unused.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\n" + tet_faces_obj), 5,
                       "vertex 4 is not used by any face");
  expect_surface_error(tmp.write("dup.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 0 0\n" + tet_faces_obj + "f 1 5 4\n"), 5,
                       "vertices 1 and 4 have the same position (duplicated vertex); the first is on line 2");
  expect_surface_error(
      tmp.write("unused.off", "OFF\n5 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n5 5 5\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n"), 7,
      "vertex 4 is not used by any face");
  expect_surface_error(tmp.write("unused.vtk",
                                 "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 5 double\n"
                                 "0 0 0\n1 0 0\n0 1 0\n0 0 1\n5 5 5\nPOLYGONS 4 16\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n"),
                       10, "vertex 4 is not used by any face");
}

TEST_CASE("readers keep a face repeated in another group, as a face of each (OBJ, VTK, MSH 4.1 as we write it, MSH 2.2)") {
  TempDir tmp;
  // Two unit boxes side by side as two groups; their common square (x = 1) is in both, in
  // opposite orientations in OBJ and VTK (each group's outward side), as written in MSH.
  PolyMesh two;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) two.points.push_back({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
  auto id = [](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return (i * 2 + j) * 2 + k; };
  for (std::uint32_t b = 0; b < 2; ++b) {
    const int g = static_cast<int>(b) + 1;
    two.add_face({id(b, 0, 0), id(b, 0, 1), id(b, 1, 1), id(b, 1, 0)}, g);  // x = b
    two.add_face({id(b + 1, 0, 0), id(b + 1, 1, 0), id(b + 1, 1, 1), id(b + 1, 0, 1)}, g);
    two.add_face({id(b, 0, 0), id(b + 1, 0, 0), id(b + 1, 0, 1), id(b, 0, 1)}, g);  // y = 0
    two.add_face({id(b, 1, 0), id(b, 1, 1), id(b + 1, 1, 1), id(b + 1, 1, 0)}, g);
    two.add_face({id(b, 0, 0), id(b, 1, 0), id(b + 1, 1, 0), id(b + 1, 0, 0)}, g);  // z = 0
    two.add_face({id(b, 0, 1), id(b + 1, 0, 1), id(b + 1, 1, 1), id(b, 1, 1)}, g);
  }
  two.group_names = {{1, "left"}, {2, "right"}};
  REQUIRE(std::ranges::is_permutation(two.face(1), two.face(6)));
  for (const std::string ext : {".obj", ".vtk", ".msh"}) {
    CAPTURE(ext);
    const std::string p = tmp.path("two" + ext);
    io::write_surface(p, two);
    const PolyMesh back = io::read_surface(p);
    check_same(two, back, true);
    if (ext != ".vtk") CHECK(back.group_names == two.group_names);  // VTK cell data holds no names
  }
  // MSH 2.2 as Gmsh writes it: the shared element once per group, on one elementary entity.
  std::string elements;
  int tag = 0;
  for (std::size_t f = 0; f < two.num_faces(); ++f) {
    elements += std::to_string(++tag) + " 3 2 " + std::to_string(two.face_group[f]) + " " + std::to_string(f == 6 ? 2 : f + 1);
    for (std::uint32_t v : two.face(f)) elements += " " + std::to_string(v + 1);
    elements += "\n";
  }
  std::string nodes;
  for (std::size_t i = 0; i < two.points.size(); ++i) {
    const Vec3& p = two.points[i];
    nodes += std::to_string(i + 1) + " " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  }
  const std::string m22 = tmp.write("two22.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n12\n" + nodes +
                                                     "$EndNodes\n$Elements\n12\n" + elements + "$EndElements\n");
  const PolyMesh back22 = io::read_surface(m22);
  check_same(two, back22, true);
}

TEST_CASE("hex writers: two named groups and a boundary with named groups; names kept by MSH, groups by every format") {
  TempDir tmp;
  hex::HexMesh m = hex_grid(2, 1, 3, true);  // groups 1, 2, 3 by layer
  m.group_names = {{2, "upper"}, {1, "lower"}, {1, "second name for 1"}, {7, "no such group"}, {0, "zero"}};
  io::HexBoundary b = grid_boundary(m);  // groups 1 (bottom) and 2 (the rest)
  b.group_names = {{1, "bottom"}, {2, ""}};
  for (const std::string ext : {".msh", ".vtk", ".vtu", ".mesh"}) {
    CAPTURE(ext);
    const std::string p = tmp.path("named" + ext);
    io::write_hex_mesh(p, m, &b);
    io::HexBoundary got;
    const hex::HexMesh back = io::read_hex_mesh(p, &got);
    check_same_hex(m, back);
    if (ext == ".msh") {
      // Group 3 has no name, group 7 no hex, group 0 no physical volume; the first name of 1 wins.
      CHECK(back.group_names == std::vector<std::pair<int, std::string>>{{1, "lower"}, {2, "upper"}});
      CHECK(got.group_names == std::vector<std::pair<int, std::string>>{{1, "bottom"}});
      const std::string text = read_file(p);
      CHECK(text.find("$PhysicalNames\n3\n2 1 \"bottom\"\n3 1 \"lower\"\n3 2 \"upper\"\n$EndPhysicalNames\n") !=
            std::string::npos);
    } else {
      CHECK(back.group_names.empty());
      CHECK(got.group_names.empty());
    }
    if (ext == ".msh" || ext == ".mesh") {
      CHECK(got.quads == b.quads);
      CHECK(got.quad_group == b.quad_group);
    }
    if (ext == ".vtk" || ext == ".vtu") {
      const std::string text = read_file(p);
      CHECK(text.find(ext == ".vtk" ? "SCALARS region int 1" : "Name=\"region\"") != std::string::npos);
      CHECK(text.find("group") == std::string::npos);
    }
  }
  // Without names the MSH file has no $PhysicalNames (as before names existed).
  m.group_names.clear();
  b.group_names.clear();
  io::write_hex_mesh(tmp.path("plain.msh"), m, &b);
  CHECK(read_file(tmp.path("plain.msh")).find("$PhysicalNames") == std::string::npos);
}

TEST_CASE("hex and surface VTK readers take a cell array named region, and still the older names") {
  TempDir tmp;
  const hex::HexMesh m = hex_grid(2, 1, 2, true);
  for (const std::string ext : {".vtk", ".vtu"}) {
    CAPTURE(ext);
    const std::string p = tmp.path("h" + ext);
    io::write_hex_mesh(p, m);
    std::string text = read_file(p);
    for (const std::string name : {"group", "CellEntityIds", "gmsh:physical", "medit:ref", "other"}) {
      CAPTURE(name);
      std::string renamed = text;
      for (std::size_t at; (at = renamed.find("region")) != std::string::npos;) renamed.replace(at, 6, name);
      const hex::HexMesh back = io::read_hex_mesh(tmp.write("r" + ext, renamed));
      CHECK(back.hex_group == (name == "other" ? std::vector<int>{} : m.hex_group));
    }
  }
  // A surface: "region" as SCALARS and as a FIELD array.
  const std::string head =
      "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
      "POLYGONS 4 16\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\nCELL_DATA 4\n";
  CHECK(io::read_surface(tmp.write("s.vtk", head + "SCALARS region int 1\nLOOKUP_TABLE default\n1 1 2 2\n")).face_group ==
        std::vector<int>{1, 1, 2, 2});
  CHECK(io::read_surface(tmp.write("f.vtk", head + "FIELD FieldData 1\nregion 1 4 int\n3 4 4 3\n")).face_group ==
        std::vector<int>{3, 4, 4, 3});
}

// ---------------------------------------------------------------------------------------------
// Assemblies made by Gmsh (tools/make_assemblies.py).

namespace {

std::vector<std::uint32_t> sorted_face(const PolyMesh& m, std::size_t f) {
  std::vector<std::uint32_t> v(m.face(f).begin(), m.face(f).end());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST_CASE("Gmsh assemblies: every group closes, MSH 2.2 and 4.1 agree, the shared faces are in exactly two groups") {
  const std::string dir = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/assembly/";
  constexpr double eps = 1e-9;
  struct Case {
    std::string name;
    std::vector<std::string> groups;                // names of groups 1, 2, ...
    std::function<bool(const Vec3&)> on_interface;  // the points where the volumes touch
    std::size_t max_faces_at_edge;                  // 3 along an interface's rim, 4 where three volumes meet
  };
  const std::vector<Case> cases = {
      {"two_boxes", {"box1", "box2"}, [&](const Vec3& p) { return std::abs(p.x - 1) < eps; }, 3},
      {"three_boxes",
       {"box1", "box2", "box3"},
       [&](const Vec3& p) { return (std::abs(p.x - 1) < eps && p.y < 1 + eps) || (std::abs(p.y - 1) < eps && p.x < 1 + eps); },
       4},
      {"cylinder_box",
       {"box", "cylinder"},
       [&](const Vec3& p) {
         const double r = std::hypot(p.x - 1, p.y - 1);
         return (std::abs(r - 0.5) < 1e-6 && p.z > 0.5 - eps && p.z < 1 + eps) || (std::abs(p.z - 0.5) < eps && r < 0.5 + 1e-6);
       },
       3},
      {"step_boxes", {"box1", "box2"}, [&](const Vec3& p) { return std::abs(p.x - 1) < eps && p.z < 0.5 + eps; }, 3},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const PolyMesh m41 = io::read_surface(dir + c.name + ".msh");
    const PolyMesh m22 = io::read_surface(dir + c.name + ".msh22.msh");
    // The same PolyMesh from both versions (only the lines differ).
    check_same(m41, m22, true);
    CHECK(m41.group_names == m22.group_names);
    std::vector<std::pair<int, std::string>> names;
    for (std::size_t g = 0; g < c.groups.size(); ++g) names.emplace_back(static_cast<int>(g) + 1, c.groups[g]);
    CHECK(m41.group_names == names);
    std::map<std::vector<std::uint32_t>, std::vector<int>> groups_of;  // vertex set -> groups holding it
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::set<std::vector<std::uint32_t>>> faces_at;  // edge -> vertex sets
    std::map<std::pair<int, std::pair<std::uint32_t, std::uint32_t>>, int> in_group;                   // (group, edge) -> faces
    for (std::size_t f = 0; f < m41.num_faces(); ++f) {
      const int g = m41.face_group[f];
      REQUIRE(g >= 1);
      REQUIRE(g <= static_cast<int>(c.groups.size()));
      CHECK(m41.face(f).size() == 4);
      groups_of[sorted_face(m41, f)].push_back(g);
      const auto fv = m41.face(f);
      for (std::size_t i = 0; i < fv.size(); ++i) {
        const auto e = std::minmax(fv[i], fv[(i + 1) % fv.size()]);
        ++in_group[{g, e}];
        faces_at[e].insert(sorted_face(m41, f));
      }
    }
    // Each group is a closed surface: every edge in exactly two of its faces.
    std::size_t bad_edges = 0;
    for (const auto& [key, n] : in_group) bad_edges += n != 2;
    CHECK(bad_edges == 0);
    // A face is in two groups exactly when it lies where the volumes touch; never in three, nor twice in one.
    std::size_t shared = 0, wrong = 0;
    for (const auto& [verts, gs] : groups_of) {
      const bool interface =
          std::all_of(verts.begin(), verts.end(), [&](std::uint32_t v) { return c.on_interface(m41.points[v]); });
      const bool two_groups = gs.size() == 2 && gs[0] != gs[1];
      shared += two_groups;
      wrong += gs.size() > 2 || (gs.size() == 2 && gs[0] == gs[1]) || interface != two_groups;
    }
    CHECK(shared > 0);
    CHECK(wrong == 0);
    std::size_t max_at_edge = 0;
    for (const auto& [e, fs] : faces_at) max_at_edge = std::max(max_at_edge, fs.size());
    CHECK(max_at_edge == c.max_faces_at_edge);
    // Every group's faces are also a face of the whole: distinct faces + shared ones = all faces.
    CHECK(groups_of.size() + shared == m41.num_faces());
  }
}

namespace {

// The faces of a surface as lists of corner coordinates: equal for two readings of one surface
// whatever the vertex numbering.
std::vector<std::vector<std::array<double, 3>>> face_corners(const PolyMesh& m) {
  std::vector<std::vector<std::array<double, 3>>> out;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    std::vector<std::array<double, 3>> c;
    for (std::uint32_t v : m.face(f)) c.push_back({m.points[v].x, m.points[v].y, m.points[v].z});
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

TEST_CASE("binary and other formats as meshio and Gmsh write them read to the same surface as the OBJ") {
  // tests/data/io/interop: models/block.obj written by tools/make_interop_samples.py.
  const PolyMesh block = io::read_surface(std::string(HEXCYCLE_SOURCE_DIR) + "/models/block.obj");
  const std::string dir = kData + "interop/";
  for (const char* name :
       {"meshio_zlib.vtu", "meshio_base64.vtu", "raw_appended.vtu", "meshio_binary.vtk", "gmsh_binary.vtk", "meshio_binary.ply",
        "big_endian.ply", "meshio_binary22.msh", "meshio_binary41.msh", "gmsh_binary22.msh", "gmsh_binary41.msh"}) {
    INFO(name);
    const PolyMesh m = io::read_surface(dir + name);
    CHECK(m.points == block.points);
    CHECK(m.face_start == block.face_start);
    CHECK(m.face_verts == block.face_verts);
  }
  // STL: each triangle's corners apart, welded back by coordinates; ASCII and binary agree.
  const PolyMesh a = io::read_surface(dir + "gmsh_ascii.stl");
  const PolyMesh b = io::read_surface(dir + "gmsh_binary.stl");
  CHECK(a.points.size() == block.points.size());
  CHECK(a.num_faces() == 2 * block.num_faces());
  CHECK(a.points == b.points);
  CHECK(a.face_verts == b.face_verts);
  PolyMesh tri;
  tri.points = block.points;
  for (std::size_t f = 0; f < block.num_faces(); ++f) {
    const auto q = block.face(f);
    tri.add_face({q[0], q[1], q[2]});
    tri.add_face({q[0], q[2], q[3]});
  }
  CHECK(face_corners(a) == face_corners(tri));
}

TEST_CASE("STL and PLY readers: solids as groups, skipped properties, and bad input with the line or byte") {
  TempDir tmp;
  const std::string facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
  const std::string facet2 = "facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\n";
  const PolyMesh two =
      io::read_stl(tmp.write("two.stl", "solid a\n" + facet + "endsolid a\nsolid b\n" + facet2 + "endsolid b\n"));
  CHECK(two.points.size() == 4);
  CHECK(two.face_group == std::vector<int>{1, 2});
  CHECK(two.group_names == std::vector<std::pair<int, std::string>>{{1, "a"}, {2, "b"}});
  expect_input_error([&] { (void)io::read_stl(tmp.write("nan.stl", "solid x\n" + facet.substr(0, 43) + "vertex 0 nan 0\n")); },
                     tmp.path("nan.stl"), 5, "NaN or infinite");
  expect_input_error([&] { (void)io::read_stl(tmp.write("kw.stl", "solid x\nfacet normal 0 0 1\nouter ring\n")); },
                     tmp.path("kw.stl"), 3, "expected 'loop' after 'outer'");
  std::string bin(84, '\0');
  bin[80] = 2;  // two triangles announced, none there
  expect_input_error([&] { (void)io::read_stl(tmp.write("short.stl", bin)); }, tmp.path("short.stl"), 0,
                     "at byte 80: binary STL announces 2 triangles, which take 184 bytes, but the file has 84");
  const std::string ply_head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const PolyMesh p = io::read_ply(tmp.write("ok.ply", ply_head + "0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n"));
  CHECK(p.points.size() == 3);
  CHECK(p.num_faces() == 1);
  expect_input_error([&] { (void)io::read_ply(tmp.write("idx.ply", ply_head + "0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 7\n")); },
                     tmp.path("idx.ply"), 14, "face 0 refers to vertex 7");
  expect_input_error([&] { (void)io::read_ply(tmp.write("fmt.ply", "ply\nformat binary 1.0\nend_header\n")); },
                     tmp.path("fmt.ply"), 2, "unknown PLY format 'binary'");
  std::string le = ply_head;
  le.replace(le.find("ascii"), 5, "binary_little_endian");
  expect_input_error([&] { (void)io::read_ply(tmp.write("le.ply", le + std::string(20, '\0'))); }, tmp.path("le.ply"), 0,
                     "file ends inside a vertex property");
}
