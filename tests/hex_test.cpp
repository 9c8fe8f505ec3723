#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "core/topology.h"
#include "hex/complex.h"
#include "hex/elimination.h"
#include "hex/mesh_component.h"
#include "hex/scheme.h"

#include "hex_stage.h"
#include "test_meshes.h"

using namespace hexcycle;
using namespace hexcycle::hex;
using hexcycle::test::mesh_component;

namespace {

using test::build;

bool polyhedral(const SurfaceMesh& m) {
  const TopologyReport t = check_topology(m);
  return t.connected && t.genus == 0 && !t.non_simple && !t.not_3connected;
}

// Zonohedron of generators g (no three coplanar): one parallelogram per crossing of the great
// circles g_i · x = 0, vertices Σ ±g_k / 2 keyed by sign vector. Its chords are the k zones.
PolyMesh zonohedron(const std::vector<Vec3>& g) {
  PolyMesh m;
  std::map<std::uint64_t, std::uint32_t> ids;
  auto vertex = [&](std::uint64_t signs) {
    auto [it, inserted] = ids.try_emplace(signs, static_cast<std::uint32_t>(m.points.size()));
    if (inserted) {
      Vec3 p;
      for (std::size_t k = 0; k < g.size(); ++k) p += g[k] * (((signs >> k) & 1) ? 0.5 : -0.5);
      m.points.push_back(p);
    }
    return it->second;
  };
  for (std::size_t i = 0; i < g.size(); ++i) {
    for (std::size_t j = i + 1; j < g.size(); ++j) {
      for (double s : {1.0, -1.0}) {
        const Vec3 p = normalized(cross(g[i], g[j])) * s;
        std::uint64_t base = 0;
        for (std::size_t k = 0; k < g.size(); ++k) {
          if (k != i && k != j && dot(g[k], p) > 0) base |= std::uint64_t{1} << k;
        }
        const std::uint64_t bi = std::uint64_t{1} << i, bj = std::uint64_t{1} << j;
        std::array<std::uint32_t, 4> f{vertex(base), vertex(base | bi), vertex(base | bi | bj), vertex(base | bj)};
        if (dot(cross(g[i], g[j]), p) < 0) std::reverse(f.begin(), f.end());
        m.add_face({f[0], f[1], f[2], f[3]});
      }
    }
  }
  return m;
}

PolyMesh random_zonohedron(std::mt19937& rng, int k) {
  std::normal_distribution<double> nd;
  std::vector<Vec3> g;
  for (int i = 0; i < k; ++i) g.push_back(Vec3{nd(rng), nd(rng), nd(rng)});
  return zonohedron(g);
}

// Boundary of a face-connected set of unit voxels in an N³ grid; nullopt if it is not a
// simple 3-connected sphere (edge- or vertex-touching voxels, handles, thin parts).
std::optional<SurfaceMesh> voxel_surface(const std::set<std::array<int, 3>>& cells) {
  PolyMesh m;
  std::map<std::array<int, 3>, std::uint32_t> ids;
  auto pt = [&](int x, int y, int z) {
    auto [it, inserted] = ids.try_emplace(std::array<int, 3>{x, y, z}, static_cast<std::uint32_t>(m.points.size()));
    if (inserted) m.points.push_back(Vec3{double(x), double(y), double(z)});
    return it->second;
  };
  for (const auto& c : cells) {
    for (int a = 0; a < 3; ++a) {
      for (int dir : {-1, 1}) {
        std::array<int, 3> nb = c;
        nb[a] += dir;
        if (cells.count(nb)) continue;
        const int b = (a + 1) % 3, cc = (a + 2) % 3;
        auto corner = [&](int u, int w) {
          std::array<int, 3> p = c;
          if (dir > 0) p[a] += 1;
          p[b] += u;
          p[cc] += w;
          return pt(p[0], p[1], p[2]);
        };
        if (dir > 0) m.add_face({corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)});
        else m.add_face({corner(0, 0), corner(0, 1), corner(1, 1), corner(1, 0)});
      }
    }
  }
  try {
    SurfaceMesh s = SurfaceMesh::from_poly(m);
    if (!polyhedral(s)) return std::nullopt;
    return s;
  } catch (const FormatError&) {
    return std::nullopt;
  }
}

