#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "surface/collapse.h"
#include "surface/project.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

std::size_t self_crossing_quads(const SurfaceMesh& m) {
  std::size_t n = 0;
  for (const Chord& c : compute_chords(m).chords) n += c.self_crossings;
  return n;
}

// Distance from p to the nearest input quad (both triangles of each), by brute force.
double distance_to(const SurfaceMesh& in, const Vec3& p) {
  double best = 1e300;
  for (FaceId f : in.faces()) {
    const std::vector<VertexId> v = in.face_vertices(f);
    for (int t = 0; t < 2; ++t) {
      const Vec3 q = surface::closest_point_on_triangle(p, in.position(v[0]), in.position(v[1 + t]), in.position(v[2 + t]));
      best = std::min(best, norm(q - p));
    }
  }
  return best;
}

// Regions as the collapse defines them, written again here: faces joined across edges of one
// group bending by at most `deg`.
std::vector<int> regions_of(const SurfaceMesh& m, double deg) {
  auto normal = [&](FaceId f) {
    Vec3 n;
    const std::vector<VertexId> v = m.face_vertices(f);
    for (std::size_t i = 0; i < v.size(); ++i) n += cross(m.position(v[i]), m.position(v[(i + 1) % v.size()]));
    return normalized(n);
  };
  std::vector<int> reg(m.num_faces(), -1);
  int next = 0;
  for (FaceId f : m.faces()) {
    if (reg[f.idx()] >= 0) continue;
    std::vector<FaceId> stack{f};
    reg[f.idx()] = next;
    while (!stack.empty()) {
      const FaceId g = stack.back();
      stack.pop_back();
      for (HalfedgeId h : m.halfedges()) {
        if (m.face(h) != g) continue;
        const FaceId o = m.face(SurfaceMesh::twin(h));
        if (reg[o.idx()] < 0 && m.group(o) == m.group(g) && dot(normal(g), normal(o)) >= std::cos(deg * M_PI / 180)) {
          reg[o.idx()] = next;
          stack.push_back(o);
        }
      }
    }
    ++next;
  }
  return reg;
}

double min_corner_sine(const SurfaceMesh& m) {
  double worst = 1;
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> c = m.face_vertices(f);
    Vec3 n;
    for (std::size_t i = 0; i < 4; ++i) n += cross(m.position(c[i]), m.position(c[(i + 1) % 4]));
    n = normalized(n);
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3 p = m.position(c[k]), a = m.position(c[(k + 1) % 4]) - p, b = m.position(c[(k + 3) % 4]) - p;
      worst = std::min(worst, dot(cross(a, b), n) / (norm(a) * norm(b)));
    }
  }
  return worst;
}

