#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/assembly.h"
#include "core/chords.h"
#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "io/surface_io.h"
#include "surface/assembly_cancel.h"
#include "surface/cancel.h"
#include "test_meshes.h"

using namespace hexcycle;
using namespace hexcycle::surface;

namespace {

// ---------------------------------------------------------------- assemblies built here

// An axis-aligned box of lattice cells: [lo[a], hi[a]) per axis.
struct Box {
  std::array<int, 3> lo, hi;
};

// The unit squares on the surfaces of `boxes` (a square two boxes share is one), each kept or cut
// into two triangles: `cut(square index)` is 0 (kept), 1 (along corners 0-2) or 2 (along 1-3).
// Then every box's surface as the radial graph of these polygons (random_radial_sphere in
// test_meshes.h): one quad (v, centre of one polygon, w, centre of the other) per edge vw of the
// box. A quad of an edge inside a shared patch is the same for both boxes (an interface face); a
// quad at the rim of a shared patch is not, and the edges v-centre there are branching. Radial
// graphs of triangulations have many self-intersecting chords; where most squares are kept, few.
// Groups: box k is group k + 1, named "box<k+1>". With `plain`, box k's own lattice squares
// instead (chords all simple).
template <class Cut>
PolyMesh radial_boxes(const std::vector<Box>& boxes, Cut cut, const std::vector<char>& plain = {}) {
  PolyMesh soup;
  std::map<std::array<int, 3>, std::uint32_t> point_of;
  const auto point = [&](int x, int y, int z) {
    const auto [it, fresh] = point_of.try_emplace({x, y, z}, static_cast<std::uint32_t>(soup.points.size()));
    if (fresh) soup.points.push_back({static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)});
    return it->second;
  };
  std::map<std::array<int, 4>, std::uint32_t> square_of;    // (axis, at, u, w) -> square index
  std::vector<std::array<std::uint32_t, 4>> squares;        // corners in cyclic order
  std::vector<std::vector<std::uint32_t>> polygons;         // one or two per square
  std::vector<std::vector<std::uint32_t>> square_polygons;  // per square
  std::vector<std::uint32_t> centre;                        // point of each polygon's centre
  std::vector<std::vector<std::uint32_t>> box_squares(boxes.size());
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const Box& box = boxes[b];
    for (int a = 0; a < 3; ++a) {
      const int p = (a + 1) % 3, q = (a + 2) % 3;
      for (int at : {box.lo[static_cast<std::size_t>(a)], box.hi[static_cast<std::size_t>(a)]}) {
        for (int u = box.lo[static_cast<std::size_t>(p)]; u < box.hi[static_cast<std::size_t>(p)]; ++u) {
          for (int w = box.lo[static_cast<std::size_t>(q)]; w < box.hi[static_cast<std::size_t>(q)]; ++w) {
            const auto [it, fresh] = square_of.try_emplace({a, at, u, w}, static_cast<std::uint32_t>(squares.size()));
            if (fresh) {
              std::array<std::uint32_t, 4> c{};
              const int du[4] = {0, 1, 1, 0}, dw[4] = {0, 0, 1, 1};
              for (std::size_t k = 0; k < 4; ++k) {
                std::array<int, 3> xyz{};
                xyz[static_cast<std::size_t>(a)] = at;
                xyz[static_cast<std::size_t>(p)] = u + du[k];
                xyz[static_cast<std::size_t>(q)] = w + dw[k];
                c[k] = point(xyz[0], xyz[1], xyz[2]);
              }
              squares.push_back(c);
            }
            box_squares[b].push_back(it->second);
          }
        }
      }
    }
  }
  for (std::size_t s = 0; s < squares.size(); ++s) {
    const auto& c = squares[s];
    const int how = cut(s);
    const auto add = [&](std::vector<std::uint32_t> poly) {
      square_polygons.resize(s + 1);
      square_polygons[s].push_back(static_cast<std::uint32_t>(polygons.size()));
      Vec3 sum{0, 0, 0};
      for (std::uint32_t v : poly) sum = sum + soup.points[v];
      centre.push_back(static_cast<std::uint32_t>(soup.points.size()));
      soup.points.push_back(sum * (1.0 / static_cast<double>(poly.size())));
      polygons.push_back(std::move(poly));
    };
    if (how == 1) {
      add({c[0], c[1], c[2]});
      add({c[0], c[2], c[3]});
    } else if (how == 2) {
      add({c[0], c[1], c[3]});
      add({c[1], c[2], c[3]});
    } else {
      add({c[0], c[1], c[2], c[3]});
    }
  }
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const int group = static_cast<int>(b) + 1;
    soup.group_names.emplace_back(group, "box" + std::to_string(group));
    if (!plain.empty() && plain[b]) {
      for (std::uint32_t s : box_squares[b]) soup.add_face(squares[s], group);
      continue;
    }
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edge_polygons;
    for (std::uint32_t s : box_squares[b]) {
      for (std::uint32_t t : square_polygons[s]) {
        const auto& poly = polygons[t];
        for (std::size_t i = 0; i < poly.size(); ++i) {
          const std::uint32_t u = poly[i], v = poly[(i + 1) % poly.size()];
          edge_polygons[{std::min(u, v), std::max(u, v)}].push_back(t);
        }
      }
    }
    for (const auto& [e, ts] : edge_polygons) {
      REQUIRE(ts.size() == 2);
      soup.add_face({e.first, centre[ts[0]], e.second, centre[ts[1]]}, group);
    }
  }
  // Centres of polygons only plain boxes have are no points of the soup.
  std::vector<std::uint32_t> id(soup.points.size(), UINT32_MAX);
  for (std::uint32_t v : soup.face_verts) id[v] = 0;
  std::vector<Vec3> kept;
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (id[i] == 0) {
      id[i] = static_cast<std::uint32_t>(kept.size());
      kept.push_back(soup.points[i]);
    }
  }
  for (std::uint32_t& v : soup.face_verts) v = id[v];
  soup.points = std::move(kept);
  return soup;
}

