// §3.3's refinement of an assembly (surface/assembly_bmatch.h): the level layout for any numbers
// with one parity per chord class, the half-density b-matching with doubling, and the pipeline's
// ladder (the b-matching rung, the chord-class fallback).
#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "assembly_meshes.h"
#include "core/assembly.h"
#include "core/chords.h"
#include "core/topology.h"
#include "io/model.h"
#include "pipeline/assembly.h"
#include "surface/assembly_bmatch.h"
#include "surface/assembly_refine.h"

using namespace hexcycle;

namespace {

// A random polycube of `cubes` unit cubes grown face to face, each side an n × n grid, points
// moved by up to `jitter` of a grid step inside the sides (not across them).
Assembly random_polycube(std::mt19937& rng, int cubes, int n) {
  std::vector<std::array<int, 3>> at{{0, 0, 0}};
  while (static_cast<int>(at.size()) < cubes) {
    std::array<int, 3> c = at[rng() % at.size()];
    c[rng() % 3] += rng() % 2 ? 1 : -1;
    if (std::find(at.begin(), at.end(), c) == at.end()) at.push_back(c);
  }
  return test::oriented(test::cube_assembly(at, n));
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> edges_of(const Assembly& a) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> e;
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i)
      e.emplace_back(std::min(fv[i], fv[(i + 1) % 4]), std::max(fv[i], fv[(i + 1) % 4]));
  }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

// Brute force, independent of core/chords.h: every chord of `m` walked quad by quad (in at a
// halfedge, out at the opposite one); the number of chords that pass some quad twice.
std::size_t brute_self_crossing_chords(const SurfaceMesh& m) {
  std::vector<char> done(m.num_edges(), 0);
  std::size_t bad = 0;
  for (HalfedgeId h0 : m.halfedges()) {
    if (done[SurfaceMesh::edge(h0).idx()]) continue;
    std::map<std::uint32_t, int> visits;
    HalfedgeId h = h0;
    bool twice = false;
    for (std::size_t step = 0; step <= 4 * m.num_faces(); ++step) {
      done[SurfaceMesh::edge(h).idx()] = 1;
      if (++visits[m.face(h).idx()] > 1) twice = true;
      h = SurfaceMesh::twin(m.next(m.next(h)));
      if (h == h0) break;
    }
    bad += twice ? 1 : 0;
  }
  return bad;
}

// The refined points strictly inside coarse edge (u, v): on the segment, in neither end.
std::size_t points_inside(const Assembly& coarse, const Assembly& fine, std::uint32_t u, std::uint32_t v) {
  const Vec3 p = coarse.mesh.points[u], q = coarse.mesh.points[v];
  std::size_t n = 0;
  for (std::size_t k = coarse.mesh.points.size(); k < fine.mesh.points.size(); ++k) {
    const Vec3 w = fine.mesh.points[k];
    const double t = dot(w - p, q - p) / dot(q - p, q - p);
    if (t > 1e-9 && t < 1 - 1e-9 && norm(p + (q - p) * t - w) < 1e-9) ++n;
  }
  return n;
}

// Everything the refinement promises, checked apart from check_assembly_refinement.
void check_refined(const Assembly& a, const Assembly& r, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges,
                   const std::vector<std::int64_t>& x, bool brute_points) {
  for (std::size_t reg = 0; reg < r.regions.size(); ++reg) {
    CAPTURE(reg);
    const RegionSurface s = region_surface(r, reg);
    CHECK(s.mesh.is_quad_mesh());
    const TopologyReport topo = check_topology(s.mesh);
    CHECK(topo.genus == 0);
    CHECK(!topo.not_3connected);
    CHECK(s.mesh.num_faces() % 2 == 0);
    CHECK(brute_self_crossing_chords(s.mesh) == 0);
    CHECK(compute_chords(s.mesh).self_intersecting() == 0);
  }
  // Shared faces once: each refined face in exactly the regions of its coarse face, and the
  // two regions' surfaces hold the same point sets there.
  std::vector<int> uses(r.mesh.num_faces(), 0);
  for (const AssemblyRegion& reg : r.regions) {
    for (std::uint32_t f : reg.faces) ++uses[f];
  }
  std::size_t shared = 0;
  for (std::size_t f = 0; f < uses.size(); ++f) {
    CHECK(uses[f] == (r.face_side[f][1] >= 0 ? 2 : 1));
    shared += r.face_side[f][1] >= 0;
  }
  CHECK(shared == r.interface_faces());
  if (brute_points) {
    for (std::size_t e = 0; e < edges.size(); ++e)
      CHECK(points_inside(a, r, edges[e].first, edges[e].second) == static_cast<std::size_t>(x[e]));
  }
  // No point twice: every new point made once per assembly edge or face.
  std::set<std::array<double, 3>> seen;
  for (const Vec3& p : r.mesh.points) CHECK(seen.insert({p.x, p.y, p.z}).second);
}

}  // namespace

