#include <doctest/doctest.h>

#include <map>
#include <set>

#include <fstream>
#include <sstream>
#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"

#include "graded_instances.h"
#include "surface/cancel.h"
#include "surface/collapse.h"
#include "surface/quadrangulate.h"
#include "test_meshes.h"

using namespace hexcycle;
using namespace hexcycle::surface;

namespace {

using test::build;

// Simple, 3-connected, genus 0, every chord simple.
void check_lemma1(const SurfaceMesh& m) {
  m.validate();
  CHECK(m.is_quad_mesh());
  CHECK(is_connected(m));
  CHECK(genus(m) == 0);
  CHECK(!find_non_simple(m));
  CHECK(!find_3connectivity_violation(m));
  const ChordSet s = compute_chords(m);
  CHECK(s.self_intersecting() == 0);
  const test::ChordFacts facts = test::chord_facts_by_union_find(m);
  CHECK(facts.self_intersecting == 0);
}

// A pentagonal prism: two pentagons and five quads.
PolyMesh pentagonal_prism() {
  PolyMesh m;
  for (int z = 0; z < 2; ++z)
    for (int i = 0; i < 5; ++i) m.points.push_back({std::cos(1.2566370614359172 * i), std::sin(1.2566370614359172 * i), 1.0 * z});
  m.add_face({0, 4, 3, 2, 1});
  m.add_face({5, 6, 7, 8, 9});
  for (std::uint32_t i = 0; i < 5; ++i) m.add_face({i, (i + 1) % 5, 5 + (i + 1) % 5, 5 + i});
  return m;
}

// A cube with a point on one top edge: a hexagon and a pentagon meet in two edges at a vertex of
// degree 2, which no quadrangulation into a 3-connected mesh can keep.
PolyMesh degree_two_box() {
  PolyMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {0.5, 0, 1}};
  m.add_face({0, 3, 2, 1});
  m.add_face({4, 8, 5, 6, 7});
  m.add_face({0, 1, 5, 8, 4});
  m.add_face({2, 3, 7, 6});
  m.add_face({1, 2, 6, 5});
  m.add_face({0, 4, 7, 3});
  return m;
}

}  // namespace

TEST_CASE("quadrangulate: an all-quad input is kept, triangles and n-gons become quads") {
  const SurfaceMesh box = build(box_surface(2, 2, 2));
  const QuadrangulateResult kept = quadrangulate(box);
  CHECK(!kept.stats.split);
  CHECK(kept.mesh.num_faces() == box.num_faces());

  const SurfaceMesh tri = build(test::cut_quads(cubed_sphere(2)));
  const QuadrangulateResult q = quadrangulate(tri);
  CHECK(q.stats.split);
  CHECK(q.stats.input_triangles == tri.num_faces());
  CHECK(q.mesh.num_faces() == 3 * tri.num_faces());
  CHECK(q.mesh.num_vertices() == tri.num_vertices() + tri.num_edges() + tri.num_faces());
  for (VertexId v : tri.vertices()) CHECK(q.mesh.position(v) == tri.position(v));
  CHECK(q.mesh.is_quad_mesh());
  CHECK(!find_non_simple(q.mesh));
  CHECK(!find_3connectivity_violation(q.mesh));
  // Every new quad lies in the plane of its triangle: its corners are coplanar.
  for (FaceId f : q.mesh.faces()) {
    const auto vs = q.mesh.face_vertices(f);
    const Vec3 a = q.mesh.position(vs[0]), b = q.mesh.position(vs[1]), c = q.mesh.position(vs[2]), d = q.mesh.position(vs[3]);
    CHECK(std::abs(dot(cross(b - a, c - a), d - a)) < 1e-12);
  }

  const SurfaceMesh mixed = build(pentagonal_prism());
  const QuadrangulateResult qm = quadrangulate(mixed);
  CHECK(qm.stats.input_polygons == 2);
  CHECK(qm.stats.input_quads == 5);
  CHECK(qm.mesh.num_faces() == 5 + 5 + 4 * 5);
  CHECK(qm.mesh.num_faces() % 2 == 0);
  CHECK(!find_3connectivity_violation(qm.mesh));
}

TEST_CASE("quadrangulate: keeps a torus a torus, rejects graphs that are not 3-connected") {
  // A torus: 4x4 quad grid with periodic identification.
  PolyMesh torus;
  const int n = 4;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * 3.14159265358979 * i / n, b = 2 * 3.14159265358979 * j / n;
      torus.points.push_back({(2 + std::cos(b)) * std::cos(a), (2 + std::cos(b)) * std::sin(a), std::sin(b)});
    }
  auto id = [n](int i, int j) { return static_cast<std::uint32_t>(((j % n) * n) + (i % n)); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) torus.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  // A surface with handles is quadrangulated as any other (the hex stage cuts it into a ball):
  // the genus is kept and the chords are simple.
  const SurfaceMesh t = build(torus);
  const QuadrangulateResult tq = quadrangulate(t);
  CHECK(genus(tq.mesh) == 1);
  CHECK(compute_chords(tq.mesh).self_intersecting() == 0);
  // A non-3-connected quad input (the radial graph of a polygon) is rejected too.
  CHECK_THROWS_AS(quadrangulate(build(test::radial_of_polygon(4))), MeshingError);
  CHECK_THROWS_AS(quadrangulate(build(degree_two_box())), MeshingError);
}

TEST_CASE("cancel: split_quads doubles every chord") {
  const SurfaceMesh m = build(box_surface(2, 1, 1));
  const SurfaceMesh s = split_quads(m);
  s.validate();
  CHECK(s.num_faces() == 4 * m.num_faces());
  const ChordSet a = compute_chords(m), b = compute_chords(s);
  CHECK(b.chords.size() == 2 * a.chords.size());
}

TEST_CASE("cancel: a mesh without self-intersections is kept") {
  const SurfaceMesh m = build(cubed_sphere(3));
  const CancelResult r = cancel_self_intersections(m);
  CHECK(!r.stats.split);
  CHECK(r.mesh.num_faces() == m.num_faces());
  CHECK(r.stats.crossings_cancelled == 0);
}

// The chords of the split mesh that pass no block are the chords of the output, quad by quad.
std::size_t check_untouched_chords(const SurfaceMesh& input, const CancelResult& r) {
  const SurfaceMesh split = split_quads(input);
  const ChordSet sc = compute_chords(split);
  const ChordSet oc = compute_chords(r.mesh);
  std::map<std::pair<std::uint32_t, std::uint32_t>, FaceId> out_face;  // (input face, child) -> output face
  for (FaceId f : r.mesh.faces()) {
    if (r.origin[f.idx()].piece < 4) out_face[{r.origin[f.idx()].face.idx(), r.origin[f.idx()].piece}] = f;
  }
  std::set<std::uint32_t> blocks;
  for (FaceId f : r.mesh.faces()) {
    if (r.origin[f.idx()].piece >= 4) blocks.insert(r.origin[f.idx()].face.idx());
  }
  std::set<std::vector<std::uint32_t>> out_sequences;
  for (const Chord& c : oc.chords) {
    std::vector<std::uint32_t> seq;
    for (FaceId q : c.quads) seq.push_back(q.idx());
    out_sequences.insert(test::canonical_cycle(seq));
  }
  std::size_t untouched = 0;
  for (const Chord& c : sc.chords) {
    bool touches = false;
    std::vector<std::uint32_t> seq;
    for (FaceId q : c.quads) {
      const std::uint32_t parent = q.idx() / 4, child = q.idx() % 4;
      if (blocks.count(parent)) touches = true;
      else seq.push_back(out_face.at({parent, child}).idx());
    }
    if (touches) continue;
    ++untouched;
    CHECK(out_sequences.count(test::canonical_cycle(seq)) == 1);
  }
  return untouched;
}