// Each square cut with probability `cut` (then along either diagonal), from `seed`.
PolyMesh radial_boxes(const std::vector<Box>& boxes, unsigned seed, const std::vector<char>& plain = {}, double cut = 1) {
  std::mt19937 rng(seed);
  return radial_boxes(
      boxes,
      [&](std::size_t) {
        const bool c = std::uniform_real_distribution<double>(0, 1)(rng) < cut;
        return c ? 1 + static_cast<int>(rng() % 2) : 0;
      },
      plain);
}

Assembly assembly_of(const PolyMesh& soup) {
  check_poly_mesh(soup);
  std::optional<Assembly> a = assembly_from_groups(soup, "test");
  REQUIRE(a);
  orient_assembly(*a, true);
  return *a;
}

// A random partition of [0,X)×[0,Y)×[0,Z) into at most `parts` boxes by guillotine cuts at lattice
// planes: interfaces, T-junctions, edges in three or four faces.
std::vector<Box> guillotine(std::array<int, 3> size, int parts, std::mt19937& rng) {
  std::vector<Box> boxes{{{0, 0, 0}, size}};
  for (int attempt = 0; attempt < 8 * parts && static_cast<int>(boxes.size()) < parts; ++attempt) {
    const std::size_t b = rng() % boxes.size();
    const std::size_t a = rng() % 3;
    const int len = boxes[b].hi[a] - boxes[b].lo[a];
    if (len < 2) continue;
    const int cut = boxes[b].lo[a] + 1 + static_cast<int>(rng() % static_cast<unsigned>(len - 1));
    Box upper = boxes[b];
    upper.lo[a] = cut;
    boxes[b].hi[a] = cut;
    boxes.push_back(upper);
  }
  return boxes;
}

// ---------------------------------------------------------------- independent checks

// Region r of `a` as a half-edge mesh built here (faces reversed as the region uses them, in the
// region's order).
SurfaceMesh region_mesh(const Assembly& a, std::size_t r) {
  const AssemblyRegion& reg = a.regions[r];
  PolyMesh p;
  std::map<std::uint32_t, std::uint32_t> local;
  for (std::size_t i = 0; i < reg.faces.size(); ++i) {
    std::vector<std::uint32_t> v;
    for (std::uint32_t x : a.mesh.face(reg.faces[i])) {
      const auto [it, fresh] = local.try_emplace(x, static_cast<std::uint32_t>(p.points.size()));
      if (fresh) p.points.push_back(a.mesh.points[x]);
      v.push_back(it->second);
    }
    if (reg.reversed[i]) std::reverse(v.begin(), v.end());
    p.add_face(v);
  }
  return SurfaceMesh::from_poly(p);
}

struct CheckFigures {
  std::size_t untouched_chords = 0;   // chords of the split input that pass no template, found in the output
  std::size_t untouched_regions = 0;  // regions without a template: output == their split, chord for chord
};

