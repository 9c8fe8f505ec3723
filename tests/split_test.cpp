#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "hex/complex.h"
#include "hex/scheme.h"
#include "hex/split.h"
#include "surface/cancel.h"
#include "surface/quadrangulate.h"
#include "test_meshes.h"

using namespace hexcycle;
using namespace hexcycle::hex;
using hexcycle::test::build;

namespace {

SurfaceMesh load_data(const std::string& name) {
  return build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + name));
}

// The Gmsh surfaces made ready for §4: triangles quadrangulated, self-crossings cancelled (§3.1).
SurfaceMesh gmsh_surface(const std::string& file) {
  SurfaceMesh m = load_data(file);
  if (!m.is_quad_mesh()) m = surface::quadrangulate(m).mesh;
  return surface::cancel_self_intersections(m).mesh;
}

// Boundary of a union of unit voxels (integer corners), oriented outward.
PolyMesh voxel_surface(const std::set<std::array<int, 3>>& cells) {
  PolyMesh p;
  std::map<std::array<int, 3>, std::uint32_t> id;
  auto vtx = [&](std::array<int, 3> c) {
    auto [it, fresh] = id.emplace(c, static_cast<std::uint32_t>(p.points.size()));
    if (fresh) p.points.push_back({double(c[0]), double(c[1]), double(c[2])});
    return it->second;
  };
  for (const auto& c : cells)
    for (int axis = 0; axis < 3; ++axis)
      for (int dir : {0, 1}) {
        std::array<int, 3> n = c;
        n[axis] += dir ? 1 : -1;
        if (cells.count(n)) continue;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        std::array<int, 3> o = c;
        o[axis] += dir;
        std::array<std::uint32_t, 4> q;
        for (int k = 0; k < 4; ++k) {
          std::array<int, 3> x = o;
          x[u] += (k == 1 || k == 2), x[v] += (k >= 2);
          q[k] = vtx(x);
        }
        p.add_face({q[0], q[1], q[2], q[3]});
      }
  return p;
}

// An L-shaped block of three m-cubes: two arms meeting along a reflex edge on x = m, y = m.
SurfaceMesh l_block(int m) {
  std::set<std::array<int, 3>> cells;
  for (int x = 0; x < 2 * m; ++x)
    for (int y = 0; y < 2 * m; ++y)
      for (int z = 0; z < m; ++z)
        if (x < m || y < m) cells.insert({x, y, z});
  return build(voxel_surface(cells));
}