std::optional<SurfaceMesh> random_voxels(std::mt19937& rng, int count) {
  std::set<std::array<int, 3>> cells{{0, 0, 0}};
  std::uniform_int_distribution<int> pick(0, 5);
  while (static_cast<int>(cells.size()) < count) {
    std::vector<std::array<int, 3>> v(cells.begin(), cells.end());
    std::array<int, 3> c = v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
    const int d = pick(rng);
    c[d / 2] += d % 2 ? 1 : -1;
    if (std::abs(c[0]) <= 2 && std::abs(c[1]) <= 2 && std::abs(c[2]) <= 2) cells.insert(c);
  }
  return voxel_surface(cells);
}

// Inserts a sheet along the boundary walk of the face set S (S on the walk's left): the inverse
// of an elimination. Walk vertices get one copy per pass on S's side and a single copy on the
// other side, so where S touches itself at a vertex the new chord's right side is pinched there.
PolyMesh insert_sheet(const SurfaceMesh& m, const std::vector<char>& in_s) {
  std::vector<HalfedgeId> walk;
  for (HalfedgeId h : m.halfedges()) {
    if (in_s[m.face(h).idx()] && !in_s[m.face(SurfaceMesh::twin(h)).idx()]) {
      walk.push_back(h);
      break;
    }
  }
  if (walk.empty()) return m.to_poly();
  for (std::size_t guard = 0; guard < m.num_halfedges(); ++guard) {
    HalfedgeId k = m.next(walk.back());
    while (in_s[m.face(SurfaceMesh::twin(k)).idx()]) k = m.next(SurfaceMesh::twin(k));
    if (k == walk.front()) break;
    walk.push_back(k);
  }
  PolyMesh p = m.to_poly();
  const std::size_t n = walk.size();
  // corner[(f, v)] = new id of vertex v in face f.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> corner;
  std::map<std::uint32_t, std::uint32_t> right_copy;
  std::vector<std::uint32_t> left_copy(n);
  for (std::size_t k = 0; k < n; ++k) {
    const HalfedgeId out = walk[k], in = walk[(k + n - 1) % n];
    const VertexId v = m.from(out);
    left_copy[k] = static_cast<std::uint32_t>(p.points.size());
    Vec3 c;
    int cnt = 0;
    for (HalfedgeId h = out; h != SurfaceMesh::twin(in); h = m.rotate(h), ++cnt) {
      corner[{m.face(h).idx(), v.idx()}] = left_copy[k];
      c += m.position(m.to(h));
    }
    p.points.push_back(m.position(v) * 0.9 + c / std::max(cnt, 1) * 0.1);
    right_copy.try_emplace(v.idx(), v.idx());
  }
  PolyMesh out;
  out.points = p.points;
  std::vector<std::uint32_t> buf;
  for (FaceId f : m.faces()) {
    buf.clear();
    for (VertexId v : m.face_vertices(f)) {
      auto it = corner.find({f.idx(), v.idx()});
      buf.push_back(it != corner.end() ? it->second : v.idx());
    }
    out.add_face(buf);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t u = m.from(walk[k]).idx(), x = m.to(walk[k]).idx();
    out.add_face({left_copy[(k + 1) % n], left_copy[k], u, x});
  }
  return out;
}

std::optional<SurfaceMesh> random_sheet_insertion(const SurfaceMesh& m, std::mt19937& rng) {
  std::vector<char> in_s(m.num_faces(), 0);
  const std::size_t want = std::uniform_int_distribution<std::size_t>(1, m.num_faces() / 2)(rng);
  std::vector<FaceId> frontier{FaceId(std::uniform_int_distribution<std::size_t>(0, m.num_faces() - 1)(rng))};
  std::size_t got = 0;
  while (!frontier.empty() && got < want) {
    const std::size_t i = std::uniform_int_distribution<std::size_t>(0, frontier.size() - 1)(rng);
    const FaceId f = frontier[i];
    frontier.erase(frontier.begin() + static_cast<std::ptrdiff_t>(i));
    if (in_s[f.idx()]) continue;
    in_s[f.idx()] = 1;
    ++got;
    // Growing through shared vertices as well as edges makes S touch itself at vertices.
    const bool by_vertex = rng() % 2 == 0;
    for (HalfedgeId h = m.halfedge(f);;) {
      frontier.push_back(m.face(SurfaceMesh::twin(h)));
      if (by_vertex) {
        for (HalfedgeId r = m.rotate(h); r != h; r = m.rotate(r)) frontier.push_back(m.face(r));
      }
      h = m.next(h);
      if (h == m.halfedge(f)) break;
    }
  }
  try {
    SurfaceMesh s = SurfaceMesh::from_poly(insert_sheet(m, in_s));
    if (!polyhedral(s) || compute_chords(s).self_intersecting() > 0) return std::nullopt;
    return s;
  } catch (const FormatError&) {
    return std::nullopt;
  }
}