// Everything cancel_assembly promises, recomputed here: each region a closed manifold sphere with
// simple chords (union-find, not compute_chords); both sides of every interface the same output
// faces (pieces of the same input face, reversed in exactly one region); the pieces of each input
// face 4 or 12 as its template says, its corners among them; and every chord of a region's split
// that passes no template still a chord of the output, quad for quad.
CheckFigures check_cancelled(const Assembly& in, const AssemblyCancelResult& r) {
  CheckFigures figures;
  const Assembly& out = r.assembly;
  REQUIRE(out.regions.size() == in.regions.size());
  REQUIRE(r.origin.size() == out.mesh.num_faces());
  REQUIRE(out.face_side.size() == out.mesh.num_faces());
  std::vector<char> templated(in.mesh.num_faces(), 0);
  for (std::uint32_t f : r.templated) templated[f] = 1;
  // Pieces per input face, in order.
  std::vector<std::vector<std::uint32_t>> pieces(in.mesh.num_faces());
  for (std::size_t f = 0; f < out.mesh.num_faces(); ++f) {
    const FaceOrigin& o = r.origin[f];
    CHECK(static_cast<std::size_t>(o.piece) == pieces[o.face.idx()].size() + (templated[o.face.idx()] ? 4 : 0));
    pieces[o.face.idx()].push_back(static_cast<std::uint32_t>(f));
    CHECK(out.face_side[f] == in.face_side[o.face.idx()]);
    CHECK(out.mesh.face_group[f] == in.mesh.face_group[o.face.idx()]);
  }
  for (std::size_t f = 0; f < in.mesh.num_faces(); ++f) {
    REQUIRE(pieces[f].size() == (templated[f] ? 12u : 4u));
    if (!templated[f]) {  // child k has corner k of its input face, and positions are kept
      for (std::size_t k = 0; k < 4; ++k) {
        const std::uint32_t v = out.mesh.face(pieces[f][k])[0];
        CHECK(v == in.mesh.face(f)[k]);
        CHECK(out.mesh.points[v] == in.mesh.points[in.mesh.face(f)[k]]);
      }
    }
  }
  // No face twice (as a point set).
  std::set<std::vector<std::uint32_t>> sets;
  for (std::size_t f = 0; f < out.mesh.num_faces(); ++f) {
    std::vector<std::uint32_t> s(out.mesh.face(f).begin(), out.mesh.face(f).end());
    std::sort(s.begin(), s.end());
    CHECK(sets.insert(s).second);
  }
  // Interfaces: every output face in the regions its sides name, reversed in exactly one of two.
  std::vector<std::vector<std::pair<std::size_t, char>>> uses(out.mesh.num_faces());
  for (std::size_t k = 0; k < out.regions.size(); ++k) {
    const AssemblyRegion& reg = out.regions[k];
    CHECK(reg.name == in.regions[k].name);
    CHECK(reg.tag == in.regions[k].tag);
    for (std::size_t i = 0; i < reg.faces.size(); ++i) uses[reg.faces[i]].push_back({k, reg.reversed[i]});
  }
  for (std::size_t f = 0; f < out.mesh.num_faces(); ++f) {
    const auto& side = out.face_side[f];
    if (side[1] < 0) {
      REQUIRE(uses[f].size() == 1);
      CHECK(uses[f][0].first == static_cast<std::size_t>(side[0]));
    } else {
      REQUIRE(uses[f].size() == 2);
      CHECK(uses[f][0].second != uses[f][1].second);
    }
  }
  // Regions.
  for (std::size_t k = 0; k < out.regions.size(); ++k) {
    CAPTURE(out.regions[k].name);
    const SurfaceMesh m = region_mesh(out, k);
    m.validate();
    CHECK(m.is_quad_mesh());
    CHECK(is_connected(m));
    const SurfaceMesh m_in = region_mesh(in, k);
    CHECK(m.euler_characteristic() == m_in.euler_characteristic());
    const test::ChordFacts facts = test::chord_facts_by_union_find(m);
    CHECK(facts.self_intersecting == 0);
    if (genus(m) == 0) CHECK(!find_3connectivity_violation(m));
    CHECK(!find_non_simple(m));
    // The region's split (split_quads of the input region) chord by chord, where no template is.
    const AssemblyRegion& reg = in.regions[k];
    const auto out_face = [&](std::size_t split_face) {  // split face 4i+c: child at corner c of region face i
      const std::size_t i = split_face / 4, c = split_face % 4;
      const std::uint32_t f = reg.faces[i];
      // region_mesh reverses the whole vertex list: corner c of a reversed face is stored corner 3 - c.
      return pieces[f][reg.reversed[i] ? 3 - c : c];
    };
    const ChordSet split = compute_chords(split_quads(m_in));
    const ChordSet got = compute_chords(m);
    std::set<std::vector<std::uint32_t>> got_sequences;
    for (const Chord& c : got.chords) {
      std::vector<std::uint32_t> seq;
      for (FaceId q : c.quads) seq.push_back(out.regions[k].faces[q.idx()]);
      got_sequences.insert(test::canonical_cycle(seq));
    }
    bool any_template = false;
    for (std::uint32_t f : reg.faces) any_template = any_template || templated[f];
    std::size_t untouched = 0;
    for (const Chord& c : split.chords) {
      std::vector<std::uint32_t> seq;
      bool touches = false;
      for (FaceId q : c.quads) {
        const std::uint32_t f = reg.faces[q.idx() / 4];
        if (templated[f]) {
          touches = true;
          break;
        }
        seq.push_back(out_face(q.idx()));
      }
      if (touches) continue;
      ++untouched;
      CHECK(got_sequences.count(test::canonical_cycle(seq)) == 1);
    }
    figures.untouched_chords += untouched;
    if (!any_template) {
      CHECK(untouched == split.chords.size());
      CHECK(got.chords.size() == split.chords.size());
      ++figures.untouched_regions;
    }
  }
  // The stats agree with what is here.
  CHECK(r.stats.quads_before == in.mesh.num_faces());
  CHECK(r.stats.quads_after == out.mesh.num_faces());
  CHECK(r.stats.templates == r.templated.size());
  REQUIRE(r.stats.regions.size() == in.regions.size());
  for (std::size_t k = 0; k < in.regions.size(); ++k) {
    CHECK(r.stats.regions[k].self_intersecting_before == test::chord_facts_by_union_find(region_mesh(in, k)).self_intersecting);
    CHECK(r.stats.regions[k].self_intersecting_after == 0);
    CHECK(r.stats.regions[k].quads_after == out.regions[k].faces.size());
  }
  return figures;
}

std::size_t self_intersecting(const Assembly& a, std::size_t r) { return compute_chords(region_mesh(a, r)).self_intersecting(); }

// A one-region assembly of a closed oriented quad soup.
Assembly single(const PolyMesh& p) {
  Assembly a;
  a.mesh = p;
  a.regions.resize(1);
  a.regions[0].name = "single";
  for (std::uint32_t f = 0; f < p.num_faces(); ++f) {
    a.regions[0].faces.push_back(f);
    a.regions[0].reversed.push_back(0);
    a.regions[0].source.push_back(f);
    a.face_side.push_back({0, -1});
  }
  return a;
}

}  // namespace

// ---------------------------------------------------------------- the lane tables of cancel.h

