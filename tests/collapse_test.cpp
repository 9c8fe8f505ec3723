#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "surface/collapse.h"
#include "surface/project.h"
#include "surface/quad_soup.h"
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
void check_collapse(const SurfaceMesh& in, const surface::CollapseResult& r, const std::string& name,
                    double corner_slack = 0.05) {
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
  // so a little below the bound is allowed on curved parts); the collapse's own measure, about
  // the input's normal, keeps the bound exactly.
  CHECK(min_corner_sine(out) >= std::min(min_corner_sine(in), 0.1) - corner_slack);
  if (r.stats.collapses > 0) CHECK(r.stats.min_corner_sine >= std::min(min_corner_sine(in), 0.1) - 0.05);
}

// input_vertex and input_face against the mesh: one output vertex per kept input vertex (one
// fewer per collapse), the moved count is the count of positions that differ from their input
// vertex's, and every output face is its input face with merged-away corners replaced.
void check_maps(const SurfaceMesh& in, const surface::CollapseResult& r, const std::string& name) {
  INFO(name);
  const SurfaceMesh& out = r.mesh;
  REQUIRE(r.input_vertex.size() == out.num_vertices());
  REQUIRE(r.input_face.size() == out.num_faces());
  CHECK(out.num_vertices() == in.num_vertices() - r.stats.collapses);
  std::vector<char> kept(in.num_vertices(), 0);
  std::size_t moved = 0;
  for (VertexId v : out.vertices()) {
    const VertexId iv = r.input_vertex[v.idx()];
    REQUIRE(iv.idx() < in.num_vertices());
    CHECK(!kept[iv.idx()]);
    kept[iv.idx()] = 1;
    moved += out.position(v) != in.position(iv) ? 1 : 0;
  }
  CHECK(moved == r.stats.moved);
  for (FaceId f : out.faces()) {
    const FaceId g = r.input_face[f.idx()];
    REQUIRE(g.idx() < in.num_faces());
    if (f.idx() > 0) CHECK(r.input_face[f.idx() - 1].idx() < g.idx());
    CHECK(out.group(f) == in.group(g));
    const std::vector<VertexId> o = out.face_vertices(f), i = in.face_vertices(g);
    bool fits = false;  // some rotation where each corner is the input's, or replaces a merged-away one
    for (std::size_t rot = 0; rot < 4 && !fits; ++rot) {
      fits = true;
      for (std::size_t k = 0; k < 4; ++k) {
        const VertexId a = r.input_vertex[o[(k + rot) % 4].idx()], b = i[k];
        fits = fits && (a == b || !kept[b.idx()]);
      }
    }
    CHECK(fits);
  }
}

// Breaches of the frozen promise: a frozen vertex missing or moved, a collapsed input face with a
// frozen corner, a face of frozen vertices whose cycle changed.
std::size_t frozen_breaches(const SurfaceMesh& in, const std::vector<char>& frozen, const surface::CollapseResult& r) {
  std::size_t n = 0;
  std::vector<std::uint32_t> out_of(in.num_vertices(), UINT32_MAX);
  for (VertexId v : r.mesh.vertices()) out_of[r.input_vertex[v.idx()].idx()] = v.idx();
  for (VertexId v : in.vertices()) {
    if (!frozen[v.idx()]) continue;
    const std::uint32_t o = out_of[v.idx()];
    n += o == UINT32_MAX || !(r.mesh.position(VertexId(o)) == in.position(v)) ? 1 : 0;
  }
  std::vector<std::uint32_t> out_face(in.num_faces(), UINT32_MAX);
  for (FaceId f : r.mesh.faces()) out_face[r.input_face[f.idx()].idx()] = f.idx();
  for (FaceId g : in.faces()) {
    const std::vector<VertexId> i = in.face_vertices(g);
    const auto nf = std::count_if(i.begin(), i.end(), [&](VertexId v) { return frozen[v.idx()] != 0; });
    if (out_face[g.idx()] == UINT32_MAX) {
      n += nf > 0 ? 1 : 0;
    } else if (nf == 4) {
      std::vector<VertexId> o;
      for (VertexId v : r.mesh.face_vertices(FaceId(out_face[g.idx()]))) o.push_back(r.input_vertex[v.idx()]);
      bool same = false;
      for (std::size_t rot = 0; rot < 4; ++rot) {
        same = same || o == i;
        std::rotate(o.begin(), o.begin() + 1, o.end());
      }
      n += same ? 0 : 1;
    }
  }
  return n;
}