// The checks the tests add to split_along's own: positions harmonic, finite and inside C's box,
// the part vertices mapped to the right points, the sides as stated.
void check_split(const SurfaceMesh& m, const Separator& sep, const SplitParts& s) {
  const std::size_t n = m.num_vertices();
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (HalfedgeId h : sep.cycle) {
    const Vec3& p = m.position(m.from(h));
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  REQUIRE(s.disc_positions.size() == s.disc_points);
  for (const Vec3& p : s.disc_positions) {
    REQUIRE(is_finite(p));
    CHECK(p.x >= lo.x - 1e-9);
    CHECK(p.y >= lo.y - 1e-9);
    CHECK(p.z >= lo.z - 1e-9);
    CHECK(p.x <= hi.x + 1e-9);
    CHECK(p.y <= hi.y + 1e-9);
    CHECK(p.z <= hi.z + 1e-9);
  }
  CHECK(s.disc_quads >= sep.cycle.size() + sep.cycle.size() / 4);  // ring + at least one crossing per path
  double scale = norm(hi - lo);
  for (int k = 0; k < 2; ++k) {
    const SurfaceMesh& p = s.part[k];
    REQUIRE(s.global[k].size() == p.num_vertices());
    std::size_t disc_faces = 0;
    for (FaceId f : p.faces()) disc_faces += s.input_face[k][f.idx()] == UINT32_MAX;
    CHECK(disc_faces == s.disc_quads);
    CHECK(p.num_faces() == sep.faces[k] + s.disc_quads);
    for (VertexId v : p.vertices()) {
      const std::uint32_t g = s.global[k][v.idx()];
      if (g < n) {
        CHECK(p.position(v) == m.position(VertexId(g)));
      } else {
        // Harmonic: each disc vertex is the average of its neighbours.
        Vec3 avg;
        const HalfedgeId h0 = p.halfedge(v);
        HalfedgeId h = h0;
        do {
          avg += p.position(p.to(h));
          h = p.rotate(h);
        } while (h != h0);
        avg = avg / static_cast<double>(p.degree(v));
        CHECK(norm(avg - p.position(v)) <= 1e-6 * scale);
        CHECK(p.position(v) == s.disc_positions[g - n]);
      }
    }
  }
}

// find_separator + split_along + the checks; returns the separator.
Separator split_and_check(const SurfaceMesh& m, const SplitOptions& opt = {}) {
  const ChordSet chords = compute_chords(m);
  SplitStats stats;
  const std::optional<Separator> sep = find_separator(m, chords, opt, stats);
  REQUIRE(sep.has_value());
  CHECK(check_separator(m, chords, *sep) == "");
  const auto target = static_cast<std::size_t>(std::ceil(opt.min_side_fraction * static_cast<double>(m.num_faces())));
  CHECK(sep->faces[0] >= target);
  CHECK(sep->faces[1] >= target);
  CHECK(sep->faces[0] + sep->faces[1] == m.num_faces());
  CHECK(stats.pairs_tried >= 1);
  // Each side holds its chord completely (condition iii).
  for (int k = 0; k < 2; ++k)
    for (FaceId f : chords.chords[sep->chord[k]].quads) CHECK(sep->face_side[f.idx()] == k);
  const SplitParts s = split_along(m, chords, *sep);
  check_split(m, *sep, s);
  return *sep;
}

// A random bond: a random connected face set grown from a random face, with the components of
// its complement other than the largest added to it. Empty if the result has a side below 4 faces.
std::vector<std::uint8_t> random_bond(const SurfaceMesh& m, std::mt19937& rng) {
  const std::size_t nf = m.num_faces();
  std::vector<std::uint8_t> side(nf, 1);
  std::vector<std::uint32_t> frontier{static_cast<std::uint32_t>(rng() % nf)};
  const std::size_t want = 1 + rng() % (nf - 1);
  side[frontier[0]] = 0;
  std::size_t count = 1;
  while (count < want && !frontier.empty()) {
    const std::size_t i = rng() % frontier.size();
    const std::uint32_t f = frontier[i];
    std::vector<std::uint32_t> open;
    for (HalfedgeId h = m.halfedge(FaceId(f)), h0 = h;;) {
      const std::uint32_t g = m.face(SurfaceMesh::twin(h)).idx();
      if (side[g]) open.push_back(g);
      h = m.next(h);
      if (h == h0) break;
    }
    if (open.empty()) {
      frontier.erase(frontier.begin() + static_cast<std::ptrdiff_t>(i));
      continue;
    }
    const std::uint32_t g = open[rng() % open.size()];
    side[g] = 0;
    ++count;
    frontier.push_back(g);
  }
  // Complement components: keep the largest as side 1.
  std::vector<std::uint32_t> comp(nf, UINT32_MAX), size;
  for (std::uint32_t f = 0; f < nf; ++f) {
    if (!side[f] || comp[f] != UINT32_MAX) continue;
    const auto c = static_cast<std::uint32_t>(size.size());
    size.push_back(0);
    std::vector<std::uint32_t> stack{f};
    comp[f] = c;
    while (!stack.empty()) {
      const std::uint32_t x = stack.back();
      stack.pop_back();
      ++size[c];
      for (HalfedgeId h = m.halfedge(FaceId(x)), h0 = h;;) {
        const std::uint32_t g = m.face(SurfaceMesh::twin(h)).idx();
        if (side[g] && comp[g] == UINT32_MAX) comp[g] = c, stack.push_back(g);
        h = m.next(h);
        if (h == h0) break;
      }
    }
  }
  if (size.empty()) return {};
  const auto big = static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::size_t ones = 0;
  for (std::uint32_t f = 0; f < nf; ++f) {
    if (side[f] && comp[f] != big) side[f] = 0;
    ones += side[f];
  }
  if (ones < 4 || nf - ones < 4) return {};
  return side;
}

// The boundary of side 0 chained from its smallest halfedge (assumes a bond).
std::vector<HalfedgeId> chain(const SurfaceMesh& m, const std::vector<std::uint8_t>& side) {
  std::vector<HalfedgeId> out(m.num_vertices());
  HalfedgeId first;
  for (HalfedgeId h : m.halfedges())
    if (side[m.face(h).idx()] == 0 && side[m.face(SurfaceMesh::twin(h)).idx()] == 1) {
      out[m.from(h).idx()] = h;
      if (!first.valid()) first = h;
    }
  std::vector<HalfedgeId> c;
  for (HalfedgeId h = first; h.valid() && (c.empty() || h != first) && c.size() <= m.num_edges(); h = out[m.to(h).idx()])
    c.push_back(h);
  return c;
}

// A separator made from random_bond, or nullopt when the bond came out too small.
std::optional<Separator> random_separator(const SurfaceMesh& m, std::mt19937& rng) {
  Separator sep;
  sep.face_side = random_bond(m, rng);
  if (sep.face_side.empty()) return std::nullopt;
  sep.cycle = chain(m, sep.face_side);
  for (std::uint8_t x : sep.face_side) ++sep.faces[x];
  return sep;
}

}  // namespace