TEST_CASE("cancel: random radial spheres (self-intersecting chords) become Lemma-1 clean") {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const SurfaceMesh m = build(test::random_radial_sphere(2 + static_cast<int>(seed % 3), seed));
    if (find_3connectivity_violation(m) || find_non_simple(m)) continue;
    const ChordSet before = compute_chords(m);
    const CancelResult r = cancel_self_intersections(m);
    CAPTURE(seed);
    CHECK(r.stats.self_intersecting_before == before.self_intersecting());
    std::size_t crossing_quads = 0;
    for (const Chord& c : before.chords) crossing_quads += c.self_crossings;
    CHECK(r.stats.crossings_cancelled == crossing_quads);
    CHECK(r.mesh.num_faces() == 4 * m.num_faces() + 8 * crossing_quads);
    check_lemma1(r.mesh);
    check_untouched_chords(m, r);
  }
}

namespace {

// cancel with only_self_intersecting, checked against the input's chords: Lemma 1 on the output,
// the quad count (a quad is split across each doubled chord through it, the template where one
// crosses itself), and every simple chord of the input still there, one quad longer for each
// quad of it that a doubled chord crosses.
void check_selective_cancel(const SurfaceMesh& m) {
  const ChordSet before = compute_chords(m);
  CancelOptions o;
  o.only_self_intersecting = true;
  const CancelResult r = cancel_self_intersections(m, o);
  check_lemma1(r.mesh);
  std::size_t quads = 0;
  std::map<std::uint32_t, std::size_t> pieces;  // per input face: its output faces, by origin
  for (const FaceOrigin& origin : r.origin) ++pieces[origin.face.idx()];
  REQUIRE(r.origin.size() == r.mesh.num_faces());
  for (FaceId f : m.faces()) {
    const auto& fc = before.face_chords[f.idx()];
    const bool d0 = !before.chords[fc[0]].simple(), d1 = !before.chords[fc[1]].simple();
    const std::size_t want = d0 && d1 ? (fc[0] == fc[1] ? 12 : 4) : (d0 || d1 ? 2 : 1);
    quads += want;
    CHECK(pieces[f.idx()] == want);
  }
  CHECK(r.mesh.num_faces() == quads);
  std::multiset<std::size_t> want, got;
  for (std::uint32_t ci = 0; ci < before.chords.size(); ++ci) {
    const Chord& c = before.chords[ci];
    if (!c.simple()) continue;
    std::size_t len = c.length();
    for (FaceId f : c.quads) {
      const auto& fc = before.face_chords[f.idx()];
      const std::uint32_t other = fc[0] == ci ? fc[1] : fc[0];
      len += before.chords[other].simple() ? 0 : 1;
    }
    want.insert(len);
  }
  for (const Chord& c : compute_chords(r.mesh).chords) got.insert(c.length());
  for (std::size_t len : want) {
    const auto it = got.find(len);
    CHECK(it != got.end());
    if (it != got.end()) got.erase(it);
  }
  CHECK(r.stats.crossings_cancelled > 0);
}

}  // namespace

TEST_CASE("cancel: doubling only the self-intersecting chords (after collapses) is Lemma-1 clean too") {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const SurfaceMesh m = build(test::random_radial_sphere(2 + static_cast<int>(seed % 3), seed));
    if (find_3connectivity_violation(m) || find_non_simple(m) || compute_chords(m).self_intersecting() == 0) continue;
    CAPTURE(seed);
    check_selective_cancel(m);
  }
  for (const char* part : {"boss", "notch", "lblock", "chamfer"}) {
    CAPTURE(part);
    const SurfaceMesh in =
        build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + part + "_quad.obj"));
    const SurfaceMesh collapsed = collapse_self_crossings(in).mesh;
    REQUIRE(compute_chords(collapsed).self_intersecting() > 0);  // what the collapses leave
    check_selective_cancel(collapsed);
  }
}

TEST_CASE("cancel: the radial graph of an odd polygon (one chord through every quad twice)") {
  for (int n : {3, 5, 7}) {
    const SurfaceMesh m = build(test::radial_of_polygon(n));
    CHECK(compute_chords(m).self_intersecting() == 1);
    CancelOptions o;
    o.require_3connected = false;
    const CancelResult r = cancel_self_intersections(m, o);
    CHECK(r.stats.crossings_cancelled == static_cast<std::size_t>(n));
    CHECK(r.mesh.num_faces() == static_cast<std::size_t>(12 * n));
    r.mesh.validate();
    CHECK(compute_chords(r.mesh).self_intersecting() == 0);
    CHECK(genus(r.mesh) == 0);
    // The input is not 3-connected, so the default options reject it.
    CHECK_THROWS_AS(cancel_self_intersections(m), MeshingError);
  }
}

namespace {
SurfaceMesh load_data(const std::string& name) {
  return build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + name));
}
}  // namespace

TEST_CASE("cancel: Gmsh recombined quad surfaces and quadrangulated triangle surfaces") {
  std::size_t total_cancelled = 0, untouched = 0;
  for (const char* name : {"ball", "boss", "lblock", "notch"}) {
    CAPTURE(std::string(name));
    const SurfaceMesh quad = load_data(std::string(name) + "_quad.obj");
    const ChordSet before = compute_chords(quad);
    const CancelResult r = cancel_self_intersections(quad);
    CHECK(r.stats.self_intersecting_before == before.self_intersecting());
    CHECK(r.stats.self_intersecting_after == 0);
    total_cancelled += r.stats.crossings_cancelled;
    check_lemma1(r.mesh);
    untouched += check_untouched_chords(quad, r);
    // Input vertices keep their ids and positions.
    for (VertexId v : quad.vertices()) CHECK(r.mesh.position(v) == quad.position(v));

    const SurfaceMesh tri = load_data(std::string(name) + "_tri.obj");
    const QuadrangulateResult q = quadrangulate(tri);
    const CancelResult rt = cancel_self_intersections(q.mesh);
    check_lemma1(rt.mesh);
    total_cancelled += rt.stats.crossings_cancelled;
  }
  CHECK(total_cancelled > 0);
  CHECK(untouched > 0);
}

// ---------------------------------------------------------------- refinement (§3.2)
#include <random>

#include "surface/refine.h"
#include "surface/refine_detail.h"

namespace {

// Σ over curves of copies × (1 per cycle pass, 2 per path edge) reproduces x on every edge; every
// cycle closes and visits each quad once; every path is simple.
void check_decomposition(const SurfaceMesh& m, const std::vector<std::int64_t>& x, const detail::Decomposition& d) {
  std::vector<std::int64_t> sum(m.num_edges(), 0);
  for (const detail::Curve& c : d.curves) {
    CHECK(c.copies >= 1);
    std::set<std::uint32_t> seen;
    for (std::size_t j = 0; j < c.passes.size(); ++j) {
      const detail::Pass& p = c.passes[j];
      CHECK(seen.insert(p.quad.idx()).second);
      if (p.in.valid()) CHECK(m.face(p.in) == p.quad);
      if (p.out.valid()) {
        CHECK(m.face(p.out) == p.quad);
        sum[SurfaceMesh::edge(p.out).idx()] += c.copies * (c.kind == detail::Curve::Kind::path ? 2 : 1);
        const detail::Pass& q = c.passes[(j + 1) % c.passes.size()];
        if (c.kind != detail::Curve::Kind::path || j + 1 < c.passes.size()) CHECK(q.in == SurfaceMesh::twin(p.out));
      }
    }
    if (c.kind == detail::Curve::Kind::path) {
      CHECK(!c.passes.front().in.valid());
      CHECK(!c.passes.back().out.valid());
      CHECK(c.passes.size() >= 2);
    }
  }
  CHECK(sum == x);
}

DensityField uniform(double h) { return DensityField::uniform(h); }

double median_ratio(const SurfaceMesh& m, const DensityField& f) {
  std::vector<double> r;
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 a = m.position(m.from(h)), b = m.position(m.to(h));
    r.push_back(norm(b - a) / f.size_at((a + b) * 0.5, m.group(m.face(h))));
  }
  std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
  return r[r.size() / 2];
}

}  // namespace

