#pragma once
// Small meshes built by hand for the tests.
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/poly_mesh.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"

namespace hexcycle::test {

// A cyclic sequence in canonical form: its smallest rotation in either direction.
inline std::vector<std::uint32_t> canonical_cycle(std::vector<std::uint32_t> seq) {
  std::vector<std::uint32_t> best;
  for (int dir = 0; dir < 2; ++dir) {
    for (std::size_t s = 0; s < seq.size(); ++s) {
      std::vector<std::uint32_t> rot(seq.begin() + static_cast<long>(s), seq.end());
      rot.insert(rot.end(), seq.begin(), seq.begin() + static_cast<long>(s));
      if (best.empty() || rot < best) best = rot;
    }
    std::reverse(seq.begin(), seq.end());
  }
  return best;
}

// The test data are plain OBJ files ("v x y z", "f a b c [d]"), read without the io library so
// that tests of the lower modules need not link it. Throws std::runtime_error if the file is missing.
inline PolyMesh read_test_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in.good()) throw std::runtime_error("cannot open test data " + path);
  PolyMesh p;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vec3 v;
      ls >> v.x >> v.y >> v.z;
      p.points.push_back(v);
    } else if (tag == "f") {
      std::vector<std::uint32_t> f;
      std::uint32_t i = 0;
      while (ls >> i) f.push_back(i - 1);
      p.add_face(f);
    }
  }
  return p;
}

// Each quad of `p` cut into two triangles along its diagonal v0-v2, or with `alternate` along
// v0-v2 and v1-v3 in turn; groups kept. O(faces).
inline PolyMesh cut_quads(const PolyMesh& p, bool alternate = false) {
  PolyMesh t;
  t.points = p.points;
  for (std::size_t f = 0; f < p.num_faces(); ++f) {
    const auto v = p.face(f);
    if (alternate && f % 2 == 1) {
      t.add_face({v[0], v[1], v[3]}, p.face_group[f]);
      t.add_face({v[1], v[2], v[3]}, p.face_group[f]);
    } else {
      t.add_face({v[0], v[1], v[2]}, p.face_group[f]);
      t.add_face({v[0], v[2], v[3]}, p.face_group[f]);
    }
  }
  return t;
}

// A checked half-edge mesh of a soup: checks it, orients it outward, builds and validates.
inline SurfaceMesh build(PolyMesh p) {
  check_poly_mesh(p);
  orient_outward(p);
  SurfaceMesh m = SurfaceMesh::from_poly(p);
  m.validate();
  return m;
}

// The radial graph of an n-gon drawn on the sphere: n equator vertices, both poles, one quad
// per polygon edge (v_i, S, v_{i+1}, N). For odd n its single chord passes every quad twice.
inline PolyMesh radial_of_polygon(int n) {
  PolyMesh m;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    m.points.push_back({std::cos(t), std::sin(t), 0});
  }
  const std::uint32_t north = static_cast<std::uint32_t>(n), south = north + 1;
  m.points.push_back({0, 0, 1});
  m.points.push_back({0, 0, -1});
  for (int i = 0; i < n; ++i) {
    const auto a = static_cast<std::uint32_t>(i), b = static_cast<std::uint32_t>((i + 1) % n);
    m.add_face({a, south, b, north});
  }
  orient_outward(m);
  return m;
}

