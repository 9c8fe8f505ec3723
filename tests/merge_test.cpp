#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "surface/merge.h"
#include "surface/quadrangulate.h"
#include "surface/regions.h"
#include "surface/sparsify.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

double area(const std::vector<Vec3>& p) {
  Vec3 n;
  for (std::size_t i = 0; i < p.size(); ++i) n += cross(p[i], p[(i + 1) % p.size()]);
  return norm(n) / 2;
}

std::vector<Vec3> points(const SurfaceMesh& m, FaceId f) {
  std::vector<Vec3> p;
  for (VertexId v : m.face_vertices(f)) p.push_back(m.position(v));
  return p;
}

// Everything merge_coplanar promises, checked on its output for input `in` with feature flags
// `feature` (per edge of `in`, or empty).
void check_merge(const SurfaceMesh& in, const std::vector<char>& feature, const surface::MergeResult& r,
                 const surface::MergeOptions& o = {}) {
  const SurfaceMesh& out = r.mesh;
  out.validate();
  REQUIRE(out.num_vertices() == in.num_vertices());
  for (VertexId v : in.vertices()) CHECK(out.position(v) == in.position(v));
  CHECK(out.euler_characteristic() == in.euler_characteristic());
  CHECK(out.num_faces() == r.stats.polygons);
  CHECK(in.num_faces() - out.num_faces() == r.stats.merges);
  CHECK(r.stats.merges <= r.stats.merges_first);
  CHECK((r.stats.split_back == 0) == (r.stats.merges == r.stats.merges_first));
  // Each polygon is the union of its input faces: same group, same plane, same area.
  REQUIRE(r.polygon.size() == in.num_faces());
  std::vector<double> sum(out.num_faces(), 0);
  for (FaceId f : in.faces()) {
    const FaceId p(r.polygon[f.idx()]);
    CHECK(in.group(f) == out.group(p));
    sum[p.idx()] += area(points(in, f));
    const std::vector<Vec3> q = points(out, p);
    Vec3 n;
    for (std::size_t i = 0; i < q.size(); ++i) n += cross(q[i], q[(i + 1) % q.size()]);
    for (const Vec3& x : points(in, f)) CHECK(std::abs(dot(normalized(n), x - q[0])) < 1e-9);
  }
  for (FaceId p : out.faces()) CHECK(std::abs(sum[p.idx()] - area(points(out, p))) < 1e-9 * (1 + sum[p.idx()]));
  // Merged polygons are convex, corners below the bound, and no vertex has degree below 3.
  const double min_turn = std::sin((180 - o.max_corner_deg) * 3.14159265358979323846 / 180);
  for (FaceId p : out.faces()) {
    if (out.valence(p) == 3) continue;
    const std::vector<Vec3> q = points(out, p);
    CHECK(q.size() <= o.max_sides);
    Vec3 n;
    for (std::size_t i = 0; i < q.size(); ++i) n += cross(q[i], q[(i + 1) % q.size()]);
    for (std::size_t k = 0; k < q.size(); ++k) {
      const Vec3 a = q[k] - q[(k + q.size() - 1) % q.size()], b = q[(k + 1) % q.size()] - q[k];
      CHECK(dot(cross(a, b), normalized(n)) > min_turn * norm(a) * norm(b) * 0.999);
    }
  }
  for (VertexId v : out.vertices()) CHECK(out.degree(v) >= 3);
  // Every feature edge is still an edge, with its flag.
  if (!feature.empty()) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, char> flag;
    for (EdgeId e : out.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      flag[{std::min(out.from(h).idx(), out.to(h).idx()), std::max(out.from(h).idx(), out.to(h).idx())}] =
          r.feature_edge[e.idx()];
    }
    for (EdgeId e : in.edges()) {
      if (!feature[e.idx()]) continue;
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const auto it = flag.find({std::min(in.from(h).idx(), in.to(h).idx()), std::max(in.from(h).idx(), in.to(h).idx())});
      REQUIRE(it != flag.end());
      CHECK(it->second == 1);
    }
  }
  // Step 1's split of the polygons: a valid quad mesh whose chords are all simple.
  surface::QuadrangulateOptions qo;
  qo.shaped_triangles = true;
  qo.split_quads = true;
  const SurfaceMesh q = surface::quadrangulate(out, qo).mesh;
  CHECK_FALSE(find_non_simple(q).has_value());
  CHECK_FALSE(find_3connectivity_violation(q).has_value());
  CHECK(compute_chords(q).self_intersecting() == 0);
}