// Applies up to `steps` feasible eliminations chosen at random (random chord, random side).
SurfaceMesh random_eliminations(SurfaceMesh m, std::mt19937& rng, int steps) {
  PeelSurface s = make_peel_surface(m);
  std::uint32_t next_global = static_cast<std::uint32_t>(m.num_vertices());
  for (int k = 0; k < steps; ++k) {
    const ChordSet cs = compute_chords(s.mesh);
    std::vector<std::pair<std::size_t, Side>> ok;
    for (std::size_t c = 0; c < cs.chords.size(); ++c) {
      for (Side side : {Side::left, Side::right}) {
        if (check_elimination(s.mesh, cs.chords[c], side).feasible()) ok.emplace_back(c, side);
      }
    }
    if (ok.empty()) break;
    const auto [c, side] = ok[std::uniform_int_distribution<std::size_t>(0, ok.size() - 1)(rng)];
    Sheet sh = eliminate(s, cs.chords[c], side, next_global, 5);
    next_global += static_cast<std::uint32_t>(sh.fresh_points.size());
    s = std::move(sh.next);
  }
  return std::move(s.mesh);
}

// The test corpus: boxes, spheres, cylinders, zonohedra, voxel parts, and all of these after a
// few random eliminations.
std::vector<SurfaceMesh> corpus() {
  std::vector<SurfaceMesh> out;
  for (const PolyMesh& p : {box_surface(2, 2, 2), box_surface(3, 1, 2), box_surface(2, 3, 4), box_surface(1, 1, 3),
                            cubed_sphere(3), o_grid_cylinder(2, 1, 2), o_grid_cylinder(3, 2, 1), o_grid_cylinder(1, 1, 1)}) {
    out.push_back(build(p));
  }
  std::mt19937 rng(12345);
  for (int k = 4; k <= 7; ++k) out.push_back(build(random_zonohedron(rng, k)));
  for (int i = 0; i < 60 && out.size() < 40; ++i) {
    if (auto v = random_voxels(rng, 3 + i % 10)) out.push_back(std::move(*v));
  }
  const std::size_t base = out.size();
  for (std::size_t i = 0, made = 0; i < 8 * base && made < 2 * base; ++i) {
    if (auto v = random_sheet_insertion(out[i % out.size()], rng)) {
      out.push_back(std::move(*v));
      ++made;
    }
  }
  const std::size_t base2 = out.size();
  for (std::size_t i = 0; i < base2; ++i) out.push_back(random_eliminations(out[i], rng, 1 + static_cast<int>(i % 3)));
  return out;
}

}  // namespace

TEST_CASE("corpus: every mesh is a simple 3-connected sphere with simple chords") {
  const std::vector<SurfaceMesh> c = corpus();
  CHECK(c.size() >= 40);
  for (const SurfaceMesh& m : c) {
    m.validate();
    CHECK(polyhedral(m));
    CHECK(compute_chords(m).self_intersecting() == 0);
  }
}

TEST_CASE("zonohedron of the cube's body diagonals is the rhombic dodecahedron") {
  const SurfaceMesh m = build(zonohedron({{1, 1, 1}, {1, -1, 1}, {1, 1, -1}, {-1, 1, 1}}));
  CHECK(m.num_faces() == 12);
  CHECK(m.num_vertices() == 14);
  CHECK(polyhedral(m));
  const ChordSet cs = compute_chords(m);
  CHECK(cs.chords.size() == 4);
  for (const Chord& ch : cs.chords) {
    CHECK(ch.length() == 6);
    for (Side s : {Side::left, Side::right}) CHECK(check_elimination(m, ch, s).feasible());
  }
}

TEST_CASE("side connectivity (ii) is exactly a simple boundary walk") {
  std::size_t simple = 0, pinched = 0;
  std::vector<char> mark;
  std::vector<FaceId> queue;
  for (const SurfaceMesh& m : corpus()) {
    mark.clear();
    for (const Chord& ch : compute_chords(m).chords) {
      for (Side s : {Side::left, Side::right}) {
        std::vector<VertexId> w = boundary_walk(m, ch, s);
        std::sort(w.begin(), w.end());
        const bool walk_simple = std::adjacent_find(w.begin(), w.end()) == w.end();
        const SideFaces sf = side_faces(m, ch, s);
        CHECK(walk_simple == (sf.components == 1));
        // The count the search uses, with scratch shared across calls (left all 0 between them).
        CHECK(side_face_count(m, ch, s, mark, queue) == sf.faces.size());
        CHECK(std::count(mark.begin(), mark.end(), 0) == static_cast<std::ptrdiff_t>(mark.size()));
        (walk_simple ? simple : pinched) += 1;
      }
    }
  }
  MESSAGE("sides with a simple walk: " << simple << ", pinched: " << pinched);
  CHECK(simple > 100);
  CHECK(pinched > 10);
}

