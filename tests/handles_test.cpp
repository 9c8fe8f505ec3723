#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "core/handles.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "core/topology.h"
#include "core/union_find.h"
#include "handle_meshes.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

using test::build;

std::vector<Vec3> circle(Vec3 c, Vec3 u, Vec3 v, double radius, int n = 64) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    p.push_back(c + radius * (std::cos(a) * u + std::sin(a) * v));
  }
  return p;
}

// The halfedges of the closed vertex path (consecutive vertices adjacent). Throws if not.
std::vector<HalfedgeId> path_halfedges(const SurfaceMesh& m, const std::vector<VertexId>& vs) {
  std::vector<HalfedgeId> out;
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const VertexId a = vs[i], b = vs[(i + 1) % vs.size()];
    HalfedgeId found;
    for (const HalfedgeId h : m.halfedges())
      if (m.from(h) == a && m.to(h) == b) found = h;
    if (!found.valid()) throw std::runtime_error("path_halfedges: not adjacent");
    out.push_back(found);
  }
  return out;
}

// A cycle is a simple closed edge path of m: consistent halfedges, no vertex twice.
void check_simple_closed(const SurfaceMesh& m, const CuttingCycle& c) {
  REQUIRE(c.vertices.size() == c.halfedges.size());
  REQUIRE(c.vertices.size() >= 3);
  for (std::size_t i = 0; i < c.halfedges.size(); ++i) {
    CHECK(m.from(c.halfedges[i]) == c.vertices[i]);
    CHECK(m.to(c.halfedges[i]) == c.vertices[(i + 1) % c.vertices.size()]);
  }
  std::set<VertexId> seen(c.vertices.begin(), c.vertices.end());
  CHECK(seen.size() == c.vertices.size());
}

struct CutFacts {
  std::size_t components = 0, boundary_loops = 0;
  long euler = 0;
  bool boundary_is_loops = true;  // every boundary vertex in exactly two boundary edges
};