TEST_CASE("cancel_assembly: the lane tables of cancel.h are the lanes of split children and the template") {
  // One cube, face 0 templated, face 1 split: walk each lane from each block side through the
  // block's pieces and see where it leaves and which pieces it passes.
  Assembly a = single(box_surface(1, 1, 1));
  for (bool t : {false, true}) {
    std::vector<char> templated(a.mesh.num_faces(), 0);
    templated[0] = t ? 1 : 0;
    const AssemblyCancelResult r = apply_templates(a, templated);
    const RegionSurface s = region_surface(r.assembly, 0);
    const SurfaceMesh& m = s.mesh;
    // o_0..o_7 of block 0 from its pieces.
    std::array<VertexId, 8> o{};
    std::vector<FaceId> block;
    for (FaceId f : m.faces()) {
      if (r.origin[s.face[f.idx()]].face.idx() == 0) block.push_back(f);
    }
    REQUIRE(block.size() == (t ? 12u : 4u));
    for (std::size_t k = 0; k < (t ? 8u : 4u); ++k) {
      const std::vector<VertexId> fv = m.face_vertices(block[k]);
      if (t) {
        o[k] = fv[0];
      } else {
        o[2 * k] = fv[0];
        o[2 * k + 1] = fv[1];
      }
    }
    const auto in_block = [&](FaceId f) { return std::find(block.begin(), block.end(), f) != block.end(); };
    const auto side_of = [&](HalfedgeId h) {
      for (std::size_t k = 0; k < 8; ++k) {
        if ((m.from(h) == o[k] && m.to(h) == o[(k + 1) % 8]) || (m.to(h) == o[k] && m.from(h) == o[(k + 1) % 8])) return k;
      }
      return std::size_t{99};
    };
    std::array<std::set<std::size_t>, 8> passed;  // per entry port: the pieces its lane passes
    for (std::size_t k = 0; k < 8; ++k) {
      HalfedgeId h;
      for (FaceId f : block) {
        for (HalfedgeId g = m.halfedge(f), e = g;;) {
          if (side_of(g) == k) h = g;
          g = m.next(g);
          if (g == e) break;
        }
      }
      REQUIRE(h.valid());
      for (int guard = 0; in_block(m.face(h)) && guard < 20; ++guard) {
        passed[k].insert(static_cast<std::size_t>(std::find(block.begin(), block.end(), m.face(h)) - block.begin()));
        h = SurfaceMesh::twin(m.next(m.next(h)));
      }
      const std::size_t exit = side_of(h);
      CHECK(exit == (t ? kTemplateLane : kSplitLane)[k]);
    }
    // Each crossing piece is passed by exactly the two lanes the crossing table names.
    const auto& crossing = t ? kTemplateCrossing : kSplitCrossing;
    for (std::size_t j = 0; j < 4; ++j) {
      const std::size_t piece = t ? 8 + j : j;  // block index of inner piece 12+j is 8+j
      std::set<std::size_t> lanes;              // by their smaller port
      for (std::size_t k = 0; k < 8; ++k) {
        if (passed[k].count(piece)) lanes.insert(std::min<std::size_t>(k, (t ? kTemplateLane : kSplitLane)[k]));
      }
      const auto lane_of = [&](std::size_t p) { return std::min<std::size_t>(p, (t ? kTemplateLane : kSplitLane)[p]); };
      CHECK(lanes == std::set<std::size_t>{lane_of(crossing[j][0]), lane_of(crossing[j][1])});
    }
  }
}

// ---------------------------------------------------------------- cancel_assembly

TEST_CASE("cancel_assembly: an assembly without self-intersecting chords is returned unchanged, or only split") {
  const Assembly a = assembly_of(radial_boxes({{{0, 0, 0}, {2, 1, 1}}, {{2, 0, 0}, {3, 1, 1}}}, 1u, {1, 1}));
  REQUIRE(a.interface_faces() == 1);
  const AssemblyCancelResult r = cancel_assembly(a);
  CHECK(!r.stats.split);
  CHECK(r.assembly.mesh.face_verts == a.mesh.face_verts);
  CHECK(r.assembly.mesh.points == a.mesh.points);
  CHECK(r.templated.empty());
  AssemblyCancelOptions o;
  o.always_split = true;
  const AssemblyCancelResult s = cancel_assembly(a, o);
  CHECK(s.stats.split);
  CHECK(s.assembly.mesh.num_faces() == 4 * a.mesh.num_faces());
  CHECK(s.assembly.interface_faces() == 4);
  CHECK(check_cancelled(a, s).untouched_regions == 2);
}

TEST_CASE("cancel_assembly: one region is what cancel_self_intersections makes of it") {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const SurfaceMesh m = test::build(test::random_radial_sphere(2 + static_cast<int>(seed % 2), seed));
    if (find_3connectivity_violation(m) || compute_chords(m).self_intersecting() == 0) continue;
    CAPTURE(seed);
    const Assembly a = single(m.to_poly());
    const AssemblyCancelResult r = cancel_assembly(a);
    const CancelResult c = cancel_self_intersections(m);
    CHECK(r.stats.rounds == 0);
    CHECK(r.templated.size() == c.stats.crossings_cancelled);
    CHECK(r.assembly.mesh.num_faces() == c.mesh.num_faces());
    // The same pieces of the same faces, in the same order.
    REQUIRE(r.origin.size() == c.origin.size());
    for (std::size_t f = 0; f < r.origin.size(); ++f) {
      CHECK(r.origin[f].face == c.origin[f].face);
      CHECK(r.origin[f].piece == c.origin[f].piece);
    }
    std::multiset<std::size_t> mine, theirs;
    for (const Chord& ch : compute_chords(region_mesh(r.assembly, 0)).chords) mine.insert(ch.length());
    for (const Chord& ch : compute_chords(c.mesh).chords) theirs.insert(ch.length());
    CHECK(mine == theirs);
    check_cancelled(a, r);
  }
}

