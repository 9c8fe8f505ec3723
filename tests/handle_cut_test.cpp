#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "assembly_meshes.h"
#include "core/assembly.h"
#include "core/handles.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "handle_meshes.h"
#include "hex/complex.h"
#include "hex/handle_cut.h"
#include "hex/mesh_component.h"
#include "io/obj.h"
#include "pipeline/assembly.h"
#include "pipeline/component.h"
#include "surface/handle_parity.h"
#include "surface/quadrangulate.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

using test::build;

struct Solid {
  const char* name;
  SurfaceMesh surface;
};

std::vector<Solid> solids() {
  std::vector<Solid> s;
  s.push_back({"square torus", build(test::square_torus(16, 2))});
  s.push_back({"round torus", build(test::round_torus(16, 8))});
  s.push_back({"torus shape", build(torus_surface(12, 4))});
  s.push_back({"box with hole", build(test::box_with_hole().surface(1))});
  s.push_back({"box with hole, split 2", build(test::box_with_hole().surface(2))});
  s.push_back({"double torus", build(test::double_torus_block().surface(2))});
  s.push_back({"plate with three holes", build(test::plate_with_three_holes().surface(2))});
  s.push_back({"plate shape, two holes", build(holed_plate(2, 3))});
  return s;
}

// The sorted corner list of a quad, for comparing faces whatever their start and direction.
std::vector<std::uint32_t> corners(std::vector<std::uint32_t> q) {
  std::sort(q.begin(), q.end());
  return q;
}

}  // namespace

TEST_CASE("cut_open: the ball is a simple 3-connected sphere with simple chords whose disc copies glue one to one") {
  for (const Solid& solid : solids()) {
    CAPTURE(solid.name);
    const SurfaceMesh& s = solid.surface;
    const std::size_t g = static_cast<std::size_t>(genus(s));
    const std::vector<CuttingCycle> cycles = cutting_cycles(s);
    REQUIRE(cycles.size() == g);
    const hex::HandleCut cut = hex::cut_open(s, compute_chords(s), cycles);
    const SurfaceMesh& b = cut.ball;
    // Independently of cut_open's own checks.
    CHECK(is_connected(b));
    CHECK(genus(b) == 0);
    CHECK_FALSE(find_non_simple(b));
    CHECK_FALSE(find_3connectivity_violation(b));
    CHECK(compute_chords(b).self_intersecting() == 0);
    CHECK(cut.euler == 1 - static_cast<long>(g));
    // Faces: S's first, one to one after gluing; then two copies of every disc, each copy's
    // quads glued onto the same solid quads as the other's, traversed the other way.
    std::size_t disc_quads = 0;
    for (const hex::HandleDisc& d : cut.discs) disc_quads += d.quads;
    REQUIRE(b.num_faces() == s.num_faces() + 2 * disc_quads);
    auto glued = [&](FaceId f) {
      std::vector<std::uint32_t> q;
      for (VertexId v : b.face_vertices(f)) q.push_back(cut.glue[v.idx()]);
      return q;
    };
    for (FaceId f : s.faces()) {
      std::vector<std::uint32_t> q;
      for (VertexId v : s.face_vertices(f)) q.push_back(v.idx());
      CHECK(glued(f) == q);
    }
    std::size_t at = s.num_faces();
    for (const hex::HandleDisc& d : cut.discs) {
      for (std::size_t j = 0; j < d.quads; ++j) {
        std::vector<std::uint32_t> left = glued(FaceId(static_cast<std::uint32_t>(at + j)));
        const std::vector<std::uint32_t> right = glued(FaceId(static_cast<std::uint32_t>(at + d.quads + j)));
        CHECK(corners(left) == corners(right));
        std::reverse(left.begin(), left.end());
        bool same = false;
        for (int r = 0; r < 4 && !same; ++r) {
          same = left == right;
          std::rotate(left.begin(), left.begin() + 1, left.end());
        }
        CHECK(same);
      }
      at += 2 * d.quads;
    }
    // The glue map: S's vertices are themselves, every other vertex a copy of one.
    for (std::uint32_t v = 0; v < s.num_vertices(); ++v) CHECK(cut.glue[v] == v);
    std::map<std::uint32_t, int> copies;
    for (std::uint32_t v = static_cast<std::uint32_t>(s.num_vertices()); v < b.num_vertices(); ++v) {
      CHECK(cut.glue[v] < s.num_vertices() + cut.disc_points);
      ++copies[cut.glue[v]];
    }
    for (const auto& [v, k] : copies) CHECK(k == (v < s.num_vertices() ? 1 : 2));
  }
}