TEST_CASE("level layout: random numbers with one parity per chord class refine every region with simple chords") {
  std::mt19937 rng(11);
  std::size_t caps = 0, runs = 0;
  for (int trial = 0; trial < 24; ++trial) {
    CAPTURE(trial);
    const Assembly a = random_polycube(rng, 2 + trial % 4, 1 + trial % 2);
    const surface::ChordClasses classes = surface::chord_classes(a);
    std::vector<int> parity(classes.count);
    for (int& p : parity) p = static_cast<int>(rng() % 2);
    const auto edges = edges_of(a);
    std::vector<std::int64_t> x(edges.size());
    for (std::size_t e = 0; e < edges.size(); ++e)
      x[e] = 2 * static_cast<std::int64_t>(rng() % 4) + parity[classes.of(edges[e].first, edges[e].second)];
    for (bool near_side : {true, false}) {  // both cap depths
      CAPTURE(near_side);
      const surface::AssemblyLayout lay = surface::layout_assembly(a, edges, x, near_side);
      REQUIRE_MESSAGE(lay.ok, lay.reason);
      CHECK(surface::check_assembly_refinement(a, lay.assembly, edges, x) == "");
      check_refined(a, lay.assembly, edges, x, trial < 6);
      caps += lay.caps;
      ++runs;
    }
  }
  MESSAGE(runs << " layouts of random polycubes, " << caps << " capped lane pairs");
  CHECK(caps > 0);  // the caps (paths of even multiplicity) were exercised, not only grids
}

TEST_CASE("level layout: numbers of two parities on opposite sides are refused, and the check names what broke") {
  const Assembly a = test::oriented(test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 1));
  const auto edges = edges_of(a);
  std::vector<std::int64_t> x(edges.size(), 2);
  x[0] = 1;  // one edge odd, its opposite sides even
  const surface::AssemblyLayout lay = surface::layout_assembly(a, edges, x);
  CHECK(!lay.ok);
  CHECK(lay.reason.find("opposite sides of every quad have numbers of one parity") == 0);
  // A correct layout against wrong numbers: the edge check fails.
  std::vector<std::int64_t> y(edges.size(), 2);
  const surface::AssemblyLayout good = surface::layout_assembly(a, edges, y);
  REQUIRE(good.ok);
  std::vector<std::int64_t> wrong = y;
  wrong[3] = 4;
  CHECK(surface::check_assembly_refinement(a, good.assembly, edges, wrong) ==
        "every coarse edge is split into x_e + 1 refined edges");
  // Numbers above the quad limit: refused before the layout.
  surface::AssemblyRefineOptions o;
  o.max_quads = 1000;
  const surface::AssemblyRefineResult big = surface::refine_assembly(a, surface::DensityField::uniform(0.01), o);
  CHECK(!big.ok);
  CHECK(big.reason.find("the refinement stays within the quad limit") == 0);
  // A face dropped from one region: the interface check fails.
  Assembly broken = good.assembly;
  broken.regions[0].faces.pop_back();
  broken.regions[0].reversed.pop_back();
  broken.regions[0].source.pop_back();
  CHECK(surface::check_assembly_refinement(a, broken, edges, y) != "");
}