// Cuts m open along the cycles' edges (each vertex split into one copy per wedge between cut
// edges around it) and counts the result from scratch: components, boundary loops, V − E + F.
CutFacts cut_open(const SurfaceMesh& m, const std::vector<CuttingCycle>& cycles) {
  std::vector<std::uint8_t> cut(m.num_edges(), 0);
  for (const auto& c : cycles)
    for (const HalfedgeId h : c.halfedges) cut[SurfaceMesh::edge(h).idx()] = 1;
  std::vector<std::uint32_t> corner(m.num_halfedges(), 0);  // new vertex of the corner of face(h) at from(h)
  std::uint32_t next_id = 0;
  for (const VertexId v : m.vertices()) {
    std::vector<HalfedgeId> fan;
    HalfedgeId h = m.halfedge(v);
    do {
      fan.push_back(h);
      h = m.rotate(h);
    } while (h != m.halfedge(v));
    std::size_t start = 0;
    for (std::size_t k = 0; k < fan.size(); ++k)
      if (cut[SurfaceMesh::edge(fan[k]).idx()]) {
        start = k;
        break;
      }
    std::uint32_t w = next_id;
    for (std::size_t k = 0; k < fan.size(); ++k) {
      const HalfedgeId x = fan[(start + k) % fan.size()];
      if (k > 0 && cut[SurfaceMesh::edge(x).idx()]) ++w;
      corner[x.idx()] = w;
    }
    next_id = w + 1;
  }
  PolyMesh p;
  p.points.resize(next_id);
  for (const FaceId f : m.faces()) {
    std::vector<std::uint32_t> vs;
    HalfedgeId h = m.halfedge(f);
    do {
      vs.push_back(corner[h.idx()]);
      h = m.next(h);
    } while (h != m.halfedge(f));
    p.add_face(vs);
  }
  CutFacts r;
  std::uint32_t nc = 0;
  face_components(p, &nc);
  r.components = nc;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (std::size_t f = 0; f < p.num_faces(); ++f) {
    const auto fv = p.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const std::uint32_t a = fv[i], b = fv[(i + 1) % fv.size()];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  UnionFind uf(next_id);
  std::vector<int> bdeg(next_id, 0);
  for (const auto& [e, count] : edges)
    if (count == 1) {
      uf.unite(e.first, e.second);
      ++bdeg[e.first];
      ++bdeg[e.second];
    }
  std::set<std::uint32_t> roots;
  for (std::uint32_t v = 0; v < next_id; ++v) {
    if (bdeg[v] != 0 && bdeg[v] != 2) r.boundary_is_loops = false;
    if (bdeg[v] > 0) roots.insert(uf.find(v));
  }
  r.boundary_loops = roots.size();
  r.euler = static_cast<long>(next_id) - static_cast<long>(edges.size()) + static_cast<long>(p.num_faces());
  return r;
}

// The checks every result must pass: g cycles, each simple and closed, pairwise vertex-disjoint,
// and the surface cut along them is one sphere with 2g holes (connected, 2g boundary loops,
// χ = 2 − 2g, so genus (2 − χ − b)/2 = 0), which makes them independent in H1.
void check_cut_system(const SurfaceMesh& m, const std::vector<CuttingCycle>& cycles) {
  const long g = genus(m);
  REQUIRE(static_cast<long>(cycles.size()) == g);
  std::set<VertexId> all;
  std::size_t total = 0;
  for (const auto& c : cycles) {
    check_simple_closed(m, c);
    all.insert(c.vertices.begin(), c.vertices.end());
    total += c.vertices.size();
  }
  CHECK(all.size() == total);
  const CutFacts f = cut_open(m, cycles);
  CHECK(f.components == 1);
  CHECK(f.boundary_is_loops);
  CHECK(f.boundary_loops == static_cast<std::size_t>(2 * g));
  CHECK(f.euler == 2 - 2 * g);
  CHECK((2 - f.euler - static_cast<long>(f.boundary_loops)) / 2 == 0);
}

long det(std::vector<std::vector<long>> a) {  // small integer matrix, Bareiss
  const std::size_t n = a.size();
  long sign = 1, prev = 1;
  for (std::size_t k = 0; k < n; ++k) {
    if (a[k][k] == 0) {
      std::size_t r = k + 1;
      while (r < n && a[r][k] == 0) ++r;
      if (r == n) return 0;
      std::swap(a[r], a[k]);
      sign = -sign;
    }
    for (std::size_t i = k + 1; i < n; ++i)
      for (std::size_t j = k + 1; j < n; ++j) a[i][j] = (a[i][j] * a[k][k] - a[i][k] * a[k][j]) / prev;
    prev = a[k][k];
  }
  return sign * a[n - 1][n - 1];
}

double azimuth(const Vec3& p) { return std::atan2(p.y, p.x); }

// The spread of the azimuths of the points (smallest arc holding them all), in radians.
double azimuth_spread(const std::vector<Vec3>& pts) {
  std::vector<double> a;
  for (const Vec3& p : pts) a.push_back(azimuth(p));
  std::sort(a.begin(), a.end());
  double gap = a.front() + 2 * std::numbers::pi - a.back();
  for (std::size_t i = 1; i < a.size(); ++i) gap = std::max(gap, a[i] - a[i - 1]);
  return 2 * std::numbers::pi - gap;
}

std::vector<Vec3> positions(const SurfaceMesh& m, const std::vector<VertexId>& vs) {
  std::vector<Vec3> p;
  for (const VertexId v : vs) p.push_back(m.position(v));
  return p;
}

}  // namespace

TEST_CASE("linking number: Hopf link ±1 (sign flips with orientation), unlinked 0, double winding 2") {
  const auto a = circle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1);
  const auto b = circle({1, 0, 0}, {1, 0, 0}, {0, 0, 1}, 1, 37);
  const long l = linking_number(a, b);
  CHECK(std::abs(l) == 1);
  auto b_rev = b;
  std::reverse(b_rev.begin(), b_rev.end());
  CHECK(linking_number(a, b_rev) == -l);
  CHECK(linking_number(b, a) == l);
  CHECK(linking_number(a, circle({3, 0, 0}, {1, 0, 0}, {0, 0, 1}, 1)) == 0);
  CHECK(linking_number(a, circle({0, 0, 0.5}, {1, 0, 0}, {0, 1, 0}, 1)) == 0);  // parallel, not linked
  // A (1, 2) curve on the torus around a: winds around a's circle twice.
  std::vector<Vec3> w;
  for (int i = 0; i < 200; ++i) {
    const double t = 2 * std::numbers::pi * i / 200;
    w.push_back({(1 + 0.3 * std::cos(2 * t)) * std::cos(t), (1 + 0.3 * std::cos(2 * t)) * std::sin(t), 0.3 * std::sin(2 * t)});
  }
  CHECK(std::abs(linking_number(a, w)) == 2);
  // Coarse polygons: a Hopf link of two triangles.
  const std::vector<Vec3> t1{{-1, -1, 0}, {2, -1, 0}, {-1, 2, 0}};
  const std::vector<Vec3> t2{{0, 0, -1}, {0, 0, 1}, {5, 0.3, 0.2}};
  CHECK(std::abs(linking_number(t1, t2)) == 1);
  // Polygons that meet have no linking number (b through a's vertex (1, 0, 0), halfway between
  // linked and unlinked).
  CHECK_THROWS_AS(linking_number(a, circle({2, 0, 0}, {-1, 0, 0}, {0, 0, 1}, 1, 16)), std::domain_error);
  CHECK(std::abs(linking_number(a, circle({1.98, 0, 0}, {-1, 0, 0}, {0, 0, 1}, 1, 16))) == 1);
  CHECK(linking_number(a, circle({2.02, 0, 0}, {-1, 0, 0}, {0, 0, 1}, 1, 16)) == 0);
}