TEST_CASE("split: cubed spheres, boxes and an o-grid cylinder") {
  for (int n = 2; n <= 6; ++n) {
    CAPTURE(n);
    const SurfaceMesh m = build(cubed_sphere(n));
    const Separator sep = split_and_check(m);
    CHECK(sep.cycle.size() >= 4);
  }
  for (auto dims : {std::array<int, 3>{2, 2, 2}, {3, 3, 3}, {4, 2, 3}, {6, 2, 2}}) {
    CAPTURE(dims[0]);
    CAPTURE(dims[1]);
    CAPTURE(dims[2]);
    const SurfaceMesh m = build(box_surface(dims[0], dims[1], dims[2], dims[0], dims[1], dims[2]));
    const Separator sep = split_and_check(m);
    // The cut runs across the box faces, never along a box edge.
    const SplitOptions opt;
    const std::vector<double> cost = separator_edge_costs(m, opt);
    for (HalfedgeId h : sep.cycle) {
      const double len = norm(m.position(m.to(h)) - m.position(m.from(h)));
      CHECK(cost[SurfaceMesh::edge(h).idx()] == doctest::Approx(len));
    }
  }
  for (auto [c, rings, layers] : {std::array<int, 3>{2, 1, 2}, {2, 2, 4}, {3, 1, 3}}) {
    const SurfaceMesh m = build(o_grid_cylinder(c, rings, layers));
    split_and_check(m);
  }
}

TEST_CASE("split: the cut of an L-shaped block goes through its reflex edge") {
  for (int mm : {2, 3, 4}) {
    CAPTURE(mm);
    const SurfaceMesh m = l_block(mm);
    const TopologyReport t = check_topology(m);
    REQUIRE(t.genus == 0);
    REQUIRE(!t.non_simple);
    REQUIRE(!t.not_3connected);
    REQUIRE(compute_chords(m).self_intersecting() == 0);
    const Separator sep = split_and_check(m);
    std::size_t reflex = 0, convex = 0;
    const SplitOptions opt;
    const std::vector<double> cost = separator_edge_costs(m, opt);
    for (HalfedgeId h : sep.cycle) {
      const Vec3 a = m.position(m.from(h)), b = m.position(m.to(h));
      reflex += a.x == mm && a.y == mm && b.x == mm && b.y == mm;
      convex += cost[SurfaceMesh::edge(h).idx()] > 1.5 * norm(b - a);
    }
    CHECK(reflex == static_cast<std::size_t>(mm));  // the whole reflex edge
    CHECK(convex == 0);
  }
}

TEST_CASE("split: Gmsh surfaces (quadrangulated triangles and recombined quads, cancelled)") {
  for (const char* name : {"ball", "boss", "lblock", "notch"})
    for (const char* kind : {"_tri.obj", "_quad.obj"}) {
      const std::string file = std::string(name) + kind;
      CAPTURE(file);
      const SurfaceMesh m = gmsh_surface(file);
      split_and_check(m);
    }
}

TEST_CASE("split: random separating cycles always give parts that pass every check") {
  std::mt19937 rng(12345);
  std::size_t split = 0, equal_labels = 0;
  std::vector<SurfaceMesh> meshes;
  meshes.push_back(build(cubed_sphere(3)));
  meshes.push_back(build(box_surface(3, 2, 2)));
  meshes.push_back(l_block(2));
  meshes.push_back(gmsh_surface("ball_tri.obj"));
  meshes.push_back(gmsh_surface("lblock_quad.obj"));
  for (const SurfaceMesh& m : meshes) {
    const ChordSet chords = compute_chords(m);
    for (int trial = 0; trial < 60; ++trial) {
      std::optional<Separator> bond = random_separator(m, rng);
      if (!bond) continue;
      Separator& sep = *bond;
      // A bond's boundary is one simple cycle: always a valid separator.
      REQUIRE(check_separator(m, chords, sep) == "");
      const SplitParts s = split_along(m, chords, sep);
      check_split(m, sep, s);
      ++split;
      if (s.corner_quads > 0) ++equal_labels;
      CHECK(s.corner_quads != 1);
    }
  }
  MESSAGE("random cycles split: " << split << ", with neighbouring equal labels (corner quads): " << equal_labels);
  CHECK(split >= 150);
  CHECK(equal_labels >= 1);
}