TEST_CASE("solids with handles: the glued hex mesh is valid, bounded by S, with V - E + F - C = 1 - g and no inverted hex") {
  for (const Solid& solid : solids()) {
    CAPTURE(solid.name);
    const SurfaceMesh& s = solid.surface;
    const hex::HandleCut cut = hex::cut_open(s, compute_chords(s), cutting_cycles(s));
    hex::HexOptions o;
    o.glue = &cut;
    const hex::MeshAttempt a = hex::mesh_attempt(cut.ball, o, std::nullopt);
    if (!a.result) FAIL(std::string(a.failure->what()));
    const hex::HexMesh& m = a.result->mesh;
    // Points 0..n-1 are S's vertices, exactly.
    for (VertexId v : s.vertices()) CHECK(m.points[v.idx()] == s.position(v));
    const hex::HexComplexStats st = hex::validate_hex_complex(m, s, 1 - genus(s));
    CHECK(st.euler == 1 - genus(s));
    CHECK(st.boundary_faces == s.num_faces());
    CHECK_FALSE(hex::find_thin_interior_edge(m, s));
    CHECK(a.result->quality.inverted == 0);
    CHECK(hex::mesh_quality(m).inverted == 0);
    // A check that must fail on the glued mesh: it is no ball.
    CHECK_THROWS_WITH_AS(hex::validate_hex_complex(m, s), doctest::Contains("Euler characteristic of a ball"), std::logic_error);
    MESSAGE(std::string(solid.name) << ": " << s.num_faces() << " quads, genus " << genus(s) << ", " << m.hexes.size()
                                    << " hexes, SJ " << a.result->quality.min_scaled_jacobian << " / "
                                    << a.result->quality.mean_scaled_jacobian);
  }
}

TEST_CASE("a disc that leaves the solid is named when its hexes stay inverted") {
  const SurfaceMesh s = build(test::grooved_ring());
  REQUIRE(genus(s) == 1);
  const hex::HandleCut cut = hex::cut_open(s, compute_chords(s), cutting_cycles(s));
  // The disc's first positions span the U-shaped section, across the groove.
  std::vector<Vec3> points = s.positions().raw();
  std::set<std::uint32_t> outside_points;  // each disc point has two copies in the ball, at one position
  for (VertexId v : cut.ball.vertices()) {
    const std::uint32_t p = cut.glue[v.idx()];
    if (p < s.num_vertices()) continue;
    if (points.size() <= p) points.resize(p + 1);
    points[p] = cut.ball.position(v);
    if (winding_number(s, points[p]) == 0) outside_points.insert(p);
  }
  const std::size_t outside = outside_points.size();
  REQUIRE(outside > 0);
  CHECK(hex::disc_outside_solid(cut, points) == "the disc of cutting cycle 0 leaves the solid: " + std::to_string(outside) +
                                                    " of its " + std::to_string(cut.disc_points) +
                                                    " points lie outside the surface");
  CHECK(hex::disc_outside_solid(cut, std::vector<Vec3>(s.positions().raw().begin(), s.positions().raw().end())).empty());
  // Unsmoothed, the glued mesh keeps them there and the failure says so.
  hex::HexOptions o;
  o.glue = &cut;
  o.embed.smooth = false;
  const hex::MeshAttempt a = hex::mesh_attempt(cut.ball, o, std::nullopt);
  REQUIRE_FALSE(a.result);
  CHECK(a.failure->stage() == Stage::hex_smoothing);
  CHECK(std::string(a.failure->what()).find("the disc of cutting cycle 0 leaves the solid") != std::string::npos);
}