TEST_CASE("linking number: the trefoil's core links a small circle around its tube once, a far one not") {
  std::vector<Vec3> core;
  for (int i = 0; i < 300; ++i) core.push_back(test::trefoil(2 * std::numbers::pi * i / 300));
  for (const double t : {0.0, 1.3, 4.0}) {
    const auto [N, B] = test::trefoil_frame(t);
    CHECK(std::abs(linking_number(core, circle(test::trefoil(t), N, B, 0.3))) == 1);
  }
  CHECK(linking_number(core, circle({10, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1)) == 0);
}

TEST_CASE("homology basis: 2g cycles with unit classes, faces and trees have class zero") {
  for (const PolyMesh& p :
       {test::round_torus(8, 5), test::double_torus_block().surface(), test::plate_with_three_holes().surface()}) {
    const SurfaceMesh m = build(p);
    const HomologyBasis b = homology_basis(m);
    REQUIRE(b.rank == static_cast<std::size_t>(2 * genus(m)));
    REQUIRE(b.cycles.size() == b.rank);
    for (std::size_t i = 0; i < b.rank; ++i) {
      check_simple_closed(m, b.cycles[i]);
      const auto x = b.class_of(b.cycles[i].halfedges);
      for (std::size_t j = 0; j < b.rank; ++j) CHECK(x[j] == (i == j ? 1 : 0));
      auto rev = b.cycles[i].halfedges;
      std::reverse(rev.begin(), rev.end());
      for (HalfedgeId& h : rev) h = SurfaceMesh::twin(h);
      CHECK(b.class_of(rev)[i] == -1);
    }
    for (const FaceId f : m.faces()) {
      std::vector<HalfedgeId> bd;
      HalfedgeId h = m.halfedge(f);
      do {
        bd.push_back(h);
        h = m.next(h);
      } while (h != m.halfedge(f));
      const auto x = b.class_of(bd);
      CHECK(std::all_of(x.begin(), x.end(), [](std::int64_t v) { return v == 0; }));
    }
  }
  SurfaceMesh two = build([] {
    PolyMesh p = box_surface(1, 1, 1);
    PolyMesh q = box_surface(1, 1, 1);
    for (Vec3& v : q.points) v.x += 3;
    p.append(q);
    return p;
  }());
  CHECK_THROWS_AS(homology_basis(two), std::invalid_argument);
}

TEST_CASE("round torus: one cycle around the tube at one azimuth, a meridian not a longitude") {
  const int n = 24, mm = 8;
  const SurfaceMesh m = build(test::round_torus(n, mm));
  const auto cycles = cutting_cycles(m);
  check_cut_system(m, cycles);
  const CuttingCycle& c = cycles[0];
  CHECK(c.vertices.size() == static_cast<std::size_t>(mm));
  CHECK(azimuth_spread(positions(m, c.vertices)) < 1e-9);  // all at one azimuth: around the tube
  CHECK(c.cost == doctest::Approx(mm * 2 * std::sin(std::numbers::pi / mm)));
  // Against curves known independently: the core circle inside (linked once by a meridian) and a
  // circle around the tube outside (linked by no curve pushed into the solid).
  const auto core = circle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 3, 97);
  const auto around = circle({3, 0, 0.0}, {1, 0, 0}, {0, 0, 1}, 1.5, 41);
  CHECK(std::abs(linking_number(push_off(m, c.vertices, 0.1), core)) == 1);
  CHECK(linking_number(push_off(m, c.vertices, -0.1), around) == 0);
  // A longitude (profile index 0 at every azimuth) links `around` and bounds no disc.
  std::vector<VertexId> lon;
  for (int i = 0; i < n; ++i) lon.push_back(VertexId(i * mm));
  CHECK(azimuth_spread(positions(m, lon)) > 6);
  CHECK(std::abs(linking_number(push_off(m, lon, -0.1), around)) == 1);
  const SolidHomology sh = solid_homology(m);
  CHECK(sh.kernel_rank == 1);
  CHECK_FALSE(sh.bounds_in_solid(path_halfedges(m, lon)));
  std::vector<VertexId> mer;
  for (int j = 0; j < mm; ++j) mer.push_back(VertexId(5 * mm + j));
  CHECK(sh.bounds_in_solid(path_halfedges(m, mer)));
  CHECK(sh.bounds_in_solid(c.halfedges));
}