TEST_CASE("refine: keep returns the mesh; uniform density on a box is a grid refinement") {
  const SurfaceMesh m = build(box_surface(2, 1, 1, 2, 1, 1));
  DensityField keep;
  CHECK(refine(m, keep).mesh.num_faces() == m.num_faces());
  const DensityField f = uniform(0.1);
  const RefineResult r = refine(m, f);
  CHECK(!r.stats.fallback_used);
  CHECK(check_refinement(m, r.mesh, r.subdivisions).empty());
  // 20 × 10 × 10 box: 2 (20·10 + 10·10 + 10·20) quads.
  CHECK(r.mesh.num_faces() == 2 * (200 + 100 + 200));
  CHECK(median_ratio(r.mesh, f) == doctest::Approx(1.0).epsilon(0.01));
  CHECK(r.order.chords.size() == compute_chords(r.mesh).chords.size());
}

// Graded fields that the general layout used to get wrong (each fell back to the chord-uniform
// refinement): paths of multiplicity two whose end turn-backs crossed only their own chord (a flat
// refined quad with all four corners on one coarse edge; for a path over one edge, two such quads
// glued into a pillow), and turning curves drawn straight across the corner they cut, on the
// wrong side of the quad's centre. Now the general layout holds Lemmas 3-4 without a fallback.
TEST_CASE("refine: path ends wrap around the end quad's centre; turns pass it on their ports' side") {
  struct Case {
    int mesh;
    std::uint32_t vertex;
    bool box;
    double size;
    bool paths;
  };
  const SurfaceMesh meshes[] = {build(box_surface(3, 2, 2, 3, 2, 2)), build(cubed_sphere(3)), build(o_grid_cylinder(2, 1, 2))};
  const Case cases[] = {{0, 9, true, 0.1, true},  {0, 8, true, 0.05, true},    {1, 5, true, 0.1, true},
                        {2, 6, false, 0.1, true}, {1, 35, false, 0.05, false}, {0, 31, false, 0.1, false}};
  for (const Case& c : cases) {
    const SurfaceMesh& m = meshes[c.mesh];
    DensityField f = uniform(0.4);
    Attractor a;
    a.kind = c.box ? Attractor::Kind::box : Attractor::Kind::point;
    a.a = m.position(VertexId(c.vertex));
    a.b = a.a + Vec3{0.3, 0.3, 0.3};
    a.radius = 0.1;
    a.size = c.size;
    a.growth = 1.3;
    f.attractors.push_back(a);
    RefineOptions o;
    o.fallback = false;
    CAPTURE(c.mesh);
    CAPTURE(c.vertex);
    RefineResult r;
    CHECK_NOTHROW(r = refine(m, f, o));
    CHECK(!r.stats.fallback_used);
    CHECK(r.stats.turning_cycles > 0);
    if (c.paths) CHECK(r.stats.paths > 0);
    CHECK(check_refinement(m, r.mesh, r.subdivisions).empty());
  }
}

// Every output passes the Lemma 3-4 checks, and the general layout (turning cycles, paths) succeeds
// on every one of these graded fields: the chord-uniform fallback is never used.
TEST_CASE("refine: graded fields; every output holds Lemmas 3-4") {
  std::size_t fallbacks = 0, turning = 0, paths = 0, runs = 0;
  std::mt19937 rng(7);
  std::vector<SurfaceMesh> meshes;
  meshes.push_back(build(box_surface(3, 2, 2, 3, 2, 2)));
  meshes.push_back(build(cubed_sphere(3)));
  meshes.push_back(build(o_grid_cylinder(2, 1, 2)));
  meshes.push_back(cancel_self_intersections(load_data("lblock_quad.obj")).mesh);
  for (const SurfaceMesh& m : meshes) {
    for (int trial = 0; trial < 6; ++trial) {
      DensityField f = uniform(0.5);
      Attractor a;
      a.kind = trial % 2 ? Attractor::Kind::box : Attractor::Kind::point;
      const auto& p = m.position(VertexId(static_cast<std::uint32_t>(rng() % m.num_vertices())));
      a.a = p;
      a.b = p + Vec3{0.3, 0.3, 0.3};
      a.radius = 0.1;
      a.size = 0.05 + 0.05 * (trial % 3);
      a.growth = 1.3;
      f.attractors.push_back(a);
      RefineOptions o;
      o.fallback = true;
      const RefineResult r = refine(m, f, o);
      ++runs;
      CAPTURE(runs);
      CAPTURE(r.stats.fallback_reason);
      fallbacks += r.stats.fallback_used;
      turning += r.stats.turning_cycles;
      paths += r.stats.paths;
      CHECK(check_refinement(m, r.mesh, r.subdivisions).empty());
      // Decomposition certificate.
      const ChordSet chords = compute_chords(m);
      const detail::Decomposition d = detail::decompose(m, chords, r.subdivisions);
      check_decomposition(m, r.subdivisions, d);
    }
  }
  MESSAGE("runs " << runs << ", fallbacks " << fallbacks << ", turning cycles " << turning << ", paths " << paths);
  CHECK(turning > 0);
  CHECK(paths > 0);
  CHECK(fallbacks == 0);  // was 10 of 24 before path ends wrapped around the centre, 1 before the exact levels
}

namespace {

// Turns of a pass: 'R', 'L', 'S' (straight) or ' ' (a path's end).
char turn_of(const SurfaceMesh& m, const detail::Pass& p) {
  if (!p.in.valid() || !p.out.valid()) return ' ';
  return p.out == m.next(p.in) ? 'R' : p.out == m.prev(p.in) ? 'L' : 'S';
}

// Every path of the decomposition goes straight (§3.2.3: turning paths are split at their turns).
bool paths_are_straight(const SurfaceMesh& m, const detail::Decomposition& d) {
  for (const detail::Curve& c : d.curves) {
    if (c.kind != detail::Curve::Kind::path) continue;
    if (c.turns != 0) return false;
    for (const detail::Pass& p : c.passes) {
      if (turn_of(m, p) == 'R' || turn_of(m, p) == 'L') return false;
    }
  }
  return true;
}

// The quad at `c` (the centre of a unit cell on the bottom z = 0 of a box surface).
FaceId quad_at(const SurfaceMesh& m, double px, double py) {
  for (FaceId f : m.faces()) {
    Vec3 c{0, 0, 0};
    HalfedgeId h = m.halfedge(f);
    for (int k = 0; k < 4; ++k, h = m.next(h)) c = c + m.position(m.from(h)) * 0.25;
    if (norm(c - Vec3{px, py, 0}) < 1e-9) return f;
  }
  FAIL("no quad at the point");
  return FaceId();
}

// x = 2 on the edges between consecutive quads of `chain`, 0 elsewhere.
std::vector<std::int64_t> chain_x(const SurfaceMesh& m, const std::vector<FaceId>& chain) {
  std::vector<std::int64_t> x(m.num_edges(), 0);
  for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
    HalfedgeId h = m.halfedge(chain[i]);
    bool found = false;
    for (int k = 0; k < 4; ++k, h = m.next(h)) {
      if (m.face(SurfaceMesh::twin(h)) == chain[i + 1]) {
        x[SurfaceMesh::edge(h).idx()] = 2;
        found = true;
      }
    }
    REQUIRE(found);
  }
  return x;
}

}  // namespace

