#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <vector>

#include "core/shapes.h"
#include "core/topology.h"
#include "surface/pair.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

// Each quad of `p` cut along a diagonal, v0-v2 and v1-v3 in turn.
SurfaceMesh triangulated(const PolyMesh& p) { return SurfaceMesh::from_poly(test::cut_quads(p, true)); }

void check_valid(const SurfaceMesh& q) {
  CHECK(q.is_quad_mesh());
  CHECK(is_connected(q));
  CHECK(genus(q) == 0);
  CHECK_FALSE(find_non_simple(q).has_value());
  CHECK_FALSE(find_3connectivity_violation(q).has_value());
}

using Tri = std::array<std::uint32_t, 3>;

std::set<Tri> triangle_set(const SurfaceMesh& m) {
  std::set<Tri> s;
  for (FaceId f : m.faces()) {
    const auto v = m.face_vertices(f);
    Tri t{v[0].idx(), v[1].idx(), v[2].idx()};
    std::sort(t.begin(), t.end());
    s.insert(t);
  }
  return s;
}

// The corner angle sum at a of the two triangles (a, b, c) and (b, a, d), written again here.
double angle_at(const Vec3& at, const Vec3& p, const Vec3& q) {
  const Vec3 u = p - at, v = q - at;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

// A regular icosahedron with its points moved a little at random (fixed seed).
SurfaceMesh jittered_icosahedron(unsigned seed) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  PolyMesh p;
  p.points = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
              {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  const std::uint32_t f[20][3] = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                  {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                  {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (const auto& t : f) p.add_face({t[0], t[1], t[2]});
  unsigned s = seed;
  const auto rnd = [&] {
    s = s * 1103515245u + 12345u;
    return static_cast<double>((s >> 8) % 1000) / 1000.0 - 0.5;
  };
  for (Vec3& q : p.points) q = q + Vec3{rnd(), rnd(), rnd()} * 0.3;
  return SurfaceMesh::from_poly(p);
}

}  // namespace

TEST_CASE("pairing a triangulated cubed sphere gives back quads of two triangles each, none alone") {
  const SurfaceMesh tri = triangulated(cubed_sphere(4));
  surface::PairOutcome out = surface::pair_triangles(tri, {});
  REQUIRE(out.result.has_value());
  const SurfaceMesh& q = out.result->mesh;
  check_valid(q);
  CHECK(out.stats.regions == 1);
  CHECK(out.stats.alone == 0);
  CHECK(out.stats.midpoints == 0);
  CHECK(q.num_faces() * 2 == tri.num_faces());
  CHECK(q.num_vertices() == tri.num_vertices());  // no point added
  // Every quad is two input triangles across one of its diagonals, and every triangle is used once.
  const std::set<Tri> tris = triangle_set(tri);
  std::set<Tri> used;
  for (FaceId f : q.faces()) {
    const auto v = q.face_vertices(f);
    bool found = false;
    for (int d = 0; d < 2 && !found; ++d) {
      Tri a{v[d].idx(), v[d + 1].idx(), v[(d + 2) % 4].idx()}, b{v[(d + 2) % 4].idx(), v[(d + 3) % 4].idx(), v[d].idx()};
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      if (tris.count(a) && tris.count(b)) {
        found = true;
        CHECK(used.insert(a).second);
        CHECK(used.insert(b).second);
      }
    }
    CHECK(found);
  }
  CHECK(used.size() == tris.size());
  // Same input, same output.
  const surface::PairOutcome again = surface::pair_triangles(tri, {});
  REQUIRE(again.result.has_value());
  CHECK(again.result->mesh.to_poly().face_verts == q.to_poly().face_verts);
}

TEST_CASE("pairing a triangulated box keeps every quad inside one face group and every group edge as an edge") {
  const PolyMesh box = box_surface(2, 3, 2, 1.0, 1.5, 1.0);
  const SurfaceMesh tri = triangulated(box);
  const surface::PairOutcome out = surface::pair_triangles(tri, {});
  REQUIRE(out.result.has_value());
  const SurfaceMesh& q = out.result->mesh;
  check_valid(q);
  CHECK(out.stats.regions == 6);
  for (FaceId f : q.faces()) {
    // All four corners lie in the plane of the quad's group.
    const auto v = q.face_vertices(f);
    const int g = q.group(f);
    const int axis = (g - 1) / 2;
    const double c = q.position(v[0])[axis];
    for (VertexId w : v) CHECK(q.position(w)[axis] == doctest::Approx(c));
    CHECK(out.result->face_region[f.idx()] < out.stats.regions);
  }
  // Every input edge between two groups is an output edge or halved by an output point.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (EdgeId e : q.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    edges[std::minmax(q.from(h).idx(), q.to(h).idx())] = 1;
    CHECK(out.result->feature_edge[e.idx()] == (q.group(q.face(h)) != q.group(q.face(SurfaceMesh::twin(h))) ? 1 : 0));
  }
  for (EdgeId e : tri.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    if (tri.group(tri.face(h)) == tri.group(tri.face(SurfaceMesh::twin(h)))) continue;
    const std::uint32_t a = tri.from(h).idx(), b = tri.to(h).idx();
    if (edges.count(std::minmax(a, b))) continue;
    bool halved = false;
    for (VertexId m : q.vertices()) {
      if (norm(q.position(m) - (tri.position(VertexId(a)) + tri.position(VertexId(b))) * 0.5) > 1e-12) continue;
      halved = edges.count(std::minmax(a, m.idx())) && edges.count(std::minmax(m.idx(), b));
    }
    CHECK_MESSAGE(halved, "group edge " << a << "-" << b << " lost");
  }
}

TEST_CASE(
    "an octahedron: every edge is sharp, every region odd; the midpoints and the lanes still give a valid quad mesh on the "
    "faces") {
  PolyMesh p;
  p.points = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const std::uint32_t f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& t : f) p.add_face({t[0], t[1], t[2]});
  const SurfaceMesh tri = SurfaceMesh::from_poly(p);
  const surface::PairOutcome out = surface::pair_triangles(tri, {});
  REQUIRE_MESSAGE(out.result.has_value(), out.failure);
  const SurfaceMesh& q = out.result->mesh;
  check_valid(q);
  CHECK(out.stats.regions == 8);
  CHECK(out.stats.odd_regions == 8);
  CHECK(out.stats.midpoints >= 4);
  // Each output quad lies in the plane of one octahedron face (|x| + |y| + |z| = 1 with one sign pattern).
  for (FaceId g : q.faces()) {
    const auto v = q.face_vertices(g);
    Vec3 c;
    for (VertexId w : v) c += q.position(w);
    const Vec3 s{c.x >= 0 ? 1.0 : -1.0, c.y >= 0 ? 1.0 : -1.0, c.z >= 0 ? 1.0 : -1.0};
    for (VertexId w : v) CHECK(dot(q.position(w), s) == doctest::Approx(1.0));
  }
  // Every octahedron edge is a chain of output edges: the output points on it, in order.
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (EdgeId e : q.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    edges.insert(std::minmax(q.from(h).idx(), q.to(h).idx()));
  }
  for (EdgeId e : tri.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 a = tri.position(tri.from(h)), b = tri.position(tri.to(h));
    std::vector<std::pair<double, std::uint32_t>> on;
    for (VertexId w : q.vertices()) {
      const Vec3 d = q.position(w) - a;
      const double t = dot(d, b - a) / dot(b - a, b - a);
      if (t >= -1e-12 && t <= 1 + 1e-12 && norm(d - (b - a) * t) < 1e-12) on.push_back({t, w.idx()});
    }
    std::sort(on.begin(), on.end());
    REQUIRE(on.size() >= 2);
    for (std::size_t k = 0; k + 1 < on.size(); ++k) CHECK(edges.count(std::minmax(on[k].second, on[k + 1].second)));
  }
}