TEST_CASE("fat torus: the short inner longitude is not taken, the longer meridian is") {
  const int n = 32, mm = 8;
  const SurfaceMesh m = build(test::round_torus(n, mm, 1.25, 1));  // inner equator radius 0.25
  const auto cycles = cutting_cycles(m);
  check_cut_system(m, cycles);
  const double longitude = n * 2 * 0.25 * std::sin(std::numbers::pi / n), meridian = mm * 2 * std::sin(std::numbers::pi / mm);
  REQUIRE(longitude < meridian / 3);
  CHECK(azimuth_spread(positions(m, cycles[0].vertices)) < 1e-9);
  CHECK(cycles[0].cost == doctest::Approx(meridian));
}

TEST_CASE("square torus: the meridian is the square cross-section") {
  const int n = 16, k = 3;
  const SurfaceMesh m = build(test::square_torus(n, k));
  const auto cycles = cutting_cycles(m);
  check_cut_system(m, cycles);
  CHECK(azimuth_spread(positions(m, cycles[0].vertices)) < 1e-9);
  CHECK(cycles[0].cost == doctest::Approx(8.0));
  const auto around = circle({3, 0, 0.0}, {1, 0, 0}, {0, 0, 1}, 2, 41);
  CHECK(linking_number(push_off(m, cycles[0].vertices, -0.1), around) == 0);
}

TEST_CASE("knotted torus: the cycle is the small circle around the tube, the longitude is rejected") {
  const int n = 96, mm = 8;
  const double r = 0.4;
  const SurfaceMesh m = build(test::trefoil_tube(n, mm, r));
  REQUIRE(genus(m) == 1);
  const auto cycles = cutting_cycles(m);
  check_cut_system(m, cycles);
  const CuttingCycle& c = cycles[0];
  CHECK(c.vertices.size() == static_cast<std::size_t>(mm));
  std::set<std::uint32_t> steps;  // the tube step i of each vertex (vertex i·m + j)
  for (const VertexId v : c.vertices) steps.insert(v.idx() / mm);
  CHECK(steps.size() == 1);
  std::vector<Vec3> core;
  for (int i = 0; i < 300; ++i) core.push_back(test::trefoil(2 * std::numbers::pi * i / 300));
  CHECK(std::abs(linking_number(push_off(m, c.vertices, 0.1), core)) == 1);
  const double t0 = 2 * std::numbers::pi * *steps.begin() / n;
  const auto [N, B] = test::trefoil_frame(t0 + 0.5);
  const auto around = circle(test::trefoil(t0 + 0.5), N, B, 1.5 * r, 31);  // outside the tube
  CHECK(linking_number(push_off(m, c.vertices, -0.1), around) == 0);
  std::vector<VertexId> lon;
  for (int i = 0; i < n; ++i) lon.push_back(VertexId(i * mm + 2));
  CHECK(std::abs(linking_number(push_off(m, lon, -0.1), around)) == 1);
  const SolidHomology sh = solid_homology(m);
  CHECK_FALSE(sh.bounds_in_solid(path_halfedges(m, lon)));
  CHECK(sh.bounds_in_solid(c.halfedges));
}

