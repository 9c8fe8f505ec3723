#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "surface/project.h"
#include "surface/remesh.h"
#include "surface/sparsify.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

std::function<double(const Vec3&, int)> uniform(double h) {
  return [h](const Vec3&, int) { return h; };
}

surface::SparsifyResult sparse_of(const SurfaceMesh& in, double h, double sharp_angle = 30) {
  surface::SparsifyOptions so;
  so.target_size = uniform(h);
  so.tolerance = 0.25;
  so.sharp_angle_deg = sharp_angle;
  return surface::sparsify(in, so);
}

// Distance from p to the nearest input triangle, by brute force.
double off_input(const surface::SparsifyResult& s, const Vec3& p) {
  double best = 1e300;
  const PolyMesh& t = s.input_triangles;
  for (std::size_t f = 0; f < t.num_faces(); ++f) {
    const auto& c = t.face(f);
    best = std::min(best, norm(surface::closest_point_on_triangle(p, t.points[c[0]], t.points[c[1]], t.points[c[2]]) - p));
  }
  return best;
}

// Distance from p to the nearest input feature edge, by brute force.
double off_lines(const surface::SparsifyResult& s, const Vec3& p) {
  double best = 1e300;
  for (const auto& seg : s.input_features) best = std::min(best, norm(surface::closest_point_on_segment(p, seg[0], seg[1]) - p));
  return best;
}

void check_closed(const SurfaceMesh& m) {
  m.validate();
  CHECK(is_connected(m));
  CHECK(genus(m) == 0);
  CHECK_FALSE(find_non_simple(m).has_value());
  for (FaceId f : m.faces()) CHECK(m.valence(f) == 3);
}

double median_length(const SurfaceMesh& m) {
  std::vector<double> len;
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    len.push_back(norm(m.position(m.to(h)) - m.position(m.from(h))));
  }
  std::sort(len.begin(), len.end());
  return len[len.size() / 2];
}

}  // namespace

TEST_CASE("remeshing a sparse box at twice the size: edges near the length, faces, edges and corners kept") {
  const Vec3 size{3, 2, 1};
  const SurfaceMesh in = test::build(box_surface(12, 8, 4, size.x, size.y, size.z));
  surface::SparsifyResult s = sparse_of(in, 0.3);
  const std::size_t sparse_triangles = s.mesh.num_faces();
  surface::RemeshOptions ro;
  ro.length = 2;
  const surface::RemeshStats st = surface::remesh_sparse(s, uniform(0.3), ro);
  const SurfaceMesh& m = s.mesh;
  check_closed(m);
  CHECK(st.triangles_before == sparse_triangles);
  CHECK(st.triangles == m.num_faces());
  CHECK(st.corners == 8);
  CHECK(st.min_angle_deg >= 15 - 1e-9);
  REQUIRE(s.face_patch.size() == m.num_faces());
  REQUIRE(s.feature_edge.size() == m.num_edges());
  // The edges come out near 0.6, and there are many more triangles than the sparse corners make.
  CHECK(median_length(m) / 0.6 >= 0.8);
  CHECK(median_length(m) / 0.6 <= 1.25);
  CHECK(m.num_faces() > 4 * sparse_triangles);
  // Every triangle lies in one face of the box (its region: the sparse triangles' patches are
  // the box's faces), so each of its vertices is on that face's plane.
  const auto coord = [](const Vec3& p, int axis) { return axis == 0 ? p.x : axis == 1 ? p.y : p.z; };
  const auto bounds = [&](const Vec3& p) {
    int n = 0;
    for (int a = 0; a < 3; ++a) n += std::abs(coord(p, a)) < 1e-9 || std::abs(coord(p, a) - coord(size, a)) < 1e-9;
    return n;
  };
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> v = m.face_vertices(f);
    bool in_one_plane = false;
    for (int a = 0; a < 3 && !in_one_plane; ++a) {
      for (double c : {0.0, coord(size, a)}) {
        bool all = true;
        for (VertexId x : v) all = all && std::abs(coord(m.position(x), a) - c) < 1e-9;
        in_one_plane = in_one_plane || all;
      }
    }
    CHECK(in_one_plane);
  }
  // Feature edges run along the box's edges and cover them; the other edges do not.
  double feature_length = 0;
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 a = m.position(m.from(h)), b = m.position(m.to(h));
    const Vec3 mid = (a + b) * 0.5;
    CHECK(static_cast<bool>(s.feature_edge[e.idx()]) == (bounds(mid) >= 2));
    if (s.feature_edge[e.idx()]) feature_length += norm(b - a);
  }
  CHECK(feature_length == doctest::Approx(4 * (size.x + size.y + size.z)));
  std::size_t corners = 0;
  for (VertexId v : m.vertices()) corners += bounds(m.position(v)) == 3 ? 1 : 0;
  CHECK(corners == 8);
  // The same input gives the same output.
  surface::SparsifyResult again = sparse_of(in, 0.3);
  surface::remesh_sparse(again, uniform(0.3), ro);
  REQUIRE(again.mesh.num_vertices() == m.num_vertices());
  bool same = again.mesh.num_faces() == m.num_faces();
  for (VertexId v : m.vertices()) same = same && again.mesh.position(v) == m.position(v);
  CHECK(same);
}