surface::SparsifyResult sparse_part(const std::string& name, double size) {
  const SurfaceMesh in =
      test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + name + ".obj"));
  surface::SparsifyOptions so;
  so.target_size = [size](const Vec3&, int) { return size; };
  so.tolerance = 0.25;
  return surface::sparsify(in, so);
}

}  // namespace

// The chords of step 1's split of a polygon mesh, derived in merge.h: checked against the split
// itself on random polygon meshes: a box grid whose quads are kept, cut into two triangles
// either way, or joined with the next quad of their row into a hexagon. The quads of the split
// whose two chords are one chord are exactly split_self_crossings() of them.
TEST_CASE("split_self_crossings counts the split's quads where a chord meets itself, on random polygon meshes") {
  std::size_t with_crossings = 0, without = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    CAPTURE(seed);
    const PolyMesh grid = box_surface(3, 2, 2);
    unsigned state = seed;
    const auto coin = [&](unsigned percent) {
      state = state * 1103515245u + 12345u;
      return (state >> 16) % 100 < percent;
    };
    // Each grid quad stays whole (a quad), is cut in two, or joins the next quad of its row.
    PolyMesh p;
    p.points = grid.points;
    std::vector<char> used(grid.num_faces(), 0);
    for (std::size_t f = 0; f < grid.num_faces(); ++f) {
      if (used[f]) continue;
      const auto v = grid.face(f);
      used[f] = 1;
      // A neighbour across v[1]-v[2] in the same side: the hexagon v0 v1 w? v2 v3.
      std::size_t g = grid.num_faces();
      for (std::size_t k = f + 1; k < grid.num_faces() && g == grid.num_faces(); ++k) {
        const auto w = grid.face(k);
        if (!used[k] && w[0] == v[1] && w[3] == v[2]) g = k;
      }
      // Seeds 1-5 keep every quad (simple chords: the box's own, doubled), 6-10 cut every one
      // (§3.4's loops around vertices); the rest mix all four at random.
      const unsigned join = seed <= 10 ? 0 : 30, whole = seed <= 5 ? 100 : seed <= 10 ? 0 : 50;
      if (g < grid.num_faces() && coin(join)) {
        const auto w = grid.face(g);
        used[g] = 1;
        p.add_face({v[0], v[1], w[1], w[2], v[2], v[3]});
      } else if (coin(whole)) {
        p.add_face({v[0], v[1], v[2], v[3]});
      } else if (coin(50)) {
        p.add_face({v[0], v[1], v[2]});
        p.add_face({v[0], v[2], v[3]});
      } else {
        p.add_face({v[0], v[1], v[3]});
        p.add_face({v[1], v[2], v[3]});
      }
    }
    const SurfaceMesh m = SurfaceMesh::from_poly(p);
    m.validate();
    bool degree_two = false;
    for (VertexId x : m.vertices()) degree_two = degree_two || m.degree(x) < 3;
    if (degree_two) continue;  // two quads of the split would share two sides
    surface::QuadrangulateOptions qo;
    qo.split_quads = true;
    const SurfaceMesh q = surface::quadrangulate(m, qo).mesh;
    const ChordSet chords = compute_chords(q);
    std::size_t same = 0;
    for (const auto& fc : chords.face_chords) same += fc[0] == fc[1] ? 1 : 0;
    CHECK(surface::split_self_crossings(m) == same);
    CHECK((same == 0) == (chords.self_intersecting() == 0));
    (same > 0 ? with_crossings : without) += 1;
  }
  // Both kinds occur, so the comparison is not vacuous.
  CHECK(with_crossings > 10);
  CHECK(without >= 10);
}