// Self-crossing quads of m with a frozen corner (frozen per input vertex, map per vertex of m).
std::size_t frozen_crossings(const SurfaceMesh& m, const std::vector<VertexId>& map, const std::vector<char>& frozen) {
  std::size_t n = 0;
  for (const Chord& c : compute_chords(m).chords) {
    for (FaceId q : c.self_crossing_quads) {
      const std::vector<VertexId> vs = m.face_vertices(q);
      n += std::any_of(vs.begin(), vs.end(), [&](VertexId v) { return frozen[map[v.idx()].idx()] != 0; }) ? 1 : 0;
    }
  }
  return n;
}

// All corners of the faces whose centre lies beyond `t` of the way along x (an interface patch).
std::vector<char> freeze_slab(const SurfaceMesh& m, double t) {
  double lo = 1e300, hi = -1e300;
  for (VertexId v : m.vertices()) lo = std::min(lo, m.position(v).x), hi = std::max(hi, m.position(v).x);
  std::vector<char> frozen(m.num_vertices(), 0);
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> vs = m.face_vertices(f);
    Vec3 c;
    for (VertexId v : vs) c += m.position(v);
    if (c.x / 4 < lo + t * (hi - lo)) continue;
    for (VertexId v : vs) frozen[v.idx()] = 1;
  }
  return frozen;
}

std::vector<char> freeze_random(const SurfaceMesh& m, unsigned seed, unsigned percent) {
  std::mt19937 rng(seed);
  std::vector<char> frozen(m.num_vertices(), 0);
  for (char& f : frozen) f = rng() % 100 < percent ? 1 : 0;
  return frozen;
}

// One frozen run, checked: the collapse's promises (corners about their own normal within
// `corner_slack` of the input's or the bound), the maps, the frozen promise, the remaining
// self-crossings at frozen corners counted, determinism. Adds the frozen-corner self-crossings
// left to *skipped; returns the breaches of a run without the frozen set (to show it mattered).
std::size_t check_frozen_run(const SurfaceMesh& in, const std::vector<char>& frozen, const std::string& name, double corner_slack,
                             std::size_t* skipped) {
  INFO(name);
  surface::CollapseOptions o;
  o.frozen = frozen;
  const surface::CollapseResult r = surface::collapse_self_crossings(in, o);
  check_collapse(in, r, name, corner_slack);
  check_maps(in, r, name);
  CHECK(frozen_breaches(in, frozen, r) == 0);
  CHECK(r.stats.frozen_skipped == frozen_crossings(r.mesh, r.input_vertex, frozen));
  CHECK(r.stats.frozen_skipped <= r.stats.self_crossings_after);
  *skipped += r.stats.frozen_skipped;
  const surface::CollapseResult again = surface::collapse_self_crossings(in, o);
  CHECK(again.mesh.to_poly().points == r.mesh.to_poly().points);
  CHECK(again.mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
  const surface::CollapseResult free = surface::collapse_self_crossings(in);
  return frozen_breaches(in, frozen, free);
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

TEST_CASE("diagonal collapses with frozen vertices: none moves or goes, no quad at one collapsed, faces of them kept") {
  std::size_t breaches_unfrozen = 0, skipped = 0, runs = 0;
  for (const char* part : {"ball", "boss", "notch", "lblock", "chamfer"}) {
    const SurfaceMesh in =
        test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + part + "_quad.obj"));
    for (double t : {0.5, 0.8}) {
      const std::vector<char> frozen = freeze_slab(in, t);
      breaches_unfrozen += check_frozen_run(in, frozen, std::string(part) + " slab " + std::to_string(t), 0.05, &skipped);
      ++runs;
    }
    for (unsigned seed = 1; seed <= 2; ++seed) {
      const std::vector<char> frozen = freeze_random(in, seed, 10);
      breaches_unfrozen += check_frozen_run(in, frozen, std::string(part) + " random " + std::to_string(seed), 0.05, &skipped);
      ++runs;
    }
  }
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const SurfaceMesh in = test::build(test::random_radial_sphere(1 + static_cast<int>(seed % 3), seed));
    if (find_3connectivity_violation(in) || find_non_simple(in)) continue;
    // Coarse spheres: quads far from planar, so about their own normal only no corner folds.
    breaches_unfrozen += check_frozen_run(in, freeze_random(in, seed, 15), "radial seed " + std::to_string(seed), 0.1, &skipped);
    breaches_unfrozen += check_frozen_run(in, freeze_slab(in, 0.6), "radial slab seed " + std::to_string(seed), 0.1, &skipped);
    runs += 2;
  }
  // The frozen sets matter: without them the collapses merge or move frozen vertices.
  CHECK(runs > 20);
  CHECK(breaches_unfrozen > 0);
  CHECK(skipped > 0);
  MESSAGE("frozen runs: " << runs << ", self-crossings left at frozen corners: " << skipped
                          << ", breaches without the frozen sets: " << breaches_unfrozen);
}