TEST_CASE("cut_open refuses an odd cutting cycle: such a surface bounds no hex mesh") {
  // A torus whose meridian has 5 edges: every cycle bounding a disc inside is odd.
  const SurfaceMesh s = build(torus_surface(8, 5));
  const std::vector<CuttingCycle> cycles = cutting_cycles(s);
  REQUIRE(cycles.size() == 1);
  CHECK(cycles[0].halfedges.size() % 2 == 1);
  CHECK_THROWS_WITH_AS(hex::cut_open(s, compute_chords(s), cycles), doctest::Contains("odd length"), hex::HandleCutError);
}

TEST_CASE("cut_open rejects cycles that are no closed paths or share a vertex") {
  const SurfaceMesh s = build(torus_surface(8, 4));
  std::vector<CuttingCycle> cycles = cutting_cycles(s);
  const ChordSet chords = compute_chords(s);
  std::vector<CuttingCycle> twice{cycles[0], cycles[0]};
  CHECK_THROWS_AS(hex::cut_open(s, chords, twice), std::invalid_argument);
  CuttingCycle broken = cycles[0];
  std::swap(broken.halfedges[0], broken.halfedges[1]);
  CHECK_THROWS_AS(hex::cut_open(s, chords, {broken}), std::invalid_argument);
}