TEST_CASE("cancel_assembly: every pattern of diagonals on two unit cubes sharing a face (brute force)") {
  // 11 squares, 2^11 triangulations, each a two-region radial assembly of 34 faces.
  const std::vector<Box> boxes{{{0, 0, 0}, {1, 1, 1}}, {{1, 0, 0}, {2, 1, 1}}};
  std::size_t cases = 0, cancelled = 0, closure_needed = 0, naive_broken = 0, templates = 0, max_rounds = 0;
  for (unsigned pattern = 0; pattern < (1u << 11); ++pattern) {
    const Assembly a = assembly_of(radial_boxes(boxes, [&](std::size_t s) { return 1 + static_cast<int>((pattern >> s) & 1u); }));
    CAPTURE(pattern);
    ++cases;
    const AssemblyCancelResult r = cancel_assembly(a);
    if (!r.stats.split) {
      for (std::size_t k = 0; k < a.regions.size(); ++k) CHECK(self_intersecting(a, k) == 0);
      continue;
    }
    ++cancelled;
    check_cancelled(a, r);
    templates += r.templated.size();
    max_rounds = std::max(max_rounds, r.stats.rounds);
    if (r.stats.rounds > 0) ++closure_needed;
    // The naive way: the templates at the self-crossing quads only.
    std::vector<char> initial(a.mesh.num_faces(), 0);
    for (std::size_t k = 0; k < a.regions.size(); ++k) {
      const RegionSurface s = region_surface(a, k);
      for (const Chord& c : compute_chords(s.mesh).chords)
        for (FaceId f : c.self_crossing_quads) initial[s.face[f.idx()]] = 1;
    }
    const Assembly naive = apply_templates(a, initial).assembly;
    bool broken = false;
    for (std::size_t k = 0; k < a.regions.size(); ++k) broken = broken || self_intersecting(naive, k) > 0;
    CHECK(broken == (r.stats.rounds > 0));  // the closure adds templates exactly when the naive way fails
    naive_broken += broken ? 1 : 0;
  }
  MESSAGE("two unit cubes: " << cases << " patterns, " << cancelled << " with self-intersections, " << naive_broken
                             << " where the naive templates break a region, " << closure_needed << " needing the closure, "
                             << templates << " templates in all, at most " << max_rounds << " rounds");
  CHECK(cancelled > 0);
  CHECK(closure_needed > 0);
}

TEST_CASE("cancel_assembly: the naive templates make a new self-intersection in the other region; the closure removes it") {
  // The first seed on two boxes where a region without self-intersecting chords gets one from the
  // templates of the other region's self-crossings.
  bool found = false;
  for (unsigned seed = 1; seed <= 400 && !found; ++seed) {
    const Assembly a = assembly_of(radial_boxes({{{0, 0, 0}, {2, 2, 1}}, {{0, 0, 1}, {2, 2, 2}}}, seed, {}, 0.3));
    std::vector<std::size_t> before(a.regions.size());
    for (std::size_t k = 0; k < a.regions.size(); ++k) before[k] = self_intersecting(a, k);
    const std::size_t clean = before[0] == 0 ? 0 : before[1] == 0 ? 1 : 2;
    if (clean == 2 || before[1 - clean] == 0) continue;
    std::vector<char> initial(a.mesh.num_faces(), 0);
    const RegionSurface s = region_surface(a, 1 - clean);
    for (const Chord& c : compute_chords(s.mesh).chords)
      for (FaceId f : c.self_crossing_quads) initial[s.face[f.idx()]] = 1;
    const Assembly naive = apply_templates(a, initial).assembly;
    if (self_intersecting(naive, clean) == 0) continue;
    found = true;
    CAPTURE(seed);
    CHECK(self_intersecting(naive, 1 - clean) == 0);  // the templated region itself is fine
    const AssemblyCancelResult r = cancel_assembly(a);
    CHECK(r.stats.rounds > 0);
    CHECK(r.templated.size() > static_cast<std::size_t>(std::count(initial.begin(), initial.end(), 1)));
    CHECK(r.stats.regions[clean].self_intersecting_before == 0);
    CHECK(r.stats.regions[clean].templates > 0);
    check_cancelled(a, r);
    MESSAGE("seed " << seed << ": region '" << a.regions[clean].name << "' (no self-intersecting chord) gets "
                    << self_intersecting(naive, clean) << " from the naive templates; the closure: " << r.stats.templates_initial
                    << " + " << r.templated.size() - r.stats.templates_initial << " templates in " << r.stats.rounds
                    << " rounds, " << r.stats.quads_before << " -> " << r.stats.quads_after << " quads");
  }
  CHECK(found);
}