TEST_CASE("local feasibility check agrees with the full contraction re-check") {
  std::map<Blocker, std::size_t> seen;
  std::size_t full_feasible_touching = 0, agree = 0, feasible_other_pinched = 0;
  for (const SurfaceMesh& m : corpus()) {
    for (const Chord& ch : compute_chords(m).chords) {
      for (Side s : {Side::left, Side::right}) {
        const Feasibility local = check_elimination(m, ch, s);
        const Feasibility full = check_elimination_full(m, ch, s);
        ++seen[local.blocker];
        if (local.blocker == Blocker::sides_touch) {
          full_feasible_touching += full.feasible();
          continue;
        }
        INFO("local: " << blocker_name(local.blocker) << " " << local.detail);
        INFO("full: " << blocker_name(full.blocker) << " " << full.detail);
        CHECK(local.feasible() == full.feasible());
        if (local.feasible()) {
          std::vector<VertexId> w = boundary_walk(m, ch, other(s));
          std::sort(w.begin(), w.end());
          feasible_other_pinched += std::adjacent_find(w.begin(), w.end()) != w.end();
        }
        agree += local.feasible() == full.feasible();
      }
    }
  }
  for (const auto& [b, n] : seen) MESSAGE(std::string(blocker_name(b)) << ": " << n);
  MESSAGE("agreeing decisions: " << agree);
  // a ∩ b = ∅ follows from (i) (Jordan); the defensive check never fires.
  CHECK(seen[Blocker::sides_touch] == 0);
  CHECK(full_feasible_touching == 0);
  // Feasible eliminations whose other side is pinched (its walk repeats a vertex) are covered.
  MESSAGE("feasible with the other side pinched: " << feasible_other_pinched);
  CHECK(feasible_other_pinched > 0);
  CHECK(seen[Blocker::none] > 50);
  CHECK(seen[Blocker::not_3connected] > 0);
  CHECK(seen[Blocker::side_not_connected] > 0);
}

TEST_CASE("elimination builds the contracted surface and one hex per quad of the side") {
  std::size_t done = 0;
  for (const SurfaceMesh& m : corpus()) {
    const PeelSurface s = make_peel_surface(m);
    const ChordSet cs = compute_chords(s.mesh);
    for (const Chord& ch : cs.chords) {
      for (Side side : {Side::left, Side::right}) {
        if (!check_elimination(s.mesh, ch, side).feasible()) continue;
        const Sheet sh = eliminate(s, ch, side, static_cast<std::uint32_t>(m.num_vertices()), 3);
        sh.next.mesh.validate();
        CHECK(polyhedral(sh.next.mesh));
        CHECK(sh.next.mesh.num_faces() == m.num_faces() - ch.length());
        CHECK(sh.next.mesh.num_vertices() == m.num_vertices() - ch.length());
        CHECK(compute_chords(sh.next.mesh).chords.size() == cs.chords.size() - 1);
        CHECK(sh.hexes.size() == sh.side_quads);
        CHECK(sh.side_quads == side_faces(s.mesh, ch, side).faces.size());
        // The contraction is the union-find contraction up to renaming: same face count and degrees.
        const SurfaceMesh ref = SurfaceMesh::from_poly(contract_chord(s.mesh, ch));
        std::multiset<std::uint32_t> d1, d2;
        for (VertexId v : ref.vertices()) d1.insert(ref.degree(v));
        for (VertexId v : sh.next.mesh.vertices()) d2.insert(sh.next.mesh.degree(v));
        CHECK(d1 == d2);
        for (const auto& hx : sh.hexes) {
          std::set<std::uint32_t> distinct(hx.begin(), hx.end());
          CHECK(distinct.size() == 8);
        }
        ++done;
      }
    }
  }
  CHECK(done > 50);
}