TEST_CASE("the pipeline meshes a solid with handles at its density and says why it refuses the others") {
  pipeline::Options o;
  const pipeline::ComponentInfo info{"plate", "plate.obj", {}, 1};
  const SurfaceMesh plate = build(holed_plate(2, 2));
  const pipeline::ComponentResult r = pipeline::run_component(plate, info, o);
  REQUIRE(r.status == pipeline::ComponentStatus::meshed);
  REQUIRE(r.handles);
  CHECK(r.handles->genus == 2);
  CHECK(r.handles->cycles.size() == 2);
  for (const auto& c : r.handles->cycles) {
    CHECK(c.disc.boundary % 2 == 0);
    CHECK(c.cost > 0);
  }
  const hex::HexMesh& m = r.hex->mesh->mesh;
  CHECK(hex::validate_hex_complex(m, r.surface.mesh, -1).euler == -1);
  // An odd meridian: chords are doubled when the surface may change; else the component fails in
  // stage "hex handles", naming the reason.
  const SurfaceMesh odd_torus = build(torus_surface(8, 5));
  const pipeline::ComponentResult fixed = pipeline::run_component(odd_torus, info, o);
  REQUIRE(fixed.status == pipeline::ComponentStatus::meshed);
  REQUIRE(fixed.handles);
  CHECK(fixed.handles->parity_doubled_chords > 0);
  CHECK(fixed.handles->parity_quads_before == odd_torus.num_faces());
  CHECK(fixed.surface.mesh.num_faces() > odd_torus.num_faces());
  CHECK(hex::validate_hex_complex(fixed.hex->mesh->mesh, fixed.surface.mesh, 0).euler == 0);
  pipeline::Options kept = o;
  kept.surface.modify = false;
  const pipeline::ComponentResult odd = pipeline::run_component(odd_torus, info, kept);
  CHECK(odd.status == pipeline::ComponentStatus::failed);
  REQUIRE(odd.failure);
  CHECK(odd.failure->stage == Stage::hex_handles);
  CHECK(odd.failure->what.find("odd length") != std::string::npos);
  // Refined to a size, and from triangles.
  pipeline::Options sized = o;
  sized.density.type = pipeline::DensityType::uniform;
  sized.density.size = 0.3;
  const pipeline::ComponentResult refined = pipeline::run_component(plate, info, sized);
  REQUIRE(refined.status == pipeline::ComponentStatus::meshed);
  CHECK(refined.surface.mesh.num_faces() > plate.num_faces());
  CHECK(hex::validate_hex_complex(refined.hex->mesh->mesh, refined.surface.mesh, -1).euler == -1);
  // Self-intersecting chords at the input's density: diagonal collapses remove them all on
  // Gmsh's washer, which then meshes; its torus keeps some, and fails in stage cancel saying so;
  // with the surface prescribed, both are refused before any stage.
  const auto gmsh = [](const char* name) {
    return build(io::read_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/handles/" + name));
  };
  const SurfaceMesh gmsh_washer = gmsh("washer_quad.obj"), gmsh_torus = gmsh("torus_quad.obj");
  REQUIRE(genus(gmsh_washer) == 1);
  REQUIRE(compute_chords(gmsh_washer).self_intersecting() > 0);
  const pipeline::ComponentResult washer = pipeline::run_component(gmsh_washer, info, o);
  REQUIRE(washer.status == pipeline::ComponentStatus::meshed);
  REQUIRE(washer.surface.report.collapse);
  CHECK(washer.surface.report.collapse->collapses > 0);
  CHECK(compute_chords(washer.surface.mesh).self_intersecting() == 0);
  CHECK(hex::validate_hex_complex(washer.hex->mesh->mesh, washer.surface.mesh, 0).euler == 0);
  CHECK(washer.hex->mesh->quality.inverted == 0);
  const pipeline::ComponentResult torus = pipeline::run_component(gmsh_torus, info, o);
  CHECK(torus.status == pipeline::ComponentStatus::failed);
  REQUIRE(torus.failure);
  CHECK(torus.failure->stage == Stage::cancel);
  CHECK(torus.failure->what.find("needs simple chords") != std::string::npos);
  CHECK_THROWS_WITH_AS(pipeline::check_component(gmsh_washer, info, kept), doctest::Contains("self-intersecting chords"),
                       InputError);
}

TEST_CASE("cut_open gives no disc quad a flat corner at a cycle vertex") {
  // The quadrangulated triangles of a holed plate: the cutting cycle crosses the plate's
  // section with a point in the middle of each side. A 2 × 2 grid with its corners there keeps
  // the chords simple, but its corner quads would be flat between points fixed on S (every hex
  // on them too); cut_open takes another disc.
  const SurfaceMesh s = surface::quadrangulate(build(test::cut_quads(holed_plate(1, 1)))).mesh;
  REQUIRE(genus(s) == 1);
  const hex::HandleCut cut = hex::cut_open(s, compute_chords(s), cutting_cycles(s));
  const SurfaceMesh& b = cut.ball;
  std::size_t corners_at_cycle = 0;
  for (std::uint32_t f = static_cast<std::uint32_t>(s.num_faces()); f < b.num_faces(); ++f) {
    const std::vector<VertexId> q = b.face_vertices(FaceId(f));
    for (std::size_t k = 0; k < 4; ++k) {
      if (cut.glue[q[k].idx()] >= s.num_vertices()) continue;  // a disc point
      const Vec3 p = b.position(q[k]), u = b.position(q[(k + 1) % 4]) - p, w = b.position(q[(k + 3) % 4]) - p;
      const double angle = std::acos(std::clamp(dot(u, w) / (norm(u) * norm(w)), -1.0, 1.0)) * 180 / std::acos(-1.0);
      CHECK(angle < 170);
      ++corners_at_cycle;
    }
  }
  CHECK(corners_at_cycle >= 2 * cut.discs[0].boundary);
}

TEST_CASE("solids with handles from triangles: a valid glued mesh") {
  pipeline::Options o;
  const pipeline::ComponentInfo info{"plate", "plate.obj", {}, 1};
  // Triangles are quadrangulated (genus kept) and go to the hex stage through the ball.
  const pipeline::ComponentResult from_triangles = pipeline::run_component(build(test::cut_quads(holed_plate(1, 1))), info, o);
  CHECK(from_triangles.surface.mesh.is_quad_mesh());
  CHECK(genus(from_triangles.surface.mesh) == 1);
  REQUIRE(from_triangles.status == pipeline::ComponentStatus::meshed);
  CHECK(hex::validate_hex_complex(from_triangles.hex->mesh->mesh, from_triangles.surface.mesh, 0).euler == 0);
  CHECK(from_triangles.hex->mesh->quality.inverted == 0);
  CHECK(hex::mesh_quality(from_triangles.hex->mesh->mesh).inverted == 0);
}

TEST_CASE(
    "even_handles on a surface: the chords doubled make every cutting cycle and the quad count even (brute force on small "
    "tori)") {
  std::size_t fixed = 0;
  for (int n = 3; n <= 8; ++n)
    for (int m = 3; m <= 7; ++m) {
      CAPTURE(n);
      CAPTURE(m);
      const SurfaceMesh s = build(torus_surface(n, m));
      const Assembly a = surface::single_region(s);
      const bool even = surface::odd_region(a, 0).empty();
      CHECK(even == (s.num_faces() % 2 == 0 && cutting_cycles(s)[0].halfedges.size() % 2 == 0));
      const surface::AssemblyParityFix fix = surface::even_handles(a);
      CHECK((fix.doubled == 0) == even);
      const SurfaceMesh t = SurfaceMesh::from_poly(fix.assembly.mesh);
      CHECK(genus(t) == 1);
      CHECK(t.num_faces() % 2 == 0);
      CHECK(compute_chords(t).self_intersecting() == 0);
      const std::vector<CuttingCycle> after = cutting_cycles(t);
      REQUIRE(after.size() == 1);
      CHECK(after[0].halfedges.size() % 2 == 0);
      if (even) continue;
      ++fixed;
      CHECK_FALSE(fix.all_doubled);
      // Brute force with the true counts (subdivided and measured): no smaller chord set fixes it.
      const surface::ChordClasses classes = surface::chord_classes(a);
      REQUIRE(classes.count == static_cast<std::uint32_t>(n + m));
      if (n + m > 11) continue;
      std::size_t best = classes.count + 1;
      for (std::uint32_t mask = 1; mask < (1u << classes.count); ++mask) {
        const auto size = static_cast<std::size_t>(__builtin_popcount(mask));
        if (size >= best) continue;
        std::vector<int> counts(classes.count, 1);
        for (std::uint32_t c = 0; c < classes.count; ++c) counts[c] = (mask >> c & 1) ? 2 : 1;
        if (surface::odd_region(surface::subdivide_classes(a, classes, counts), 0).empty()) best = size;
      }
      CHECK(fix.doubled == best);
    }
  CHECK(fixed > 0);
}

TEST_CASE("winding_number: 1 inside a closed outward surface, 0 outside; a cavity is refused naming both surfaces") {
  const SurfaceMesh box = build(box_surface(2, 3, 2, 1, 1, 1));
  CHECK(winding_number(box, {0.5, 0.5, 0.5}) == 1);
  CHECK(winding_number(box, {0.1, 0.9, 0.2}) == 1);
  CHECK(winding_number(box, {1.5, 0.5, 0.5}) == 0);
  CHECK(winding_number(box, {-3, 7, 0.5}) == 0);
  const SurfaceMesh torus = build(torus_surface(24, 12));
  CHECK(winding_number(torus, {2, 0, 0}) == 1);  // in the tube
  CHECK(winding_number(torus, {0, 0, 0}) == 0);  // in the hole
  // A hollow box: the outer surface and the inner one in one file.
  const std::string dir = (std::filesystem::temp_directory_path() / ("hexcycle-cavity-" + std::to_string(getpid()))).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    std::ofstream o(dir + "/hollow.obj");
    const double b[2][2] = {{0, 3}, {1, 2}};
    for (int k = 0; k < 2; ++k)
      for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
          for (int x = 0; x < 2; ++x) o << "v " << b[k][x] << " " << b[k][y] << " " << b[k][z] << "\n";
    const int q[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {2, 4, 8, 6}, {4, 3, 7, 8}, {3, 1, 5, 7}};
    for (int k = 0; k < 2; ++k)
      for (const auto& f : q)
        o << "f " << f[0] + 8 * k << " " << f[1] + 8 * k << " " << f[2] + 8 * k << " " << f[3] + 8 * k << "\n";
  }
  const std::string cmd =
      std::string(HEXCYCLE_BINARY) + " mesh " + dir + "/hollow.obj -o " + dir + "/out.vtu 2> " + dir + "/err.txt";
  const int rc = std::system(cmd.c_str());
  CHECK(WEXITSTATUS(rc) == 2);
  std::ifstream e(dir + "/err.txt");
  const std::string err((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
  CHECK(err.find("lies inside component") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/out.vtu"));
  std::filesystem::remove_all(dir);
}

namespace {

// Each region's hex mesh is valid for its final surface with the Euler characteristic of its
// solid; the glued mesh has no inverted hex.
void check_regions(const pipeline::AssemblyResult& r) {
  REQUIRE(r.failed == 0);
  REQUIRE(r.mesh.has_value());
  CHECK(hex::mesh_quality(*r.mesh).inverted == 0);
  for (std::size_t k = 0; k < r.final.regions.size(); ++k) {
    const RegionSurface s = region_surface(r.final, k);
    CHECK(surface::odd_region(r.final, k).empty());
    const long euler = 1 - genus(s.mesh);
    CHECK(hex::validate_hex_complex(r.regions[k].hex->mesh->mesh, s.mesh, euler).euler == euler);
  }
}

}  // namespace

TEST_CASE("an assembly region with a handle: cut, meshed and glued to its neighbour") {
  pipeline::Options o;
  SUBCASE("at the input density") {
    const pipeline::AssemblyResult r = pipeline::mesh_assembly(test::oriented(test::holed_plate_and_block(2)), "t", o);
    check_regions(r);
    CHECK(r.steps.regions_with_handles == 1);
    CHECK(r.steps.handle_parity_doubled == 0);
    REQUIRE(r.regions[0].handles.has_value());
    CHECK(r.regions[0].handles->genus == 1);
  }
  SUBCASE("with a size") {
    o.density.type = pipeline::DensityType::uniform;
    o.density.size = 0.34;
    const pipeline::AssemblyResult r = pipeline::mesh_assembly(test::oriented(test::holed_plate_and_block(1)), "t", o);
    check_regions(r);
    CHECK(r.steps.max_count == 3);
  }
}

TEST_CASE("even_handles on an assembly: its region with a handle made even by doubling chord classes, shared faces kept") {
  // The holed plate and its block, with one chord class at a time cut in two: where that class
  // crosses the plate's meridian an odd number of times, the plate becomes odd.
  std::vector<Assembly> cases;
  {
    const Assembly a = test::oriented(test::holed_plate_and_block(1));
    const surface::ChordClasses classes = surface::chord_classes(a);
    for (std::uint32_t c = 0; c < classes.count; ++c) {
      std::vector<int> counts(classes.count, 1);
      counts[c] = 2;
      cases.push_back(surface::subdivide_classes(a, classes, counts));
    }
  }
  std::size_t fixed = 0;
  for (const Assembly& a : cases) {
    bool odd = false;
    for (std::size_t r = 0; r < a.regions.size(); ++r) odd = odd || !surface::odd_region(a, r).empty();
    const surface::AssemblyParityFix fix = surface::even_handles(a);
    CHECK((fix.doubled > 0) == odd);
    for (std::size_t r = 0; r < fix.assembly.regions.size(); ++r) CHECK(surface::odd_region(fix.assembly, r).empty());
    CHECK(fix.assembly.regions.size() == a.regions.size());
    CHECK((fix.assembly.interface_faces() > 0) == (a.interface_faces() > 0));
    if (!odd) continue;
    ++fixed;
    CHECK(fix.doubled < surface::chord_classes(a).count);
  }
  CHECK(fixed > 0);
}