TEST_CASE("refine_assembly: half-density b-matching, doubled; one parity per class; uniform size near its target") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 8; ++trial) {
    CAPTURE(trial);
    Assembly a = random_polycube(rng, 2 + trial % 3, 1);
    for (Vec3& p : a.mesh.points) p.x *= 1.7;  // longer along x
    for (bool class_parity : {false, true}) {
      CAPTURE(class_parity);
      surface::AssemblyRefineOptions o;
      o.class_parity = class_parity;
      const surface::AssemblyRefineResult r = surface::refine_assembly(a, surface::DensityField::uniform(0.3), o);
      REQUIRE_MESSAGE(r.ok, r.reason);
      const surface::ChordClasses classes = surface::chord_classes(a);
      std::map<std::uint32_t, std::set<std::int64_t>> parities;
      for (std::size_t e = 0; e < r.edges.size(); ++e) {
        parities[classes.of(r.edges[e].first, r.edges[e].second)].insert(r.points[e] % 2);
        if (!class_parity) CHECK(r.points[e] % 2 == 0);  // every number doubled
      }
      for (const auto& [c, ps] : parities) CHECK(ps.size() == 1);
      check_refined(a, r.assembly, r.edges, r.points, false);
      // Edges of 1 want 3.3 segments, of 1.7 want 5.7: the numbers follow.
      for (std::size_t e = 0; e < r.edges.size(); ++e) {
        const double len = norm(a.mesh.points[r.edges[e].first] - a.mesh.points[r.edges[e].second]);
        CHECK(std::abs(static_cast<double>(r.points[e] + 1) - len / 0.3) <= (class_parity ? 1.01 : 2.01));
      }
    }
  }
}

TEST_CASE("refine_assembly: a graded field grades, where one count per chord class cannot") {
  // Per coarse edge, |log(segments / wanted)| with wanted = length / size at its midpoint: the
  // b-matching's numbers against the chord-class median counts (what step 3 did before).
  std::mt19937 rng(3);
  std::size_t better = 0, runs = 0;
  for (int trial = 0; trial < 6; ++trial) {
    CAPTURE(trial);
    const Assembly a = random_polycube(rng, 3 + trial % 2, 2);
    surface::DensityField field = surface::DensityField::uniform(0.3);
    surface::Attractor at;
    at.a = a.mesh.points[0];
    at.radius = 0.2;
    at.size = 0.06;
    at.growth = 1.3;
    field.attractors.push_back(at);
    const surface::AssemblyRefineResult r = surface::refine_assembly(a, field);
    REQUIRE_MESSAGE(r.ok, r.reason);
    check_refined(a, r.assembly, r.edges, r.points, false);
    CHECK(r.stats.caps > 0);  // the numbers change along chords
    const surface::ChordClasses classes = surface::chord_classes(a);
    std::vector<double> wanted(r.edges.size());
    std::vector<std::vector<double>> wants(classes.count);
    for (std::size_t e = 0; e < r.edges.size(); ++e) {
      const Vec3 p = a.mesh.points[r.edges[e].first], q = a.mesh.points[r.edges[e].second];
      wanted[e] = norm(q - p) / field.size_at(0.5 * (p + q), 1);
      wants[classes.of(r.edges[e].first, r.edges[e].second)].push_back(wanted[e]);
    }
    std::vector<double> count(classes.count);
    for (std::uint32_t c = 0; c < classes.count; ++c) {
      std::sort(wants[c].begin(), wants[c].end());
      count[c] = std::max(1.0, std::round(wants[c][wants[c].size() / 2]));
    }
    double fit = 0, grid_fit = 0;
    for (std::size_t e = 0; e < r.edges.size(); ++e) {
      fit += std::abs(std::log(static_cast<double>(r.points[e] + 1) / wanted[e]));
      grid_fit += std::abs(std::log(count[classes.of(r.edges[e].first, r.edges[e].second)] / wanted[e]));
    }
    fit /= static_cast<double>(r.edges.size());
    grid_fit /= static_cast<double>(r.edges.size());
    MESSAGE("trial " << trial << ": per coarse edge, b-matching " << fit << " (" << r.stats.quads << " quads), chord classes "
                     << grid_fit << "; over the refined edges " << surface::assembly_fit(r.assembly, field));
    better += fit < grid_fit ? 1 : 0;
    ++runs;
  }
  CHECK(better == runs);
}