namespace {

PeelResult peel_checked(const SurfaceMesh& m, const SchemeOptions& o = {}, const std::optional<Scheme>& ext = std::nullopt) {
  PeelResult r = peel(m, o, ext, "test");
  const HexComplexStats st = validate_hex_complex(r.mesh, m);
  CHECK(st.euler == 1);
  CHECK(st.boundary_faces == m.num_faces());
  CHECK(r.mesh.hexes.size() == r.hex_sheet.size());
  CHECK(r.steps.size() == compute_chords(m).chords.size() - 3);
  // A peel's sheets never leave an interior edge in fewer than three hexes: a later hex meets
  // an earlier one only across the one face the earlier hex has on the surface.
  CHECK_FALSE(find_thin_interior_edge(r.mesh, m));
  return r;
}

// A 32-quad surface without any perfect elimination scheme: simple, 3-connected, 8 simple
// chords; an exhaustive search (every chord, both sides, at every step) dead-ends. Found by the
// corpus test below (a voxel part after random sheet insertions and eliminations).
PolyMesh no_scheme_surface() {
  PolyMesh m;
  m.points = {{-2, 0, 1},
              {-2, 1, 1},
              {-1, 1, 1},
              {0, 1, 1},
              {-1.9, 1, 1},
              {-0.95, 1, 0.95},
              {0.05, 1, 0.95},
              {-0.99, 0.004, 0.98},
              {-0.98, 1.01, 0.96},
              {0.0035, 0, -0.026},
              {-0.0046, 0.0006, 0.975},
              {-0.99, -0.0006, -1.025},
              {-0.99, 1.001, -0.029},
              {-0.99, 1, -1.027},
              {0.005, -0.0004, -1.026},
              {0.0067, 0.9995, -1.026},
              {0.0074, 1.0004, -0.028},
              {-0.98, 2.005, 0.963},
              {-0.985, 2.003, -0.033},
              {0.029, 2.002, -0.039},
              {0.042, 2.003, 0.956},
              {0.0028, 0.0018, 0.87},
              {0.005, 0.101, -0.03},
              {-0.0006, 1.035, -0.006},
              {-0.982, 1.102, -0.034},
              {-0.929, 2.003, 0.014},
              {-0.919, 1.959, 0.953},
              {-1.071, 0.011, 0.958},
              {-1.974, 0.103, 0.97},
              {-0.991, -0.99, 0.981},
              {0.0064, -0.99, 0.979},
              {-0.99, -0.984, -0.027},
              {-0.995, 0.021, -0.032},
              {0.018, -0.98, -0.036}};
  for (const auto& f : std::vector<std::array<std::uint32_t, 4>>{
           {28, 4, 5, 27},   {0, 7, 2, 1},     {31, 29, 7, 32},  {33, 9, 10, 30},  {31, 33, 30, 29}, {31, 32, 9, 33},
           {29, 30, 10, 7},  {11, 32, 12, 13}, {14, 15, 16, 9},  {11, 14, 9, 32},  {13, 12, 16, 15}, {11, 13, 15, 14},
           {32, 7, 8, 12},   {22, 23, 6, 21},  {7, 10, 3, 2},    {12, 8, 17, 18},  {23, 19, 20, 6},  {25, 26, 20, 19},
           {24, 25, 19, 23}, {5, 6, 20, 26},   {5, 4, 1, 2},     {6, 5, 2, 3},     {21, 6, 3, 10},   {22, 21, 10, 9},
           {23, 22, 9, 16},  {24, 23, 16, 12}, {25, 24, 12, 18}, {26, 25, 18, 17}, {5, 26, 17, 8},   {27, 5, 8, 7},
           {28, 27, 7, 0},   {4, 28, 0, 1}})
    m.add_face({f[0], f[1], f[2], f[3]});
  return m;
}

}  // namespace

TEST_CASE("hex complex checks reject broken complexes") {
  const SurfaceMesh cube = build(box_surface(1, 1, 1));
  const auto hx = cube_hex(cube);
  REQUIRE(hx);
  HexMesh h;
  h.points = cube.positions().raw();
  h.hexes.push_back(*hx);
  const HexComplexStats st = validate_hex_complex(h, cube);
  CHECK(st.vertices == 8);
  CHECK(st.edges == 12);
  CHECK(st.faces == 6);
  CHECK(st.cells == 1);
  HexMesh flipped = h;  // mirrored hex: every face traversed against the surface
  std::swap(flipped.hexes[0][1], flipped.hexes[0][3]);
  std::swap(flipped.hexes[0][5], flipped.hexes[0][7]);
  CHECK_THROWS_WITH_AS(validate_hex_complex(flipped, cube), doctest::Contains("positively oriented"), std::logic_error);
  HexMesh twice = h;
  twice.hexes.push_back(h.hexes[0]);
  CHECK_THROWS_AS(validate_hex_complex(twice, cube), std::logic_error);
  HexMesh repeated = h;
  repeated.hexes[0][7] = repeated.hexes[0][0];
  CHECK_THROWS_WITH_AS(validate_hex_complex(repeated, cube), doctest::Contains("8 distinct"), std::logic_error);
  // A 2x1x1 block meshed as one hex per cell, checked against the wrong surface.
  const SurfaceMesh block = build(box_surface(2, 1, 1));
  const PeelResult r = peel_checked(block);
  CHECK(r.mesh.hexes.size() == 2);
  CHECK_THROWS_WITH_AS(validate_hex_complex(r.mesh, cube), doctest::Contains("check"), std::logic_error);
  HexMesh one = r.mesh;
  one.hexes.pop_back();
  CHECK_THROWS_AS(validate_hex_complex(one, block), std::logic_error);
}