// The layout's own checks used to fail on about 1 graded field in 12 (a turn-back leg and an older
// turning lane drawn on the same line, turns cut off at their corner, a path's lane crossing its end
// chord twice in a row); refine() then fell back to the chord-uniform layout. Many small graded
// instances: the general layout passes every Lemma 3-4 check on each, without the fallback.
TEST_CASE("refine: the general layout succeeds on many graded fields (no fallback)") {
  const auto meshes = test::graded_meshes();
  std::size_t turning = 0, paths = 0, splits = 0, failed = 0, straight = 0, retried = 0;
  // Seeds 409, 7879 and 10027 failed at steps of this work (a path's lane crossing its end chord
  // twice in a row, a degree-2 vertex): kept as regressions. A layout with a straight quad corner
  // (three corners on one coarse edge: no valid hex can have it) is not taken; refine solves
  // again with the chord beside the corner copied twice. Without those solves, seeds 30 and 7879
  // get one (the count is held below); with them, none falls back.
  std::vector<unsigned> seeds = {409, 7879, 10027};
  for (unsigned s = 0; s < 90; ++s) seeds.push_back(s);
  for (unsigned seed : seeds) {
    const test::GradedInstance g = test::graded_instance(meshes, seed);
    const SurfaceMesh& m = meshes[g.mesh].second;
    RefineOptions o;
    o.fallback = false;
    CAPTURE(seed);
    RefineOptions once = o;
    once.max_straight_retries = 0;
    try {
      (void)refine(m, g.field, once);
    } catch (const std::exception& e) {
      if (std::string(e.what()).find("straight corner") != std::string::npos) ++straight;
    }
    RefineResult r;
    try {
      r = refine(m, g.field, o);
    } catch (const std::exception& e) {
      ++failed;
      FAIL_CHECK(e.what());
      continue;
    }
    retried += r.stats.straight_retries > 0;
    CHECK(!r.stats.fallback_used);
    CHECK(check_refinement(m, r.mesh, r.subdivisions).empty());
    CHECK(find_straight_corner(m, r.mesh).empty());
    CHECK(r.order.chords.size() == compute_chords(r.mesh).chords.size());
    turning += r.stats.turning_cycles;
    paths += r.stats.paths;
    const detail::Decomposition d = detail::decompose(m, compute_chords(m), r.subdivisions);
    check_decomposition(m, r.subdivisions, d);
    CHECK(paths_are_straight(m, d));
    splits += d.path_splits;
  }
  MESSAGE("instances " << seeds.size() << ", failed " << failed << ", straight corners without a new solve " << straight
                       << ", instances solved again " << retried << ", turning cycles " << turning << ", paths " << paths
                       << ", turning paths split " << splits);
  CHECK(failed == 0);
  CHECK(straight >= 1);
  CHECK(straight <= 2);
  CHECK(retried >= straight);
  CHECK(turning > 0);
  CHECK(paths > 0);
  CHECK(splits > 0);  // turning paths occur on graded fields
}

// §3.2.3: "we split all paths with alternating turns into subpaths without alternating turns" (we
// split every turning path at its turns). A staircase of five quads on the bottom of a 3x3x3 box,
// every edge between them carrying x = 2 and nothing else: the decomposition finds it as one path
// turning L, R, L (or R, L, R) and splits it at its three turns into four straight pieces; their
// layout is a refinement.
TEST_CASE("decompose: a path with alternating turns is split into straight pieces") {
  const SurfaceMesh m = build(box_surface(3, 3, 3, 3, 3, 3));
  const std::vector<FaceId> stair = {quad_at(m, 0.5, 0.5), quad_at(m, 1.5, 0.5), quad_at(m, 1.5, 1.5), quad_at(m, 2.5, 1.5),
                                     quad_at(m, 2.5, 2.5)};
  const std::vector<std::int64_t> x = chain_x(m, stair);
  const ChordSet chords = compute_chords(m);
  const detail::Decomposition d = detail::decompose(m, chords, x);
  check_decomposition(m, x, d);
  REQUIRE(d.curves.size() == 4);
  CHECK(d.path_splits == 3);
  std::string pieces;  // the pieces' passes: quads by staircase index and turns
  for (const detail::Curve& c : d.curves) {
    CHECK(c.kind == detail::Curve::Kind::path);
    CHECK(c.copies == 1);
    for (const detail::Pass& p : c.passes) {
      for (std::size_t i = 0; i < stair.size(); ++i) {
        if (p.quad == stair[i]) pieces += static_cast<char>('0' + i);
      }
      pieces += turn_of(m, p);
    }
    pieces += '|';
  }
  CHECK((pieces == "0 1 |1 2 |2 3 |3 4 |" || pieces == "4 3 |3 2 |2 1 |1 0 |"));
  CHECK(paths_are_straight(m, d));
  const detail::Layout lay = detail::layout(m, chords, x, d);
  CAPTURE(lay.reason);
  REQUIRE(lay.ok);
  CHECK(check_refinement(m, lay.mesh, x).empty());
  CHECK(compute_chords(lay.mesh).chords.size() == compute_chords(m).chords.size() + 4);
}

// The layout still takes a turning path of multiplicity two if given one (Fig. 7 with a turn):
// both lanes on the outer side of the turn, turn-backs wrapped around the end quads' centres.
TEST_CASE("layout: a turning path laid out by hand is a refinement") {
  const SurfaceMesh m = build(box_surface(3, 3, 3, 3, 3, 3));
  for (int variant = 0; variant < 2; ++variant) {
    const std::vector<FaceId> chain = variant == 0
                                          ? std::vector<FaceId>{quad_at(m, 0.5, 0.5), quad_at(m, 1.5, 0.5), quad_at(m, 1.5, 1.5)}
                                          : std::vector<FaceId>{quad_at(m, 0.5, 0.5), quad_at(m, 1.5, 0.5), quad_at(m, 2.5, 0.5),
                                                                quad_at(m, 2.5, 1.5), quad_at(m, 2.5, 2.5)};
    const std::vector<std::int64_t> x = chain_x(m, chain);
    detail::Decomposition d;
    detail::Curve c;
    c.kind = detail::Curve::Kind::path;
    for (std::size_t i = 0; i < chain.size(); ++i) {
      detail::Pass p{chain[i], HalfedgeId(), HalfedgeId()};
      HalfedgeId h = m.halfedge(chain[i]);
      for (int k = 0; k < 4; ++k, h = m.next(h)) {
        const FaceId other = m.face(SurfaceMesh::twin(h));
        if (i > 0 && other == chain[i - 1]) p.in = h;
        if (i + 1 < chain.size() && other == chain[i + 1]) p.out = h;
      }
      if (p.in.valid() && p.out.valid() && m.next(m.next(p.in)) != p.out) ++c.turns;
      c.passes.push_back(p);
    }
    CHECK(c.turns == 1);
    d.curves.push_back(c);
    check_decomposition(m, x, d);
    const ChordSet chords = compute_chords(m);
    const detail::Layout lay = detail::layout(m, chords, x, d);
    CAPTURE(variant);
    CAPTURE(lay.reason);
    REQUIRE(lay.ok);
    // A refinement, but with a straight quad corner at the turn: the reason decompose splits
    // paths at every turn.
    CHECK(check_refinement(m, lay.mesh, x).empty());
    CHECK_FALSE(find_straight_corner(m, lay.mesh).empty());
  }
}

// ---------------------------------------------------------------- sparsification (§3.4)
#include "surface/sparsify.h"

namespace {

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp(dot(p - a, d) / dot(d, d), 0.0, 1.0);
  return norm(p - (a + d * t));
}

// Distance from p to triangle abc (brute force: the plane when the foot is inside, else the sides).
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = normalized(cross(b - a, c - a));
  const Vec3 foot = p - n * dot(p - a, n);
  const bool inside =
      dot(cross(b - a, foot - a), n) >= 0 && dot(cross(c - b, foot - b), n) >= 0 && dot(cross(a - c, foot - c), n) >= 0;
  if (inside) return std::abs(dot(p - a, n));
  return std::min({point_segment_distance(p, a, b), point_segment_distance(p, b, c), point_segment_distance(p, c, a)});
}

// Every point of `m` on the triangles of `tris` (brute force): the largest distance.
double farthest_from(const SurfaceMesh& m, const PolyMesh& tris) {
  double worst = 0;
  for (VertexId v : m.vertices()) {
    double best = 1e300;
    for (std::size_t f = 0; f < tris.num_faces(); ++f) {
      const auto vs = tris.face(f);
      best = std::min(best, point_triangle_distance(m.position(v), tris.points[vs[0]], tris.points[vs[1]], tris.points[vs[2]]));
    }
    worst = std::max(worst, best);
  }
  return worst;
}

double dihedral_deg(const SurfaceMesh& m, EdgeId e) {
  const HalfedgeId h = SurfaceMesh::halfedge(e);
  const auto normal = [&](FaceId f) {
    Vec3 n;
    const std::vector<VertexId> vs = m.face_vertices(f);
    for (std::size_t k = 0; k < vs.size(); ++k) n += cross(m.position(vs[k]), m.position(vs[(k + 1) % vs.size()]));
    return normalized(n);
  };
  const double c = std::clamp(dot(normal(m.face(h)), normal(m.face(SurfaceMesh::twin(h)))), -1.0, 1.0);
  return std::acos(c) * 180 / 3.141592653589793;
}