TEST_CASE("split: find_separator re-cuts to avoid neighbouring equal labels") {
  // On the recombined Gmsh surfaces min cuts often turn between two edges of one chord; the
  // re-cuts with raised capacities find a cycle without (so the plain ring suffices).
  std::size_t recuts = 0, with_uturns = 0, runs = 0;
  for (const char* name : {"ball_quad.obj", "boss_quad.obj", "notch_quad.obj", "ball_tri.obj"}) {
    const SurfaceMesh m = gmsh_surface(name);
    const ChordSet chords = compute_chords(m);
    for (double frac : {0.2, 0.3, 0.4}) {
      SplitOptions opt;
      opt.min_side_fraction = frac;
      opt.tight_side_fraction = 0;
      SplitStats stats;
      const std::optional<Separator> sep = find_separator(m, chords, opt, stats);
      recuts += stats.recuts;
      REQUIRE(sep.has_value());
      CHECK(check_separator(m, chords, *sep) == "");
      const SplitParts s = split_along(m, chords, *sep);
      with_uturns += s.corner_quads > 0;
      ++runs;
    }
  }
  MESSAGE("re-cuts for equal neighbours: " << recuts << "; separators still with equal neighbours: " << with_uturns << " of "
                                           << runs);
  CHECK(recuts >= 1);
  CHECK(with_uturns == 0);
}

TEST_CASE("split: bad separators are rejected with std::invalid_argument") {
  const SurfaceMesh m = build(box_surface(3, 3, 3));
  const ChordSet chords = compute_chords(m);
  // Two faces meeting in one vertex only: the boundary passes that vertex twice.
  FaceId f(0u), g;
  VertexId shared;
  for (FaceId x : m.faces()) {
    if (g.valid()) break;
    if (x == f) continue;
    std::size_t common = 0;
    VertexId c;
    for (VertexId a : m.face_vertices(f))
      for (VertexId b : m.face_vertices(x))
        if (a == b) ++common, c = a;
    if (common == 1) g = x, shared = c;
  }
  REQUIRE(g.valid());
  auto loop_from = [&](FaceId face, VertexId v) {
    HalfedgeId h = m.halfedge(face);
    while (m.from(h) != v) h = m.next(h);
    std::vector<HalfedgeId> l;
    for (int k = 0; k < 4; ++k, h = m.next(h)) l.push_back(h);
    return l;
  };
  Separator sep;
  sep.face_side.assign(m.num_faces(), 1);
  sep.face_side[f.idx()] = sep.face_side[g.idx()] = 0;
  sep.cycle = loop_from(f, shared);
  for (HalfedgeId h : loop_from(g, shared)) sep.cycle.push_back(h);
  CHECK(check_separator(m, chords, sep).find("not simple") != std::string::npos);
  CHECK_THROWS_AS(split_along(m, chords, sep), std::invalid_argument);

  // A single face's loop, but side 0 holds a second face: the cycle is not the whole boundary.
  sep.cycle = loop_from(f, shared);
  CHECK(check_separator(m, chords, sep).find("not separated by the cycle alone") != std::string::npos);
  CHECK_THROWS_AS(split_along(m, chords, sep), std::invalid_argument);

  // A cycle whose halfedges have side 0 on their right.
  sep.face_side.assign(m.num_faces(), 1);
  sep.face_side[f.idx()] = 0;
  std::vector<HalfedgeId> rev;
  for (HalfedgeId h : loop_from(f, shared)) rev.insert(rev.begin(), SurfaceMesh::twin(h));
  sep.cycle = rev;
  CHECK(check_separator(m, chords, sep).find("not separating") != std::string::npos);
  CHECK_THROWS_AS(split_along(m, chords, sep), std::invalid_argument);

  // Non-consecutive halfedges, wrong sizes.
  sep.cycle = loop_from(f, shared);
  CHECK(check_separator(m, chords, sep) == "");  // one quad: a valid (if useless) separator
  std::swap(sep.cycle[1], sep.cycle[2]);
  CHECK_THROWS_AS(split_along(m, chords, sep), std::invalid_argument);
  sep.face_side.pop_back();
  CHECK_THROWS_AS(split_along(m, chords, sep), std::invalid_argument);
}

