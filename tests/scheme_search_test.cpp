#include <doctest/doctest.h>

#include <array>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "hex/complex.h"
#include "hex/elimination.h"
#include "hex/scheme.h"
#include "hex/scheme_search.h"
#include "io/job.h"
#include "io/model.h"
#include "pipeline/coarse_candidates.h"
#include "surface/cancel.h"
#include "surface/refine.h"
#include "test_meshes.h"

using namespace hexcycle;
using namespace hexcycle::hex;

namespace {

// Reference: does a perfect scheme exist? Breadth-first over the sets of eliminated chords
// reachable by feasible eliminations, each checked with the full reference check (the real
// contraction and a global topology check) instead of the local one. Chords are identified
// across states by the original quad each face copies. O(2^k · k · n).
bool scheme_exists_by_brute_force(const SurfaceMesh& surface) {
  const ChordSet original = compute_chords(surface);
  std::map<std::set<std::uint32_t>, ContractedSurface> level;
  {
    PeelSurface ps = make_peel_surface(surface);
    level[{}] = ContractedSurface{ps.mesh, ps.origin_face};
  }
  while (!level.empty()) {
    std::map<std::set<std::uint32_t>, ContractedSurface> next;
    for (const auto& [set, s] : level) {
      if (s.mesh.num_faces() == 6) return true;
      const ChordSet cs = compute_chords(s.mesh);
      if (cs.chords.size() <= 3) continue;
      for (const Chord& c : cs.chords) {
        if (!check_elimination_full(s.mesh, c, Side::left).feasible() &&
            !check_elimination_full(s.mesh, c, Side::right).feasible()) {
          continue;
        }
        std::set<std::uint32_t> child = set;
        child.insert(origin_chord(s.mesh, s.origin_face, original, c));
        if (next.count(child) == 0) next.emplace(std::move(child), contract_with_origins(s.mesh, s.origin_face, c));
      }
    }
    level = std::move(next);
  }
  return false;
}

// A closed quad surface whose chords self-intersect, made simple by §3.1: the radial graph of
// a randomly cut cube, cancelled.
SurfaceMesh cancelled_radial(unsigned seed) {
  const SurfaceMesh m = test::build(test::random_radial_sphere(1, seed));
  return surface::cancel_self_intersections(m).mesh;
}

SurfaceMesh no_scheme_mesh() {
  return io::load_model_file("no_scheme", std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/scheme/no_scheme.obj", {})
      .components.at(0)
      .mesh;
}

// Follows `scheme` with the geometric peel in external mode and checks the hex complex.
HexComplexStats build_with(const SurfaceMesh& m, const Scheme& scheme) {
  SchemeOptions o;
  o.mode = SchemeMode::external;
  o.combinatorial = false;
  const PeelResult r = peel(m, o, scheme, "test");
  CHECK(r.stats.backtracks == 0);
  return validate_hex_complex(r.mesh, m);
}

}  // namespace

TEST_CASE("combinatorial search finds schemes on boxes, the cubed sphere and the O-grid cylinder") {
  for (const PolyMesh& p :
       {box_surface(1, 1, 1), box_surface(1, 1, 2), box_surface(3, 2, 2), cubed_sphere(3), o_grid_cylinder(2, 2, 3)}) {
    const SurfaceMesh m = test::build(p);
    const SearchResult r = search_scheme(m, {}, std::nullopt);
    REQUIRE_MESSAGE(r.scheme, r.failure);
    CHECK(r.scheme->order.size() + 3 == compute_chords(m).chords.size());
    CHECK_FALSE(check_scheme(m, *r.scheme));
    CHECK(build_with(m, *r.scheme).euler == 1);
  }
}

TEST_CASE("combinatorial search on surfaces cancelled by §3.1 agrees with brute force and builds valid complexes") {
  int found = 0, brute = 0;
  for (unsigned seed : {0u, 1u, 2u, 3u, 6u, 7u, 10u}) {
    CAPTURE(seed);
    const SurfaceMesh m = cancelled_radial(seed);
    REQUIRE(compute_chords(m).self_intersecting() == 0);
    const SearchResult r = search_scheme(m, {}, std::nullopt);
    REQUIRE_MESSAGE(r.scheme, r.failure);
    ++found;
    CHECK_FALSE(check_scheme(m, *r.scheme));
    const HexComplexStats st = build_with(m, *r.scheme);
    CHECK(st.boundary_faces == m.num_faces());
    if (compute_chords(m).chords.size() <= 16) {
      CHECK(scheme_exists_by_brute_force(m));
      ++brute;
    }
  }
  CHECK(found == 7);
  CHECK(brute >= 4);  // the seeds with 14 and 16 chords
}

TEST_CASE("a surface without any feasible elimination: the search proves it and brute force agrees") {
  // A state met while peeling a cancelled Gmsh L-bracket: 54 quads, 8 simple chords, simple and
  // 3-connected, yet every chord's elimination breaks (ii) or (iii).
  const SurfaceMesh m = no_scheme_mesh();
  const ChordSet cs = compute_chords(m);
  REQUIRE(cs.chords.size() == 8);
  for (const Chord& c : cs.chords) {
    CHECK_FALSE(check_elimination_full(m, c, Side::left).feasible());
    CHECK_FALSE(check_elimination_full(m, c, Side::right).feasible());
  }
  const SearchResult r = search_scheme(m, {}, std::nullopt);
  CHECK_FALSE(r.scheme);
  CHECK(r.failure.find("every elimination order was tried") != std::string::npos);
  CHECK_FALSE(scheme_exists_by_brute_force(m));
  // peel reports the dead end with the combinatorial search's verdict.
  try {
    (void)peel(m, {}, std::nullopt, "dead");
    FAIL("peel should have failed");
  } catch (const MeshingError& e) {
    CHECK(std::string(e.what()).find("every elimination order was tried") != std::string::npos);
  }
}

TEST_CASE("check_scheme rejects infeasible, unknown, repeated and incomplete entries") {
  const SurfaceMesh m = cancelled_radial(1);
  const SearchResult r = search_scheme(m, {}, std::nullopt);
  REQUIRE(r.scheme);
  // An entry that cannot be eliminated: on the dead surface every chord is one.
  const SurfaceMesh dead = no_scheme_mesh();
  Scheme bad;
  bad.order.push_back(chord_ref(dead, compute_chords(dead).chords[0]));
  const auto why = check_scheme(dead, bad);
  REQUIRE(why);
  CHECK(why->find("entry 0") != std::string::npos);
  CHECK(why->find("cannot be eliminated") != std::string::npos);
  Scheme repeated = *r.scheme;
  repeated.order.insert(repeated.order.begin() + 1, repeated.order.front());
  REQUIRE(check_scheme(m, repeated));
  CHECK(check_scheme(m, repeated)->find("already eliminated") != std::string::npos);
  Scheme short_one = *r.scheme;
  short_one.order.pop_back();
  REQUIRE(check_scheme(m, short_one));
  CHECK(check_scheme(m, short_one)->find("quads remain") != std::string::npos);
  Scheme unknown;
  unknown.order.push_back({0, 0});
  CHECK(check_scheme(m, unknown)->find("not an edge") != std::string::npos);
}

TEST_CASE("hints order the search and a bad hint is rejected") {
  const SurfaceMesh m = test::build(box_surface(2, 2, 2));
  const ChordSet cs = compute_chords(m);
  Scheme hint;
  for (std::size_t k = cs.chords.size(); k-- > 0;) hint.order.push_back(chord_ref(m, cs.chords[k]));
  const SearchResult r = search_scheme(m, {}, hint);
  REQUIRE(r.scheme);
  // Hinted chords are tried in the hint's order: the scheme is a subsequence of the hint that
  // starts with its first entry (on a box a chord is blocked only once its parallel twin is gone).
  REQUIRE(!r.scheme->order.empty());
  CHECK(r.scheme->order.front() == hint.order.front());
  std::size_t at = 0;
  for (const ChordRef& ref : r.scheme->order) {
    while (at < hint.order.size() && !(hint.order[at] == ref)) ++at;
    CHECK(at < hint.order.size());
  }
  CHECK_FALSE(check_scheme(m, *r.scheme));
  Scheme bad;
  bad.order.push_back({0, 0});
  CHECK_THROWS_AS(search_scheme(m, {}, bad), std::invalid_argument);
}

// Refinement `which` (0..3) of the Lemma 5 tests and its coarse mesh: the cubed sphere (n = 2) at
// size 0.25, a graded box (point attractor), two cancelled random surfaces at size 0.15 (at 0.25
// the refinement model leaves every chord of seed 3 frozen).
std::pair<SurfaceMesh, surface::RefineResult> lemma5_refinement(int which) {
  surface::DensityField uniform = surface::DensityField::uniform(0.25);
  surface::DensityField graded = uniform;
  graded.size = 0.4;
  graded.attractors.push_back({surface::Attractor::Kind::point, {1, 1, 1}, {}, 0.3, 0.1, 1.3});
  SurfaceMesh coarse = which == 0   ? test::build(cubed_sphere(2))
                       : which == 1 ? test::build(box_surface(2, 2, 2, 2, 2, 2))
                                    : cancelled_radial(which == 2 ? 0u : 3u);
  surface::DensityField cancelled = uniform;
  cancelled.size = 0.15;
  surface::RefineResult rr = surface::refine(coarse, which == 1 ? graded : which == 0 ? uniform : cancelled);
  return {std::move(coarse), std::move(rr)};
}

TEST_CASE("Lemma 5: reversed insertion order completed by the coarse scheme is a perfect scheme of the refinement") {
  int checked = 0;
  for (int which = 0; which < 4; ++which) {
    CAPTURE(which);
    const auto [coarse, rr] = lemma5_refinement(which);
    REQUIRE(rr.mesh.num_faces() > coarse.num_faces());
    pipeline::CoarseSchemeReport report;
    const Scheme s = pipeline::lemma5_scheme(coarse, rr, {}, "lemma5", &report);
    CHECK(report.found);
    const auto why = check_scheme(rr.mesh, s);
    CHECK_MESSAGE(!why, why.value_or(""));
    if (!why) ++checked;
  }
  CHECK(checked == 4);
}

TEST_CASE("Lemma 5: peeling the inserted curves in reverse insertion order leaves exactly the coarse mesh") {
  // peel_prefix eliminates the refinement's curves only; every face of the surface left copies a
  // refined quad, which lies in one coarse quad (RefineResult::coarse_face). The claim of the
  // proof is that this is an isomorphism: one face left per coarse quad, neighbours to neighbours.
  for (int which = 0; which < 4; ++which) {
    CAPTURE(which);
    const auto [coarse, rr] = lemma5_refinement(which);
    // The search is off: the order's coarse part is the chords in id order, not a scheme.
    const Scheme s = pipeline::lemma5_scheme(coarse, rr, {0, 0, 0}, "lemma5", nullptr);
    REQUIRE(s.inserted > 0);
    const PrefixPeel pre = peel_prefix(rr.mesh, {}, s, s.inserted, "prefix");
    CHECK(pre.complex.steps.size() == s.inserted);
    const SurfaceMesh& rest = pre.rest.mesh;
    REQUIRE(rest.num_faces() == coarse.num_faces());
    CHECK(rest.num_vertices() == coarse.num_vertices());
    std::vector<std::uint32_t> image(rest.num_faces());
    std::vector<int> hit(coarse.num_faces(), 0);
    for (FaceId f : rest.faces()) {
      image[f.idx()] = rr.coarse_face[pre.rest.origin_face[f.idx()]].idx();
      ++hit[image[f.idx()]];
    }
    CHECK(std::count(hit.begin(), hit.end(), 1) == static_cast<long>(coarse.num_faces()));
    auto neighbours = [](const SurfaceMesh& m, FaceId f) {
      std::set<std::uint32_t> n;
      const HalfedgeId h0 = m.halfedge(f);
      HalfedgeId h = h0;
      do {
        n.insert(m.face(SurfaceMesh::twin(h)).idx());
        h = m.next(h);
      } while (h != h0);
      return n;
    };
    std::size_t kept = 0;
    for (FaceId f : rest.faces()) {
      std::set<std::uint32_t> mapped;
      for (std::uint32_t g : neighbours(rest, f)) mapped.insert(image[g]);
      if (mapped == neighbours(coarse, FaceId(image[f.idx()]))) ++kept;
    }
    CHECK(kept == rest.num_faces());
    // The sheets fill the shell between the refinement and the surface left: the faces in one hex
    // only are exactly the refined quads and the rest's quads (by their points).
    auto key = [](std::array<std::uint32_t, 4> q) {
      std::sort(q.begin(), q.end());
      return q;
    };
    std::map<std::array<std::uint32_t, 4>, int> in_hexes;
    for (const auto& hx : pre.complex.mesh.hexes) {
      for (const auto& f : kHexFaces) {
        ++in_hexes[key({hx[static_cast<std::size_t>(f[0])], hx[static_cast<std::size_t>(f[1])],
                        hx[static_cast<std::size_t>(f[2])], hx[static_cast<std::size_t>(f[3])]})];
      }
    }
    std::set<std::array<std::uint32_t, 4>> shell;
    for (const auto& [q, n] : in_hexes) {
      if (n == 1) shell.insert(q);
    }
    std::set<std::array<std::uint32_t, 4>> expected;
    auto add_quads = [&](const SurfaceMesh& m, const std::vector<std::uint32_t>& point) {
      for (FaceId f : m.faces()) {
        const std::vector<VertexId> fv = m.face_vertices(f);
        expected.insert(key({point[fv[0].idx()], point[fv[1].idx()], point[fv[2].idx()], point[fv[3].idx()]}));
      }
    };
    std::vector<std::uint32_t> same(rr.mesh.num_vertices());
    std::iota(same.begin(), same.end(), 0u);
    add_quads(rr.mesh, same);
    add_quads(rest, pre.rest.global);
    CHECK(shell == expected);
  }
}

TEST_CASE("peel_prefix: a bad prefix is refused") {
  const SurfaceMesh box = test::build(box_surface(2, 2, 2));
  const ChordSet cs = compute_chords(box);
  const Scheme twice{{chord_ref(box, cs.chords[0]), chord_ref(box, cs.chords[0])}, 2, {}, {}};
  CHECK_THROWS_WITH_AS(peel_prefix(box, {}, twice, 2, "box"), doctest::Contains("different chords"), std::invalid_argument);
  CHECK_THROWS_AS(peel_prefix(box, {}, twice, 3, "box"), std::invalid_argument);
  const Scheme one{{chord_ref(box, cs.chords[0])}, 1, {}, {}};
  const PrefixPeel p = peel_prefix(box, {}, one, 1, "box");
  CHECK(p.complex.steps.size() == 1);
  CHECK(p.rest.mesh.num_faces() == 16);  // a 2x2x1 box: one layer of the 2x2x2 box peeled
}

TEST_CASE("job key stages.hex.search_checks sets the combinatorial search budget") {
  const std::string head =
      R"({"components": [{"shape": {"type": "box", "cells": [1, 1, 1], "size": [1, 1, 1]}}], "stages": {"hex": )";
  const io::Job j = io::parse_job(head + R"({"search_checks": 5000}}})", "job.json");
  const HexOptions o = j.options.hex.mesh;
  CHECK(o.scheme.search.max_checks == 5000);
  CHECK(o.scheme.combinatorial);
  CHECK_FALSE(io::parse_job(head + R"({"search_checks": 0}}})", "job.json").options.hex.mesh.scheme.combinatorial);
  CHECK_THROWS_WITH_AS(io::parse_job(head + R"({"search_checks": -1}}})", "job.json"),
                       doctest::Contains("/stages/hex/search_checks"), JobError);
}

TEST_CASE("peel: after the plain geometric search fails, the lookahead retry and the combinatorial search follow") {
  // Seed 5 of the cancelled radial surfaces (216 quads): the plain geometric search runs out of
  // backtracks; the fallbacks find a scheme and the complex it builds is valid.
  const SurfaceMesh m = cancelled_radial(5);
  SchemeOptions plain;
  plain.lookahead_max_faces = 0;
  plain.combinatorial = false;
  CHECK_THROWS_AS(peel(m, plain, std::nullopt, "plain"), MeshingError);
  // Here the lookahead retry dead-ends too (the failure says so) and the combinatorial search
  // gives the order.
  SchemeOptions lookahead_only;
  lookahead_only.combinatorial = false;
  CHECK_THROWS_WITH_AS(peel(m, lookahead_only, std::nullopt, "lookahead"), doctest::Contains("with the lookahead"), MeshingError);
  const PeelResult r = peel(m, {}, std::nullopt, "all");
  CHECK_FALSE(r.stats.lookahead_used);
  CHECK(r.stats.combinatorial_used);
  CHECK(validate_hex_complex(r.mesh, m).euler == 1);
}

TEST_CASE("peel: the lookahead retry stops when its budget of feasibility checks is spent") {
  // Seed 5 again: with the full budget the retry ends at a dead end after its backtracks; with a
  // budget below what it spends, it stops at the budget, and the failure says so.
  const SurfaceMesh m = cancelled_radial(5);
  SchemeOptions o;
  o.combinatorial = false;
  std::string full;
  try {
    peel(m, o, std::nullopt, "full");
  } catch (const MeshingError& e) {
    full = e.why();
  }
  const std::size_t at = full.find("with the lookahead: ");
  REQUIRE(at != std::string::npos);
  CHECK(full.find("budget", at) == std::string::npos);
  // The retry's own count of checks, from its message "(B backtracks, N feasibility checks)".
  const std::size_t open = full.find(" backtracks, ", at), close = full.find(" feasibility checks)", at);
  REQUIRE(open != std::string::npos);
  REQUIRE(close != std::string::npos);
  const std::size_t spent = std::stoul(full.substr(open + 13, close - open - 13));
  CHECK(spent > 100);
  o.lookahead_max_checks = spent / 2;
  const std::string stopped =
      "with the lookahead: the lookahead's budget of " + std::to_string(spent / 2) + " feasibility checks is spent after ";
  CHECK_THROWS_WITH_AS(peel(m, o, std::nullopt, "half"), doctest::Contains(stopped.c_str()), MeshingError);
  // The budget is met exactly: the retry runs as without it.
  o.lookahead_max_checks = spent;
  const std::string same = full.substr(at);
  CHECK_THROWS_WITH_AS(peel(m, o, std::nullopt, "exact"), doctest::Contains(same.c_str()), MeshingError);
}

TEST_CASE("pinned corners: a sheet whose walk runs across a flat face is flagged and avoided") {
  // The middle ring of a 3x1x1 box: either side's sheet has corners (a; two points of a face of
  // A, b across the strip) that all lie in one flat box face: scaled Jacobian 0, fixed forever.
  const SurfaceMesh box = test::build(box_surface(3, 1, 1));
  const ChordSet cs = compute_chords(box);
  std::optional<ChordRef> middle;
  for (const Chord& c : cs.chords) {
    if (side_faces(box, c, Side::left).faces.size() == 5 && side_faces(box, c, Side::right).faces.size() == 5) {
      middle = chord_ref(box, c);
    }
  }
  REQUIRE(middle);
  SchemeOptions ext;
  ext.mode = SchemeMode::external;
  const PeelResult forced = peel(box, ext, Scheme{{*middle}, 0, {}, {}}, "forced");
  REQUIRE(!forced.steps.empty());
  CHECK(forced.steps.front().chord == *middle);
  CHECK(forced.steps.front().pinned);
  // Left to itself the search peels the caps first and never takes a pinned sheet.
  const PeelResult free_run = peel(box, {}, std::nullopt, "free");
  for (const SchemeStep& st : free_run.steps) CHECK_FALSE(st.pinned);
  CHECK(free_run.mesh.hexes.size() == 3);
}