// The smallest corner angle of face f of m, in degrees.
double smallest_angle_deg(const SurfaceMesh& m, FaceId f) {
  const std::vector<VertexId> v = m.face_vertices(f);
  double smallest = 180;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec3 p = m.position(v[k]), e1 = m.position(v[(k + 1) % v.size()]) - p,
               e2 = m.position(v[(k + v.size() - 1) % v.size()]) - p;
    smallest =
        std::min(smallest, std::acos(std::clamp(dot(e1, e2) / (norm(e1) * norm(e2)), -1.0, 1.0)) * 180 / 3.141592653589793);
  }
  return smallest;
}

// The guarantees of sparsify, checked by brute force: a closed simple genus-0 triangle mesh whose
// points are input points; every input point on the output surface; every input feature edge
// (dihedral above 1°) on an output edge; the quadrangulation's chords all simple; the reported
// smallest angle the output's.
void check_sparsified(const SurfaceMesh& in, const SparsifyResult& r, double tolerance) {
  const SurfaceMesh& out = r.mesh;
  out.validate();
  double smallest = 180;
  for (FaceId f : out.faces()) smallest = std::min(smallest, smallest_angle_deg(out, f));
  CHECK(r.stats.min_angle_deg == doctest::Approx(smallest).epsilon(1e-9));
  CHECK(genus(out) == 0);
  CHECK(!find_non_simple(out));
  std::set<std::array<double, 3>> input_points;
  for (VertexId v : in.vertices()) input_points.insert({in.position(v).x, in.position(v).y, in.position(v).z});
  for (VertexId v : out.vertices()) CHECK(input_points.count({out.position(v).x, out.position(v).y, out.position(v).z}) == 1);
  for (FaceId f : out.faces()) REQUIRE(out.valence(f) == 3);
  CHECK(farthest_from(in, out.to_poly()) <= tolerance);
  double worst_feature = 0;
  for (EdgeId e : in.edges()) {
    if (dihedral_deg(in, e) <= 1) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 mid = (in.position(in.from(h)) + in.position(in.to(h))) * 0.5;
    double best = 1e300;
    for (EdgeId g : out.edges()) {
      const HalfedgeId k = SurfaceMesh::halfedge(g);
      best = std::min(best, point_segment_distance(mid, out.position(out.from(k)), out.position(out.to(k))));
    }
    worst_feature = std::max(worst_feature, best);
  }
  CHECK(worst_feature <= tolerance);
  CHECK(r.stats.area_change <= 1e-9);
  CHECK(r.stats.volume_change <= 1e-9);
  check_lemma1(quadrangulate(out).mesh);
}

}  // namespace

TEST_CASE("sparsify: a grid box becomes its eight corners, a curved sphere keeps every vertex") {
  const SurfaceMesh box = build(box_surface(6, 4, 3, 2, 1.5, 1));
  const SparsifyResult r = sparsify(box);
  CHECK(r.stats.vertices == 8);
  CHECK(r.stats.triangles == 12);
  CHECK(r.stats.min_angle_deg >= 20);
  check_sparsified(box, r, 1e-12);
  for (VertexId v : r.mesh.vertices()) {
    const Vec3 p = r.mesh.position(v);
    CHECK(((p.x == 0 || p.x == 2) && (p.y == 0 || p.y == 1.5) && (p.z == 0 || p.z == 1)));
  }

  const SurfaceMesh sphere = build(cubed_sphere(4));
  const SparsifyResult s = sparsify(sphere);
  CHECK(s.stats.removed == 0);
  CHECK(s.stats.vertices == sphere.num_vertices());
  CHECK(s.stats.triangles == 2 * sphere.num_faces());
  check_sparsified(sphere, s, 1e-12);
}

TEST_CASE("sparsify: group boundaries are feature lines") {
  SurfaceMesh box = build(box_surface(4, 4, 4));
  // Group 7: the quads of the top face's half x < 0.5, so the line x = 0.5 across it is kept.
  for (FaceId f : box.faces()) {
    bool top = true, left = true;
    for (VertexId v : box.face_vertices(f)) {
      top = top && box.position(v).z == 1;
      left = left && box.position(v).x <= 0.5;
    }
    if (top && left) box.set_group(f, 7);
  }
  const SparsifyResult r = sparsify(box);
  check_sparsified(box, r, 1e-12);
  CHECK(r.stats.vertices == 10);  // the corners and the two ends of the line
  double group_area = 0;
  for (FaceId f : r.mesh.faces()) {
    if (r.mesh.group(f) != 7) continue;
    const std::vector<VertexId> vs = r.mesh.face_vertices(f);
    group_area +=
        0.5 * norm(cross(r.mesh.position(vs[1]) - r.mesh.position(vs[0]), r.mesh.position(vs[2]) - r.mesh.position(vs[0])));
  }
  CHECK(group_area == doctest::Approx(0.5).epsilon(1e-12));
}