TEST_CASE("split: timing on 10^4, 10^5 and 10^6-quad cubed spheres" * doctest::skip()) {
  for (int n : {41, 129, 409}) {
    const SurfaceMesh m = build(cubed_sphere(n));
    const ChordSet chords = compute_chords(m);
    SplitStats stats;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const std::optional<Separator> sep = find_separator(m, chords, {}, stats);
    const auto t1 = std::chrono::steady_clock::now();
    const std::clock_t c1 = std::clock();
    REQUIRE(sep.has_value());
    const SplitParts s = split_along(m, chords, *sep);
    const auto t2 = std::chrono::steady_clock::now();
    const std::clock_t c2 = std::clock();
    std::printf(
        "split timing: %zu quads, |C| = %zu, sides %zu/%zu, disc %zu quads; find_separator %.3f s wall %.3f s cpu (%zu pairs, "
        "%zu flows %.3f s), split_along+checks %.3f s wall %.3f s cpu (CG %zu it)\n",
        m.num_faces(), sep->cycle.size(), sep->faces[0], sep->faces[1], s.disc_quads,
        std::chrono::duration<double>(t1 - t0).count(), double(c1 - c0) / CLOCKS_PER_SEC, stats.pairs_tried, stats.flows,
        stats.flow_seconds, std::chrono::duration<double>(t2 - t1).count(), double(c2 - c1) / CLOCKS_PER_SEC,
        s.harmonic_iterations);
  }
}

TEST_CASE("split: Algorithm 1 on known cycles (one quad, a box's equator)") {
  // One face of a cube: labels a b a b, one crossing; part 0 is a cube again.
  {
    const SurfaceMesh m = build(box_surface(1, 1, 1));
    const ChordSet chords = compute_chords(m);
    SplitStats stats;
    CHECK_FALSE(find_separator(m, chords, {}, stats).has_value());  // every two chords cross
    Separator sep;
    sep.face_side.assign(m.num_faces(), 1);
    sep.face_side[0] = 0;
    for (HalfedgeId h = m.halfedge(FaceId(0u)); sep.cycle.size() < 4; h = m.next(h)) sep.cycle.push_back(h);
    sep.faces[0] = 1, sep.faces[1] = 5;
    const SplitParts s = split_along(m, chords, sep);
    check_split(m, sep, s);
    CHECK(s.disc_quads == 5);
    CHECK(s.disc_points == 4);
    CHECK(s.part[0].num_faces() == 6);
    CHECK(s.part[0].num_vertices() == 8);
    CHECK(s.part[1].num_faces() == 10);
  }
  // The equator of an n×n×n box: the x-rings pair up nested, the y-rings too, every x-path
  // crosses every y-path once: the disc is the ring plus an n×n grid.
  for (int n : {2, 3, 4, 6}) {
    CAPTURE(n);
    const SurfaceMesh m = build(box_surface(n, n, n, n, n, n));
    const ChordSet chords = compute_chords(m);
    Separator sep;
    sep.face_side.resize(m.num_faces());
    for (FaceId f : m.faces()) {
      sep.face_side[f.idx()] = 0;
      for (VertexId v : m.face_vertices(f)) sep.face_side[f.idx()] |= m.position(v).z > n / 2 + 0.5;
      ++sep.faces[sep.face_side[f.idx()]];
    }
    sep.cycle = chain(m, sep.face_side);
    REQUIRE(sep.cycle.size() == static_cast<std::size_t>(4 * n));
    const SplitParts s = split_along(m, chords, sep);
    check_split(m, sep, s);
    CHECK(s.disc_quads == static_cast<std::size_t>(4 * n + n * n));
    CHECK(s.disc_points == static_cast<std::size_t>((n + 1) * (n + 1)));
    for (int k = 0; k < 2; ++k) CHECK(s.part[k].num_faces() == sep.faces[k] + s.disc_quads);
    // The disc is flat: every disc point at the equator's height.
    for (const Vec3& p : s.disc_positions) CHECK(p.z == doctest::Approx(n / 2));
    // C is convex and planar, so the harmonic disc is a Tutte embedding: every disc quad of part
    // 0 (the lower part) faces up (+z, outward for it) with a positive area, none is folded.
    for (FaceId f : s.part[0].faces()) {
      if (s.input_face[0][f.idx()] != UINT32_MAX) continue;
      const std::vector<VertexId> vs = s.part[0].face_vertices(f);
      double area2 = 0;
      for (std::size_t k = 0; k < 4; ++k) {
        const Vec3 a = s.part[0].position(vs[k]), b = s.part[0].position(vs[(k + 1) % 4]);
        area2 += a.x * b.y - a.y * b.x;
      }
      CHECK(area2 > 1e-6);
    }
  }
}