TEST_CASE("holed blocks: g disjoint meridians, unlinked with every threading loop, dual to the rings") {
  for (const auto& [block, s] : {std::pair{test::box_with_hole(), 1}, std::pair{test::box_with_hole(), 3},
                                 std::pair{test::double_torus_block(), 1}, std::pair{test::double_torus_block(), 2},
                                 std::pair{test::plate_with_three_holes(), 1}, std::pair{test::plate_with_three_holes(), 2}}) {
    CAPTURE(block.holes.size());
    CAPTURE(s);
    const SurfaceMesh m = build(block.surface(s));
    REQUIRE(genus(m) == static_cast<long>(block.holes.size()));
    const auto cycles = cutting_cycles(m);
    check_cut_system(m, cycles);
    // Zero in H1(solid): unlinked with a basis of H1(outside) (Alexander duality, independent
    // curves). A complete system: the g × g linking matrix with a basis of H1(solid) is unimodular.
    std::vector<std::vector<long>> dual(cycles.size(), std::vector<long>(block.holes.size()));
    for (std::size_t c = 0; c < cycles.size(); ++c) {
      const auto in = push_off(m, cycles[c].vertices, -0.1);
      const auto out = push_off(m, cycles[c].vertices, 0.1);
      for (std::size_t h = 0; h < block.holes.size(); ++h) {
        CHECK(linking_number(in, block.threading_loop(h)) == 0);
        dual[c][h] = linking_number(out, block.ring(h));
      }
      // A bar's cross-section is a rectangle of perimeter 2 (thickness) + 2 (one voxel) at least.
      CHECK(cycles[c].cost >= 2.0 * (1 + block.nz) - 1e-9);
    }
    CHECK(std::abs(det(dual)) == 1);
  }
}

TEST_CASE("double torus: the second cycle avoids the first even where a cheaper one crosses it") {
  const SurfaceMesh m = build(test::double_torus_block().surface());
  auto vertex_at = [&](Vec3 p) {
    for (const VertexId v : m.vertices())
      if (norm(m.position(v) - p) < 1e-12) return v;
    throw std::runtime_error("no vertex there");
  };
  // Around the piece between the holes (in y = 1) and around the bar in front of hole 0 (in
  // x = 2): meridians, independent, sharing the vertices (2, 1, 0) and (2, 1, 1).
  const std::vector<Vec3> a{{2, 1, 0}, {3, 1, 0}, {3, 1, 1}, {2, 1, 1}}, b{{2, 0, 0}, {2, 1, 0}, {2, 1, 1}, {2, 0, 1}};
  std::vector<double> cost(m.num_edges(), 1.0);
  for (const auto* loop : {&a, &b}) {
    std::vector<VertexId> vs;
    for (const Vec3& p : *loop) vs.push_back(vertex_at(p));
    for (const HalfedgeId h : path_halfedges(m, vs)) cost[SurfaceMesh::edge(h).idx()] = 0.1;
  }
  const auto cycles = cutting_cycles(m, cost);
  check_cut_system(m, cycles);
  CHECK(cycles[0].cost == doctest::Approx(0.4));
  CHECK(cycles[1].cost > 0.4 + 1e-9);
}

TEST_CASE("pipe tee (hollow, genus 2): meridians unlinked with the channel loops, dual to the arm rings") {
  for (const int s : {1, 2}) {
    const SurfaceMesh m = build(test::pipe_tee(s));
    REQUIRE(genus(m) == 2);
    const auto cycles = cutting_cycles(m);
    check_cut_system(m, cycles);
    const auto threading = test::pipe_tee_threading();
    const auto rings = test::pipe_tee_rings();
    std::vector<std::vector<long>> dual(2, std::vector<long>(2));
    for (std::size_t c = 0; c < 2; ++c) {
      for (const auto& t : threading) CHECK(linking_number(push_off(m, cycles[c].vertices, -0.1), t) == 0);
      for (std::size_t k = 0; k < 2; ++k) dual[c][k] = linking_number(push_off(m, cycles[c].vertices, 0.1), rings[k]);
    }
    CHECK(std::abs(det(dual)) == 1);
  }
}