TEST_CASE("sparsify: Gmsh parts keep their geometry and lose most planar vertices") {
  for (const char* name : {"boss_quad", "notch_quad", "lblock_quad", "ball_quad", "boss_tri", "notch_tri"}) {
    CAPTURE(std::string(name));
    const SurfaceMesh in = load_data(std::string(name) + ".obj");
    const SparsifyResult r = sparsify(in);
    check_sparsified(in, r, 1e-7);
    if (std::string(name) != "ball_quad") CHECK(r.stats.vertices * 3 < in.num_vertices());
    // Deterministic: the same input gives the same mesh.
    const SparsifyResult again = sparsify(in);
    CHECK(again.mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
  }
}

TEST_CASE("sparsify: a detour through thinner triangles, with vertices put back, reaches fewer vertices") {
  // The quad L-block: the greedy rounds alone stop at about 60 vertices (each further removal
  // leaves a triangle of 18.4° < 20°); the detour ends at the 12 corners with 26.6°.
  for (const char* name : {"lblock_quad", "lblock_tri"}) {
    CAPTURE(std::string(name));
    const SurfaceMesh in = load_data(std::string(name) + ".obj");
    const SparsifyResult r = sparsify(in);
    check_sparsified(in, r, 1e-7);
    CHECK(r.stats.vertices == 12);
    CHECK(r.stats.triangles == 20);
    CHECK(r.stats.min_angle_deg >= 20);
    // The triangle input's greedy rounds already reach the corners.
    if (std::string(name) == "lblock_quad") CHECK(r.stats.detour_removed > 40);
    else CHECK(r.stats.detour_removed == 0);
  }
  // A 2 × 0.6 × 0.6 grid box: its long faces need a point on their long sides (corners alone
  // give 16.7°). The greedy rounds keep 22 vertices; the detour removes all but the corners and
  // puts back the points it needs.
  const SurfaceMesh bar = build(box_surface(10, 3, 3, 2, 0.6, 0.6));
  const SparsifyResult b = sparsify(bar);
  check_sparsified(bar, b, 1e-12);
  CHECK(b.stats.vertices > 8);
  CHECK(b.stats.vertices <= 12);
  CHECK(b.stats.min_angle_deg >= 20);
  CHECK(b.stats.removed + b.stats.vertices == bar.num_vertices());
  CHECK(b.stats.put_back > 0);
  CHECK(b.stats.vertices + b.stats.detour_removed == 22);  // where the greedy rounds stall
  // The Gmsh chamfered block: its slanted faces leave a triangle of 18.4° (1 : 3) that no
  // removed point can mend. 84 vertices without the detour; kept by the 0.9 × bound allowance,
  // it ends with at most 50. Its triangle input has triangles down to 6.3°: without the detour
  // 3 triangles are below 18°, and the detour makes no more.
  const SurfaceMesh chamfer = load_data("chamfer_quad.obj");
  const SparsifyResult c = sparsify(chamfer);
  check_sparsified(chamfer, c, 1e-7);
  CHECK(c.stats.vertices <= 50);
  CHECK(c.stats.min_angle_deg >= 18);
  const SurfaceMesh chamfer_tri = load_data("chamfer_tri.obj");
  const SparsifyResult ct = sparsify(chamfer_tri);
  check_sparsified(chamfer_tri, ct, 1e-7);
  std::size_t below_18 = 0;
  for (FaceId f : ct.mesh.faces()) below_18 += smallest_angle_deg(ct.mesh, f) < 18 ? 1 : 0;
  CHECK(below_18 <= 3);
  // The Gmsh notch: 41 vertices without the detour, at most 30 with it, still at 20°.
  const SurfaceMesh notch_in = load_data("notch_quad.obj");
  const SparsifyResult notch = sparsify(notch_in);
  check_sparsified(notch_in, notch, 1e-7);
  CHECK(notch.stats.vertices <= 30);
  CHECK(notch.stats.min_angle_deg >= 20);
}

TEST_CASE("sparsify: random grid boxes, exact and approximating, keep the angle bound") {
  // Thin boxes make the detour put vertices back (a face of aspect above cot 20° = 2.75 needs
  // points on its long sides); every result is checked by brute force.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cells(1, 9);
  std::uniform_real_distribution<double> side(0.2, 3);
  std::size_t thin = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const double sx = side(rng), sy = side(rng), sz = side(rng);
    const int nx = cells(rng), ny = cells(rng), nz = cells(rng);
    const SurfaceMesh box = build(box_surface(nx, ny, nz, sx, sy, sz));
    CAPTURE(trial);
    const double aspect = std::max({sx, sy, sz}) / std::min({sx, sy, sz});
    // No angle below min(18°, the input's): strict removals keep min(20°, the input's), the
    // detour 0.9 × 20° (sparsify.h). The input's cells split along a diagonal.
    const double cx = sx / nx, cy = sy / ny, cz = sz / nz;
    double input_min = 90;
    for (const auto& [p, q] : {std::pair{cx, cy}, std::pair{cy, cz}, std::pair{cx, cz}}) {
      input_min = std::min(input_min, std::atan(std::min(p, q) / std::max(p, q)) * 180 / 3.141592653589793);
    }
    for (const bool approx : {false, true}) {
      CAPTURE(approx);
      SparsifyOptions o;
      if (approx) o.target_size = [](const Vec3&, int) { return 0.3; };
      const SparsifyResult r = sparsify(box, o);
      check_sparsified(box, r, 1e-9);
      CHECK(r.stats.min_angle_deg >= std::min(18.0, input_min) - 1e-9);
      CHECK(r.stats.vertices >= 8);
      CHECK(r.stats.removed + r.stats.vertices == box.num_vertices());
      CHECK(r.stats.max_deviation <= 1e-9);
      // A box whose faces all have aspect at most 2 needs only its corners.
      if (aspect <= 2) CHECK(r.stats.vertices == 8);
      if (approx) {
        CHECK(sparsify(box).mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
        // The tracked feature lines, carried through removals and put-back points, are the box's edges.
        REQUIRE(r.feature_edge.size() == r.mesh.num_edges());
        for (EdgeId e : r.mesh.edges()) CHECK((r.feature_edge[e.idx()] != 0) == (dihedral_deg(r.mesh, e) > 1));
      }
    }
    if (aspect > 2.75) ++thin;
  }
  CHECK(thin >= 10);
}

TEST_CASE("sparsify: rejects a surface that is not one ball") {
  PolyMesh two = box_surface(1, 1, 1);
  PolyMesh other = box_surface(1, 1, 1);
  for (Vec3& p : other.points) p.x += 3;
  two.append(other);
  CHECK_THROWS_AS(sparsify(build(two)), MeshingError);
}

// ---------------------------------------------------------------- approximation and projection
#include "surface/project.h"

TEST_CASE("project: closest points on triangles and segments, and the projector, against brute force") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto rnd = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  for (int trial = 0; trial < 200; ++trial) {
    const bool degenerate = trial % 20 == 0;  // c on the line a-b: the nearest point of the sides
    const Vec3 a = rnd(), b = rnd(), c = degenerate ? a + (b - a) * 0.3 : rnd(), p = rnd() * 2.0;
    const Vec3 q = closest_point_on_triangle(p, a, b, c);
    const auto sides = [&](const Vec3& x) {
      return std::min({point_segment_distance(x, a, b), point_segment_distance(x, b, c), point_segment_distance(x, c, a)});
    };
    // Brute force over a barycentric grid: nothing on the triangle is nearer than q (up to the grid).
    double best = 1e300;
    constexpr int n = 60;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Vec3 x = a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n);
        best = std::min(best, norm(x - p));
      }
    }
    CHECK(norm(q - p) <= best + 1e-12);
    // q lies on the triangle (for a degenerate one, on its sides), and is as near as brute force says.
    CHECK((degenerate ? sides(q) : point_triangle_distance(q, a, b, c)) <= 1e-12);
    const double expected = degenerate ? sides(p) : point_triangle_distance(p, a, b, c);
    CHECK(norm(q - p) == doctest::Approx(expected).epsilon(1e-9).scale(1));
    const Vec3 s = closest_point_on_segment(p, a, b);
    CHECK(norm(s - p) == doctest::Approx(point_segment_distance(p, a, b)).epsilon(1e-12).scale(1));
  }
  // The projector on a Gmsh part, with two regions (x below or above 1), against all triangles.
  const SurfaceMesh in = load_data("boss_quad.obj");
  PolyMesh tris;
  std::vector<std::uint32_t> region;
  for (VertexId v : in.vertices()) tris.points.push_back(in.position(v));
  std::vector<std::array<Vec3, 2>> segments;
  for (FaceId f : in.faces()) {
    const std::vector<VertexId> vs = in.face_vertices(f);
    for (std::size_t k = 1; k + 1 < vs.size(); ++k) {
      tris.add_face({vs[0].idx(), vs[k].idx(), vs[k + 1].idx()});
      region.push_back(in.position(vs[0]).x < 1 ? 0u : 1u);
    }
    segments.push_back({in.position(vs[0]), in.position(vs[1])});
  }
  const Projector pr(tris, region, segments);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 p = Vec3{1, 0.6, 0.5} + rnd() * 1.3;
    const std::uint32_t want = trial % 3 == 2 ? Projector::kAnyRegion : static_cast<std::uint32_t>(trial % 3);
    double best = 1e300, best_seg = 1e300;
    for (std::size_t f = 0; f < tris.num_faces(); ++f) {
      if (want != Projector::kAnyRegion && region[f] != want) continue;
      const auto vs = tris.face(f);
      best = std::min(best, point_triangle_distance(p, tris.points[vs[0]], tris.points[vs[1]], tris.points[vs[2]]));
    }
    for (const auto& sg : segments) best_seg = std::min(best_seg, point_segment_distance(p, sg[0], sg[1]));
    CHECK(norm(pr.nearest(p, false, want).first - p) == doctest::Approx(best).epsilon(1e-9).scale(1));
    CHECK(norm(pr.nearest(p, true).first - p) == doctest::Approx(best_seg).epsilon(1e-9).scale(1));
  }
}

namespace {

// Sparsify with approximation at a uniform target size h (tolerance 0.25 h).
SparsifyResult sparsify_approx(const SurfaceMesh& in, double h) {
  SparsifyOptions o;
  o.target_size = [h](const Vec3&, int) { return h; };
  o.tolerance = 0.25;
  return sparsify(in, o);
}

}  // namespace