TEST_CASE("pairing a jittered icosahedron: the least-cost maximum pairing, checked by enumerating all pairings") {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    CAPTURE(seed);
    const SurfaceMesh tri = jittered_icosahedron(seed);
    surface::PairOptions opt;
    opt.sharp_angle_deg = 90;  // one region
    opt.max_flip_trials = 0;
    const surface::PairOutcome out = surface::pair_triangles(tri, {}, opt);
    REQUIRE(out.result.has_value());
    check_valid(out.result->mesh);
    // The allowed pairs and their costs, written again: a non-feature edge a-b whose ends have
    // degree > 3 and whose quad turns by less than 170 degrees at a and b; cost 10^4 × Σ(1 - sine).
    struct Pair {
      std::uint32_t f, g;
      std::int64_t cost;
    };
    std::vector<Pair> pairs;
    for (EdgeId e : tri.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e, 0), t = SurfaceMesh::twin(h);
      const VertexId a = tri.from(h), b = tri.to(h), c = tri.to(tri.next(h)), d = tri.to(tri.next(t));
      if (tri.degree(a) <= 3 || tri.degree(b) <= 3) continue;
      const Vec3 &pa = tri.position(a), &pb = tri.position(b), &pc = tri.position(c), &pd = tri.position(d);
      const double at_a = angle_at(pa, pb, pc) + angle_at(pa, pb, pd), at_b = angle_at(pb, pa, pc) + angle_at(pb, pa, pd);
      if (at_a >= 170 * M_PI / 180 || at_b >= 170 * M_PI / 180) continue;
      const double bad = 4 - std::sin(at_a) - std::sin(at_b) - std::sin(angle_at(pc, pa, pb)) - std::sin(angle_at(pd, pa, pb));
      pairs.push_back({tri.face(h).idx(), tri.face(t).idx(), std::llround(bad * 10000)});
    }
    // Every matching, by recursion on the first free triangle: the most pairs, then the least cost.
    std::vector<char> taken(tri.num_faces(), 0);
    std::size_t best_pairs = 0;
    std::int64_t best_cost = 0;
    std::function<void(std::size_t, std::size_t, std::int64_t)> go = [&](std::size_t from, std::size_t n, std::int64_t cost) {
      if (n > best_pairs || (n == best_pairs && cost < best_cost)) best_pairs = n, best_cost = cost;
      for (std::size_t k = from; k < pairs.size(); ++k) {
        if (taken[pairs[k].f] || taken[pairs[k].g]) continue;
        taken[pairs[k].f] = taken[pairs[k].g] = 1;
        go(k + 1, n + 1, cost + pairs[k].cost);
        taken[pairs[k].f] = taken[pairs[k].g] = 0;
      }
    };
    go(0, 0, 0);
    CHECK(out.stats.alone == tri.num_faces() - 2 * best_pairs);
    if (out.stats.rounds == 1 && out.stats.alone == 0) {
      // The output's own cost: each quad's two triangles are the pair across its diagonal in tri.
      std::int64_t cost = 0;
      const SurfaceMesh& q = out.result->mesh;
      for (FaceId f : q.faces()) {
        const auto v = q.face_vertices(f);
        for (const Pair& p : pairs) {
          std::set<std::uint32_t> corners;
          for (VertexId w : tri.face_vertices(FaceId(p.f))) corners.insert(w.idx());
          for (VertexId w : tri.face_vertices(FaceId(p.g))) corners.insert(w.idx());
          std::set<std::uint32_t> mine;
          for (VertexId w : v) mine.insert(w.idx());
          if (corners == mine) cost += p.cost;
        }
      }
      CHECK(cost == best_cost);
    }
  }
}

