#include <doctest/doctest.h>

#include <map>
#include <random>

#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "core/topology.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

using test::build;

// Independent chord facts: every quad is passed exactly twice in total, lengths sum to 2Q,
// self-crossings equal the quads a chord passes twice.
void check_chord_invariants(const SurfaceMesh& m, const ChordSet& s) {
  std::vector<int> passes(m.num_faces(), 0);
  std::size_t total = 0;
  for (std::size_t c = 0; c < s.chords.size(); ++c) {
    const Chord& ch = s.chords[c];
    std::vector<int> mine(m.num_faces(), 0);
    for (std::size_t i = 0; i < ch.length(); ++i) {
      CHECK(m.face(ch.crossed[i]) == ch.quads[i]);
      const HalfedgeId out = m.next(m.next(ch.crossed[i]));
      CHECK(SurfaceMesh::twin(out) == ch.crossed[(i + 1) % ch.length()]);
      ++passes[ch.quads[i].idx()];
      ++mine[ch.quads[i].idx()];
    }
    std::uint32_t twice = 0;
    for (int k : mine) twice += k == 2;
    CHECK(twice == ch.self_crossings);
    total += ch.length();
  }
  CHECK(total == 2 * m.num_faces());
  for (int k : passes) CHECK(k == 2);
  // Chord count, lengths, self-intersections and crossing pairs agree with union-find.
  const test::ChordFacts facts = test::chord_facts_by_union_find(m);
  std::vector<std::size_t> lengths;
  for (const Chord& ch : s.chords) lengths.push_back(ch.length());
  std::sort(lengths.begin(), lengths.end());
  CHECK(lengths == facts.lengths);
  CHECK(s.self_intersecting() == facts.self_intersecting);
  CHECK(s.crossings.size() == facts.crossing_pairs);
}

}  // namespace

TEST_CASE("cube surface: counts, Euler, simple and 3-connected") {
  const SurfaceMesh m = build(box_surface(1, 1, 1));
  CHECK(m.num_vertices() == 8);
  CHECK(m.num_edges() == 12);
  CHECK(m.num_faces() == 6);
  CHECK(m.euler_characteristic() == 2);
  CHECK(m.is_quad_mesh());
  const TopologyReport t = check_topology(m);
  CHECK(t.connected);
  CHECK(t.genus == 0);
  CHECK_FALSE(t.non_simple);
  CHECK_FALSE(t.not_3connected);
  for (VertexId v : m.vertices()) CHECK(m.degree(v) == 3);
  CHECK(signed_volume(m.to_poly()) == doctest::Approx(1.0));
}

TEST_CASE("cube chords: 3 simple chords of length 4, each pair crossing twice") {
  const SurfaceMesh m = build(box_surface(1, 1, 1));
  const ChordSet s = compute_chords(m);
  REQUIRE(s.chords.size() == 3);
  for (const Chord& c : s.chords) {
    CHECK(c.length() == 4);
    CHECK(c.simple());
  }
  CHECK(s.self_intersecting() == 0);
  REQUIRE(s.crossings.size() == 3);
  for (const ChordCrossing& p : s.crossings) CHECK(p.count == 2);
  check_chord_invariants(m, s);
}

TEST_CASE("n x m x k box chords") {
  for (auto [n, mm, k] : std::vector<std::array<int, 3>>{{3, 2, 4}, {1, 5, 2}, {4, 4, 4}, {7, 1, 3}}) {
    const SurfaceMesh m = build(box_surface(n, mm, k, 1.0 * n, 2.0, 0.5 * k));
    CHECK(m.num_faces() == static_cast<std::size_t>(2 * (n * mm + mm * k + k * n)));
    const ChordSet s = compute_chords(m);
    CHECK(s.chords.size() == static_cast<std::size_t>(n + mm + k));
    std::map<std::size_t, int> by_length;
    for (const Chord& c : s.chords) ++by_length[c.length()];
    std::map<std::size_t, int> expect;
    expect[static_cast<std::size_t>(2 * (mm + k))] += n;
    expect[static_cast<std::size_t>(2 * (n + k))] += mm;
    expect[static_cast<std::size_t>(2 * (n + mm))] += k;
    CHECK(by_length == expect);
    CHECK(s.self_intersecting() == 0);
    CHECK(s.crossings.size() == static_cast<std::size_t>(n * mm + mm * k + k * n));
    for (const ChordCrossing& p : s.crossings) CHECK(p.count == 2);
    check_chord_invariants(m, s);
    CHECK_FALSE(find_3connectivity_violation(m));
  }
}