TEST_CASE("sparsify with approximation: curved regions coarsen within the tolerance, planes and corners stay") {
  const double h = 0.2;
  const SurfaceMesh in = load_data("boss_quad.obj");
  const SparsifyResult exact = sparsify(in);
  const SparsifyResult r = sparsify_approx(in, h);
  r.mesh.validate();
  CHECK(genus(r.mesh) == 0);
  CHECK(!find_non_simple(r.mesh));
  CHECK(r.stats.approximated > 0);
  CHECK(r.stats.triangles < exact.stats.triangles);
  CHECK(r.stats.min_angle_deg >= 20);
  // Every input vertex within the tolerance of the output (brute force), as tracked.
  const double worst = farthest_from(in, r.mesh.to_poly());
  CHECK(worst <= r.stats.max_deviation + 1e-12);
  CHECK(r.stats.max_deviation <= 0.25 * h);
  CHECK(r.stats.max_deviation > 0);
  // Kept points are input points; the box's eight corners are kept.
  std::set<std::array<double, 3>> input_points, kept;
  for (VertexId v : in.vertices()) input_points.insert({in.position(v).x, in.position(v).y, in.position(v).z});
  for (VertexId v : r.mesh.vertices()) {
    CHECK(input_points.count({r.mesh.position(v).x, r.mesh.position(v).y, r.mesh.position(v).z}) == 1);
    kept.insert({r.mesh.position(v).x, r.mesh.position(v).y, r.mesh.position(v).z});
  }
  for (double x : {0.0, 2.0}) {
    for (double y : {0.0, 1.2}) {
      for (double z : {0.0, 0.6}) CHECK(kept.count({x, y, z}) == 1);
    }
  }
  // Feature edges of the output run along the input's feature lines (within the tolerance).
  REQUIRE(r.feature_edge.size() == r.mesh.num_edges());
  std::size_t features = 0;
  for (EdgeId e : r.mesh.edges()) {
    if (!r.feature_edge[e.idx()]) continue;
    ++features;
    const HalfedgeId k = SurfaceMesh::halfedge(e);
    const Vec3 mid = (r.mesh.position(r.mesh.from(k)) + r.mesh.position(r.mesh.to(k))) * 0.5;
    double best = 1e300;
    for (const auto& sg : r.input_features) best = std::min(best, point_segment_distance(mid, sg[0], sg[1]));
    CHECK(best <= 0.25 * h);
  }
  CHECK(features >= 12);  // at least the box's edges
  // The planar parts: without curved regions, the approximation is the exact sparsification.
  for (const char* name : {"notch_quad", "lblock_quad"}) {
    CAPTURE(std::string(name));
    const SurfaceMesh p = load_data(std::string(name) + ".obj");
    const SparsifyResult a = sparsify_approx(p, h), b = sparsify(p);
    CHECK(a.stats.approximated == 0);
    CHECK(a.mesh.to_poly().face_verts == b.mesh.to_poly().face_verts);
    CHECK(a.mesh.to_poly().points == b.mesh.to_poly().points);
  }
  // Deterministic.
  CHECK(sparsify_approx(in, h).mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
}

TEST_CASE("project: refined points of an approximate coarse surface go back on the input, none folds") {
  for (const auto& [name, h] : {std::pair{"boss_quad", 0.2}, std::pair{"boss_quad", 0.1}, std::pair{"ball_quad", 0.2}}) {
    CAPTURE(std::string(name));
    CAPTURE(h);
    const SurfaceMesh in = load_data(std::string(name) + ".obj");
    const SparsifyResult r = sparsify_approx(in, h);
    REQUIRE(r.stats.approximated > 0);
    QuadrangulateOptions qo;
    qo.shaped_triangles = true;
    const SurfaceMesh coarse = quadrangulate(r.mesh, qo).mesh;
    RefineResult rr = refine(coarse, uniform(h));
    const double before = farthest_from(rr.mesh, r.input_triangles);
    const ProjectStats st = project_refinement(rr.mesh, rr.coarse_face, coarse, rr.subdivisions, split_on_input(coarse, r), r);
    CHECK(st.folded_quads == 0);
    CHECK(st.max_move > 0);
    CHECK(before > 1e-3 * h);                                  // the refinement was off the input
    CHECK(farthest_from(rr.mesh, r.input_triangles) <= 1e-9);  // and is now on it
    // Points on feature edges went onto the input's feature lines (the sparse mesh's own points,
    // some of them on those lines too, are not counted).
    std::size_t on_lines = 0;
    for (VertexId v : rr.mesh.vertices()) {
      if (v.idx() < r.mesh.num_vertices()) continue;
      double best = 1e300;
      for (const auto& sg : r.input_features) best = std::min(best, point_segment_distance(rr.mesh.position(v), sg[0], sg[1]));
      on_lines += best <= 1e-9;
    }
    CHECK(on_lines >= st.on_features);
    // Smoothing on the input: the points stay on it, those on feature lines stay put, no corner
    // gets worse than it was or 0.5, and the worst corner does not get worse.
    RefineResult sm = refine(coarse, uniform(h));
    const ProjectStats ss =
        project_refinement(sm.mesh, sm.coarse_face, coarse, sm.subdivisions, split_on_input(coarse, r), r, 10);
    CHECK(ss.smoothing_moves > 0);
    CHECK(ss.folded_quads == 0);
    CHECK(ss.min_corner_before == doctest::Approx(st.min_corner_after));
    CHECK(ss.min_corner_after >= std::min(ss.min_corner_before, 0.5));
    CHECK(farthest_from(sm.mesh, r.input_triangles) <= 1e-9);
    std::size_t same = 0, moved = 0;
    for (VertexId v : sm.mesh.vertices()) {
      (sm.mesh.position(v) == rr.mesh.position(v) ? same : moved) += 1;
    }
    CHECK(same >= r.mesh.num_vertices() + st.on_features);
    CHECK(moved > 0);
  }
}

// ---------------------------------------------------------------- sampled density ("input")
#include "surface/density.h"

TEST_CASE("input density: the nearest sample's size, as brute force finds it") {
  PolyMesh p = cubed_sphere(6, 2.0);
  for (Vec3& q : p.points) q = {q.x * 3, q.y, q.z * 0.5};  // anisotropic, so sizes differ
  const SurfaceMesh m = build(p);
  const SizeSamples samples(m, 0.5);
  REQUIRE(samples.size() == m.num_vertices());
  std::vector<double> size(m.num_vertices());
  for (VertexId v : m.vertices()) {
    double sum = 0;
    int n = 0;
    for (HalfedgeId h : m.halfedges()) {
      if (m.from(h) == v) {
        sum += norm(m.position(m.to(h)) - m.position(v));
        ++n;
      }
    }
    size[v.idx()] = 0.5 * sum / n;
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-7, 7);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 q{u(rng), u(rng) / 3, u(rng) / 6};  // inside and outside the samples' box
    double best = 1e300, want = 0;
    for (VertexId v : m.vertices()) {
      const double d = norm(m.position(v) - q);
      if (d < best) {
        best = d;
        want = size[v.idx()];
      }
    }
    CHECK(samples.at(q) == doctest::Approx(want).epsilon(1e-12));
  }
  for (VertexId v : m.vertices()) CHECK(samples.at(m.position(v)) == doctest::Approx(size[v.idx()]).epsilon(1e-12));

  DensityField f;
  f.keep = false;
  f.samples = std::make_shared<const SizeSamples>(samples);
  f.group_size[3] = 0.125;
  CHECK(f.size_at(m.position(VertexId(0)), 0) == doctest::Approx(size[0]).epsilon(1e-12));
  CHECK(f.size_at(m.position(VertexId(0)), 3) == 0.125);
}

namespace {

// The smallest and the mean sine of the quad corner angles at the vertices the quadrangulation
// added (ids from `first`): 0 for a flat or folded corner, 1 for a right angle.
std::pair<double, double> added_corner_sine(const SurfaceMesh& m, std::size_t first) {
  double worst = 1, sum = 0;
  std::size_t n = 0;
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> vs = m.face_vertices(f);
    for (std::size_t i = 0; i < vs.size(); ++i) {
      if (vs[i].idx() < first) continue;
      const Vec3 a = m.position(vs[(i + 1) % vs.size()]) - m.position(vs[i]);
      const Vec3 b = m.position(vs[(i + vs.size() - 1) % vs.size()]) - m.position(vs[i]);
      const double sine = norm(cross(a, b)) / (norm(a) * norm(b));
      worst = std::min(worst, sine);
      sum += sine;
      ++n;
    }
  }
  return {worst, sum / static_cast<double>(n)};
}

}  // namespace