TEST_CASE("find_thin_interior_edge: two hexes sharing two faces have no embedding") {
  // Hex A is the unit cube 0..7; hex B, mirrored onto A's faces x = 1 and y = 1, shares them
  // (and so their common edge 2-6, in these two hexes only); points 8 and 9 are B's own.
  HexMesh h;
  h.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {2, 2, 0}, {2, 2, 1}};
  h.hexes = {{0, 1, 2, 3, 4, 5, 6, 7}, {8, 3, 2, 1, 9, 7, 6, 5}};
  PolyMesh b;
  b.points = h.points;
  for (const std::array<std::uint32_t, 4>& f : std::vector<std::array<std::uint32_t, 4>>{
           {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 0, 4, 7}, {8, 1, 2, 3}, {9, 7, 6, 5}, {8, 3, 7, 9}, {1, 8, 9, 5}})
    b.add_face({f[0], f[1], f[2], f[3]});
  const SurfaceMesh boundary = build(b);
  validate_hex_complex(h, boundary);  // a valid complex all the same: a ball bounded by `boundary`
  const std::optional<std::string> thin = find_thin_interior_edge(h, boundary);
  REQUIRE(thin);
  CHECK(thin->find("(2, 6) lies in 2 hexes only: hex 0 hex 1") != std::string::npos);
  // Against the whole surface of two boxes side by side there is no interior edge at all.
  const SurfaceMesh block = build(box_surface(2, 1, 1));
  CHECK_FALSE(find_thin_interior_edge(peel(block, {}, std::nullopt, "test").mesh, block));
  // The 2x2x1 block: its one interior edge lies in four hexes.
  const SurfaceMesh quad_block = build(box_surface(2, 2, 1, 2, 2, 1));
  const PeelResult four = peel(quad_block, {}, std::nullopt, "test");
  REQUIRE(four.mesh.hexes.size() == 4);
  CHECK_FALSE(find_thin_interior_edge(four.mesh, quad_block));
  // Checked against a surface that lacks the block's middle edges, those count as interior.
  CHECK(find_thin_interior_edge(four.mesh, build(box_surface(1, 1, 1))));
}

TEST_CASE("an n x m x k box surface gives exactly n*m*k hexes") {
  for (auto [n, mm, k] : std::vector<std::array<int, 3>>{{1, 1, 1}, {2, 1, 1}, {3, 2, 4}, {5, 1, 2}, {4, 4, 4}}) {
    const SurfaceMesh m = build(box_surface(n, mm, k, 1.0 * n, 1.0 * mm, 1.0 * k));
    const PeelResult r = peel_checked(m);
    CHECK(r.mesh.hexes.size() == static_cast<std::size_t>(n * mm * k));
    CHECK(r.stats.backtracks == 0);
    for (const SchemeStep& s : r.steps) CHECK(s.sharp);
  }
}

TEST_CASE("bundled shapes, zonohedra and voxel parts give valid hex complexes") {
  for (const PolyMesh& p : {cubed_sphere(3), cubed_sphere(4), o_grid_cylinder(2, 1, 2), o_grid_cylinder(3, 2, 3)}) {
    const SurfaceMesh m = build(p);
    const PeelResult r = peel_checked(m);
    MESSAGE(m.num_faces() << " quads: " << r.mesh.hexes.size() << " hexes, " << r.stats.backtracks << " backtracks");
  }
  const SurfaceMesh rd = build(zonohedron({{1, 1, 1}, {1, -1, 1}, {1, 1, -1}, {-1, 1, 1}}));
  CHECK(peel_checked(rd).mesh.hexes.size() == 4);
  std::mt19937 rng(7);
  for (int k = 3; k <= 8; ++k) {
    const SurfaceMesh z = build(random_zonohedron(rng, k));
    CHECK(peel_checked(z).mesh.hexes.size() == static_cast<std::size_t>(k * (k - 1) * (k - 2) / 6));
  }
  std::size_t meshed = 0, failed = 0;
  for (int i = 0; i < 40; ++i) {
    const auto v = random_voxels(rng, 2 + i % 9);
    if (!v) continue;
    try {
      peel_checked(*v);
      ++meshed;
    } catch (const MeshingError& e) {
      ++failed;
      CHECK(std::string(e.what()).find("chord through original edge") != std::string::npos);
    }
  }
  MESSAGE("voxel parts meshed: " << meshed << ", without a scheme: " << failed);
  CHECK(meshed > 5);
}