TEST_CASE("known self-intersecting chord: radial graph of a triangle") {
  const SurfaceMesh m = build(test::radial_of_polygon(3));
  const ChordSet s = compute_chords(m);
  REQUIRE(s.chords.size() == 1);
  CHECK(s.chords[0].length() == 6);
  CHECK(s.chords[0].self_crossings == 3);
  CHECK(s.self_intersecting() == 1);
  CHECK(s.crossings.empty());
  check_chord_invariants(m, s);
  // Two faces share the poles and two equator vertices ... the graph is not 3-connected.
  CHECK(find_3connectivity_violation(m));
}

TEST_CASE("radial graph of a square: two chords crossing in all four quads") {
  const SurfaceMesh m = build(test::radial_of_polygon(4));
  const ChordSet s = compute_chords(m);
  REQUIRE(s.chords.size() == 2);
  CHECK(s.self_intersecting() == 0);
  REQUIRE(s.crossings.size() == 1);
  CHECK(s.crossings[0].count == 4);
  check_chord_invariants(m, s);
}

TEST_CASE("built-in shapes are valid closed genus-0 quad meshes with simple chords") {
  for (const PolyMesh& p : {cubed_sphere(3), cubed_sphere(1), o_grid_cylinder(2, 1, 3), o_grid_cylinder(3, 2, 2)}) {
    const SurfaceMesh m = build(p);
    const TopologyReport t = check_topology(m);
    CHECK(t.connected);
    CHECK(t.genus == 0);
    CHECK_FALSE(t.not_3connected);
    CHECK(signed_volume(m.to_poly()) > 0);
    const ChordSet s = compute_chords(m);
    CHECK(s.self_intersecting() == 0);
    check_chord_invariants(m, s);
  }
  const SurfaceMesh cyl = build(o_grid_cylinder(2, 1, 3));
  CHECK(cyl.num_faces() == static_cast<std::size_t>(2 * (4 + 8) + 3 * 8));
}

TEST_CASE("orientation: inconsistent faces are fixed, inward surfaces flipped, non-orientable rejected") {
  PolyMesh p = box_surface(2, 2, 2);
  p.flip_face(3);
  p.flip_face(10);
  CHECK_THROWS_WITH_AS(SurfaceMesh::from_poly(p), doctest::Contains("inconsistent orientation"), FormatError);
  const OrientStats st = orient_outward(p);
  CHECK(st.faces_flipped_for_consistency == 2);
  CHECK(signed_volume(p) == doctest::Approx(1.0));
  SurfaceMesh::from_poly(p).validate();

  PolyMesh inward = box_surface(1, 1, 1);
  for (std::size_t f = 0; f < inward.num_faces(); ++f) inward.flip_face(f);
  CHECK(signed_volume(inward) < 0);
  CHECK(orient_outward(inward).components_flipped_outward == 1);
  CHECK(signed_volume(inward) > 0);

  PolyMesh klein = test::klein_bottle(4);
  CHECK_THROWS_WITH_AS(orient_outward(klein), doctest::Contains("not orientable"), FormatError);
}

TEST_CASE("bad soups are rejected with the problem named") {
  PolyMesh open = box_surface(1, 1, 1);
  PolyMesh cut;
  cut.points = open.points;
  for (std::size_t f = 1; f < open.num_faces(); ++f) cut.add_face(open.face(f), 0, static_cast<std::uint32_t>(f + 10));
  CHECK_THROWS_WITH_AS(SurfaceMesh::from_poly(cut), doctest::Contains("open"), FormatError);

  PolyMesh fin = box_surface(1, 1, 1);
  fin.points.push_back({0.5, 0.5, 2});
  fin.add_face({0, 1, 8});  // a third face on an edge of the cube
  check_poly_mesh(fin);
  CHECK_THROWS_WITH_AS(SurfaceMesh::from_poly(fin), doctest::Contains("non-manifold edge"), FormatError);

  PolyMesh dup = box_surface(1, 1, 1);
  dup.points.push_back(dup.points[0]);
  dup.face_verts[dup.face_start[2]] = static_cast<std::uint32_t>(dup.points.size() - 1);
  CHECK_THROWS_WITH_AS(check_poly_mesh(dup), doctest::Contains("same position"), FormatError);

  PolyMesh unused = box_surface(1, 1, 1);
  unused.points.push_back({5, 5, 5});
  CHECK_THROWS_WITH_AS(check_poly_mesh(unused), doctest::Contains("not used"), FormatError);

  PolyMesh nan = box_surface(1, 1, 1);
  nan.points[3].y = std::nan("");
  CHECK_THROWS_WITH_AS(check_poly_mesh(nan), doctest::Contains("NaN"), FormatError);

  PolyMesh repeated = box_surface(1, 1, 1);
  repeated.face_verts[1] = repeated.face_verts[0];
  CHECK_THROWS_WITH_AS(check_poly_mesh(repeated), doctest::Contains("twice"), FormatError);

  // Two cubes sharing one vertex only: each edge-connected part is fine, the vertex is not.
  PolyMesh bow = box_surface(1, 1, 1);
  const PolyMesh other = box_surface(1, 1, 1);
  std::vector<std::uint32_t> map(other.points.size());
  for (std::size_t v = 0; v < other.points.size(); ++v) {
    const Vec3 q = other.points[v] + Vec3{1, 1, 1};
    if (q == Vec3{1, 1, 1}) {
      for (std::size_t w = 0; w < bow.points.size(); ++w)
        if (bow.points[w] == q) map[v] = static_cast<std::uint32_t>(w);
    } else {
      map[v] = static_cast<std::uint32_t>(bow.points.size());
      bow.points.push_back(q);
    }
  }
  for (std::size_t f = 0; f < other.num_faces(); ++f) {
    std::vector<std::uint32_t> fv;
    for (std::uint32_t v : other.face(f)) fv.push_back(map[v]);
    bow.add_face(fv);
  }
  CHECK_THROWS_WITH_AS(SurfaceMesh::from_poly(bow), doctest::Contains("non-manifold"), FormatError);
  std::uint32_t ncomp = 0;
  face_components(bow, &ncomp);
  CHECK(ncomp == 2);
}