TEST_CASE("diagonal collapses with frozen vertices: the ball keeps only self-crossings at or near frozen vertices") {
  // Without a frozen set every self-crossing of the ball goes; with one, those left are at frozen
  // corners (frozen_skipped) or refused because frozen vertices lie within the three quad rings
  // the collapse's smoothing and corner check reach (two rings of vertices around the merged one,
  // and their quads).
  const SurfaceMesh in = test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/ball_quad.obj"));
  REQUIRE(surface::collapse_self_crossings(in).stats.self_crossings_after == 0);
  std::size_t skipped = 0;
  for (double t : {0.3, 0.5, 0.7, 0.9}) {
    surface::CollapseOptions o;
    o.frozen = freeze_slab(in, t);
    const surface::CollapseResult r = surface::collapse_self_crossings(in, o);
    INFO("slab " << t);
    CHECK(frozen_crossings(r.mesh, r.input_vertex, o.frozen) == r.stats.frozen_skipped);
    for (const Chord& c : compute_chords(r.mesh).chords) {
      for (FaceId q : c.self_crossing_quads) {
        bool near = false;
        for (VertexId v : surface::detail::quad_rings(r.mesh, r.mesh.face_vertices(q), 3)) {
          near = near || o.frozen[r.input_vertex[v.idx()].idx()] != 0;
        }
        CHECK(near);
      }
    }
    skipped += r.stats.frozen_skipped;
  }
  CHECK(skipped > 0);
}

TEST_CASE("diagonal collapses: no frozen vertex is the same as an empty frozen set; input_vertex and input_face") {
  for (const char* part : {"ball", "notch", "lblock"}) {
    const SurfaceMesh in =
        test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + part + "_quad.obj"));
    const surface::CollapseResult r = surface::collapse_self_crossings(in);
    check_maps(in, r, part);
    CHECK(r.stats.frozen_skipped == 0);
    surface::CollapseOptions o;
    o.frozen.assign(in.num_vertices(), 0);
    const surface::CollapseResult z = surface::collapse_self_crossings(in, o);
    CHECK(z.mesh.to_poly().points == r.mesh.to_poly().points);
    CHECK(z.mesh.to_poly().face_verts == r.mesh.to_poly().face_verts);
    CHECK(z.input_vertex == r.input_vertex);
    CHECK(z.input_face == r.input_face);
    CHECK(z.stats.collapses == r.stats.collapses);
    CHECK(z.stats.refused == r.stats.refused);
    CHECK(z.stats.moved == r.stats.moved);
  }
  // No collapse: the maps are the identity up to the numbering by first use.
  const SurfaceMesh box = test::build(box_surface(2, 2, 2));
  const surface::CollapseResult b = surface::collapse_self_crossings(box);
  check_maps(box, b, "box");
  CHECK(b.input_face.size() == box.num_faces());
  // A frozen set of the wrong size is refused.
  surface::CollapseOptions bad;
  bad.frozen.assign(box.num_vertices() + 1, 0);
  CHECK_THROWS_AS(surface::collapse_self_crossings(box, bad), std::invalid_argument);
}
