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
      flag[{std::min(out.from(h).idx(), out.to(h).idx()), std::max(out.from(h).idx(), out.to(h).idx())}] = r.feature_edge[e.idx()];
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
  const SurfaceMesh in = test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + name + ".obj"));
  surface::SparsifyOptions so;
  so.target_size = [size](const Vec3&, int) { return size; };
  so.tolerance = 0.25;
  return surface::sparsify(in, so);
}

}  // namespace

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
  for (const Case& c : {Case{"boss_quad", true}, Case{"lblock_quad", false}, Case{"notch_tri", true}, Case{"chamfer_quad", true}}) {
    CAPTURE(c.name);
    const surface::SparsifyResult sr = sparse_part(c.name, 0.3);
    const surface::MergeResult r = surface::merge_coplanar(sr.mesh, sr.feature_edge);
    CHECK((r.stats.split_back > 0) == c.split_back);
    if (!c.split_back) CHECK(r.stats.polygons == 10);
    check_merge(sr.mesh, sr.feature_edge, r);
  }
}