TEST_CASE("split: cycles through two edges of one chord at a vertex get corner quads") {
  // A vertex v whose edges e1, e2 (not neighbours around v) lie on the same chord; side 0 = the
  // faces of v's fan from e1 to e2 (and, for more cases, that fan grown by random faces): C turns
  // at v from e1 to e2, two neighbouring edges of C with the same label. Without the corner quads
  // the path joining them in the disc would be crossed by nothing (a degree-2 vertex).
  std::mt19937 rng(7);
  std::size_t found = 0, grown = 0, pairs_with_recut_needed = 0;
  for (const char* name : {"ball_quad.obj", "boss_quad.obj", "notch_quad.obj", "lblock_tri.obj"}) {
    const SurfaceMesh m = gmsh_surface(name);
    const ChordSet chords = compute_chords(m);
    for (VertexId v : m.vertices()) {
      std::vector<HalfedgeId> fan;  // outgoing halfedges of v in rotation order
      for (HalfedgeId h = m.halfedge(v), h0 = h;;) {
        fan.push_back(h);
        h = m.rotate(h);
        if (h == h0) break;
      }
      for (std::size_t i = 0; i < fan.size(); ++i)
        for (std::size_t j = i + 2; j + (i == 0 ? 1 : 0) < fan.size(); ++j) {  // e1, e2 not neighbours
          if (chords.edge_chord[SurfaceMesh::edge(fan[i]).idx()] != chords.edge_chord[SurfaceMesh::edge(fan[j]).idx()]) continue;
          for (int variant = 0; variant < 4; ++variant) {
            Separator sep;
            sep.face_side.assign(m.num_faces(), 1);
            for (std::size_t k = i; k < j; ++k) sep.face_side[m.face(fan[k]).idx()] = 0;
            // Variants 1..3: grow side 0 by random faces away from v, keeping it a bond.
            for (int extra = 0; extra < variant * 5; ++extra) {
              const auto f = static_cast<std::uint32_t>(rng() % m.num_faces());
              bool touches = false, at_v = false;
              for (VertexId u : m.face_vertices(FaceId(f))) at_v = at_v || u == v;
              for (HalfedgeId h = m.halfedge(FaceId(f)), h0 = h;;) {
                touches = touches || sep.face_side[m.face(SurfaceMesh::twin(h)).idx()] == 0;
                h = m.next(h);
                if (h == h0) break;
              }
              if (touches && !at_v) sep.face_side[f] = 0;
            }
            sep.cycle = chain(m, sep.face_side);
            for (std::uint8_t x : sep.face_side) ++sep.faces[x];
            if (!check_separator(m, chords, sep).empty()) continue;  // e.g. the boundary is not simple
            const std::size_t at = static_cast<std::size_t>(
                std::find_if(sep.cycle.begin(), sep.cycle.end(), [&](HalfedgeId h) { return m.to(h) == v; }) - sep.cycle.begin());
            if (at == sep.cycle.size()) continue;
            const HalfedgeId in = sep.cycle[at], out = sep.cycle[(at + 1) % sep.cycle.size()];
            if (chords.edge_chord[SurfaceMesh::edge(in).idx()] != chords.edge_chord[SurfaceMesh::edge(out).idx()]) continue;
            const SplitParts s = split_along(m, chords, sep);
            check_split(m, sep, s);
            CHECK(s.corner_quads >= 2);
            ++found;
            grown += variant > 0;
          }
        }
    }
    SplitOptions opt;
    opt.max_recuts = 0;
    SplitStats no_recut, with_recut;
    const std::optional<Separator> first = find_separator(m, chords, opt, no_recut);
    REQUIRE(first.has_value());
    split_along(m, chords, *first);  // equal neighbours allowed: still passes the checks
    const std::optional<Separator> sep = find_separator(m, chords, {}, with_recut);
    REQUIRE(sep.has_value());
    CHECK(split_along(m, chords, *sep).part[0].num_faces() == sep->faces[0] + split_along(m, chords, *sep).disc_quads);
    pairs_with_recut_needed += with_recut.recuts > 0;
  }
  MESSAGE("cycles with equal neighbouring labels split: " << found << " (" << grown << " grown from a fan sector)");
  CHECK(found >= 20);
  CHECK(grown >= 5);
  CHECK(pairs_with_recut_needed >= 1);
}