TEST_CASE("cancel_assembly: random guillotine partitions of a box (many regions, T-junctions, edges in 3-4 faces)") {
  // Every square cut (dense self-intersections), or few (sparse ones, where the closure matters most).
  for (double cut : {0.15, 0.4, 1.0}) {
    std::size_t runs = 0, closure_needed = 0, templates = 0, initial = 0, max_rounds = 0, regions = 0;
    std::size_t quads_before = 0, quads_after = 0, untouched_chords = 0, untouched_regions = 0;
    for (unsigned seed = 1; seed <= 30; ++seed) {
      std::mt19937 rng(seed);
      const std::array<int, 3> size{2 + static_cast<int>(rng() % 3), 2 + static_cast<int>(rng() % 2),
                                    1 + static_cast<int>(rng() % 2)};
      const std::vector<Box> boxes = guillotine(size, 2 + static_cast<int>(rng() % 4), rng);
      if (boxes.size() < 2) continue;
      const Assembly a = assembly_of(radial_boxes(boxes, seed * 7919u, {}, cut));
      CAPTURE(cut);
      CAPTURE(seed);
      const AssemblyCancelResult r = cancel_assembly(a);
      ++runs;
      regions += a.regions.size();
      if (!r.stats.split) continue;
      const CheckFigures fig = check_cancelled(a, r);
      untouched_regions += fig.untouched_regions;
      untouched_chords += fig.untouched_chords;
      templates += r.templated.size();
      initial += r.stats.templates_initial;
      max_rounds = std::max(max_rounds, r.stats.rounds);
      closure_needed += r.stats.rounds > 0 ? 1 : 0;
      quads_before += r.stats.quads_before;
      quads_after += r.stats.quads_after;
    }
    MESSAGE("guillotine partitions, squares cut "
            << cut << ": " << runs << " assemblies, " << regions << " regions, " << quads_before << " -> " << quads_after
            << " quads, " << initial << " self-crossing quads + " << templates - initial << " by the closure = " << templates
            << " templates, " << closure_needed << " needing the closure, at most " << max_rounds << " rounds, "
            << untouched_regions << " regions without a template, " << untouched_chords << " chords away from templates kept");
    CHECK(closure_needed > 0);
  }
}

TEST_CASE("cancel_assembly: three boxes around an edge in four faces, and a stack of four") {
  const std::vector<std::vector<Box>> cases{
      {{{0, 0, 0}, {1, 1, 1}}, {{1, 0, 0}, {2, 1, 1}}, {{0, 1, 0}, {1, 2, 1}}},
      {{{0, 0, 0}, {2, 2, 1}}, {{2, 0, 0}, {4, 2, 1}}, {{0, 2, 0}, {2, 4, 1}}},
      {{{0, 0, 0}, {2, 2, 1}}, {{0, 0, 1}, {2, 2, 2}}, {{0, 0, 2}, {2, 2, 3}}, {{0, 0, 3}, {2, 2, 4}}},
      {{{0, 0, 0}, {2, 2, 2}}, {{2, 0, 0}, {3, 1, 1}}},  // a step: part of a face shared
  };
  for (std::size_t c = 0; c < cases.size(); ++c) {
    std::size_t templates = 0, rounds = 0, max_added = 0;
    for (unsigned seed = 1; seed <= 25; ++seed) {
      CAPTURE(c);
      CAPTURE(seed);
      const Assembly a = assembly_of(radial_boxes(cases[c], seed));
      const AssemblyCancelResult r = cancel_assembly(a);
      if (!r.stats.split) continue;
      check_cancelled(a, r);
      templates += r.templated.size();
      rounds = std::max(rounds, r.stats.rounds);
      for (std::size_t n : r.stats.added) max_added = std::max(max_added, n);
    }
    MESSAGE("case " << c << ": " << templates << " templates over 25 seeds, at most " << rounds << " rounds, at most "
                    << max_added << " added in one round");
  }
}

TEST_CASE("cancel_assembly: a region kept away from every template is only split") {
  // Two radial boxes sharing a face, and two plain boxes sharing a face that touch them only along
  // an edge: the plain ones have simple chords and no template, so their output is their split.
  const std::vector<Box> boxes{{{0, 0, 0}, {1, 1, 1}}, {{1, 0, 0}, {2, 1, 1}}, {{2, 1, 0}, {3, 2, 1}}, {{3, 1, 0}, {4, 2, 1}}};
  std::size_t checked = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    const Assembly a = assembly_of(radial_boxes(boxes, seed, {0, 0, 1, 1}));
    const AssemblyCancelResult r = cancel_assembly(a);
    if (!r.stats.split) continue;
    CHECK(r.stats.regions[2].templates == 0);
    CHECK(r.stats.regions[3].templates == 0);
    checked += check_cancelled(a, r).untouched_regions >= 2 ? 1 : 0;
  }
  CHECK(checked > 0);
}