TEST_CASE("append shifts vertex ids and sets or keeps groups") {
  PolyMesh a = box_surface(1, 1, 1);
  const PolyMesh b = box_surface(2, 1, 1);
  a.append(b, 9);
  CHECK(a.points.size() == 8 + b.points.size());
  CHECK(a.num_faces() == 6 + b.num_faces());
  CHECK(a.face(6)[0] == 8 + b.face(0)[0]);
  CHECK(a.face_group[6] == 9);
  a.append(b);
  CHECK(a.face_group.back() == b.face_group.back());
  std::uint32_t n = 0;
  face_components(a, &n);
  CHECK(n == 3);
}

TEST_CASE("pillow of two quads is not 3-connected") {
  PolyMesh p;
  p.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  p.add_face({0, 1, 2, 3});
  p.add_face({3, 2, 1, 0});
  const SurfaceMesh m = SurfaceMesh::from_poly(p);
  m.validate();
  const auto why = find_3connectivity_violation(m);
  REQUIRE(why);
  CHECK(why->find("not 3-connected") != std::string::npos);
}

TEST_CASE("3-connectivity agrees with a brute-force vertex-pair removal on small meshes") {
  // Brute force: remove every pair of vertices and test connectivity of the rest.
  auto brute = [](const SurfaceMesh& m) {
    const std::size_t n = m.num_vertices();
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        std::vector<char> seen(n, 0);
        seen[a] = seen[b] = 1;
        std::size_t start = 0;
        while (seen[start]) ++start;
        std::vector<std::size_t> st{start};
        seen[start] = 1;
        std::size_t count = 3;
        while (!st.empty()) {
          const VertexId v(st.back());
          st.pop_back();
          HalfedgeId h = m.halfedge(v);
          do {
            const std::size_t w = m.to(h).idx();
            if (!seen[w]) {
              seen[w] = 1;
              ++count;
              st.push_back(w);
            }
            h = m.rotate(h);
          } while (h != m.halfedge(v));
        }
        if (count < n) return false;
      }
    }
    return true;
  };
  for (const PolyMesh& p :
       {box_surface(1, 1, 1), box_surface(2, 1, 1), test::radial_of_polygon(3), test::radial_of_polygon(5), cubed_sphere(2),
        o_grid_cylinder(1, 1, 1), test::random_radial_sphere(1, 3), test::random_radial_sphere(2, 5)}) {
    const SurfaceMesh m = build(p);
    CHECK(brute(m) == !find_3connectivity_violation(m).has_value());
  }
}

TEST_CASE("random radial spheres: chords agree with union-find, many self-intersect") {
  std::size_t with_self = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const SurfaceMesh m = build(test::random_radial_sphere(1 + static_cast<int>(seed % 4), seed));
    const ChordSet s = compute_chords(m);
    check_chord_invariants(m, s);
    with_self += s.self_intersecting() > 0;
    const TopologyReport t = check_topology(m);
    CHECK(t.genus == 0);
    CHECK_FALSE(t.not_3connected);
  }
  CHECK(with_self >= 10);
}

TEST_CASE("shape_quads counts make_shape's quads without making them") {
  for (const std::string name : {"box", "sphere", "cylinder"}) {
    for (int a = 1; a <= 4; ++a) {
      for (int b = 1; b <= 3; ++b) {
        for (int c = 1; c <= 3; ++c) {
          ShapeParams p;
          p.name = name;
          p.nx = a;
          p.ny = b;
          p.nz = c;
          CAPTURE(name);
          CAPTURE(a);
          CHECK(shape_quads(p) == static_cast<double>(make_shape(p).num_faces()));
        }
      }
    }
  }
  ShapeParams huge;
  huge.nx = huge.ny = huge.nz = 100000;
  CHECK(shape_quads(huge) == 6e10);  // no int overflow
}