TEST_CASE("refine_assembly: random attractors; the GF(2) phase makes the half-density b-matching feasible") {
  std::mt19937 rng(1);
  std::size_t flipped = 0, infeasible_without = 0;
  for (int trial = 0; trial < 40; ++trial) {
    CAPTURE(trial);
    const Assembly a = random_polycube(rng, 2 + trial % 4, 1 + trial % 3);
    surface::DensityField field = surface::DensityField::uniform(0.2 + 0.1 * static_cast<double>(rng() % 4));
    surface::Attractor at;
    at.a = {static_cast<double>(rng() % 100) / 50 - 0.5, static_cast<double>(rng() % 100) / 50 - 0.5,
            static_cast<double>(rng() % 100) / 50 - 0.5};
    at.radius = 0.1;
    at.size = 0.03 + 0.01 * static_cast<double>(rng() % 5);
    at.growth = 1.2 + 0.1 * static_cast<double>(rng() % 4);
    field.attractors.push_back(at);
    const surface::AssemblyRefineResult r = surface::refine_assembly(a, field);
    REQUIRE_MESSAGE(r.ok, r.reason);
    check_refined(a, r.assembly, r.edges, r.points, false);
    if (r.stats.branching_flipped == 0) continue;
    ++flipped;
    // Without the flips some patch sees an odd sum of fixed half counts: no perfect b-matching.
    surface::AssemblyRefineOptions o;
    o.branching_parity = false;
    const surface::AssemblyRefineResult w = surface::refine_assembly(a, field, o);
    if (!w.ok && w.reason.find("the half-density b-matching is feasible") == 0) ++infeasible_without;
  }
  MESSAGE(flipped << " of 40 needed the GF(2) phase; without it " << infeasible_without << " were infeasible");
  CHECK(flipped > 0);
  CHECK(infeasible_without == flipped);
}

TEST_CASE("mesh_assembly: the b-matching is step 3's first rung; a graded field uses it, the report says which and why") {
  PolyMesh poly = test::cube_assembly({{0, 0, 0}, {1, 0, 0}}, 1);
  pipeline::Options options;
  options.density.type = pipeline::DensityType::uniform;
  options.density.size = 0.2;
  options.hex.enabled = false;
  const pipeline::AssemblyResult uni = pipeline::mesh_assembly(test::oriented(poly), "t", options);
  // Uniform: both rungs are laid out and the better fit is kept; a cube's grid is exact either way.
  CHECK((uni.steps.refine_rung == "bmatching" || uni.steps.refine_rung == "chord_classes"));
  if (uni.steps.refine_rung == "chord_classes") CHECK(!uni.steps.refine_fallback.empty());
  CHECK(uni.steps.quads == 11 * 25);  // 5 × 5 on each of the 11 sides (the shared one once)
  options.density.attractors.push_back({surface::Attractor::Kind::point, {0, 0, 0}, {}, 0.2, 0.05, 1.4});
  const pipeline::AssemblyResult graded = pipeline::mesh_assembly(test::oriented(poly), "t", options);
  CHECK(graded.steps.refine_rung == "bmatching");
  CHECK(graded.steps.refine_fallback == "");
  CHECK(graded.steps.bmatching.caps > 0);
  for (std::size_t r = 0; r < graded.final.regions.size(); ++r) {
    CHECK(compute_chords(region_surface(graded.final, r).mesh).self_intersecting() == 0);
  }
}

TEST_CASE("mesh_assembly: the Gmsh assemblies (after their collapses and §3.1) grade around an attractor") {
  pipeline::Options options;
  options.hex.enabled = false;
  options.density.type = pipeline::DensityType::uniform;
  options.density.size = 0.25;
  options.density.attractors.push_back({surface::Attractor::Kind::point, {1, 0, 0}, {}, 0.1, 0.03, 1.3});
  for (const std::string name : {"two_boxes", "three_boxes", "step_boxes", "cylinder_box"}) {
    CAPTURE(name);
    const std::string path = std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/assembly/" + name + ".msh";
    const io::LoadedModel model = io::load_model_file(name, path, {});
    REQUIRE(model.assembly.has_value());
    const pipeline::AssemblyResult r = pipeline::mesh_assembly(*model.assembly, path, options);
    CHECK(r.steps.refine_rung == "bmatching");
    CHECK(r.steps.refine_fallback == "");
    CHECK(r.steps.bmatching.max_points > 0);
    CHECK(r.steps.bmatching.min_points == 0);  // far from the attractor the edges stay whole
    CHECK(r.failed == 0);
    for (std::size_t k = 0; k < r.final.regions.size(); ++k) {
      const RegionSurface s = region_surface(r.final, k);
      CHECK(brute_self_crossing_chords(s.mesh) == 0);
      CHECK(!check_topology(s.mesh).not_3connected);
    }
  }
}