TEST_CASE(
    "cancel_assembly: two chords crossing once (a torus region) cannot be parted; the error names the region and the quad") {
  // Region 0: a radial sphere with a self-crossing quad f0. Region 1: a 4×4 grid torus one of whose
  // quads is f0 (used reversed): its two chords through f0 cross there only, so the template that
  // region 0 needs joins them for good.
  SurfaceMesh sphere;
  FaceId f0;
  for (unsigned seed = 1;; ++seed) {
    sphere = test::build(test::random_radial_sphere(2, seed));
    const ChordSet c = compute_chords(sphere);
    if (c.self_intersecting() == 0 || find_3connectivity_violation(sphere)) continue;
    for (const Chord& ch : c.chords)
      if (!ch.simple()) f0 = ch.self_crossing_quads.front();
    break;
  }
  Assembly a = single(sphere.to_poly());
  a.regions[0].name = "sphere";
  a.face_side[f0.idx()][1] = 1;
  const auto corners = a.mesh.face(f0.idx());
  const std::array<std::uint32_t, 4> q{corners[0], corners[1], corners[2], corners[3]};
  const int n = 4;
  std::vector<std::uint32_t> id(n * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const std::size_t v = static_cast<std::size_t>(j * n + i);
      if (i < 2 && j < 2) {  // (0,0) (1,0) (1,1) (0,1) are f0's corners
        id[v] = q[static_cast<std::size_t>(j == 0 ? i : 3 - i)];
      } else {
        id[v] = static_cast<std::uint32_t>(a.mesh.points.size());
        a.mesh.points.push_back({10.0 + i, static_cast<double>(j), 0});
      }
    }
  }
  AssemblyRegion torus;
  torus.name = "torus";
  torus.tag = 2;
  a.regions[0].tag = 1;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const auto v = [&](int x, int y) { return id[static_cast<std::size_t>((y % n) * n + (x % n))]; };
      if (i == 0 && j == 0) {  // f0, reversed: the torus runs (0,0) (0,1) (1,1) (1,0)
        torus.faces.push_back(f0.idx());
        torus.reversed.push_back(1);
        continue;
      }
      torus.faces.push_back(static_cast<std::uint32_t>(a.mesh.num_faces()));
      torus.reversed.push_back(0);
      a.mesh.add_face({v(i, j), v(i, j + 1), v(i + 1, j + 1), v(i + 1, j)});
      a.face_side.push_back({1, -1});
    }
  }
  std::vector<std::size_t> order(torus.faces.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return torus.faces[x] < torus.faces[y]; });
  AssemblyRegion sorted = torus;
  for (std::size_t k = 0; k < order.size(); ++k) {
    sorted.faces[k] = torus.faces[order[k]];
    sorted.reversed[k] = torus.reversed[order[k]];
  }
  sorted.source = sorted.faces;
  a.regions.push_back(sorted);
  REQUIRE(genus(region_surface(a, 1).mesh) == 1);
  REQUIRE(self_intersecting(a, 1) == 0);
  try {
    (void)cancel_assembly(a);
    FAIL("no MeshingError");
  } catch (const MeshingError& e) {
    CHECK(e.component() == "torus");
    CHECK(e.stage() == Stage::cancel);
    CHECK(std::string(e.what()).find("face " + std::to_string(f0.idx())) != std::string::npos);
    MESSAGE(std::string(e.what()));
  }
  // Completed: the torus gets the template on every face, its chords run around its vertices.
  AssemblyCancelOptions o;
  o.complete_stalled = true;
  const AssemblyCancelResult r = cancel_assembly(a, o);
  CHECK(r.stats.completed_regions == 1);
  CHECK(r.stats.regions[1].templates == static_cast<std::size_t>(n * n));
  check_cancelled(a, r);
  MESSAGE("completed: " << r.stats.templates << " templates, " << r.stats.quads_before << " -> " << r.stats.quads_after
                        << " quads");
}

TEST_CASE("cancel_assembly: the template on every face leaves chords around the vertices only, on any genus") {
  // With every block templated, each lane turns around one corner in every block (kTemplateLane:
  // port 2j, the half of side j away from corner j+1, to port 2j+3, the half of side j+1 away from
  // it), and the block across an edge turns around the same vertex: each chord is a loop around
  // one vertex, passing its faces once (four quads of each), or a template's ring. So S = all faces
  // is always simple.
  std::vector<Assembly> cases;
  cases.push_back(assembly_of(radial_boxes({{{0, 0, 0}, {2, 1, 1}}, {{2, 0, 0}, {3, 1, 1}}, {{0, 1, 0}, {1, 2, 1}}}, 4u)));
  {
    // A 5×3 grid torus, one region.
    PolyMesh t;
    const int nx = 5, ny = 3;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) t.points.push_back({static_cast<double>(i), static_cast<double>(j), 0});
    const auto v = [&](int i, int j) { return static_cast<std::uint32_t>((j % ny) * nx + (i % nx)); };
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) t.add_face({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
    cases.push_back(single(t));
  }
  for (const Assembly& a : cases) {
    const AssemblyCancelResult r = apply_templates(a, std::vector<char>(a.mesh.num_faces(), 1));
    for (std::size_t k = 0; k < a.regions.size(); ++k) {
      const SurfaceMesh in = region_mesh(a, k), out = region_mesh(r.assembly, k);
      std::multiset<std::size_t> want, got;
      for (VertexId v : in.vertices()) want.insert(4 * in.degree(v));  // ring, two inner quads, ring per block
      for (std::size_t f = 0; f < in.num_faces(); ++f) want.insert(8);
      const ChordSet c = compute_chords(out);
      for (const Chord& ch : c.chords) got.insert(ch.length());
      CHECK(c.self_intersecting() == 0);
      CHECK(got == want);
    }
  }
}

TEST_CASE("cancel_assembly: bad input is named") {
  PolyMesh soup = radial_boxes({{{0, 0, 0}, {1, 1, 1}}, {{1, 0, 0}, {2, 1, 1}}}, 3u);
  Assembly a = assembly_of(soup);
  Assembly tri = a;
  tri.mesh.face_verts.pop_back();  // the last face loses its last corner
  tri.mesh.face_start.back() -= 1;
  CHECK_THROWS_AS(cancel_assembly(tri), MeshingError);
  // radial_of_polygon(3) is not 3-connected.
  Assembly radial = single(test::radial_of_polygon(3));
  CHECK_THROWS_AS(cancel_assembly(radial), MeshingError);
  AssemblyCancelOptions o;
  o.require_3connected = false;
  const AssemblyCancelResult r = cancel_assembly(radial, o);
  CHECK(r.templated.size() == 3);
  CHECK(self_intersecting(r.assembly, 0) == 0);
}