TEST_CASE("split: the parts can be split again (recursion keeps every invariant)") {
  for (const char* name : {"sphere", "ball"}) {
    CAPTURE(std::string(name));
    std::vector<SurfaceMesh> level{std::string(name) == "ball" ? gmsh_surface("ball_tri.obj") : build(cubed_sphere(8))};
    const std::size_t quads = level[0].num_faces();
    std::size_t splits = 0;
    for (int depth = 0; depth < 3; ++depth) {
      std::vector<SurfaceMesh> next;
      for (const SurfaceMesh& m : level) {
        const ChordSet chords = compute_chords(m);
        SplitStats stats;
        const std::optional<Separator> sep = find_separator(m, chords, {}, stats);
        if (!sep) continue;  // e.g. a part too small to hold two disjoint chords
        const SplitParts s = split_along(m, chords, *sep);
        check_split(m, *sep, s);
        ++splits;
        next.push_back(s.part[0]);
        next.push_back(s.part[1]);
      }
      level = std::move(next);
    }
    MESSAGE(std::string(name) << ": " << quads << " quads, " << splits << " splits over 3 levels, " << level.size()
                              << " parts at the last");
    CHECK(splits >= 5);
  }
  SplitStats stats;
  const SurfaceMesh m = build(cubed_sphere(2));
  CHECK_THROWS_AS(find_separator(m, compute_chords(build(cubed_sphere(3))), {}, stats), std::invalid_argument);
  // A surface with self-intersecting chords (before §3.1) is refused.
  const SurfaceMesh raw = load_data("ball_quad.obj");
  const ChordSet raw_chords = compute_chords(raw);
  REQUIRE(raw_chords.self_intersecting() > 0);
  CHECK_THROWS_AS(find_separator(raw, raw_chords, {}, stats), std::invalid_argument);
}

TEST_CASE("split parts: sheets that leave a disc edge in a single hex are flagged and avoided") {
  // Gluing two parts that both leave a disc edge in one hex gives an interior edge of two
  // hexes, which no embedding has (complex.h). The scheme knows the disc by the vertex numbering
  // (SchemeOptions::original_vertices): the part renumbered with its input vertices first
  // (renumber_part, as the hex stage does).
  std::size_t singles_with = 0, singles_without = 0;
  for (unsigned seed : {5u, 26u, 29u}) {
    CAPTURE(seed);
    const SurfaceMesh m = surface::cancel_self_intersections(build(test::random_radial_sphere(1, seed))).mesh;
    const ChordSet chords = compute_chords(m);
    SplitStats stats;
    const std::vector<Separator> seps = find_separators(m, chords, {}, stats, 3);
    REQUIRE(!seps.empty());
    const std::optional<Separator> first = find_separator(m, chords, {}, stats);
    CHECK(first->face_side == seps[0].face_side);
    for (std::size_t k = 1; k < seps.size(); ++k) CHECK(seps[k].face_side != seps[k - 1].face_side);
    const SplitParts parts = split_along(m, chords, seps[0]);
    for (int k = 0; k < 2; ++k) {
      const std::vector<std::uint32_t>& g = parts.global[k];
      const SurfaceMesh part = renumber_part(parts.part[k], g).mesh;
      const std::size_t original =
          static_cast<std::size_t>(std::count_if(g.begin(), g.end(), [&](std::uint32_t x) { return x < m.num_vertices(); }));
      for (const bool penalty : {false, true}) {
        hex::SchemeOptions o;
        o.fixed_vertices = original;
        o.original_vertices = penalty ? original : SIZE_MAX;
        o.lookahead_max_faces = 0;  // only the geometric search: a part without a scheme fails fast
        o.combinatorial = false;
        hex::PeelResult r;
        try {
          r = hex::peel(part, o, std::nullopt, "part");
        } catch (const MeshingError&) {
          continue;  // some parts have no scheme (the hex stage then splits or peels the whole)
        }
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> hexes_of;
        for (const hex::EdgeHex& e : hex::edge_hexes(r.mesh)) hexes_of[{e.u, e.v}].push_back(e.hex);
        for (const auto& [e, hs] : hexes_of) {
          const bool disc = e.second < part.num_vertices() && e.second >= original;
          if (!disc || hs.size() != 1) continue;
          ++(penalty ? singles_with : singles_without);
          // Every such edge comes from a step the scheme flagged (taken as a last resort).
          const std::uint32_t sheet = r.hex_sheet[hs[0]];
          if (penalty) {
            INFO("edge (", e.first, ", ", e.second, "), sheet ", sheet);
            CHECK((sheet < r.steps.size() && r.steps[sheet].disc_single));
          }
        }
        if (!penalty) {
          for (const hex::SchemeStep& st : r.steps) CHECK_FALSE(st.disc_single);
        }
      }
    }
  }
  MESSAGE("disc edges in a single hex: " << singles_without << " without the penalty, " << singles_with << " with it");
  CHECK(singles_with < singles_without);  // 0 against 8 when this was written
}