// The Klein bottle as an n×n quad grid with a twisted identification (not orientable).
inline PolyMesh klein_bottle(int n) {
  PolyMesh m;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.points.push_back({static_cast<double>(i), static_cast<double>(j), 0});
  auto id = [n](int i, int j) -> std::uint32_t {
    i = ((i % n) + n) % n;
    if (j == n) {
      j = 0;
      i = (n - i) % n;
    }
    return static_cast<std::uint32_t>(j * n + i);
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

}  // namespace hexcycle::test

#include <algorithm>
#include <numeric>
#include <set>
#include <vector>

#include "core/surface_mesh.h"

namespace hexcycle::test {

// Chord facts computed independently of compute_chords: union-find over edges, joining the
// two opposite sides of every quad. Returns the chord lengths (edges per class, sorted), the
// number of classes with a quad whose two side pairs are both in it, and the number of
// distinct class pairs that meet in a quad.
struct ChordFacts {
  std::vector<std::size_t> lengths;
  std::size_t self_intersecting = 0;
  std::size_t crossing_pairs = 0;
};

inline ChordFacts chord_facts_by_union_find(const SurfaceMesh& m) {
  std::vector<std::uint32_t> parent(m.num_edges());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (FaceId f : m.faces()) {
    const HalfedgeId h0 = m.halfedge(f);
    const HalfedgeId h1 = m.next(h0), h2 = m.next(h1), h3 = m.next(h2);
    parent[find(SurfaceMesh::edge(h0).idx())] = find(SurfaceMesh::edge(h2).idx());
    parent[find(SurfaceMesh::edge(h1).idx())] = find(SurfaceMesh::edge(h3).idx());
  }
  std::vector<std::size_t> size(m.num_edges(), 0);
  for (EdgeId e : m.edges()) ++size[find(e.idx())];
  ChordFacts facts;
  for (EdgeId e : m.edges()) {
    if (find(e.idx()) == e.idx()) facts.lengths.push_back(size[e.idx()]);
  }
  std::sort(facts.lengths.begin(), facts.lengths.end());
  std::set<std::uint32_t> selfish;
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (FaceId f : m.faces()) {
    const HalfedgeId h0 = m.halfedge(f);
    const std::uint32_t a = find(SurfaceMesh::edge(h0).idx()), b = find(SurfaceMesh::edge(m.next(h0)).idx());
    if (a == b) {
      selfish.insert(a);
    } else {
      pairs.insert({std::min(a, b), std::max(a, b)});
    }
  }
  facts.self_intersecting = selfish.size();
  facts.crossing_pairs = pairs.size();
  return facts;
}

}  // namespace hexcycle::test

#include <random>

namespace hexcycle::test {

// A random closed quad mesh with irregular chords: the radial graph of a random
// triangulation (a cubed sphere whose quads are cut along random diagonals). Its vertices are
// the triangulation's vertices and triangle centres, one quad per triangulation edge
// (v, centre of the left triangle, w, centre of the right one); its chords are the
// triangulation's left-right paths, which often pass an edge twice (self-intersect).
inline PolyMesh random_radial_sphere(int n, unsigned seed) {
  const PolyMesh base = cubed_sphere(n);
  std::mt19937 rng(seed);
  std::vector<std::array<std::uint32_t, 3>> tris;
  for (std::size_t f = 0; f < base.num_faces(); ++f) {
    auto q = base.face(f);
    if (rng() % 2) {
      tris.push_back({q[0], q[1], q[2]});
      tris.push_back({q[0], q[2], q[3]});
    } else {
      tris.push_back({q[0], q[1], q[3]});
      tris.push_back({q[1], q[2], q[3]});
    }
  }
  PolyMesh m;
  m.points = base.points;
  const auto first_centre = static_cast<std::uint32_t>(m.points.size());
  for (const auto& t : tris) m.points.push_back(normalized(m.points[t[0]] + m.points[t[1]] + m.points[t[2]]));
  // Directed edge (a, b) of triangle t: the quad is (a, centre of the twin's triangle, b, centre of t).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> tri_of;
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (int i = 0; i < 3; ++i)
      tri_of[{tris[t][static_cast<std::size_t>(i)], tris[t][static_cast<std::size_t>((i + 1) % 3)]}] =
          static_cast<std::uint32_t>(t);
  for (const auto& [edge, t] : tri_of) {
    if (edge.first > edge.second) continue;
    const std::uint32_t other = tri_of.at({edge.second, edge.first});
    m.add_face({edge.first, first_centre + other, edge.second, first_centre + t});
  }
  orient_outward(m);
  return m;
}

}  // namespace hexcycle::test
