#include <doctest/doctest.h>

// End to end (issue "surface stage", done-when): every surface-stage output is meshed by the hex
// stage — random quad spheres whose chords self-intersect (cancel only, and refined) and
// Gmsh-made triangle parts (quadrangulated). Each must come out meshed, with no inverted hex,
// the hex mesh's boundary points bit-identical to the final surface, and a valid complex.
#include <algorithm>
#include <array>
#include <string>

#include "core/topology.h"
#include "hex/complex.h"
#include "io/job.h"
#include "io/model.h"
#include "io/run_job.h"
#include "io/surface_io.h"
#include "pipeline/options.h"
#include "surface/project.h"

#include "test_meshes.h"

using namespace hexcycle;

namespace {

// The pipeline on one component; size > 0 sets a uniform density on `job`.
io::ComponentOutcome run(const SurfaceMesh& m, const std::string& name, double size, pipeline::Options job = {}) {
  if (size > 0) {
    job.density.type = pipeline::DensityType::uniform;
    job.density.size = size;
  }
  io::SurfaceComponent c;
  c.name = name;
  c.mesh = m;
  c.face_line.assign(m.num_faces(), 0);
  return io::process_component(c, name, job, 0, false);
}

// A bundled Gmsh part, tests/data/surface/NAME.obj, loaded as the CLI loads it (io::load_model_file
// orients and orders it like `hexcycle mesh`; the sparse triangulation depends on that order).
SurfaceMesh gmsh_part(const std::string& name) {
  return io::load_model_file(name, std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + name + ".obj", {})
      .components.at(0)
      .mesh;
}

void check_meshed(const io::ComponentOutcome& r) {
  INFO(r.json.dump().substr(0, 2000));
  REQUIRE_FALSE(r.failed);
  REQUIRE(r.hex);
  CHECK(r.hex->quality.inverted == 0);
  CHECK(r.hex->quality.min_scaled_jacobian > 0);
  CHECK(r.json["chords"]["self_intersecting"] == 0);
  for (VertexId v : r.surface.vertices()) CHECK(r.hex->mesh.points[v.idx()] == r.surface.position(v));
  hex::validate_hex_complex(r.hex->mesh, r.surface);
  for (const hex::SchemeStep& st : r.hex->scheme) {  // refs name surface vertices or hex-mesh points
    CHECK(st.chord.u < r.hex->mesh.points.size());
    CHECK(st.chord.v < r.hex->mesh.points.size());
  }
  INFO("splits ", r.hex->stats.splits, ", pillow ", r.hex->stats.pillowed);
}

SurfaceMesh gmsh(const std::string& file) {
  return test::build(io::read_surface(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + file));
}

// The largest distance of a point of `out` from the surface of `in`, by brute force over every
// triangle of three corners of each input face (a quad's two triangulations, so a point on
// either counts as on it). Faces of three or four corners.
double max_distance_to_input(const SurfaceMesh& out, const SurfaceMesh& in) {
  std::vector<std::array<Vec3, 3>> tris;
  for (FaceId f : in.faces()) {
    const std::vector<VertexId> v = in.face_vertices(f);
    if (v.size() == 3) {
      tris.push_back({in.position(v[0]), in.position(v[1]), in.position(v[2])});
      continue;
    }
    REQUIRE(v.size() == 4);
    for (const auto& [a, b, c] : {std::array{0, 1, 2}, std::array{0, 2, 3}, std::array{0, 1, 3}, std::array{1, 2, 3}}) {
      tris.push_back({in.position(v[a]), in.position(v[b]), in.position(v[c])});
    }
  }
  double worst = 0;
  for (VertexId v : out.vertices()) {
    const Vec3 p = out.position(v);
    double best = 1e300;
    for (const auto& t : tris) best = std::min(best, norm(surface::closest_point_on_triangle(p, t[0], t[1], t[2]) - p));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

// About 25 s (its failing first attempt searches long): in the long label.
TEST_CASE("radial sphere seed 1 kept: collapsed, the chords left doubled find no scheme; §3.1 on the collapsed surface meshes" *
          doctest::skip()) {
  // Seed 1 of the sweep below: a regression instance (72 quads, self-intersecting chords). The
  // collapses leave two self-crossings next to sharp edges; with its two chords doubled the
  // surface has no perfect scheme, and the pipeline then meshes §3.1's split of the collapsed
  // surface, reporting the first attempt.
  const SurfaceMesh m = test::build(test::random_radial_sphere(2, 1));
  REQUIRE_FALSE(find_3connectivity_violation(m));
  REQUIRE_FALSE(find_non_simple(m));
  const io::ComponentOutcome r = run(m, "radial1", 0);
  check_meshed(r);
  REQUIRE(r.json.contains("cancel_attempts"));
  REQUIRE(r.json["cancel_attempts"].size() == 1);
  CHECK(r.json["cancel_attempts"][0]["cancel"] == "collapse");
  CHECK(r.json["cancel_attempts"][0]["surface"]["self_crossings_after"].get<int>() > 0);
  CHECK(r.json["cancel_attempts"][0]["failure"]["stage"].get<std::string>().rfind("hex", 0) == 0);
  CHECK(r.json["surface"].contains("collapse"));
  CHECK(r.json["surface"]["cancel"]["only_self_intersecting"] == false);
  CHECK(r.json["surface"]["cancel"]["split"] == true);
}

TEST_CASE("radial sphere seed 3 kept: collapsed, the chords left doubled, meshed at the first attempt") {
  const SurfaceMesh m = test::build(test::random_radial_sphere(2, 3));
  const io::ComponentOutcome r = run(m, "radial3", 0);
  check_meshed(r);
  CHECK_FALSE(r.json.contains("cancel_attempts"));
  CHECK(r.json["surface"]["cancel"]["only_self_intersecting"] == true);
  CHECK(r.json["surface"]["collapse"]["collapses"].get<int>() > 0);
  CHECK(r.surface.num_faces() < 4 * m.num_faces());  // 158 quads from 72; §3.1 alone: 864
}

TEST_CASE("a Gmsh quad ball kept at its density: diagonal collapses remove every self-crossing, and it meshes") {
  const SurfaceMesh m = gmsh("ball_quad.obj");
  const io::ComponentOutcome r = run(m, "ball", 0);
  check_meshed(r);
  INFO(r.json["surface"].dump());
  CHECK_FALSE(r.json.contains("cancel_attempts"));
  CHECK(r.json["surface"]["collapse"]["self_crossings_before"] == 30);
  CHECK(r.json["surface"]["collapse"]["self_crossings_after"] == 0);
  CHECK(r.json["surface"]["cancel"]["split"] == false);
  CHECK(r.surface.num_faces() == m.num_faces() - r.json["surface"]["collapse"]["collapses"].get<std::size_t>());
  // Same input, "split": §3.1's four times as many quads.
  pipeline::Options job;
  job.surface.cancel = pipeline::CancelMode::split;
  job.hex.enabled = false;
  const io::ComponentOutcome s = run(m, "ball", 0, job);
  CHECK_FALSE(s.json["surface"].contains("collapse"));
  CHECK(s.surface.num_faces() > 4 * m.num_faces());
}

// This sweep reports which mesh, and holds the count: 7 of 8 with §3.1 alone (seed 3 did not),
// all 8 since the collapses (seeds 2, 3, 5, 6 and 8 at the first attempt, 1 and 4 through
// collapse_split, 7 through split).
TEST_CASE("sweep: random radial spheres, cancelled, meshed" * doctest::skip()) {
  int tried = 0, meshed = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const SurfaceMesh m = test::build(test::random_radial_sphere(2, seed));
    if (find_3connectivity_violation(m) || find_non_simple(m)) continue;
    ++tried;
    const io::ComponentOutcome r = run(m, "radial" + std::to_string(seed), 0);
    const bool ok = !r.failed && r.hex && r.hex->quality.inverted == 0;
    MESSAGE("seed ", seed, ": ", ok ? "meshed" : r.json["failure"]["reason"].get<std::string>().substr(0, 600));
    if (ok) check_meshed(r);
    if (!ok) {  // one message: the component is named once, the stages of both attempts are given
      const std::string why = r.json["failure"]["reason"].get<std::string>();
      CHECK(why.find("component '") == why.rfind("component '"));
    }
    meshed += ok;
  }
  MESSAGE(meshed, " of ", tried, " meshed");
  // Refined (§3.2, with the Lemma 5 order) as well.
  const SurfaceMesh m = test::build(test::random_radial_sphere(2, 1));
  check_meshed(run(m, "radial1-refined", 0.5));
  CHECK(meshed >= 8);
}

TEST_CASE("Gmsh triangle ball (quadrangulated)") { check_meshed(run(gmsh("ball_tri.obj"), "ball_tri", 0)); }

TEST_CASE("Gmsh triangle parts (quadrangulated): L-block, notch, boss" * doctest::skip()) {
  for (const char* f : {"lblock_tri.obj", "notch_tri.obj", "boss_tri.obj"}) {
    CAPTURE(f);
    check_meshed(run(gmsh(f), f, 0));
  }
}

// §3.4 sparsification: the Gmsh quad L-block (312 quads, 4 self-intersecting chords) with a
// refinement asked for is sparsified to triangles first; at size 0.5 every chord of the coarse
// mesh is frozen, so the hex stage meshes the sparsified coarse surface itself.
TEST_CASE("Gmsh quad L-block: sparsified (§3.4), then meshed") {
  const io::ComponentOutcome r = run(gmsh("lblock_quad.obj"), "lblock_quad", 0.5);
  CHECK(r.json["surface"]["sparsify"]["used"] == true);
  CHECK(r.json["chords_before"]["self_intersecting"] == 4);
  CHECK(r.json["surface"]["cancel"]["crossings_cancelled"] == 0);
  check_meshed(r);
}

// The Gmsh quad boss at size 0.2: its cylinder is coarsened by the approximate sparsification,
// the refined points are put back on the input, and the hex stage meshes that surface. Every
// boundary point of the hex mesh lies on the input (one of the two triangulations of its quad).
TEST_CASE("Gmsh quad boss: curved regions sparsified within a tolerance, put back on the input, meshed") {
  const SurfaceMesh in = gmsh_part("boss_quad");
  const io::ComponentOutcome r = run(in, "boss_quad", 0.2);
  CHECK(r.json["surface"]["sparsify"]["approximated"].get<std::size_t>() > 0);
  CHECK(r.json["surface"]["project"]["folded_quads"] == 0);
  check_meshed(r);
  CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
}

// The sparse triangles of the Gmsh triangle L-block paired into quads (surface/pair.h) instead of
// split into three each: at size 0.2 the split's spokes and half sides give edges of about 0.8 ×
// the size (median), the pairs keep the triangles' sides. The pipeline takes the better fit, with
// the coarse scheme of Lemma 5, and the result meshes with every point on the input.
TEST_CASE("Gmsh triangle L-block at 0.2: the paired sparse triangles fit the size better than the split, and mesh") {
  const SurfaceMesh in = gmsh("lblock_tri.obj");
  const io::ComponentOutcome r = run(in, "lblock_tri", 0.2);
  const nlohmann::json& s = r.json["surface"];
  INFO(s.dump().substr(0, 3000));
  CHECK(s["coarse"]["used"] == "pair");
  CHECK(s["pair"]["alone"] == 0);
  CHECK(s["pair"]["coarse_scheme"]["found"] == true);
  CHECK(s["coarse"]["pair_mean_abs_log"].get<double>() < s["coarse"]["split_mean_abs_log"].get<double>());
  const double median = s["edge_length_over_target"]["median"].get<double>();
  CHECK(median >= 0.8);
  CHECK(median <= 1.25);
  check_meshed(r);
  CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
  // With the split asked for, the same part keeps the shorter edges (the surface stage only).
  pipeline::Options split;
  split.surface.coarse = pipeline::CoarseMode::split;
  split.hex.enabled = false;
  const io::ComponentOutcome q = run(in, "lblock_tri", 0.2, split);
  CHECK_FALSE(q.json["surface"].contains("coarse"));
  CHECK(q.json["surface"]["edge_length_over_target"]["median"].get<double>() < 0.9);
}

// The sparse notch's coplanar triangles merged into convex polygons (surface/merge.h) before the
// split: fewer, longer spokes. Merges that would make a chord cross itself are split back, so
// the coarse mesh's chords stay simple (the pipeline checks it) and the coarse scheme is found.
TEST_CASE("Gmsh triangle notch at 0.3: coplanar sparse triangles merged, the split fits the size better, and meshes") {
  const SurfaceMesh in = gmsh_part("notch_tri");
  const io::ComponentOutcome r = run(in, "notch_tri", 0.3);
  const nlohmann::json& s = r.json["surface"];
  INFO(s.dump().substr(0, 3000));
  CHECK(s["coarse"]["used"] == "merged");
  CHECK(s["merge"]["used"] == true);
  CHECK(s["merge"]["merges"].get<int>() > 0);
  CHECK(s["merge"]["split_back"].get<int>() > 0);
  CHECK(s["merge"]["coarse_scheme"]["found"] == true);
  CHECK(s["coarse_scheme"]["found"] == true);
  check_meshed(r);
  CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
  pipeline::Options plain;
  plain.surface.merge = false;
  plain.hex.enabled = false;
  const io::ComponentOutcome q = run(in, "notch_tri", 0.3, plain);
  CHECK_FALSE(q.json["surface"].contains("merge"));
  CHECK(q.json["surface"]["coarse"]["used"] == "split");
  CHECK(s["coarse"]["split_mean_abs_log"] == q.json["surface"]["edge_length_over_target"]["mean_abs_log"]);
  const double merged = s["edge_length_over_target"]["in_band"].get<double>();
  const double split = q.json["surface"]["edge_length_over_target"]["in_band"].get<double>();
  CHECK(merged > split + 0.1);
  CHECK(s["edge_length_over_target"]["mean_abs_log"].get<double>() <
        q.json["surface"]["edge_length_over_target"]["mean_abs_log"].get<double>());
}

// On a uniform field the chord-uniform refinement (one count per coarse chord, a grid in every
// coarse quad) is kept when it fits better: on the Gmsh quad notch at 0.15 the general layout's
// turns make 708 quads (median length / target 0.83), the grid 422 (1.04). Its Lemma 5 order is
// the hex stage's, and it meshes.
TEST_CASE("Gmsh quad notch at 0.15: the chord-uniform refinement fits the size, and meshes") {
  const SurfaceMesh in = gmsh_part("notch_quad");
  const io::ComponentOutcome r = run(in, "notch_quad", 0.15);
  const nlohmann::json& s = r.json["surface"];
  INFO(s.dump().substr(0, 3000));
  CHECK(s["refine"]["uniform"]["used"] == true);
  CHECK(s["refine"]["uniform"]["uniform_fit"].get<double>() < s["refine"]["uniform"]["general_fit"].get<double>());
  CHECK(s["refine"]["turning_cycles"] == 0);
  CHECK(s["refine"]["paths"] == 0);
  const double median = s["edge_length_over_target"]["median"].get<double>();
  CHECK(median >= 0.8);
  CHECK(median <= 1.25);
  CHECK(s["coarse_scheme"]["found"] == true);
  check_meshed(r);
  CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
  pipeline::Options general;
  general.surface.uniform = false;
  general.hex.enabled = false;
  const io::ComponentOutcome q = run(in, "notch_quad", 0.15, general);
  const nlohmann::json& t = q.json["surface"];
  CHECK(t["refine"]["uniform"]["used"] == false);
  CHECK(t["refine"]["uniform"]["unused"] == "off (stages.surface.uniform)");
  CHECK(t["refine"]["turning_cycles"].get<int>() + t["refine"]["paths"].get<int>() > 0);
  CHECK(q.json["quads"].get<int>() > r.json["quads"].get<int>());
  CHECK(t["edge_length_over_target"]["mean_abs_log"].get<double>() > s["edge_length_over_target"]["mean_abs_log"].get<double>());
}

// Chord collapses (surface/coarsen.h) where the coarse mesh is about as fine as the size: the
// triangle chamfer at 0.3, whose split (3 kites per sparse triangle) refines to edges 0.71 × the
// size at the median, is coarsened and refined instead; the quad ball at 0.3, whose pairs are
// halved by §3.1 along the chords it doubles, gets those collapsed back.
TEST_CASE("Gmsh triangle chamfer at 0.3: the split coarsened by chord collapses fits the size better, and meshes") {
  const SurfaceMesh in = gmsh_part("chamfer_tri");
  pipeline::Options job;  // without the pass with smaller sparse angles, which fits better still (job_test)
  job.surface.sparsify_min_angle_alt = 0;
  job.surface.remesh_alt.clear();  // and without remeshing, which follows when the median stays below 0.8
  const io::ComponentOutcome r = run(in, "chamfer_tri", 0.3, job);
  const nlohmann::json& s = r.json["surface"];
  INFO(s.dump().substr(0, 3000));
  REQUIRE(s.contains("coarsen"));
  const nlohmann::json& c = s["coarsen"];
  CHECK(c["used"] == true);
  CHECK(s["coarse"]["used"] == "coarsened");
  CHECK(c["collapses"].get<int>() > 0);
  CHECK(c["quads_after"].get<int>() < c["quads_before"].get<int>());
  CHECK(c["predicted_fit_after"].get<double>() < c["predicted_fit_before"].get<double>());
  CHECK(s["edge_length_over_target"]["mean_abs_log"].get<double>() < 0.95 * c["replaced_mean_abs_log"].get<double>());
  CHECK(c["refined_min_corner_sine"].get<double>() >= 0.8 * c["replaced_min_corner_sine"].get<double>());
  CHECK(s["coarse_scheme"]["found"] == true);
  CHECK(s["refine"]["coarse_quads"].get<int>() == c["quads_before"].get<int>());  // the split's refinement, replaced
  check_meshed(r);
  CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
  pipeline::Options off = job;
  off.surface.coarsen = false;
  off.hex.enabled = false;
  const io::ComponentOutcome q = run(in, "chamfer_tri", 0.3, off);
  CHECK_FALSE(q.json["surface"].contains("coarsen"));
  CHECK(q.json["surface"]["edge_length_over_target"]["mean_abs_log"] == c["replaced_mean_abs_log"]);
  CHECK(q.json["quads"].get<int>() > r.json["quads"].get<int>());
  // With the defaults the pass with sparse angles down to 15 degrees follows and fits better
  // still, by less than 5 %: taken (any gain counts for that last pass), the median in the band.
  pipeline::Options surface_only;
  surface_only.hex.enabled = false;
  const io::ComponentOutcome d = run(in, "chamfer_tri", 0.3, surface_only);
  const nlohmann::json& a = d.json["surface"]["min_angle_alt"];
  INFO(a.dump());
  CHECK(a["used"] == true);
  CHECK(a["first_mean_abs_log"] == s["edge_length_over_target"]["mean_abs_log"]);
  CHECK(a["mean_abs_log"].get<double>() < a["first_mean_abs_log"].get<double>());
  CHECK(a["mean_abs_log"].get<double>() > 0.95 * a["first_mean_abs_log"].get<double>());
  const double median_d = d.json["surface"]["edge_length_over_target"]["median"].get<double>();
  CHECK(median_d >= 0.8);
  CHECK(median_d <= 1.25);
  CHECK(d.json["chords"]["self_intersecting"] == 0);
}

// Remeshing the sparse triangles (surface/remesh.h): the Gmsh triangle boss at 0.3 comes from an
// input of size 0.35, so its sparse triangles are about as fine as the size (the circles' 7 and
// 8 points are corners, as the cylinder's facets meet at more than 30 degrees) and every pass
// before leaves the median at 0.51. Remeshed with sharp angle 55 the circles coarsen and the
// median comes into the band; the result meshes, every point on the input.
TEST_CASE("Gmsh triangle boss at 0.3: the sparse triangles remeshed for the size fit it, and mesh") {
  const SurfaceMesh in = gmsh_part("boss_tri");
  const io::ComponentOutcome r = run(in, "boss_tri", 0.3);
  const nlohmann::json& s = r.json["surface"];
  INFO(s.dump().substr(0, 3000));
  REQUIRE(s.contains("remesh"));
  CHECK(s["remesh"]["corners"] == 8);
  CHECK(s["remesh"]["max_off_input"].get<double>() <= 1e-9);
  CHECK(s["remesh"]["min_angle"].get<double>() >= 15 - 1e-9);
  // The passes are tried in order (lengths 2.5, 3; sharp angles 30, 55) while the median is short.
  const nlohmann::json* used = nullptr;
  double fit = s["remesh_alt_0"]["first_mean_abs_log"].get<double>();
  for (int k = 0; k < 4 && s.contains("remesh_alt_" + std::to_string(k)); ++k) {
    const nlohmann::json& a = s["remesh_alt_" + std::to_string(k)];
    CHECK(a["first_mean_abs_log"].get<double>() == fit);
    if (a["used"] == true) {
      CHECK(a["mean_abs_log"].get<double>() < fit);
      CHECK(a["min_corner_sine"].get<double>() >= 0.8 * a["first_min_corner_sine"].get<double>());
      fit = a["mean_abs_log"].get<double>();
      used = &a;
    }
  }
  REQUIRE(used != nullptr);
  CHECK((*used)["sharp_angle"] == 55);
  CHECK(s["remesh"]["length"] == (*used)["length"]);
  CHECK(s["edge_length_over_target"]["mean_abs_log"].get<double>() == fit);
  CHECK(fit < 0.8 * s["remesh_alt_0"]["first_mean_abs_log"].get<double>());
  const double median = s["edge_length_over_target"]["median"].get<double>();
  CHECK(median >= 0.8);
  CHECK(median <= 1.25);
  CHECK(s["project"]["folded_quads"] == 0);
  CHECK(s["coarse_scheme"]["found"] == true);
  check_meshed(r);
  CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
  // Off, the stage ends as before with the short edges.
  pipeline::Options off;
  off.surface.remesh_alt.clear();
  off.hex.enabled = false;
  const io::ComponentOutcome q = run(in, "boss_tri", 0.3, off);
  CHECK_FALSE(q.json["surface"].contains("remesh"));
  CHECK(q.json["surface"]["edge_length_over_target"]["median"].get<double>() < 0.8);
  CHECK(q.json["surface"]["edge_length_over_target"]["mean_abs_log"] == s["remesh_alt_0"]["first_mean_abs_log"]);
  // The quad chamfer at 0.3 has no edge bending by 30–55 degrees: one pass per length, with the
  // sharp angle 30 (the second would find the same feature lines); its median stays below 0.8.
  pipeline::Options surface_only;
  surface_only.hex.enabled = false;
  const nlohmann::json ch = run(gmsh_part("chamfer_quad"), "chamfer_quad", 0.3, surface_only).json["surface"];
  INFO(ch.dump().substr(0, 2000));
  CHECK(ch["remesh_alt_0"]["sharp_angle"] == 30);
  CHECK(ch["remesh_alt_1"]["sharp_angle"] == 30);
  CHECK(ch["remesh_alt_1"]["length"] == 3);
  CHECK_FALSE(ch.contains("remesh_alt_2"));
  // The quad notch at 0.3: the first pass brings the median into the band (the vertices of its
  // thinnest triangles moved at the end, it keeps the corner-sine guard), so no other runs.
  const nlohmann::json n = run(gmsh_part("notch_quad"), "notch_quad", 0.3, surface_only).json["surface"];
  INFO(n.dump().substr(0, 2000));
  CHECK(n["remesh_alt_0"]["used"] == true);
  CHECK(n["remesh"]["repairs"].get<int>() > 0);
  CHECK(n["remesh_alt_0"]["min_corner_sine"].get<double>() >= 0.8 * n["remesh_alt_0"]["first_min_corner_sine"].get<double>());
  CHECK(n["edge_length_over_target"]["median"].get<double>() >= 0.8);
  CHECK_FALSE(n.contains("remesh_alt_1"));
  // The triangle L-block at 0.2 fits in the first pass (median 1.0): no pass runs.
  const nlohmann::json l = run(gmsh_part("lblock_tri"), "lblock_tri", 0.2, surface_only).json["surface"];
  CHECK(l["edge_length_over_target"]["median"].get<double>() >= 0.8);
  CHECK_FALSE(l.contains("remesh_alt_0"));
  CHECK_FALSE(l.contains("remesh"));
}

TEST_CASE("Gmsh quad ball at 0.3: the pairs' chords doubled by §3.1 collapsed again, a better fit, and meshes") {
  const SurfaceMesh in = gmsh_part("ball_quad");
  const io::ComponentOutcome r = run(in, "ball_quad", 0.3);
  const nlohmann::json& s = r.json["surface"];
  INFO(s.dump().substr(0, 3000));
  CHECK(s["coarse"]["used"] == "pair");
  const nlohmann::json& c = s["pair"]["coarsen"];
  CHECK(c["collapses"].get<int>() > 0);
  CHECK(c["quads_before"] == s["pair"]["cancel"]["quads_after"]);
  CHECK(c["quads_after"] == s["pair"]["refine"]["coarse_quads"]);
  CHECK(s["pair"]["coarse_scheme"]["found"] == true);
  CHECK(s["coarse_scheme"] == s["pair"]["coarse_scheme"]);  // the scheme of the coarse mesh used
  const double median = s["edge_length_over_target"]["median"].get<double>();
  CHECK(median >= 0.8);
  CHECK(median <= 1.25);
  check_meshed(r);
  CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
  pipeline::Options off;
  off.surface.coarsen = false;
  off.hex.enabled = false;
  const io::ComponentOutcome q = run(in, "ball_quad", 0.3, off);
  CHECK_FALSE(q.json["surface"]["pair"].contains("coarsen"));
  CHECK(q.json["surface"]["edge_length_over_target"]["mean_abs_log"].get<double>() >
        s["edge_length_over_target"]["mean_abs_log"].get<double>());
}

// A pillow layer tried for quality (hex.pillow_retry_sj, 0.1): the Gmsh quad ball at 0.2 meshes
// without one, but hexes with three faces on its smooth surface are flat (smallest scaled
// Jacobian 0.006); with the pillow layer the smallest is about 0.4, and that mesh is kept.
TEST_CASE("auto pillow for quality: tried below pillow_retry_sj, and kept when its smallest scaled Jacobian is larger") {
  const SurfaceMesh ball = gmsh_part("ball_quad");
  const io::ComponentOutcome with = run(ball, "ball_quad", 0.2);
  check_meshed(with);
  CHECK(with.hex->stats.pillowed);
  CHECK(with.hex->stats.pillow_reason.rfind("the smallest scaled Jacobian without it is", 0) == 0);
  CHECK(with.hex->stats.pillow_retry_min_sj < 0.1);
  CHECK(with.hex->quality.min_scaled_jacobian > with.hex->stats.pillow_retry_min_sj);
  CHECK(with.hex->quality.min_scaled_jacobian > 0.3);
  CHECK(with.json["hex"]["pillow"]["used"] == true);
  CHECK(with.json["hex"]["pillow"]["without_min_scaled_jacobian"] == with.hex->stats.pillow_retry_min_sj);
  // The inner copy reuses the complex glued from split parts (no new search).
  CHECK(with.json["hex"]["pillow"]["reused_split_complex"] == true);
}

// The same with the retry off keeps the flat hexes; the quad notch at 0.3 (0.049 without) tries
// the pillow and keeps its own mesh (0.043 with it), hex for hex the mesh made without the retry.
// The notch's surface is the one before the remeshing passes (session 22), which it now takes.
// In the long label: four hex meshings, slow under the sanitizers.
TEST_CASE("auto pillow for quality: off keeps the plain mesh; not kept when no better" * doctest::skip()) {
  pipeline::Options off;
  off.hex.mesh.pillow_retry_sj = 0;
  off.hex.valence_retry_sj = 0;  // the pillow alone: no valence retry for quality (below) in either run
  const io::ComponentOutcome with = run(gmsh_part("ball_quad"), "ball_quad", 0.2);
  const io::ComponentOutcome without = run(gmsh_part("ball_quad"), "ball_quad", 0.2, off);
  check_meshed(without);
  CHECK_FALSE(without.hex->stats.pillowed);
  CHECK(without.hex->quality.min_scaled_jacobian == with.hex->stats.pillow_retry_min_sj);
  // The reused complex under the pillow: one more hex per surface quad.
  CHECK(with.hex->mesh.hexes.size() == without.hex->mesh.hexes.size() + with.surface.num_faces());
  const SurfaceMesh notch = gmsh_part("notch_quad");
  pipeline::Options unremeshed;
  unremeshed.surface.remesh_alt.clear();
  unremeshed.hex.valence_retry_sj = 0;
  pipeline::Options unremeshed_off = off;
  unremeshed_off.surface.remesh_alt.clear();
  const io::ComponentOutcome kept = run(notch, "notch_quad", 0.3, unremeshed);
  const io::ComponentOutcome plain = run(notch, "notch_quad", 0.3, unremeshed_off);
  check_meshed(kept);
  CHECK_FALSE(kept.hex->stats.pillowed);
  CHECK(kept.hex->stats.pillow_tried.find("not kept: its smallest scaled Jacobian is") != std::string::npos);
  CHECK(kept.json["hex"]["pillow"]["tried"] == kept.hex->stats.pillow_tried);
  CHECK(kept.hex->quality.min_scaled_jacobian == plain.hex->quality.min_scaled_jacobian);
  CHECK(kept.hex->mesh.hexes == plain.hex->mesh.hexes);
}

// The valence retry for quality (hex.valence_retry_sj, 0.1). The quad notch at 0.3 meshes at
// valence weight 1 with a smallest scaled Jacobian of 0.040 (an interior point where 48 hexes
// meet, from the Lemma 5 order under a pillow layer); at weight 5 its own search gives 0.128,
// and that mesh is kept: hex for hex the mesh asked for at weight 5. The triangle notch at 0.3
// gives 0.073 at both weights: the first is kept, hex for hex the mesh made without the retry.
TEST_CASE("valence retry for quality: made below valence_retry_sj, kept when its smallest scaled Jacobian is larger") {
  pipeline::Options off;
  off.hex.valence_retry_sj = 0;
  pipeline::Options five;
  five.hex.mesh.scheme.valence_weight = 5;
  const SurfaceMesh notch = gmsh_part("notch_quad");
  const io::ComponentOutcome kept = run(notch, "notch_quad", 0.3);
  const io::ComponentOutcome first = run(notch, "notch_quad", 0.3, off);
  const io::ComponentOutcome asked = run(notch, "notch_quad", 0.3, five);
  check_meshed(kept);
  check_meshed(first);
  CHECK_FALSE(first.json["hex"].contains("valence_quality_retry"));
  CHECK(first.hex->quality.min_scaled_jacobian < 0.1);
  CHECK(kept.hex->quality.min_scaled_jacobian > first.hex->quality.min_scaled_jacobian);
  CHECK(kept.json["hex"]["valence_quality_retry"]["result"].get<std::string>().find(": kept") != std::string::npos);
  CHECK(kept.json["hex"]["valence_quality_retry"]["kept"] == true);
  CHECK(kept.json["hex"]["valence_quality_retry"]["first_min_scaled_jacobian"] == first.hex->quality.min_scaled_jacobian);
  CHECK(kept.hex->mesh.hexes == asked.hex->mesh.hexes);
  CHECK(kept.hex->mesh.points == asked.hex->mesh.points);
  // Asked for at weight 5 at the start, there is no retry (its weight is not larger).
  CHECK_FALSE(asked.json["hex"].contains("valence_quality_retry"));

  const SurfaceMesh tri = gmsh_part("notch_tri");
  const io::ComponentOutcome tried = run(tri, "notch_tri", 0.3);
  const io::ComponentOutcome plain = run(tri, "notch_tri", 0.3, off);
  check_meshed(tried);
  REQUIRE(plain.hex->quality.min_scaled_jacobian < 0.1);
  CHECK(tried.json["hex"]["valence_quality_retry"]["result"].get<std::string>().find(": not kept") != std::string::npos);
  CHECK(tried.json["hex"]["valence_quality_retry"]["kept"] == false);
  CHECK(tried.hex->mesh.hexes == plain.hex->mesh.hexes);
  CHECK(tried.hex->mesh.points == plain.hex->mesh.points);
}

// A random radial sphere has no feature line, but its approximate sparse triangles bend by more
// than the sharp angle: the pairs' regions must be the sparsification's patches, or points go
// looking for feature lines that are not there (this crashed once). Every size, surface only.
TEST_CASE("random radial spheres refined: the paired triangles' regions are the sparse patches") {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    for (double size : {0.5, 0.3, 0.15}) {
      CAPTURE(seed);
      CAPTURE(size);
      pipeline::Options job;
      job.hex.enabled = false;
      const io::ComponentOutcome r = run(test::build(test::random_radial_sphere(2, seed)), "radial", size, job);
      INFO(r.json["surface"].dump().substr(0, 2000));
      REQUIRE_FALSE(r.failed);
      CHECK(r.json["chords"]["self_intersecting"] == 0);
      CHECK(r.json["surface"].contains("pair") == r.json["surface"]["sparsify"]["used"].get<bool>());
    }
  }
}

// An exact sparsification (tolerance 0) puts no point back on the input: the pairs are then made
// of coplanar triangles only, so every refined point lies on the input. The L-block pairs as
// with the approximation; the boss's cylinder leaves 168 triangles alone, its lanes make a coarse
// mesh of 1110 quads without a scheme found, and the split is used.
TEST_CASE("Gmsh quad L-block and boss, sparsified exactly, pairs of coplanar triangles: every point on the input") {
  for (const char* name : {"lblock_quad", "boss_quad"}) {
    CAPTURE(name);
    const SurfaceMesh in = gmsh_part(name);
    pipeline::Options job;
    job.surface.sparsify_tolerance = 0;
    job.surface.coarse = pipeline::CoarseMode::pair;
    job.hex.enabled = false;
    const io::ComponentOutcome r = run(in, name, 0.2, job);
    const nlohmann::json& s = r.json["surface"];
    INFO(s.dump().substr(0, 3000));
    REQUIRE_FALSE(r.failed);
    CHECK(s["sparsify"]["used"] == true);
    CHECK_FALSE(s.contains("project"));
    CHECK(s["coarse"]["used"] == (std::string(name) == "lblock_quad" ? "pair" : "split"));
    CHECK(r.json["chords"]["self_intersecting"] == 0);
    CHECK(max_distance_to_input(r.surface, in) <= 1e-9);
  }
}

TEST_CASE("Gmsh quad parts: sparsified (§3.4), refined, meshed" * doctest::skip()) {
  for (const auto& [f, size] :
       {std::pair{"lblock_quad.obj", 0.2}, std::pair{"notch_quad.obj", 0.15}, std::pair{"boss_quad.obj", 0.15}}) {
    CAPTURE(f);
    const io::ComponentOutcome r = run(gmsh(f), f, size);
    CHECK(r.json["surface"]["sparsify"]["used"] == true);
    check_meshed(r);
  }
}

TEST_CASE("Gmsh quad parts kept at their density: collapsed, the chords left doubled, meshed" * doctest::skip()) {
  // Before the collapses the boss and the notch (§3.1 alone: 3840 and 4440 quads) found no
  // scheme in 9-17 minutes. docs/benchmarks.md has these runs' figures.
  for (const std::string f : {"lblock_quad.obj", "boss_quad.obj", "notch_quad.obj", "chamfer_quad.obj"}) {
    CAPTURE(f);
    const SurfaceMesh m = gmsh(f);
    const io::ComponentOutcome r = run(m, f, 0);
    check_meshed(r);
    CHECK_FALSE(r.json.contains("cancel_attempts"));
    const auto& col = r.json["surface"]["collapse"];
    CHECK(col["self_crossings_after"].get<std::size_t>() * 5 <= col["self_crossings_before"].get<std::size_t>());
    CHECK(r.json["surface"]["cancel"]["only_self_intersecting"] == true);
    CHECK(r.surface.num_faces() < 3 * m.num_faces());  // 1.4-2.1 times here; §3.1 alone: more than 4 times
  }
}