// Everything the collapse promises, checked independently of its own checks.
void check_collapse(const SurfaceMesh& in, const surface::CollapseResult& r, const std::string& name) {
  INFO(name);
  const SurfaceMesh& out = r.mesh;
  REQUIRE(out.is_quad_mesh());
  CHECK(is_connected(out));
  CHECK(genus(out) == 0);
  CHECK(!find_non_simple(out));
  CHECK(!find_3connectivity_violation(out));
  const std::size_t before = self_crossing_quads(in), after = self_crossing_quads(out);
  CHECK(r.stats.self_crossings_before == before);
  CHECK(r.stats.self_crossings_after == after);
  CHECK(after <= before);
  // Each collapse removes one quad and at least one self-crossing.
  CHECK(r.stats.quads_after == out.num_faces());
  CHECK(in.num_faces() - out.num_faces() == r.stats.collapses);
  CHECK(before - after >= r.stats.collapses);
  CHECK(compute_chords(out).self_intersecting() == r.stats.self_intersecting_after);
  // Every point on the input surface; every feature point (on two regions or a sharp edge) kept where it was.
  double diag = 0;
  for (VertexId v : in.vertices()) diag = std::max(diag, norm(in.position(v) - in.position(VertexId(0))));
  double worst = 0;
  for (VertexId v : out.vertices()) worst = std::max(worst, distance_to(in, out.position(v)));
  CHECK(worst <= 1e-9 * diag);
  const std::vector<int> reg = regions_of(in, 30);
  auto normal = [&](FaceId f) {
    Vec3 n;
    const std::vector<VertexId> c = in.face_vertices(f);
    for (std::size_t i = 0; i < c.size(); ++i) n += cross(in.position(c[i]), in.position(c[(i + 1) % c.size()]));
    return normalized(n);
  };
  std::size_t features = 0, kept = 0;
  for (VertexId v : in.vertices()) {
    std::vector<int> rs;
    bool sharp = false;  // at an edge bending more than 30° (also inside one region: a crease that ends)
    for (HalfedgeId h : in.halfedges()) {
      if (in.from(h) != v) continue;
      rs.push_back(reg[in.face(h).idx()]);
      sharp = sharp || dot(normal(in.face(h)), normal(in.face(SurfaceMesh::twin(h)))) < std::cos(30 * M_PI / 180);
    }
    std::sort(rs.begin(), rs.end());
    if (!sharp && std::unique(rs.begin(), rs.end()) - rs.begin() < 2) continue;
    ++features;
    for (VertexId w : out.vertices()) {
      if (out.position(w) == in.position(v)) {
        ++kept;
        break;
      }
    }
  }
  CHECK(kept == features);
  // Corners: none worse than the input's worst or the bound (about each quad's own normal here,
  // so a little below the bound is allowed on curved parts).
  CHECK(min_corner_sine(out) >= std::min(min_corner_sine(in), 0.1) - 0.05);
}

}  // namespace

TEST_CASE("diagonal collapses on the Gmsh quad parts: fewer self-crossings, same surface, features and corners kept") {
  for (const char* part : {"ball", "boss", "notch", "lblock", "chamfer"}) {
    const SurfaceMesh in =
        test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + part + "_quad.obj"));
    REQUIRE(self_crossing_quads(in) > 0);
    const surface::CollapseResult r = surface::collapse_self_crossings(in);
    check_collapse(in, r, part);
    // Most self-crossings go (the L-block keeps 8 of 56); the ball's all.
    CHECK(r.stats.self_crossings_after * 5 <= r.stats.self_crossings_before);
    if (std::string(part) == "ball") CHECK(r.stats.self_crossings_after == 0);
    // Deterministic.
    const surface::CollapseResult again = surface::collapse_self_crossings(in);
    CHECK(again.mesh.to_poly().points == r.mesh.to_poly().points);
    CHECK(again.mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
  }
}

TEST_CASE("diagonal collapses on random radial spheres (chords that pass edges twice)") {
  std::size_t total_before = 0, total_after = 0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    const SurfaceMesh in = test::build(test::random_radial_sphere(1 + static_cast<int>(seed % 3), seed));
    if (find_3connectivity_violation(in) || find_non_simple(in)) continue;
    const surface::CollapseResult r = surface::collapse_self_crossings(in);
    check_collapse(in, r, "radial seed " + std::to_string(seed));
    total_before += r.stats.self_crossings_before;
    total_after += r.stats.self_crossings_after;
  }
  CHECK(total_before > 0);
  CHECK(total_after * 2 < total_before);
  MESSAGE("random radial spheres: " << total_before << " self-crossings, " << total_after << " left");
}

TEST_CASE("diagonal collapses: a surface with simple chords is returned as it is; bad input is refused") {
  const SurfaceMesh box = test::build(box_surface(2, 2, 2));
  const surface::CollapseResult r = surface::collapse_self_crossings(box);
  CHECK(r.stats.collapses == 0);
  CHECK(r.mesh.to_poly().points == box.to_poly().points);
  PolyMesh tri;
  tri.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tri.add_face({0, 2, 1});
  tri.add_face({0, 1, 3});
  tri.add_face({1, 2, 3});
  tri.add_face({2, 0, 3});
  CHECK_THROWS_AS(surface::collapse_self_crossings(SurfaceMesh::from_poly(tri)), MeshingError);
}
