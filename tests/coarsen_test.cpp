#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "surface/coarsen.h"
#include "surface/project.h"
#include "surface/quadrangulate.h"
#include "surface/sparsify.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

// A quad mesh that is its own input, its face groups the regions.
surface::SelfInput on_itself(const SurfaceMesh& m) {
  std::vector<std::uint32_t> region;
  for (FaceId f : m.faces()) region.push_back(static_cast<std::uint32_t>(m.group(f)));
  return surface::self_input(m, region);
}

surface::DensityField uniform(double size) { return surface::DensityField::uniform(size); }

// The smallest corner sine of a quad about its Newell normal (planar quads here).
double min_sine(const SurfaceMesh& m) {
  double worst = 1;
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> v = m.face_vertices(f);
    const Vec3 n = face_normal(m, f);
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3 a = m.position(v[(k + 1) % 4]) - m.position(v[k]), b = m.position(v[(k + 3) % 4]) - m.position(v[k]);
      worst = std::min(worst, dot(cross(a, b), n) / (norm(a) * norm(b)));
    }
  }
  return worst;
}

void check_mesh(const SurfaceMesh& m) {
  m.validate();
  CHECK(m.is_quad_mesh());
  CHECK(is_connected(m));
  CHECK(genus(m) == 0);
  CHECK_FALSE(find_non_simple(m).has_value());
  CHECK_FALSE(find_3connectivity_violation(m).has_value());
  CHECK(compute_chords(m).self_intersecting() == 0);
}

// The box [0,s]: faces, edges and corners. Group g of box_surface lies in the plane
// coordinate (g - 1) / 2 = 0 or s (g even: the far side).
struct Box {
  Vec3 s;
  double c(const Vec3& p, int axis) const { return axis == 0 ? p.x : axis == 1 ? p.y : p.z; }
  double size(int axis) const { return c(s, axis); }
  bool at_bound(const Vec3& p, int axis) const { return std::abs(c(p, axis)) < 1e-9 || std::abs(c(p, axis) - size(axis)) < 1e-9; }
  bool on_face(const Vec3& p, int group) const {
    const int axis = (group - 1) / 2;
    return std::abs(c(p, axis) - (group % 2 == 0 ? size(axis) : 0.0)) < 1e-9;
  }
  int bounds(const Vec3& p) const { return at_bound(p, 0) + at_bound(p, 1) + at_bound(p, 2); }
};

// Checks a coarsened box: every quad in its face's plane, the feature edges exactly the edges
// between faces and all on the box's edges, covering them, the 8 corners kept, fixed vertices
// at input vertices.
void check_box(const SurfaceMesh& in, const surface::CoarsenResult& r, const Box& box) {
  const SurfaceMesh& m = r.mesh;
  REQUIRE(r.where.face_region.size() == m.num_faces());
  REQUIRE(r.where.feature_edge.size() == m.num_edges());
  REQUIRE(r.where.fixed.size() == m.num_vertices());
  for (FaceId f : m.faces()) {
    CHECK(r.where.face_region[f.idx()] == static_cast<std::uint32_t>(m.group(f)));
    for (VertexId v : m.face_vertices(f)) CHECK(box.on_face(m.position(v), m.group(f)));
  }
  double feature_length = 0;
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const bool between = m.group(m.face(h)) != m.group(m.face(SurfaceMesh::twin(h)));
    CHECK(static_cast<bool>(r.where.feature_edge[e.idx()]) == between);
    if (!between) continue;
    const Vec3 a = m.position(m.from(h)), b = m.position(m.to(h));
    CHECK(box.bounds(a) >= 2);
    CHECK(box.bounds(b) >= 2);
    feature_length += norm(b - a);
  }
  CHECK(feature_length == doctest::Approx(4 * (box.s.x + box.s.y + box.s.z)));
  std::size_t corners = 0;
  std::set<std::array<double, 3>> input_points;
  for (VertexId v : in.vertices()) input_points.insert({in.position(v).x, in.position(v).y, in.position(v).z});
  for (VertexId v : m.vertices()) {
    const Vec3& p = m.position(v);
    corners += box.bounds(p) == 3 ? 1 : 0;
    if (r.where.fixed[v.idx()]) CHECK(input_points.count({p.x, p.y, p.z}) == 1);
  }
  CHECK(corners == 8);
}