TEST_CASE("split: random cycles with neighbouring equal labels (one or several U-turns)") {
  // Random bonds on the Gmsh surfaces; the ones whose boundary turns at a vertex between two
  // edges of one chord are split (the rest are covered by the random test above).
  std::mt19937 rng(99);
  std::map<std::size_t, std::size_t> hist;  // U-turns per cycle → cycles split
  for (const char* name : {"ball_quad.obj", "boss_quad.obj", "notch_quad.obj", "lblock_quad.obj", "boss_tri.obj"}) {
    const SurfaceMesh m = gmsh_surface(name);
    const ChordSet chords = compute_chords(m);
    for (int t = 0; t < 400; ++t) {
      std::optional<Separator> bond = random_separator(m, rng);
      if (!bond) continue;
      Separator& sep = *bond;
      std::size_t u = 0;
      for (std::size_t i = 0; i < sep.cycle.size(); ++i)
        u += chords.edge_chord[SurfaceMesh::edge(sep.cycle[i]).idx()] ==
             chords.edge_chord[SurfaceMesh::edge(sep.cycle[(i + 1) % sep.cycle.size()]).idx()];
      if (u == 0) continue;
      const SplitParts s = split_along(m, chords, sep);
      check_split(m, sep, s);
      CHECK(s.corner_quads == std::max<std::size_t>(u, 2));
      ++hist[u];
    }
  }
  std::size_t total = 0, several = 0;
  for (auto [k, v] : hist) total += v, several += k >= 2 ? v : 0;
  MESSAGE("random cycles with U-turns split: " << total << ", with several: " << several);
  CHECK(total >= 40);
  CHECK(several >= 2);
}

TEST_CASE("split: exchange balancing gives valid separators; figures against growing") {
  // Exchange separators are valid on the inputs of the tests above (split_and_check runs every
  // Lemma 9 check). With HEXCYCLE_SPLIT_FIGURES set, one line per input compares grow, exchange
  // and both: cost, balance, score (cost · (1 + |F0 - F1| / F), what find_separator
  // minimises), |C| and the disc's quads and corner quads.
  std::vector<std::pair<std::string, SurfaceMesh>> inputs;
  for (int n = 2; n <= 6; ++n) inputs.emplace_back("cubed sphere " + std::to_string(n), build(cubed_sphere(n)));
  for (auto d : {std::array<int, 3>{2, 2, 2}, {3, 3, 3}, {4, 2, 3}, {6, 2, 2}})
    inputs.emplace_back("box " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]),
                        build(box_surface(d[0], d[1], d[2], d[0], d[1], d[2])));
  for (auto [c, rings, layers] : {std::array<int, 3>{2, 1, 2}, {2, 2, 4}, {3, 1, 3}})
    inputs.emplace_back("o-grid " + std::to_string(c) + "," + std::to_string(rings) + "," + std::to_string(layers),
                        build(o_grid_cylinder(c, rings, layers)));
  for (int mm : {2, 3, 4}) inputs.emplace_back("L-block " + std::to_string(mm), l_block(mm));
  for (const char* name : {"ball", "boss", "lblock", "notch"})
    for (const char* kind : {"_tri.obj", "_quad.obj"}) {
      const std::string file = std::string(name) + kind;
      inputs.emplace_back(file, gmsh_surface(file));
    }
  const bool print = std::getenv("HEXCYCLE_SPLIT_FIGURES") != nullptr;
  if (print)
    std::printf("%-16s %5s | %-36s | %-36s | %-36s\n%-22s |%s|%s|%s\n", "input", "quads", "grow", "exchange", "both", "",
                " cost   |F0-F1|/F score |C|  disc cq ", " cost   |F0-F1|/F score |C|  disc cq ", " cost   |F0-F1|/F score |C|  disc cq ");
  for (const auto& [name, m] : inputs) {
    CAPTURE(name);
    SplitOptions ex;
    ex.balance = SplitBalance::exchange;
    const Separator b = split_and_check(m, ex);
    if (!print) continue;
    SplitOptions both;
    both.balance = SplitBalance::both;
    const Separator a = split_and_check(m), c = split_and_check(m, both);
    const ChordSet chords = compute_chords(m);
    auto row = [&](const Separator& s) {
      const SplitParts p = split_along(m, chords, s);
      const double imbalance = std::abs(double(s.faces[0]) - double(s.faces[1])) / double(m.num_faces());
      std::printf(" %8.3f %6.3f %8.3f %4zu %4zu %2zu |", s.cost, imbalance, s.cost * (1 + imbalance), s.cycle.size(), p.disc_quads,
                  p.corner_quads);
    };
    std::printf("%-16s %5zu |", name.c_str(), m.num_faces());
    row(a);
    row(b);
    row(c);
    std::printf("\n");
  }
}
