#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "hex/complex.h"
#include "hex/mesh_component.h"
#include "hex/scheme.h"
#include "io/model.h"
#include "io/surface_io.h"
#include "pipeline/coarse_candidates.h"
#include "surface/cancel.h"
#include "surface/quadrangulate.h"
#include "surface/refine.h"

#include "hex_stage.h"
#include "test_meshes.h"

using namespace hexcycle;
using namespace hexcycle::hex;
using hexcycle::test::mesh_component;

namespace {

// Hexes per edge of a hex mesh, by point pair.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_valences(const HexMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> ev;
  for (const EdgeHex& e : edge_hexes(m)) ++ev[{e.u, e.v}];
  return ev;
}

// The first component of a file under tests/data (`rel`: "hex/boss.obj"), as the job loads it.
SurfaceMesh data_surface(const std::string& rel) {
  return io::load_model_file(rel, std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/" + rel, {}).components.at(0).mesh;
}

// Default job options with the untangling starved to `rounds` rounds of `iterations`
// iterations, no pillow and no split: a complex that is hard to untangle then fails.
HexOptions starved_options(const std::string& component, int rounds, int iterations) {
  HexOptions o;
  o.component = component;
  o.group = 1;
  o.pillow = PillowMode::never;
  o.split = SplitMode::never;
  o.embed.smoothing.max_untangle_rounds = rounds;
  o.embed.smoothing.untangle_iterations = iterations;
  return o;
}

// A Gmsh-made triangulated ball (tests/data/surface, 114 triangles) split into 342 quads: a
// smooth surface whose chords all run around one of its corners, so first sheets have walls
// almost coplanar with their outer faces.
SurfaceMesh gmsh_ball() {
  PolyMesh p = io::read_surface(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/ball_tri.obj");
  return surface::quadrangulate(test::build(std::move(p))).mesh;
}

// Interior edges (an end off the surface) of a peel's complex in other than four hexes.
std::size_t irregular_interior_edges(const SurfaceMesh& s, double valence_weight) {
  SchemeOptions so;
  so.valence_weight = valence_weight;
  const PeelResult p = peel(s, so, std::nullopt, "x");
  std::size_t k = 0;
  for (const auto& [e, c] : edge_valences(p.mesh)) k += (e.first >= s.num_vertices() || e.second >= s.num_vertices()) && c != 4;
  return k;
}

}  // namespace

TEST_CASE("pillow_inner_surface: same connectivity, every vertex moved inward by depth times its mean edge") {
  const SurfaceMesh s = test::build(o_grid_cylinder(4, 2, 3));
  const SurfaceMesh in = pillow_inner_surface(s, 0.3);
  REQUIRE(in.num_vertices() == s.num_vertices());
  REQUIRE(in.num_faces() == s.num_faces());
  for (FaceId f : s.faces()) CHECK(in.face_vertices(f) == s.face_vertices(f));
  for (VertexId v : s.vertices()) {
    double mean = 0;
    int k = 0;
    const HalfedgeId h0 = s.halfedge(v);
    HalfedgeId h = h0;
    do {
      mean += norm(s.position(s.to(h)) - s.position(v));
      ++k;
      h = s.rotate(h);
    } while (h != h0);
    CHECK(norm(in.position(v) - s.position(v)) == doctest::Approx(0.3 * mean / k));
    // Inward: below the plane of every face at v, the cylinder being convex.
    h = h0;
    do {
      const HalfedgeId f = s.halfedge(s.face(h));
      const Vec3 n =
          cross(s.position(s.to(s.next(f))) - s.position(s.from(f)), s.position(s.to(s.next(s.next(f)))) - s.position(s.to(f)));
      CHECK(dot(in.position(v) - s.position(v), n) < 0);
      h = s.rotate(h);
    } while (h != h0);
  }
}

TEST_CASE("pillow always: one layer hex per quad on top of the inner mesh, a valid complex, boundary exact") {
  const SurfaceMesh s = test::build(box_surface(2, 3, 4));
  HexOptions o;
  o.pillow = PillowMode::always;
  const MeshComponentResult r = mesh_component(s, o, std::nullopt);
  CHECK(r.stats.pillowed);
  CHECK(r.stats.pillow_reason == "asked for");
  CHECK(r.mesh.hexes.size() == s.num_faces() + 2 * 3 * 4);
  CHECK(r.quality.inverted == 0);
  CHECK(r.quality.min_scaled_jacobian > 0.2);
  for (VertexId v : s.vertices()) CHECK(r.mesh.points[v.idx()] == s.position(v));
  // The first |Q| hexes are the layer: top face = an input quad, in sheet 0.
  for (FaceId f : s.faces()) {
    const auto& hx = r.mesh.hexes[f.idx()];
    const std::vector<VertexId> fv = s.face_vertices(f);
    for (std::size_t k = 0; k < 4; ++k) CHECK(hx[k + 4] == fv[k].idx());
    CHECK(r.hex_sheet[f.idx()] == 0);
  }
  validate_hex_complex(r.mesh, s);  // mesh_component checked it; once more on the result handed out
  // No layer point is on the input surface but the top corners.
  for (std::size_t h = 0; h < s.num_faces(); ++h) {
    for (std::size_t k = 0; k < 4; ++k) CHECK(r.mesh.hexes[h][k] >= s.num_vertices());
  }
}

TEST_CASE("pillow auto, no split: a smooth ball pins a first sheet; with the pillow the mesh is valid") {
  const SurfaceMesh s = gmsh_ball();
  REQUIRE(s.num_faces() == 342);
  const PeelResult plain = peel(s, SchemeOptions{}, std::nullopt, "ball");
  CHECK(std::any_of(plain.steps.begin(), plain.steps.end(), [](const SchemeStep& st) { return st.pinned; }));
  HexOptions o;
  o.component = "ball";
  o.split = SplitMode::never;  // (the split of §4 avoids the pins: next test)
  const MeshComponentResult r = mesh_component(s, o, std::nullopt);
  CHECK(r.stats.pillowed);
  CHECK(r.stats.pillow_reason.find("pinned") != std::string::npos);
  CHECK(r.quality.inverted == 0);
  CHECK(r.quality.min_scaled_jacobian > 0.05);
  for (VertexId v : s.vertices()) CHECK(r.mesh.points[v.idx()] == s.position(v));
}

TEST_CASE("valence term: fewer irregular interior edges over a family of cylinders, none on cubed spheres") {
  std::size_t with = 0, without = 0;
  for (int n = 1; n <= 4; ++n) {
    for (int rings = 1; rings <= 3; ++rings) {
      const SurfaceMesh s = test::build(o_grid_cylinder(n, rings, 3));
      with += irregular_interior_edges(s, 1);
      without += irregular_interior_edges(s, 0);
    }
  }
  INFO("irregular interior edges with the valence term ", with, ", without ", without);
  CHECK(with < without);
  for (int n = 2; n <= 4; ++n) CHECK(irregular_interior_edges(test::build(cubed_sphere(n)), 1) == 0);
}

TEST_CASE("split (§4): balls are cut where no chord is attractive; the glued complex is valid and better") {
  // The bundled cubed sphere: no chord is attractive (no sharp edge), one split into halves.
  const SurfaceMesh cubed = test::build(cubed_sphere(4));
  HexOptions o;
  o.component = "cubed";
  const std::optional<SchemeStep> first = best_first_step(cubed, o.scheme);
  REQUIRE(first);
  CHECK(first->score < o.attractive_score);
  const MeshComponentResult split = mesh_component(cubed, o, std::nullopt);
  CHECK(split.stats.splits >= 1);
  CHECK_FALSE(split.stats.pillowed);
  CHECK(split.quality.inverted == 0);
  for (VertexId v : cubed.vertices()) CHECK(split.mesh.points[v.idx()] == cubed.position(v));
  validate_hex_complex(split.mesh, cubed);
  o.split = SplitMode::never;
  const MeshComponentResult whole = mesh_component(cubed, o, std::nullopt);
  CHECK(whole.stats.splits == 0);
  INFO("min scaled Jacobian split ", split.quality.min_scaled_jacobian, ", whole ", whole.quality.min_scaled_jacobian);
  CHECK(split.quality.min_scaled_jacobian > whole.quality.min_scaled_jacobian + 0.2);
  CHECK(split.quality.mean_scaled_jacobian > whole.quality.mean_scaled_jacobian);

  // The Gmsh ball: split instead of pillowed, valid.
  const SurfaceMesh ball = gmsh_ball();
  o.split = SplitMode::automatic;
  const MeshComponentResult r = mesh_component(ball, o, std::nullopt);
  CHECK(r.stats.splits >= 1);
  CHECK(r.quality.inverted == 0);
  validate_hex_complex(r.mesh, ball);
  for (const MeshComponentResult* m : {&split, &r}) {
    for (const SchemeStep& st : m->scheme) {
      CHECK(st.chord.u < m->mesh.points.size());
      CHECK(st.chord.v < m->mesh.points.size());
      CHECK(st.chord.u != st.chord.v);
    }
  }

  // A box has attractive chords (its edges are sharp): never split.
  const SurfaceMesh box = test::build(box_surface(3, 4, 5));
  const MeshComponentResult b = mesh_component(box, o, std::nullopt);
  CHECK(b.stats.splits == 0);
  CHECK(b.mesh.hexes.size() == 60);
}

TEST_CASE("pillow after a split: the inner copy takes the split complex as it is, no second search") {
  const SurfaceMesh s = test::build(cubed_sphere(4));
  HexOptions o;
  o.component = "cubed";
  const MeshComponentResult split = mesh_component(s, o, std::nullopt);
  REQUIRE(split.stats.splits >= 1);
  REQUIRE_FALSE(split.stats.pillowed);
  o.pillow = PillowMode::always;
  const MeshComponentResult r = mesh_component(s, o, std::nullopt);
  CHECK(r.stats.pillowed);
  CHECK(r.stats.pillow_reused_split);
  CHECK(r.stats.splits == split.stats.splits);  // the splits of the one search, none for the copy
  // Layer first (one hex per quad), then the split complex on the copy's points (ids + n).
  const auto n = static_cast<std::uint32_t>(s.num_vertices());
  REQUIRE(r.mesh.hexes.size() == s.num_faces() + split.mesh.hexes.size());
  for (std::size_t k = 0; k < split.mesh.hexes.size(); ++k) {
    auto expect = split.mesh.hexes[k];
    for (auto& i : expect) i += n;
    CHECK(r.mesh.hexes[s.num_faces() + k] == expect);
  }
  validate_hex_complex(r.mesh, s);
  CHECK_FALSE(find_thin_interior_edge(r.mesh, s));
  CHECK(r.quality.inverted == 0);
  for (VertexId v : s.vertices()) CHECK(r.mesh.points[v.idx()] == s.position(v));
  // The copy's points are free: none of the layer's bottom points is on the input surface.
  for (std::size_t h = 0; h < s.num_faces(); ++h) {
    for (std::size_t k = 0; k < 4; ++k) CHECK(r.mesh.hexes[h][k] >= n);
  }
}

TEST_CASE("Lemma 5 with a split coarse complex: the inserted curves peeled, the coarse surface left split and glued") {
  // The cubed sphere meshes only through a §4 split (no chord is attractive), so no order of its
  // chords is a scheme to hand over. Its refinement's inserted curves, peeled in reverse insertion
  // order, leave the cubed sphere's connectivity, which is split and glued on.
  const SurfaceMesh coarse = test::build(cubed_sphere(4));
  surface::DensityField uniform = surface::DensityField::uniform(0.2);
  const surface::RefineResult rr = surface::refine(coarse, uniform);
  const Scheme order = pipeline::lemma5_scheme(coarse, rr, {0, 0, 0}, "lemma5", nullptr);  // coarse part: no scheme
  REQUIRE(order.inserted > 0);
  HexOptions o;
  o.component = "lemma5";
  HexStats st;
  const std::optional<PeelResult> p = lemma5_complex(rr.mesh, o, order, st);
  auto valid = [&](const std::optional<PeelResult>& c, const HexStats& s) {
    REQUIRE(c);
    CHECK(s.lemma5_glued);
    CHECK(validate_hex_complex(c->mesh, rr.mesh).euler == 1);
    CHECK_FALSE(find_thin_interior_edge(c->mesh, rr.mesh));
  };
  valid(p, st);
  CHECK(st.splits >= 1);
  // The first steps eliminate exactly the inserted curves.
  const ChordSet cs = compute_chords(rr.mesh);
  std::set<std::uint32_t> inserted, peeled;
  for (std::size_t k = 0; k < order.inserted; ++k) inserted.insert(*chord_of_edge(rr.mesh, cs, order.order[k]));
  REQUIRE(p->steps.size() > order.inserted);
  for (std::size_t k = 0; k < order.inserted; ++k) peeled.insert(*chord_of_edge(rr.mesh, cs, p->steps[k].chord));
  CHECK(peeled == inserted);
  HexStats again_stats;
  const std::optional<PeelResult> again = lemma5_complex(rr.mesh, o, order, again_stats);  // deterministic
  REQUIRE(again);
  CHECK(again->mesh.hexes == p->mesh.hexes);
  CHECK(again->mesh.points == p->mesh.points);
  // Without the coarse mesh the peeled surface itself is searched (its geometry is the initial
  // embedding's). There a level-2 split's parts both join points 32 and 42 of C by an edge (an
  // input edge on one side, inside the other): glued, a face lies in three hexes. That split is
  // given up (meet_outside_disc), and another one glues.
  Scheme bare = order;
  bare.coarse = SurfaceMesh{};
  bare.coarse_face.clear();
  HexStats bare_stats;
  const std::optional<PeelResult> q = lemma5_complex(rr.mesh, o, bare, bare_stats);
  valid(q, bare_stats);
  CHECK(bare_stats.splits_rejected >= 1);
  CHECK_THROWS_AS(lemma5_complex(rr.mesh, o, Scheme{order.order, 0, {}, {}}, st), std::invalid_argument);
}

TEST_CASE("mesh_component takes the Lemma 5 way when the geometric peel of a refinement fails") {
  // A cancelled random radial sphere (seed 7, 120 quads) refined to 0.25: without backtracking
  // the geometric peel of the refinement dead-ends, and the order names only the inserted curves
  // (no coarse scheme to follow). The Lemma 5 complex meshes it: the coarse surface's own complex
  // (with a §4 split) glued under the inserted curves' sheets.
  const SurfaceMesh coarse = surface::cancel_self_intersections(test::build(test::random_radial_sphere(1, 7))).mesh;
  const surface::DensityField field = surface::DensityField::uniform(0.25);
  const surface::RefineResult rr = surface::refine(coarse, field);
  Scheme order = pipeline::lemma5_scheme(coarse, rr, {0, 0, 0}, "lemma5", nullptr);
  order.order.resize(order.inserted);
  HexOptions o;
  o.component = "radial7";
  o.scheme.max_backtracks = 0;
  SchemeOptions plain = o.scheme;
  plain.lookahead_max_faces = 0;
  plain.combinatorial = false;
  CHECK_THROWS_AS(peel(rr.mesh, plain, std::nullopt, "plain"), MeshingError);
  const MeshComponentResult r = mesh_component(rr.mesh, o, order);
  CHECK(r.stats.lemma5_glued);
  CHECK(r.stats.splits >= 1);
  CHECK(r.quality.inverted == 0);
  validate_hex_complex(r.mesh, rr.mesh);
  CHECK_FALSE(find_thin_interior_edge(r.mesh, rr.mesh));
  for (VertexId v : rr.mesh.vertices()) CHECK(r.mesh.points[v.idx()] == rr.mesh.position(v));
}

// A failed smoothing says how the untangling went, so that a user can tell whether more rounds
// (stages.hex.untangle_rounds) might help. Starved of iterations, the boss (tests/data/hex, whose
// peel embedding has inverted hexes) is still untangling when the rounds run out.
TEST_CASE("a smoothing failure gives the untangling's inverted corners, first and last round") {
  const SurfaceMesh s = data_surface("hex/boss.obj");
  HexOptions o = starved_options("boss", 12, 1);
  std::string why;
  try {
    (void)mesh_component(s, o, std::nullopt);
  } catch (const MeshingError& e) {
    CHECK(e.stage() == Stage::hex_smoothing);
    why = e.why();
  }
  INFO(why);
  REQUIRE_FALSE(why.empty());
  const std::string head = "; untangling: ", after_first = " inverted corners after round 1, ";
  const std::size_t at = why.find(head);
  REQUIRE(at != std::string::npos);
  const std::size_t first = std::stoul(why.substr(at + head.size()));
  const std::size_t mid = why.find(after_first, at);
  REQUIRE(mid != std::string::npos);
  const std::size_t last = std::stoul(why.substr(mid + after_first.size()));
  CHECK(why.find(" after round 12 (still falling: more rounds, stages.hex.untangle_rounds, may help)", mid) != std::string::npos);
  CHECK(last < first);
  CHECK(last > 0);
}

TEST_CASE("without a complex of the coarse mesh the Lemma 5 retry is skipped, and the failure says why") {
  // The 54-quad surface without any feasible elimination (tests/data/scheme), refined: its
  // Lemma 5 order has the inserted curves but no coarse scheme, and the coarse mesh itself finds
  // no complex. A retry with the Lemma 5 complex first would repeat the attempt that failed.
  const SurfaceMesh coarse = data_surface("scheme/no_scheme.obj");
  const surface::DensityField field = surface::DensityField::uniform(0.3);
  const surface::RefineResult rr = surface::refine(coarse, field);
  const Scheme order = pipeline::lemma5_scheme(coarse, rr, {0, 0, 0}, "no_scheme", nullptr);
  REQUIRE(order.inserted > 0);
  REQUIRE(order.coarse.num_faces() == coarse.num_faces());
  HexOptions o;
  o.component = "no_scheme";
  o.split = SplitMode::never;
  o.pillow = PillowMode::never;
  o.scheme.max_backtracks = 0;
  o.scheme.lookahead_max_faces = 0;
  o.scheme.combinatorial = false;
  std::string why;
  try {
    mesh_component(rr.mesh, o, order);
  } catch (const MeshingError& e) {
    why = e.why();
  }
  CHECK(why.find("no retry with the Lemma 5 complex first: the coarse mesh found no complex") != std::string::npos);
  CHECK(why.find("without the Lemma 5 complex") == std::string::npos);
  HexStats st;
  CHECK_FALSE(lemma5_complex(rr.mesh, o, order, st));
  CHECK(st.lemma5_coarse_failed);
}

TEST_CASE("a complex that does not smooth is retried once with the larger valence weight") {
  // The flange (tests/data/hex) with the untangling starved to 8 rounds of 5 iterations: the
  // complex of the default weight (1) keeps inverted hexes, the one of weight 5 untangles.
  const SurfaceMesh s = data_surface("hex/flange.obj");
  pipeline::HexStageOptions o;
  o.mesh = starved_options("flange", 8, 5);
  REQUIRE(o.mesh.scheme.valence_weight == 1);
  REQUIRE(o.valence_retry == 5);
  const pipeline::HexStageResult r = pipeline::run_hex_stage(s, o, std::nullopt);
  REQUIRE(r.mesh);
  CHECK(r.valence_retry.rfind("stage hex smoothing: ", 0) == 0);
  CHECK(r.mesh->quality.inverted == 0);
  validate_hex_complex(r.mesh->mesh, s);
  // The same as asking for weight 5 from the start (the retry is that attempt).
  pipeline::HexStageOptions five = o;
  five.mesh.scheme.valence_weight = 5;
  const pipeline::HexStageResult direct = pipeline::run_hex_stage(s, five, std::nullopt);
  REQUIRE(direct.mesh);
  CHECK(direct.valence_retry.empty());
  CHECK(direct.mesh->mesh.hexes == r.mesh->mesh.hexes);
  CHECK(direct.mesh->mesh.points == r.mesh->mesh.points);
  // Without the retry the first failure stands; with both failing, the message has both.
  CHECK_THROWS_WITH_AS(mesh_component(s, o.mesh, std::nullopt, 0), doctest::Contains("stage hex smoothing"), MeshingError);
  CHECK_THROWS_WITH_AS(mesh_component(s, starved_options("flange", 4, 1), std::nullopt),
                       doctest::Contains("; before that, with the valence weight 1, stage hex smoothing: "), MeshingError);
}

TEST_CASE("a separator whose Algorithm 1 disc has a vertex of two neighbours is not used (no internal error)") {
  // Splitting this surface meets, at split level 1, two separators whose discs have a vertex
  // with two neighbours (two arcs leaving a corner quad cross at once). They used to fail the
  // Lemma 9 check (std::logic_error, exit 3); now they are skipped, and the surface, which has
  // no perfect scheme, fails as a MeshingError.
  const SurfaceMesh s = test::build(io::read_surface(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/hex/degenerate_disc.obj"));
  REQUIRE(s.num_faces() == 162);
  HexOptions o;
  o.component = "degenerate_disc";
  CHECK_THROWS_AS(mesh_component(s, o, std::nullopt), MeshingError);
}