TEST_CASE("remeshing the sparse Gmsh triangle boss at 0.3: its circles coarsen, staying within the tolerance") {
  const SurfaceMesh in = test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/boss_tri.obj"));
  // With sharp angle 55 the cylinder's facets (up to 51 degrees apart: circles of 7 and 8
  // segments) are no feature lines; the circles are (90 degrees).
  surface::SparsifyResult s = sparse_of(in, 0.3, 55);
  const SurfaceMesh sparse = s.mesh;
  surface::RemeshOptions ro;
  ro.length = 2.5;
  const surface::RemeshStats st = surface::remesh_sparse(s, uniform(0.3), ro);
  const SurfaceMesh& m = s.mesh;
  check_closed(m);
  CHECK(st.corners == 8);  // the block's
  const auto on_top_circle = [](const Vec3& p) {
    return std::abs(p.z - 1.1) < 1e-9 && std::abs(std::hypot(p.x - 1, p.y - 0.6) - 0.35) < 0.2;
  };
  std::size_t before = 0, after = 0;
  for (VertexId v : sparse.vertices()) before += on_top_circle(sparse.position(v)) ? 1 : 0;
  for (VertexId v : m.vertices()) after += on_top_circle(m.position(v)) ? 1 : 0;
  CHECK(before >= 7);  // of the input's 8, sparsify removes one within the tolerance
  MESSAGE("top circle: ", before, " sparse vertices, ", after, " remeshed");
  CHECK(after < before);
  CHECK(after >= 3);
  // Every vertex on the input, a feature edge's ends on its feature lines, and the triangles'
  // centres and sides' midpoints within the tolerance (0.25 × 0.3) of the input. Without the
  // tolerance the circles shrink to triangles and the boss to a spike.
  for (VertexId v : m.vertices()) CHECK(off_input(s, m.position(v)) < 1e-9);
  double worst = 0;
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> v = m.face_vertices(f);
    const Vec3 a = m.position(v[0]), b = m.position(v[1]), c = m.position(v[2]);
    for (const Vec3& x : {(a + b + c) / 3.0, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5})
      worst = std::max(worst, off_input(s, x));
  }
  CHECK(worst <= 0.25 * 0.3 + 1e-9);
  for (EdgeId e : m.edges()) {
    if (!s.feature_edge[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    CHECK(off_lines(s, m.position(m.from(h))) < 1e-9);
    CHECK(off_lines(s, m.position(m.to(h))) < 1e-9);
    CHECK(off_lines(s, (m.position(m.from(h)) + m.position(m.to(h))) * 0.5) <= 0.25 * 0.3 + 1e-9);
  }
  CHECK(st.max_off_input < 1e-9);
}

TEST_CASE("remeshing the sparse Gmsh quad notch at 0.3: the thinnest triangles repaired at the end") {
  const SurfaceMesh in =
      test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/notch_quad.obj"));
  surface::RemeshOptions ro;
  ro.length = 2.5;
  ro.repair_angle_deg = 0;
  surface::SparsifyResult plain = sparse_of(in, 0.3);
  const surface::RemeshStats a = surface::remesh_sparse(plain, uniform(0.3), ro);
  ro.repair_angle_deg = 20;
  surface::SparsifyResult repaired = sparse_of(in, 0.3);
  const surface::RemeshStats b = surface::remesh_sparse(repaired, uniform(0.3), ro);
  MESSAGE("smallest angle ", a.min_angle_deg, " without the repair, ", b.min_angle_deg, " with it (", b.repairs, " moves)");
  CHECK(a.repairs == 0);
  CHECK(b.repairs > 0);
  CHECK(b.min_angle_deg > a.min_angle_deg + 1);
  CHECK(a.min_angle_deg >= 15 - 1e-9);
  check_closed(repaired.mesh);
  CHECK(repaired.mesh.num_faces() == plain.mesh.num_faces());  // moves only
  for (VertexId v : repaired.mesh.vertices()) CHECK(off_input(repaired, repaired.mesh.position(v)) < 1e-9);
}

TEST_CASE("remeshing needs the input data of an approximating sparsification") {
  const SurfaceMesh in = test::build(box_surface(2, 2, 2));
  surface::SparsifyResult exact = surface::sparsify(in);  // no target size: no input data
  try {
    surface::remesh_sparse(exact, uniform(0.3));
    FAIL("no error");
  } catch (const MeshingError& e) {
    CHECK(e.stage() == Stage::remesh);
  }
  surface::SparsifyResult s = sparse_of(in, 0.3);
  surface::RemeshOptions ro;
  ro.length = 0;
  CHECK_THROWS_AS(surface::remesh_sparse(s, uniform(0.3), ro), MeshingError);
}