TEST_CASE("cutting cycles: edge costs steer the choice; bad costs and budgets are refused") {
  const int n = 24, mm = 8;
  const SurfaceMesh m = build(test::round_torus(n, mm));
  std::vector<double> cost(m.num_edges(), 1.0);
  for (const EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    if (m.from(h).idx() / mm == 7 && m.to(h).idx() / mm == 7) cost[e.idx()] = 0.25;
  }
  const auto cycles = cutting_cycles(m, cost);
  REQUIRE(cycles.size() == 1);
  for (const VertexId v : cycles[0].vertices) CHECK(v.idx() / mm == 7);
  CHECK(cycles[0].cost == doctest::Approx(0.25 * mm));
  // Without the cheap ring some other azimuth wins.
  const auto plain = cutting_cycles(m);
  CHECK(plain[0].vertices[0].idx() / mm != 7);
  cost.pop_back();
  CHECK_THROWS_AS(cutting_cycles(m, cost), std::invalid_argument);
  cost.push_back(-1);
  CHECK_THROWS_AS(cutting_cycles(m, cost), std::invalid_argument);
  cost.back() = std::nan("");
  CHECK_THROWS_AS(cutting_cycles(m, cost), std::invalid_argument);
  CHECK_THROWS_AS(cutting_cycles(m, {}, CuttingOptions{0, 0.1}), std::invalid_argument);
}

TEST_CASE("cutting cycles: genus 0 gives none; results are deterministic") {
  CHECK(cutting_cycles(build(box_surface(2, 3, 2))).empty());
  CHECK(cutting_cycles(build(cubed_sphere(3))).empty());
  CHECK_THROWS_AS(cutting_cycles(build(cubed_sphere(3)), std::vector<double>(3, 1.0)), std::invalid_argument);
  const SurfaceMesh m = build(test::plate_with_three_holes().surface(2));
  const auto a = cutting_cycles(m);
  const auto b = cutting_cycles(build(test::plate_with_three_holes().surface(2)));
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].halfedges == b[i].halfedges);
    CHECK(a[i].cost == b[i].cost);
  }
}

TEST_CASE("cutting cycles: figures on larger shapes") {
  struct Case {
    std::string name;
    PolyMesh p;
    double shortest;  // the shortest meridian: a ring around the tube, a bar's cross-section
  };
  const std::vector<Case> cases{
      {"round torus 128x64", test::round_torus(128, 64), 64 * 2 * std::sin(std::numbers::pi / 64)},
      {"trefoil tube 384x24", test::trefoil_tube(384, 24, 0.4), 24 * 0.8 * std::sin(std::numbers::pi / 24)},
      {"box with a hole s=12", test::box_with_hole().surface(12), 6},
      {"double torus s=10", test::double_torus_block().surface(10), 4},
      {"plate with three holes s=8", test::plate_with_three_holes().surface(8), 4}};
  for (const Case& c : cases) {
    const SurfaceMesh m = build(c.p);
    const auto t0 = std::chrono::steady_clock::now();
    const auto cycles = cutting_cycles(m);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    check_cut_system(m, cycles);
    std::string lengths;
    for (const auto& cy : cycles) CHECK(cy.cost == doctest::Approx(c.shortest));
    for (const auto& cy : cycles)
      lengths += " " + std::to_string(cy.cost) + " (" + std::to_string(cy.halfedges.size()) + " edges)";
    MESSAGE(c.name << ": " << m.num_vertices() << " vertices, genus " << genus(m) << ", " << seconds << " s, cycles" << lengths);
  }
}

TEST_CASE("coarse, thin and fat tori: the meridian ring, robust pushes") {
  struct Case {
    PolyMesh p;
    double meridian;  // the length of a ring around the tube
  };
  auto ring = [](int m, double r) { return m * 2 * r * std::sin(std::numbers::pi / m); };
  const std::vector<Case> cases{{test::round_torus(3, 3), ring(3, 1)},
                                {test::round_torus(4, 3), ring(3, 1)},
                                {test::square_torus(4, 1), 8},
                                {test::trefoil_tube(48, 4, 0.4), ring(4, 0.4)},
                                {test::round_torus(64, 6, 3, 0.05), ring(6, 0.05)},
                                {test::round_torus(6, 64, 1.02, 1), ring(64, 1)}};
  for (const Case& c : cases) {
    const SurfaceMesh m = build(c.p);
    CAPTURE(m.num_vertices());
    const auto cycles = cutting_cycles(m);
    check_cut_system(m, cycles);
    CHECK(cycles[0].cost == doctest::Approx(c.meridian));
  }
}