TEST_CASE("cancel_assembly: the Gmsh assemblies of tests/data/assembly") {
  const std::filesystem::path dir = std::filesystem::path(HEXCYCLE_SOURCE_DIR) / "tests/data/assembly";
  std::vector<std::string> files;
  if (std::filesystem::is_directory(dir)) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() == ".msh") files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) MESSAGE("no .msh files in " << dir.string() << " yet");
  for (const std::string& file : files) {
    CAPTURE(file);
    const PolyMesh poly = io::read_surface(file);
    std::optional<Assembly> a = assembly_from_groups(poly, std::filesystem::path(file).stem().string());
    REQUIRE(a);
    orient_assembly(*a, true);
    const AssemblyCancelResult r = cancel_assembly(*a);
    std::size_t before = 0;
    for (const RegionCancelStats& s : r.stats.regions) before += s.self_intersecting_before;
    if (r.stats.split) check_cancelled(*a, r);
    MESSAGE(std::filesystem::path(file).filename().string()
            << ": " << a->regions.size() << " regions, " << a->interface_faces() << " interface faces, " << before
            << " self-intersecting chords; " << r.stats.templates_initial << " + "
            << r.stats.templates - r.stats.templates_initial << " templates in " << r.stats.rounds << " rounds, "
            << r.stats.quads_before << " -> " << r.stats.quads_after << " quads");
  }
}

TEST_CASE("cancel_assembly: timing on a large partition" * doctest::skip()) {
  std::mt19937 rng(5);
  const std::vector<Box> boxes = guillotine({16, 16, 8}, 40, rng);
  const Assembly a = assembly_of(radial_boxes(boxes, 11u));
  const auto t0 = std::chrono::steady_clock::now();
  const AssemblyCancelResult r = cancel_assembly(a);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE(boxes.size() << " boxes, " << r.stats.quads_before << " -> " << r.stats.quads_after << " quads, "
                       << r.stats.templates_initial << " + " << r.stats.templates - r.stats.templates_initial << " templates, "
                       << r.stats.rounds << " rounds, " << s << " s");
}

TEST_CASE("cancel_assembly: a long sweep for stalls on genus-0 regions" * doctest::skip()) {
  std::size_t runs = 0, stalls = 0, max_rounds = 0;
  for (unsigned seed = 1; seed <= 6000; ++seed) {
    std::mt19937 rng(seed);
    const std::array<int, 3> size{1 + static_cast<int>(rng() % 4), 1 + static_cast<int>(rng() % 4),
                                  1 + static_cast<int>(rng() % 3)};
    const std::vector<Box> boxes = guillotine(size, 2 + static_cast<int>(rng() % 6), rng);
    if (boxes.size() < 2) continue;
    const double cut = seed % 4 == 0 ? 1.0 : 0.05 + 0.1 * (seed % 4);
    const Assembly a = assembly_of(radial_boxes(boxes, seed * 31u, {}, cut));
    ++runs;
    try {
      const AssemblyCancelResult r = cancel_assembly(a);
      max_rounds = std::max(max_rounds, r.stats.rounds);
    } catch (const MeshingError& e) {
      ++stalls;
      MESSAGE(seed << ": " << std::string(e.what()));
    }
  }
  // Three unit cubes around an edge, every pattern of diagonals on their 16 squares.
  const std::vector<Box> l{{{0, 0, 0}, {1, 1, 1}}, {{1, 0, 0}, {2, 1, 1}}, {{0, 1, 0}, {1, 2, 1}}};
  for (unsigned pattern = 0; pattern < (1u << 16); ++pattern) {
    const Assembly a = assembly_of(radial_boxes(l, [&](std::size_t s) { return 1 + static_cast<int>((pattern >> s) & 1u); }));
    ++runs;
    try {
      const AssemblyCancelResult r = cancel_assembly(a);
      max_rounds = std::max(max_rounds, r.stats.rounds);
    } catch (const MeshingError& e) {
      ++stalls;
      MESSAGE(pattern << ": " << std::string(e.what()));
    }
  }
  MESSAGE(runs << " assemblies, " << stalls << " stalls, at most " << max_rounds << " rounds");
  CHECK(stalls == 0);
}

TEST_CASE("cancel_assembly: the closure from any set of templates on a sphere ends simple (no stall)") {
  std::vector<PolyMesh> spheres{box_surface(3, 2, 2), box_surface(4, 4, 1), cubed_sphere(3), cubed_sphere(5),
                                o_grid_cylinder(4, 2, 3)};
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const SurfaceMesh m = test::build(test::random_radial_sphere(2 + static_cast<int>(seed % 3), seed));
    CancelOptions o;
    o.require_3connected = false;
    spheres.push_back(cancel_self_intersections(m, o).mesh.to_poly());
  }
  for (const char* part : {"boss", "notch", "lblock", "chamfer", "ball"}) {
    const SurfaceMesh m =
        test::build(test::read_test_obj(std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/" + part + "_quad.obj"));
    spheres.push_back(cancel_self_intersections(m).mesh.to_poly());
  }
  std::size_t runs = 0, stalls = 0, max_rounds = 0;
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const Assembly a = single(test::build(spheres[k]).to_poly());
    REQUIRE(self_intersecting(a, 0) == 0);
    std::mt19937 rng(static_cast<unsigned>(k));
    for (double p : {0.002, 0.01, 0.05, 0.2, 0.5}) {
      for (int trial = 0; trial < (a.mesh.num_faces() > 3000 ? 5 : 60); ++trial) {
        std::vector<char> t(a.mesh.num_faces(), 0);
        for (char& x : t) x = std::uniform_real_distribution<double>(0, 1)(rng) < p ? 1 : 0;
        const TemplateClosure c = close_templates(a, t);
        ++runs;
        max_rounds = std::max(max_rounds, c.added.size());
        if (c.stalled_region >= 0) {
          ++stalls;
          if (stalls < 5) MESSAGE("sphere " << k << " p " << p << ": stall at face " << c.stalled_face);
        }
      }
    }
  }
  MESSAGE(runs << " closures, " << stalls << " stalls, at most " << max_rounds << " rounds");
  CHECK(stalls == 0);
}