// The feature lines kept: every corner of the input's feature lines (one feature edge, three or
// more, or two bending by more than a degree) is an output vertex at its place, points along
// every output feature edge lie on input feature edges, and the lines' total length is the same.
void check_features_kept(const SurfaceMesh& in, const std::vector<char>& in_feature, const SurfaceMesh& out,
                         const std::vector<char>& out_feature) {
  std::vector<std::vector<Vec3>> dirs(in.num_vertices());
  std::vector<std::array<Vec3, 2>> segments;
  double in_length = 0, out_length = 0;
  for (EdgeId e : in.edges()) {
    if (!in_feature[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 a = in.position(in.from(h)), b = in.position(in.to(h));
    dirs[in.from(h).idx()].push_back(normalized(b - a));
    dirs[in.to(h).idx()].push_back(normalized(a - b));
    segments.push_back({a, b});
    in_length += norm(b - a);
  }
  std::set<std::array<double, 3>> out_points;
  for (VertexId v : out.vertices()) out_points.insert({out.position(v).x, out.position(v).y, out.position(v).z});
  for (VertexId v : in.vertices()) {
    const std::vector<Vec3>& d = dirs[v.idx()];
    if (d.empty() || (d.size() == 2 && dot(d[0], d[1]) < -std::cos(std::numbers::pi / 180))) continue;
    const Vec3& p = in.position(v);
    CHECK(out_points.count({p.x, p.y, p.z}) == 1);
  }
  for (EdgeId e : out.edges()) {
    if (!out_feature[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 a = out.position(out.from(h)), b = out.position(out.to(h));
    out_length += norm(b - a);
    for (int k = 0; k <= 8; ++k) {
      const Vec3 x = a + (b - a) * (k / 8.0);
      double best = 1e300;
      for (const auto& s : segments) best = std::min(best, norm(surface::closest_point_on_segment(x, s[0], s[1]) - x));
      CHECK(best < 1e-9);
    }
  }
  CHECK(out_length == doctest::Approx(in_length));
}
}  // namespace

TEST_CASE("chord collapses coarsen a fine box grid towards the size, keeping its faces, edges and corners") {
  const Box box{{3, 2, 1}};
  const SurfaceMesh in = test::build(box_surface(12, 8, 4, 3, 2, 1));  // cells of 0.25
  const surface::SelfInput o = on_itself(in);
  const surface::DensityField field = uniform(0.6);
  const surface::CoarsenResult r = surface::coarsen_chords(in, o.where, o.sparse, field);
  check_mesh(r.mesh);
  check_box(in, r, box);
  check_features_kept(in, o.where.feature_edge, r.mesh, r.where.feature_edge);
  const surface::CoarsenStats& st = r.stats;
  CHECK(st.quads_before == in.num_faces());
  CHECK(st.quads_after == r.mesh.num_faces());
  CHECK(st.collapses > 0);
  CHECK(st.chords_before - st.chords_after == st.collapses);  // each collapse removes one chord
  CHECK(st.fit_before == doctest::Approx(surface::predicted_fit(in, field)).epsilon(1e-12));
  CHECK(st.fit_after == doctest::Approx(surface::predicted_fit(r.mesh, field)).epsilon(1e-12));
  CHECK(st.fit_after < 0.5 * st.fit_before);
  // A box grid stays a grid: cells between the distinct coordinates on each axis, and every
  // chord's rungs lie in one cell row, of a width that a further collapse would not improve.
  std::array<std::set<double>, 3> coords;
  for (VertexId v : r.mesh.vertices()) {
    for (int a = 0; a < 3; ++a) coords[a].insert(std::round(box.c(r.mesh.position(v), a) * 1e9) / 1e9);
  }
  const std::size_t cells =
      2 * ((coords[0].size() - 1) * (coords[1].size() - 1) + (coords[1].size() - 1) * (coords[2].size() - 1) +
           (coords[2].size() - 1) * (coords[0].size() - 1));
  CHECK(cells == r.mesh.num_faces());
  for (int a = 0; a < 3; ++a) {
    CAPTURE(a);
    std::vector<double> widths;
    for (auto it = std::next(coords[a].begin()); it != coords[a].end(); ++it) widths.push_back(*it - *std::prev(it));
    // The collapses take the shortest rows first, while the prediction improves: no two
    // neighbouring rows are both below the size (merging them would fit better).
    for (std::size_t k = 0; k + 1 < widths.size(); ++k) CHECK(widths[k] + widths[k + 1] > 0.6 - 1e-9);
  }
  // Determinism.
  const surface::CoarsenResult again = surface::coarsen_chords(in, o.where, o.sparse, field);
  REQUIRE(again.mesh.num_vertices() == r.mesh.num_vertices());
  for (VertexId v : r.mesh.vertices()) CHECK(again.mesh.position(v) == r.mesh.position(v));
  CHECK(again.mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
}

TEST_CASE("chord collapses never merge two feature lines: a thin plate keeps one cell across its rim") {
  const Box box{{2, 2, 0.2}};
  const SurfaceMesh in = test::build(box_surface(8, 8, 2, 2, 2, 0.2));  // rim 2 cells of 0.1 high
  const surface::SelfInput o = on_itself(in);
  const surface::CoarsenResult r = surface::coarsen_chords(in, o.where, o.sparse, uniform(0.5));
  check_mesh(r.mesh);
  check_box(in, r, box);
  std::set<double> zs;
  for (VertexId v : r.mesh.vertices()) zs.insert(r.mesh.position(v).z);
  CHECK(zs.size() == 2);  // the rim's middle row went, its two lines stayed
  CHECK(r.stats.refused_feature > 0);
  CHECK(r.mesh.num_faces() < in.num_faces());
}

// A region of the top face bounded by a staircase: its steps are corners of its feature line
// (bends of 90 degrees), which a collapse may not merge even along a feature edge.
TEST_CASE("chord collapses keep the corners of a staircase feature line") {
  PolyMesh p = box_surface(8, 8, 4, 2, 2, 1);  // cells of 0.25
  for (std::size_t f = 0; f < p.num_faces(); ++f) {
    if (p.face_group[f] != 6) continue;
    Vec3 c;
    for (std::uint32_t v : p.face(f)) c += p.points[v];
    c = c * 0.25;
    // Cells (i, j) with i + j < 5 at their lower-left corner: steps of one cell.
    const int i = static_cast<int>(c.x / 0.25), j = static_cast<int>(c.y / 0.25);
    if (i + j < 5) p.face_group[f] = 7;
  }
  const SurfaceMesh in = test::build(p);
  const surface::SelfInput o = on_itself(in);
  const surface::CoarsenResult r = surface::coarsen_chords(in, o.where, o.sparse, uniform(1.0));
  check_mesh(r.mesh);
  CHECK(r.stats.collapses > 0);
  check_features_kept(in, o.where.feature_edge, r.mesh, r.where.feature_edge);
  CHECK(r.stats.refused_feature > 0);
}

TEST_CASE("chord collapses leave a grid at the size as it is, and refuse bad input") {
  const SurfaceMesh in = test::build(box_surface(4, 4, 4));
  const surface::SelfInput o = on_itself(in);
  const surface::CoarsenResult r = surface::coarsen_chords(in, o.where, o.sparse, uniform(0.25));
  CHECK(r.stats.collapses == 0);
  CHECK(r.mesh.to_poly().face_verts == in.to_poly().face_verts);
  CHECK(r.stats.fit_after == r.stats.fit_before);
  // A row of 0.7 × the size between rows of 1.15: a candidate, but merged into its neighbours
  // (two rows of 1.5, refined into two of 0.75 each) it would fit worse: nothing is collapsed.
  PolyMesh uneven = box_surface(3, 2, 2, 3, 2, 2);
  for (Vec3& q : uneven.points) q.x = q.x < 0.5 ? 0 : q.x < 1.5 ? 1.15 : q.x < 2.5 ? 1.85 : 3;
  const SurfaceMesh rows = test::build(uneven);
  const surface::SelfInput orows = on_itself(rows);
  const surface::CoarsenResult rr = surface::coarsen_chords(rows, orows.where, orows.sparse, uniform(1));
  CHECK(rr.stats.collapses == 0);
  CHECK(rr.stats.trials == 1);
  CHECK(rr.stats.refused_fit == 1);

  CHECK_THROWS_AS(surface::self_input(in, {}), std::logic_error);
  surface::DensityField keep;
  CHECK_THROWS_AS(surface::coarsen_chords(in, o.where, o.sparse, keep), MeshingError);
  surface::CoarseOnInput short_where = o.where;
  short_where.fixed.pop_back();
  CHECK_THROWS_AS(surface::coarsen_chords(in, short_where, o.sparse, uniform(1)), MeshingError);
  const SurfaceMesh crossing = test::build(test::random_radial_sphere(2, 1));
  REQUIRE(compute_chords(crossing).self_intersecting() > 0);
  const surface::SelfInput oc = on_itself(crossing);
  try {
    surface::coarsen_chords(crossing, oc.where, oc.sparse, uniform(1));
    FAIL("a self-intersecting chord was accepted");
  } catch (const MeshingError& e) {
    CHECK(e.stage() == Stage::coarsen);
    const std::string what = e.what();
    CAPTURE(what);
    CHECK(what.find("chord") != std::string::npos);
  }
}

// The split of a sparsified triangle surface (§3.4 step 1: three kites per triangle, chords
// around the triangle vertices), coarsened: the guarantees hold, points stay on the input,
// corners keep the bound, feature points stay where they were.
TEST_CASE("chord collapses on the split of the sparse Gmsh chamfer at 0.3") {
  const SurfaceMesh in =
      test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/chamfer_tri.obj"));
  surface::SparsifyOptions so;
  so.target_size = [](const Vec3&, int) { return 0.3; };
  so.tolerance = 0.25;
  const surface::SparsifyResult sparse = surface::sparsify(in, so);
  surface::QuadrangulateOptions qo;
  qo.shaped_triangles = true;
  const SurfaceMesh split = surface::quadrangulate(sparse.mesh, qo).mesh;
  const surface::CoarseOnInput where = surface::split_on_input(split, sparse);
  const surface::DensityField field = uniform(0.3);
  const surface::CoarsenResult r = surface::coarsen_chords(split, where, sparse, field);
  check_mesh(r.mesh);
  CHECK(r.stats.collapses > 0);
  CHECK(r.stats.fit_after < r.stats.fit_before);
  CHECK(r.stats.min_corner_sine >= std::min(0.3, min_sine(split)) - 1e-9);
  CHECK(min_sine(r.mesh) > 0);
  // Every point on the input (planar faces: the sparse triangles are in them), and every sparse
  // vertex with feature edges of three or more directions (a corner of the part) kept.
  for (VertexId v : r.mesh.vertices()) {
    double best = 1e300;
    const PolyMesh& t = sparse.input_triangles;
    for (std::size_t f = 0; f < t.num_faces(); ++f) {
      const auto& c = t.face(f);
      best = std::min(
          best, norm(surface::closest_point_on_triangle(r.mesh.position(v), t.points[c[0]], t.points[c[1]], t.points[c[2]]) -
                     r.mesh.position(v)));
    }
    CHECK(best < 1e-9);
  }
  check_features_kept(sparse.mesh, sparse.feature_edge, r.mesh, r.where.feature_edge);
  std::set<std::array<double, 3>> out_points;
  for (VertexId v : r.mesh.vertices()) out_points.insert({r.mesh.position(v).x, r.mesh.position(v).y, r.mesh.position(v).z});
  std::map<std::uint32_t, int> features_at;
  for (EdgeId e : sparse.mesh.edges()) {
    if (!sparse.feature_edge[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    ++features_at[sparse.mesh.from(h).idx()];
    ++features_at[sparse.mesh.to(h).idx()];
  }
  for (const auto& [v, n] : features_at) {
    if (n < 3) continue;
    const Vec3& p = sparse.mesh.position(VertexId(v));
    CHECK(out_points.count({p.x, p.y, p.z}) == 1);
  }
  // Feature edges of the output lie on the sparse feature lines: points along each lie on a
  // sparse feature edge (a merged line vertex can take an edge past a straight line's vertex).
  for (EdgeId e : r.mesh.edges()) {
    if (!r.where.feature_edge[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 a = r.mesh.position(r.mesh.from(h)), b = r.mesh.position(r.mesh.to(h));
    for (int k = 0; k <= 8; ++k) {
      const Vec3 x = a + (b - a) * (k / 8.0);
      double best = 1e300;
      for (EdgeId s : sparse.mesh.edges()) {
        if (!sparse.feature_edge[s.idx()]) continue;
        const HalfedgeId g = SurfaceMesh::halfedge(s);
        best = std::min(best, norm(surface::closest_point_on_segment(x, sparse.mesh.position(sparse.mesh.from(g)),
                                                                     sparse.mesh.position(sparse.mesh.to(g))) -
                                   x));
      }
      CHECK(best < 1e-9);
    }
  }
}