TEST_CASE("no scheme: the failure names the blocked chords, never a partial mesh") {
  const SurfaceMesh t = build(no_scheme_surface());
  CHECK(polyhedral(t));
  CHECK(compute_chords(t).self_intersecting() == 0);
  SchemeOptions o;
  o.max_backtracks = 100000;
  o.max_depth = 100;  // deeper than the chord count: the search is exhaustive
  std::string what;
  try {
    (void)peel(t, o, std::nullopt, "part");
  } catch (const MeshingError& e) {
    what = e.what();
  }
  INFO(what);
  CHECK(what.find("component 'part', stage hex scheme: no perfect cycle elimination scheme found") == 0);
  CHECK(what.find("chord through original edge") != std::string::npos);
  CHECK(what.find("not 3-connected") != std::string::npos);
  // The external order used as the order: a 1x1x2 block still gives its 2 hexes.
  const SurfaceMesh b = build(box_surface(1, 1, 2));
  SchemeOptions eo;
  eo.mode = SchemeMode::external;
  const ChordSet bc = compute_chords(b);
  Scheme s;
  for (const Chord& c : bc.chords) s.order.push_back(chord_ref(b, c));
  const PeelResult r = peel_checked(b, eo, s);
  CHECK(r.mesh.hexes.size() == 2);
  CHECK(r.stats.external_used);
}

TEST_CASE("external scheme: order followed, bad edge rejected, self-intersecting input refused") {
  const SurfaceMesh m = build(box_surface(3, 2, 2));
  const ChordSet cs = compute_chords(m);
  // Peel the x direction from the +x end first: the chords crossing x-edges, largest x first.
  std::vector<std::pair<double, ChordRef>> xs;
  for (const Chord& c : cs.chords) {
    const Vec3 d = m.position(m.to(c.crossed[0])) - m.position(m.from(c.crossed[0]));
    if (std::abs(d.y) + std::abs(d.z) < 1e-12)
      xs.emplace_back(-(m.position(m.to(c.crossed[0])).x + m.position(m.from(c.crossed[0])).x), chord_ref(m, c));
  }
  std::sort(xs.begin(), xs.end());
  REQUIRE(xs.size() == 3);
  Scheme s;
  for (const auto& [key, ref] : xs) s.order.push_back(ref);
  SchemeOptions o;
  o.mode = SchemeMode::external;
  const PeelResult r = peel_checked(m, o, s);
  REQUIRE(r.steps.size() >= 2);
  CHECK(r.steps[0].chord == s.order[0]);
  CHECK(r.steps[1].chord == s.order[1]);
  CHECK(r.mesh.hexes.size() == 12);
  Scheme bad{{ChordRef{0, 0}}, 0, {}, {}};
  CHECK_THROWS_AS(peel(m, o, bad, "x"), std::invalid_argument);
  PolyMesh rad;  // the radial graph of a triangle: one chord passing every quad twice
  for (int i = 0; i < 3; ++i) rad.points.push_back({std::cos(2.1 * i), std::sin(2.1 * i), 0});
  rad.points.push_back({0, 0, 1});
  rad.points.push_back({0, 0, -1});
  for (std::uint32_t i = 0; i < 3; ++i) rad.add_face({i, 4, (i + 1) % 3, 3});
  const SurfaceMesh rm = build(rad);
  CHECK_THROWS_WITH_AS(peel(rm, {}, std::nullopt, "rad"), doctest::Contains("needs the surface stage (§3.1)"), MeshingError);
}

TEST_CASE("corpus: every mesh gives a valid complex or a MeshingError naming the blocked chords") {
  std::size_t meshed = 0, failed = 0;
  for (const SurfaceMesh& m : corpus()) {
    try {
      peel_checked(m);
      ++meshed;
    } catch (const MeshingError& e) {
      ++failed;
      MESSAGE(std::string(e.what()));
      CHECK(std::string(e.what()).find("no perfect cycle elimination scheme") != std::string::npos);
    }
  }
  MESSAGE("corpus meshed: " << meshed << ", without a scheme found: " << failed);
  CHECK(meshed > 50);
}