TEST_CASE("quadrangulate: shaped triangles give their quads better angles at the added points than centroids") {
  // One long triangle: the centroid's spoke to the long side's midpoint leans over; the shaped
  // centre's quads stay convex and in the plane.
  const Vec3 a{0, 0, 0}, b{4, 0, 0}, c{1.2, 1, 0};
  const Vec3 p = triangle_centre(a, b, c);
  CHECK(p.z == 0);
  CHECK(dot(cross(b - a, p - a), Vec3{0, 0, 1}) > 0);
  CHECK(dot(cross(c - b, p - b), Vec3{0, 0, 1}) > 0);
  CHECK(dot(cross(a - c, p - c), Vec3{0, 0, 1}) > 0);
  // An equilateral triangle's centres coincide.
  const Vec3 q = triangle_centre({0, 0, 0}, {2, 0, 0}, {1, std::sqrt(3.0), 0});
  CHECK(q.x == doctest::Approx(1));
  CHECK(q.y == doctest::Approx(1 / std::sqrt(3.0)));

  for (const char* name : {"boss_quad", "notch_quad", "lblock_quad"}) {
    CAPTURE(std::string(name));
    const SparsifyResult r = sparsify(load_data(std::string(name) + ".obj"));
    QuadrangulateOptions plain, shaped;
    shaped.shaped_triangles = true;
    const SurfaceMesh qp = quadrangulate(r.mesh, plain).mesh, qs = quadrangulate(r.mesh, shaped).mesh;
    check_lemma1(qs);
    CHECK(qs.num_faces() == qp.num_faces());
    // The triangles' own angles stay; the angles at the side midpoints and the centre improve.
    const auto [worst_p, mean_p] = added_corner_sine(qp, r.mesh.num_vertices());
    const auto [worst_s, mean_s] = added_corner_sine(qs, r.mesh.num_vertices());
    MESSAGE(std::string(name), ": sine at added corners, smallest / mean: ", worst_p, " / ", mean_p, " (centroids), ", worst_s,
            " / ", mean_s, " (shaped)");
    CHECK(worst_s >= worst_p);
    CHECK(mean_s > mean_p);
  }
}

namespace {

double mean_abs_log(const SurfaceMesh& m, double size) {
  double sum = 0;
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    sum += std::abs(std::log(norm(m.position(m.to(h)) - m.position(m.from(h))) / size));
  }
  return sum / static_cast<double>(m.num_edges());
}

// x on the first and second side of quad f.
std::pair<std::int64_t, std::int64_t> side_counts(const SurfaceMesh& m, FaceId f, const std::vector<std::int64_t>& x) {
  const HalfedgeId h = m.halfedge(f);
  return {x[SurfaceMesh::edge(h).idx()], x[SurfaceMesh::edge(m.next(h)).idx()]};
}

}  // namespace

// The sparse Gmsh chamfer block, quadrangulated as the pipeline does, at size 0.1 (uniform): the
// general layout's turns around the triangles' corners and its paths' turn-backs cross the chords
// and their copies, so it makes about 1.8 times the quads the surface's area asks for; the
// chord-uniform candidate is a grid in every coarse quad and is kept.
TEST_CASE("refine: on a uniform field the chord-uniform candidate is kept when it fits better") {
  QuadrangulateOptions qo;
  qo.shaped_triangles = true;
  const SurfaceMesh coarse = quadrangulate(sparsify(load_data("chamfer_quad.obj")).mesh, qo).mesh;
  const DensityField f = uniform(0.1);
  RefineOptions off;
  off.uniform_candidate = false;
  const RefineResult g = refine(coarse, f, off);
  const RefineResult u = refine(coarse, f);
  CHECK_FALSE(g.stats.uniform_used);
  CHECK(g.stats.general_fit == 0);  // not compared
  REQUIRE(u.stats.uniform_used);
  CHECK(u.stats.uniform_unused.empty());
  CHECK(u.stats.general_fit == doctest::Approx(mean_abs_log(g.mesh, 0.1)));
  CHECK(u.stats.uniform_fit == doctest::Approx(mean_abs_log(u.mesh, 0.1)));
  CHECK(u.stats.uniform_fit < u.stats.general_fit);
  CHECK(u.mesh.num_faces() < g.mesh.num_faces());
  CHECK(median_ratio(u.mesh, f) > median_ratio(g.mesh, f));
  MESSAGE("general: " << g.mesh.num_faces() << " quads, median " << median_ratio(g.mesh, f)
                      << "; chord-uniform: " << u.mesh.num_faces() << " quads, median " << median_ratio(u.mesh, f));
  // Still a refinement as refine guarantees it, with the Lemma 5 order over every refined chord.
  CHECK(check_refinement(coarse, u.mesh, u.subdivisions).empty());
  CHECK(find_straight_corner(coarse, u.mesh).empty());
  CHECK(u.order.chords.size() == compute_chords(u.mesh).chords.size());
  CHECK(u.stats.turning_cycles == 0);
  CHECK(u.stats.paths == 0);
  // One count per coarse chord, the best in log scale: brute force over 1..64 segments.
  const ChordSet chords = compute_chords(coarse);
  std::size_t left_whole = 0;
  for (const Chord& c : chords.chords) {
    const std::int64_t x = u.subdivisions[SurfaceMesh::edge(c.crossed[0]).idx()];
    auto cost = [&](double n) {
      double sum = 0;
      for (HalfedgeId h : c.crossed) {
        CHECK(u.subdivisions[SurfaceMesh::edge(h).idx()] == x);
        sum += std::abs(std::log(norm(coarse.position(coarse.to(h)) - coarse.position(coarse.from(h))) / 0.1 / n));
      }
      return sum;
    };
    const double best = cost(static_cast<double>(x + 1));
    for (int n = 1; n <= 64; ++n) CHECK(best <= cost(n) + 1e-9);
    left_whole += x == 0;
  }
  CHECK(left_whole > 0);  // the thin step's chords
  // A grid in every coarse quad: (x_a + 1)(x_b + 1) refined quads.
  std::vector<std::int64_t> in_quad(coarse.num_faces(), 0);
  for (FaceId q : u.coarse_face) ++in_quad[q.idx()];
  for (FaceId q : coarse.faces()) {
    const auto [a, b] = side_counts(coarse, q, u.subdivisions);
    CHECK(in_quad[q.idx()] == (a + 1) * (b + 1));
  }
}

TEST_CASE("refine: the chord-uniform candidate is not kept when it fits no better, nor tried on a grid or a graded field") {
  // A box grid at a size dividing its cells: the general layout is that grid.
  const SurfaceMesh box = build(box_surface(2, 1, 1, 2, 1, 1));
  RefineOptions off;
  off.uniform_candidate = false;
  const RefineResult g = refine(box, uniform(0.1), off);
  const RefineResult u = refine(box, uniform(0.1));
  CHECK_FALSE(u.stats.uniform_used);
  CHECK(u.stats.uniform_unused == "the general layout is a grid already");
  CHECK(u.subdivisions == g.subdivisions);
  CHECK(u.mesh.num_faces() == g.mesh.num_faces());
  // The sparse boss at 0.15: the general layout turns, and fits better than the grid.
  QuadrangulateOptions qo;
  qo.shaped_triangles = true;
  const SurfaceMesh coarse = quadrangulate(sparsify(load_data("boss_quad.obj")).mesh, qo).mesh;
  const RefineResult c = refine(coarse, uniform(0.15));
  CHECK_FALSE(c.stats.uniform_used);
  CHECK(c.stats.uniform_unused == "it fits the field no better");
  CHECK(c.stats.uniform_fit >= c.stats.general_fit);
  CHECK(c.stats.turning_cycles + c.stats.paths > 0);
  // A point attractor: a chord-uniform count cannot grade, so it is not tried.
  DensityField graded = uniform(0.3);
  Attractor a;
  a.a = box.position(VertexId(0));
  a.radius = 0.1;
  a.size = 0.05;
  a.growth = 1.3;
  graded.attractors.push_back(a);
  const RefineResult r = refine(box, graded);
  CHECK_FALSE(r.stats.uniform_used);
  CHECK(r.stats.uniform_unused == "the density field is graded");
  CHECK(r.stats.general_fit == 0);
  CHECK(r.stats.uniform_fit == 0);
}