TEST_CASE("the split sine of a square is 1, of a polygon that is not convex 0") {
  const Vec3 up{0, 0, 1};
  CHECK(surface::polygon_split_sine({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, up) == doctest::Approx(1));
  // A dart: its centre lies outside the quad at the reflex corner's side.
  CHECK(surface::polygon_split_sine({{0, 0, 0}, {2, 1, 0}, {0, 2, 0}, {1.9, 1, 0}}, up) == 0);
  // Seen from below, every quad turns the other way.
  CHECK(surface::polygon_split_sine({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, up * -1.0) == 0);
}

TEST_CASE("a box cut into triangles: each side becomes one quad again, and the split's chords are simple") {
  for (bool alternate : {false, true}) {
    CAPTURE(alternate);
    const SurfaceMesh in = SurfaceMesh::from_poly(test::cut_quads(box_surface(1, 1, 1, 2, 1, 0.5), alternate));
    const std::vector<char> feature = surface::sharp_edges(in, 30);
    const surface::MergeResult r = surface::merge_coplanar(in, feature);
    CHECK(r.stats.polygons == 6);
    CHECK(r.stats.split_back == 0);
    CHECK(r.mesh.is_quad_mesh());
    check_merge(in, feature, r);
    // The feature flags keep the sides apart: without them, the same (the sides are not coplanar).
    const surface::MergeResult plain = surface::merge_coplanar(in, {});
    CHECK(plain.mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
    CHECK(plain.feature_edge.empty());
  }
}

TEST_CASE("a finer box cut into triangles: merged polygons stay convex and keep their vertices of degree 3 or more") {
  const SurfaceMesh in = SurfaceMesh::from_poly(test::cut_quads(box_surface(3, 2, 2, 1.5, 1, 1), true));
  const surface::MergeResult r = surface::merge_coplanar(in, surface::sharp_edges(in, 30));
  CHECK(r.stats.merges > 0);
  check_merge(in, surface::sharp_edges(in, 30), r);
  // Same input, same output.
  const surface::MergeResult again = surface::merge_coplanar(in, surface::sharp_edges(in, 30));
  CHECK(again.mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
  CHECK(again.mesh.to_poly().points == r.mesh.to_poly().points);
}

// A cubed sphere's quads whose corners lie on a circle are planar: their triangles merge, and
// most are split back. Past the work bound (0 here) every round splits back each polygon where a
// chord crosses itself: fewer rounds, the same guarantees.
TEST_CASE("a triangulated cubed sphere: its planar quads merge, most are split back, by either rule") {
  const SurfaceMesh in = SurfaceMesh::from_poly(test::cut_quads(cubed_sphere(41)));
  const surface::MergeResult gentle = surface::merge_coplanar(in, {});
  CHECK(gentle.stats.merges > 0);
  CHECK(gentle.stats.split_back > 0);
  check_merge(in, {}, gentle);
  surface::MergeOptions fast;
  fast.gentle_work = 0;
  const surface::MergeResult r = surface::merge_coplanar(in, {}, fast);
  CHECK(r.stats.split_rounds < gentle.stats.split_rounds);
  CHECK_FALSE(r.stats.gave_up);
  check_merge(in, {}, r, fast);
  // Past the last bound every merge is undone: the input comes back.
  fast.max_work = 0;
  const surface::MergeResult none = surface::merge_coplanar(in, {}, fast);
  CHECK(none.stats.gave_up);
  CHECK(none.stats.merges == 0);
  CHECK(none.mesh.to_poly().face_verts == in.to_poly().face_verts);
}

// One merge of two triangles into a quad joins the chords around the ends of the removed
// diagonal, and the joined chord crosses itself at both ends: a whole side of a box must be
// merged, or none. On the sparse boss and notch, merging every coplanar pair leaves chords
// crossing themselves, and polygons are split back. The L-block's sides all become quads (the
// L-shaped ones two each).
TEST_CASE("sparse Gmsh parts: polygons split back while a chord crosses itself") {
  struct Case {
    const char* name;
    bool split_back;
  };
  for (const Case& c :
       {Case{"boss_quad", true}, Case{"lblock_quad", false}, Case{"notch_tri", true}, Case{"chamfer_quad", true}}) {
    CAPTURE(c.name);
    const surface::SparsifyResult sr = sparse_part(c.name, 0.3);
    const surface::MergeResult r = surface::merge_coplanar(sr.mesh, sr.feature_edge);
    CHECK((r.stats.split_back > 0) == c.split_back);
    if (!c.split_back) CHECK(r.stats.polygons == 10);
    check_merge(sr.mesh, sr.feature_edge, r);
  }
}
