#include <doctest/doctest.h>

#include <cstring>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/topology.h"
#include "hex/complex.h"
#include "hex/mesh_component.h"
#include "hex/quality.h"
#include "hex_stage.h"
#include "io/job.h"
#include "io/model.h"
#include "io/run_job.h"

// Hex meshes of the CAD-like parts in tests/data/hex (boundaries of structured Gmsh hex meshes,
// written by tools/gmsh_hex_parts.py; their chords are simple, so no surface stage is needed)
// and of the bundled cylinder refined by the surface stage (the smoothing regression of issue 4).

using namespace hexcycle;
using namespace hexcycle::hex;
using hexcycle::test::mesh_component;

namespace {

struct Part {
  const char* name;
  std::size_t quads;  // pins the bundled file
  double min_sj;      // quality floors of the result
  double mean_sj;
};

// Floors well below today's figures (docs/benchmarks.md) but far above a mesh that only just
// untangled: a scheme or smoother regression shows up here.
const std::vector<Part> kParts = {
    {"lbracket", 782, 0.5, 0.9}, {"tblock", 654, 0.5, 0.9}, {"uchannel", 1032, 0.5, 0.9}, {"stairs", 960, 0.5, 0.9},
    {"curved", 570, 0.5, 0.9},   {"boss", 630, 0.05, 0.5},  {"flange", 320, 0.05, 0.5},
};

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

// Every check of a finished component: complex, boundary, orientation, quality figures.
void check_mesh(const SurfaceMesh& surface, const MeshComponentResult& r, double min_sj, double mean_sj) {
  const HexComplexStats cs = validate_hex_complex(r.mesh, surface);  // throws on a broken check
  CHECK(cs.euler == 1);
  CHECK(cs.boundary_faces == surface.num_faces());
  CHECK(cs.cells == r.mesh.hexes.size());
  bool boundary_kept = true;
  for (std::size_t v = 0; v < surface.num_vertices(); ++v) {
    boundary_kept = boundary_kept && same_bits(r.mesh.points[v], surface.position(VertexId(static_cast<std::uint32_t>(v))));
  }
  CHECK(boundary_kept);
  const QualitySummary q = mesh_quality(r.mesh);
  CHECK(q.inverted == 0);
  CHECK(q.degenerate == 0);
  CHECK(q.hexes == r.mesh.hexes.size());
  CHECK(q.min_scaled_jacobian == r.quality.min_scaled_jacobian);
  CHECK(q.min_scaled_jacobian >= min_sj);
  CHECK(q.mean_scaled_jacobian >= mean_sj);
  CHECK(q.max_condition < 1e3);
  CHECK(r.stats.smoothing.untangled);
}

}  // namespace

TEST_CASE("CAD-like Gmsh parts: simple chords, valid hex meshes with the boundary kept") {
  for (const Part& part : kParts) {
    const std::string name = part.name;
    CAPTURE(name);
    const std::string path = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/hex/" + part.name + ".obj";
    const io::LoadedModel model = io::load_model_file(part.name, path, {});
    REQUIRE(model.components.size() == 1);
    const SurfaceMesh& surface = model.components[0].mesh;
    CHECK(surface.num_faces() == part.quads);
    const TopologyReport t = check_topology(surface);
    CHECK(t.genus == 0);
    CHECK_FALSE(t.non_simple);
    CHECK_FALSE(t.not_3connected);
    CHECK(compute_chords(surface).self_intersecting() == 0);

    HexOptions options;
    options.component = part.name;
    options.group = 1;
    const MeshComponentResult r = mesh_component(surface, options, std::nullopt);
    check_mesh(surface, r, part.min_sj, part.mean_sj);
    MESSAGE(name << ": " << surface.num_faces() << " quads -> " << r.mesh.hexes.size() << " hexes, SJ min "
                 << r.quality.min_scaled_jacobian << " avg " << r.quality.mean_scaled_jacobian << ", cond avg "
                 << r.quality.mean_condition << " max " << r.quality.max_condition << ", " << r.stats.smoothing.inverted_before
                 << " inverted at the smoothing start, " << r.stats.smooth_seconds << " s");
  }
}

// models/cylinder.obj refined to --size 0.3 / 0.25: the sheets' initial embedding threw interior
// points far outside the cylinder and the untangler stalled with inverted hexes; smoothing now
// starts from the harmonic embedding in that case.
TEST_CASE("cylinder refined by the surface stage: no inverted hex") {
  const std::string path = std::string(HEXCYCLE_SOURCE_DIR) + "/models/cylinder.obj";
  const io::LoadedModel model = io::load_model_file("cylinder", path, {});
  REQUIRE(model.components.size() == 1);
  for (double size : {0.3, 0.25}) {
    CAPTURE(size);
    pipeline::Options job;
    job.density.type = pipeline::DensityType::uniform;
    job.density.size = size;
    const io::ComponentOutcome out = io::process_component(model.components[0], model.source, job, 1, false);
    CHECK_MESSAGE(!out.failed, out.json.dump());
    REQUIRE(out.hex.has_value());
    check_mesh(out.surface, *out.hex, 0.05, 0.5);
    MESSAGE("cylinder --size " << size << ": " << out.surface.num_faces() << " quads -> " << out.hex->mesh.hexes.size()
                               << " hexes, SJ min " << out.hex->quality.min_scaled_jacobian << " avg "
                               << out.hex->quality.mean_scaled_jacobian << ", cond avg " << out.hex->quality.mean_condition
                               << " max " << out.hex->quality.max_condition << ", smooth " << out.hex->stats.smooth_seconds
                               << " s");
  }
}