TEST_CASE("pairs of coplanar triangles only: every quad of a paired cubed sphere is planar, a box pairs as before") {
  surface::PairOptions flat;
  flat.max_bend_deg = 0.01;
  const SurfaceMesh sphere = triangulated(cubed_sphere(3));
  const surface::PairOutcome s = surface::pair_triangles(sphere, {}, flat);
  REQUIRE_MESSAGE(s.result.has_value(), s.failure);
  check_valid(s.result->mesh);
  CHECK(s.stats.alone > 0);  // most pairs of a sphere bend
  for (FaceId f : s.result->mesh.faces()) {
    const auto v = s.result->mesh.face_vertices(f);
    const Vec3 p0 = s.result->mesh.position(v[0]);
    const Vec3 n = normalized(cross(s.result->mesh.position(v[1]) - p0, s.result->mesh.position(v[2]) - p0));
    CHECK(std::abs(dot(s.result->mesh.position(v[3]) - p0, n)) < 1e-12);
  }
  const SurfaceMesh box = triangulated(box_surface(2, 2, 2));
  const surface::PairOutcome a = surface::pair_triangles(box, {}), b = surface::pair_triangles(box, {}, flat);
  REQUIRE(a.result.has_value());
  REQUIRE(b.result.has_value());
  CHECK(a.result->mesh.to_poly().face_verts == b.result->mesh.to_poly().face_verts);
}