TEST_CASE("mesh_component: boxes reach min scaled Jacobian 0.99, shapes have no inverted hex") {
  for (auto [n, mm, k] : std::vector<std::array<int, 3>>{{1, 1, 1}, {3, 2, 4}, {5, 5, 5}}) {
    const SurfaceMesh m = build(box_surface(n, mm, k, 1.0 * n, 1.0 * mm, 1.0 * k));
    const MeshComponentResult r = mesh_component(m, {}, std::nullopt);
    CHECK(r.mesh.hexes.size() == static_cast<std::size_t>(n * mm * k));
    CHECK(r.quality.inverted == 0);
    CHECK(r.quality.min_scaled_jacobian >= 0.99);
    for (std::size_t v = 0; v < m.num_vertices(); ++v) CHECK(r.mesh.points[v] == m.position(VertexId(v)));
  }
  for (const PolyMesh& p : {cubed_sphere(4), o_grid_cylinder(2, 1, 2), o_grid_cylinder(3, 2, 3)}) {
    const SurfaceMesh m = build(p);
    const MeshComponentResult r = mesh_component(m, {}, std::nullopt);
    validate_hex_complex(r.mesh, m);
    CHECK(r.quality.inverted == 0);
    MESSAGE(m.num_faces() << " quads -> " << r.mesh.hexes.size() << " hexes, min SJ " << r.quality.min_scaled_jacobian
                          << ", mean SJ " << r.quality.mean_scaled_jacobian << ", max cond " << r.quality.max_condition
                          << ", smooth " << r.stats.smooth_seconds << " s");
  }
}

namespace {

int run(const std::string& args, const std::string& out) {
  const std::string cmd = std::string(HEXCYCLE_BINARY) + " " + args + " > " + out + ".stdout 2> " + out + ".stderr";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_obj(const std::string& path, const PolyMesh& m) {
  std::ofstream o(path);
  for (const Vec3& p : m.points) o << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    o << 'f';
    for (std::uint32_t v : m.face(f)) o << ' ' << v + 1;
    o << '\n';
  }
}

}  // namespace

TEST_CASE("hexcycle mesh: outputs and exit codes") {
  const std::string dir = std::filesystem::temp_directory_path() / ("hexcycle_hex_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string block = std::string(HEXCYCLE_SOURCE_DIR) + "/models/block.obj";
  CHECK(run("mesh " + block + " -o " + dir + "/b.vtu --surface-out " + dir + "/b.obj --json", dir + "/a") == 0);
  const std::string js = slurp(dir + "/a.stdout");
  CHECK(js.find("\"inverted\":0") != std::string::npos);
  CHECK(js.find("\"hexes\":12") != std::string::npos);
  CHECK(std::filesystem::exists(dir + "/b.vtu"));
  CHECK(std::filesystem::exists(dir + "/b.obj"));
  // --size refines the 3x2x2 block of unit cells to cells of 0.5: 6x4x4 hexes.
  CHECK(run("mesh " + block + " --size 0.5 --json", dir + "/c") == 0);
  CHECK(slurp(dir + "/c.stdout").find("\"hexes\":96") != std::string::npos);
  CHECK(slurp(dir + "/c.stdout").find("\"quality\"") != std::string::npos);
  // With the hex stage off there are no hexes, so no quality (it read as perfect: SJ 1 for 0 hexes).
  CHECK(run("mesh " + block + " --size 0.5 --json --set hex.enabled=false", dir + "/f") == 0);
  CHECK(slurp(dir + "/f.stdout").find("\"hexes\":0") != std::string::npos);
  CHECK(slurp(dir + "/f.stdout").find("\"quality\"") == std::string::npos);
  CHECK(run("mesh " + block + " --size -1", dir + "/c") == 2);
  CHECK(run("mesh " + block + " -o " + dir + "/b.stl", dir + "/d") == 2);
  write_obj(dir + "/ns.obj", no_scheme_surface());
  CHECK(run("mesh " + dir + "/ns.obj -o " + dir + "/ns.vtk --json", dir + "/e") == 1);
  CHECK(slurp(dir + "/e.stderr").find("no perfect cycle elimination scheme") != std::string::npos);
  CHECK(slurp(dir + "/e.stdout").find("\"failed\":1") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/ns.vtk"));
  std::filesystem::remove_all(dir);
}
