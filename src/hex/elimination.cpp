#include "hex/elimination.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "core/errors.h"
#include "core/topology.h"
#include "hex/embed.h"

namespace hexcycle::hex {

namespace {
Vec3 diagonal_cross(const SurfaceMesh& m, FaceId f) {
  const HalfedgeId h0 = m.halfedge(f);
  const Vec3 p0 = m.position(m.from(h0)), p1 = m.position(m.to(h0));
  const Vec3 p2 = m.position(m.to(m.next(h0))), p3 = m.position(m.to(m.next(m.next(h0))));
  return cross(p2 - p0, p3 - p1);
}
}  // namespace

Vec3 quad_area_normal(const SurfaceMesh& mesh, FaceId f) { return diagonal_cross(mesh, f) * 0.5; }
Vec3 quad_normal(const SurfaceMesh& mesh, FaceId f) { return normalized(diagonal_cross(mesh, f)); }

const char* side_name(Side s) { return s == Side::left ? "left" : "right"; }

const char* blocker_name(Blocker b) {
  switch (b) {
    case Blocker::none: return "feasible";
    case Blocker::self_intersecting: return "self-intersecting chord";
    case Blocker::side_not_connected: return "side not connected";
    case Blocker::sides_touch: return "strip sides touch";
    case Blocker::degenerate_face: return "degenerate face after contraction";
    case Blocker::not_simple: return "contraction not simple";
    case Blocker::not_3connected: return "contraction not 3-connected";
  }
  return "?";
}

namespace {

std::string vid(VertexId v) { return std::to_string(v.idx()); }

// Halfedge of strip quad q_i on one side: prev(h_i) runs l_{i+1} -> l_i, next(h_i) runs r_i -> r_{i+1}.
HalfedgeId side_halfedge(const SurfaceMesh& m, HalfedgeId h, Side s) { return s == Side::left ? m.prev(h) : m.next(h); }

template <class T>
bool contains_sorted(const std::vector<T>& v, const T& x) {
  return std::binary_search(v.begin(), v.end(), x);
}

// Everything the local check looks up, in sorted vectors (no O(n) scratch).
struct LocalStrip {
  std::vector<std::pair<VertexId, VertexId>> image;    // (a_i, b_i) sorted by a_i
  std::vector<std::pair<VertexId, VertexId>> members;  // (b_i, a_i) sorted
  std::vector<FaceId> quads;                           // strip quads, sorted
  std::vector<EdgeId> dropped;                         // crossed edges and A-side strip edges, sorted

  VertexId img(VertexId v) const {
    auto it = std::lower_bound(image.begin(), image.end(), std::make_pair(v, VertexId(0u)));
    return it != image.end() && it->first == v ? it->second : v;
  }
  bool is_rep(VertexId v) const {
    auto it = std::lower_bound(members.begin(), members.end(), std::make_pair(v, VertexId(0u)));
    return it != members.end() && it->first == v;
  }
  bool strip(FaceId f) const { return contains_sorted(quads, f); }
};

// Non-strip faces around v in the contracted graph: around v and, if v is a class
// representative, around every vertex merged into it.
template <class Fn>
void for_each_contracted_fan_face(const SurfaceMesh& m, const LocalStrip& s, VertexId v, Fn&& fn) {
  auto fan = [&](VertexId x) {
    const HalfedgeId h0 = m.halfedge(x);
    HalfedgeId h = h0;
    do {
      const FaceId f = m.face(h);
      if (!s.strip(f)) fn(f);
      h = m.rotate(h);
    } while (h != h0);
  };
  fan(v);
  auto it = std::lower_bound(s.members.begin(), s.members.end(), std::make_pair(v, VertexId(0u)));
  for (; it != s.members.end() && it->first == v; ++it) fan(it->second);
}

// The face across side h of a non-strip face in the contracted graph: a strip quad in between
// collapses, so step over it to the face beyond its opposite side.
FaceId across_contracted(const SurfaceMesh& m, const LocalStrip& s, HalfedgeId h) {
  HalfedgeId t = SurfaceMesh::twin(h);
  for (std::size_t guard = 0; s.strip(m.face(t)) && guard <= s.quads.size(); ++guard) {
    t = SurfaceMesh::twin(m.next(m.next(t)));
  }
  return m.face(t);
}

}  // namespace

std::vector<VertexId> boundary_walk(const SurfaceMesh& mesh, const Chord& chord, Side side) {
  std::vector<VertexId> w;
  w.reserve(chord.length());
  for (HalfedgeId h : chord.crossed) w.push_back(side == Side::left ? mesh.from(h) : mesh.to(h));
  return w;
}

Feasibility check_elimination(const SurfaceMesh& m, const Chord& chord, Side side) {
  if (!chord.simple()) {
    return {Blocker::self_intersecting, "the chord passes " + std::to_string(chord.self_crossings) + " quads twice"};
  }
  const std::size_t n = chord.length();
  const std::vector<VertexId> a = boundary_walk(m, chord, side), b = boundary_walk(m, chord, other(side));
  LocalStrip s;
  {
    std::vector<VertexId> sa = a;
    std::sort(sa.begin(), sa.end());
    auto dup = std::adjacent_find(sa.begin(), sa.end());
    if (dup != sa.end()) {
      return {Blocker::side_not_connected,
              "the " + std::string(side_name(side)) + " boundary walk passes vertex " + vid(*dup) + " twice"};
    }
    std::vector<VertexId> sb = b;
    std::sort(sb.begin(), sb.end());
    for (VertexId v : sa) {
      if (std::binary_search(sb.begin(), sb.end(), v)) {
        return {Blocker::sides_touch, "vertex " + vid(v) + " lies on both sides of the strip"};
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    s.image.emplace_back(a[i], b[i]);
    s.members.emplace_back(b[i], a[i]);
    s.quads.push_back(chord.quads[i]);
    s.dropped.push_back(SurfaceMesh::edge(chord.crossed[i]));
    s.dropped.push_back(SurfaceMesh::edge(side_halfedge(m, chord.crossed[i], side)));
  }
  std::sort(s.image.begin(), s.image.end());
  std::sort(s.members.begin(), s.members.end());
  std::sort(s.quads.begin(), s.quads.end());
  std::sort(s.dropped.begin(), s.dropped.end());

  // Simplicity: every loop or parallel pair has an endpoint in a merged class.
  std::vector<VertexId> reps;
  for (const auto& [r, x] : s.members) {
    if (reps.empty() || reps.back() != r) reps.push_back(r);
  }
  std::vector<std::pair<VertexId, EdgeId>> ends;
  for (VertexId r : reps) {
    ends.clear();
    auto scan = [&](VertexId x) {
      const HalfedgeId h0 = m.halfedge(x);
      HalfedgeId h = h0;
      do {
        const EdgeId e = SurfaceMesh::edge(h);
        if (!contains_sorted(s.dropped, e)) ends.emplace_back(s.img(m.to(h)), e);
        h = m.rotate(h);
      } while (h != h0);
    };
    scan(r);
    auto it = std::lower_bound(s.members.begin(), s.members.end(), std::make_pair(r, VertexId(0u)));
    for (; it != s.members.end() && it->first == r; ++it) scan(it->second);
    std::sort(ends.begin(), ends.end());
    for (std::size_t k = 0; k < ends.size(); ++k) {
      if (ends[k].first == r) {
        return {Blocker::not_simple, "edge " + std::to_string(ends[k].second.idx()) + " would become a loop at vertex " + vid(r)};
      }
      if (k > 0 && ends[k].first == ends[k - 1].first) {
        return {Blocker::not_simple, "edges " + std::to_string(ends[k - 1].second.idx()) + " and " +
                                         std::to_string(ends[k].second.idx()) + " would both join vertices " + vid(r) + " and " +
                                         vid(ends[k].first)};
      }
    }
  }

  // 3-connectivity: only pairs of faces that share a merged vertex can newly violate the face
  // criterion of find_3connectivity_violation; check every face around a merged class.
  std::vector<FaceId> affected;
  for (VertexId r : reps) for_each_contracted_fan_face(m, s, r, [&](FaceId f) { affected.push_back(f); });
  std::sort(affected.begin(), affected.end());
  affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
  std::vector<std::pair<FaceId, VertexId>> touch;
  for (FaceId f : affected) {
    std::array<VertexId, 4> fv{};
    std::array<HalfedgeId, 4> fh{};
    std::size_t k = 0;
    const HalfedgeId h0 = m.halfedge(f);
    HalfedgeId h = h0;
    do {
      if (k == 4) return {Blocker::degenerate_face, "face " + std::to_string(f.idx()) + " is not a quad"};
      fh[k] = h;
      fv[k++] = s.img(m.from(h));
      h = m.next(h);
    } while (h != h0);
    for (std::size_t i = 0; i < k; ++i) {
      for (std::size_t j = i + 1; j < k; ++j) {
        if (fv[i] == fv[j]) {
          return {Blocker::degenerate_face, "face " + std::to_string(f.idx()) + " would pass vertex " + vid(fv[i]) + " twice"};
        }
      }
    }
    touch.clear();
    for (std::size_t i = 0; i < k; ++i) {
      for_each_contracted_fan_face(m, s, fv[i], [&](FaceId g) {
        if (g != f) touch.emplace_back(g, fv[i]);
      });
    }
    std::sort(touch.begin(), touch.end());
    touch.erase(std::unique(touch.begin(), touch.end()), touch.end());
    for (std::size_t i = 0; i < touch.size();) {
      std::size_t j = i;
      while (j < touch.size() && touch[j].first == touch[i].first) ++j;
      if (j - i >= 2) {
        const FaceId g = touch[i].first;
        bool ok = false;
        if (j - i == 2) {
          const VertexId x = touch[i].second, y = touch[i + 1].second;
          for (std::size_t e = 0; e < k && !ok; ++e) {
            const VertexId p = fv[e], q = fv[(e + 1) % k];
            if (((p == x && q == y) || (p == y && q == x)) && across_contracted(m, s, fh[e]) == g) ok = true;
          }
        }
        if (!ok) {
          std::string verts;
          for (std::size_t t = i; t < j; ++t) verts += (t > i ? "," : "") + vid(touch[t].second);
          return {Blocker::not_3connected, "faces " + std::to_string(f.idx()) + " and " + std::to_string(g.idx()) +
                                               " would share vertices {" + verts + "} but not as one common edge"};
        }
      }
      i = j;
    }
  }
  return {};
}

SideFaces side_faces(const SurfaceMesh& m, const Chord& chord, Side side) {
  SideFaces out;
  std::vector<char> strip(m.num_faces(), 0);
  for (FaceId q : chord.quads) strip[q.idx()] = 1;
  std::vector<std::uint32_t> comp(m.num_faces(), UINT32_MAX);
  std::vector<FaceId> stack;
  for (HalfedgeId h : chord.crossed) {
    const FaceId start = m.face(SurfaceMesh::twin(side_halfedge(m, h, side)));
    if (strip[start.idx()] || comp[start.idx()] != UINT32_MAX) continue;
    const std::uint32_t c = static_cast<std::uint32_t>(out.components++);
    comp[start.idx()] = c;
    stack.push_back(start);
    while (!stack.empty()) {
      const FaceId f = stack.back();
      stack.pop_back();
      out.faces.push_back(f);
      const HalfedgeId f0 = m.halfedge(f);
      HalfedgeId k = f0;
      do {
        const FaceId g = m.face(SurfaceMesh::twin(k));
        if (!strip[g.idx()] && comp[g.idx()] == UINT32_MAX) {
          comp[g.idx()] = c;
          stack.push_back(g);
        }
        k = m.next(k);
      } while (k != f0);
    }
  }
  std::sort(out.faces.begin(), out.faces.end());
  return out;
}

std::size_t side_face_count(const SurfaceMesh& m, const Chord& chord, Side side, std::vector<char>& mark,
                            std::vector<FaceId>& queue) {
  mark.resize(m.num_faces(), 0);
  queue.clear();
  for (FaceId q : chord.quads) mark[q.idx()] = 1;
  for (HalfedgeId h : chord.crossed) {
    const FaceId start = m.face(SurfaceMesh::twin(side_halfedge(m, h, side)));
    if (mark[start.idx()]) continue;
    mark[start.idx()] = 1;
    queue.push_back(start);
    for (std::size_t i = queue.size() - 1; i < queue.size(); ++i) {
      const HalfedgeId f0 = m.halfedge(queue[i]);
      HalfedgeId k = f0;
      do {
        const FaceId g = m.face(SurfaceMesh::twin(k));
        if (!mark[g.idx()]) {
          mark[g.idx()] = 1;
          queue.push_back(g);
        }
        k = m.next(k);
      } while (k != f0);
    }
  }
  for (FaceId q : chord.quads) mark[q.idx()] = 0;
  for (FaceId f : queue) mark[f.idx()] = 0;
  return queue.size();
}

PolyMesh contract_chord(const SurfaceMesh& m, const Chord& chord) {
  const std::size_t nv = m.num_vertices();
  std::vector<std::uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (HalfedgeId h : chord.crossed) {
    const std::uint32_t x = find(m.from(h).idx()), y = find(m.to(h).idx());
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  std::vector<char> strip(m.num_faces(), 0);
  for (FaceId q : chord.quads) strip[q.idx()] = 1;
  PolyMesh out;
  std::vector<std::uint32_t> newid(nv, UINT32_MAX);
  std::vector<std::uint32_t> buf;
  for (FaceId f : m.faces()) {
    if (strip[f.idx()]) continue;
    buf.clear();
    for (VertexId v : m.face_vertices(f)) {
      const std::uint32_t r = find(v.idx());
      if (newid[r] == UINT32_MAX) {
        newid[r] = 0;  // marked used; numbered below by smallest member
      }
      buf.push_back(r);
    }
    out.add_face(buf, m.group(f));
  }
  std::uint32_t next = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (find(static_cast<std::uint32_t>(v)) == v && newid[v] != UINT32_MAX) {
      newid[v] = next++;
      out.points.push_back(m.position(VertexId(v)));
    }
  }
  for (std::uint32_t& x : out.face_verts) x = newid[x];
  return out;
}

Feasibility check_elimination_full(const SurfaceMesh& m, const Chord& chord, Side side) {
  if (!chord.simple()) return {Blocker::self_intersecting, "not simple"};
  const SideFaces sf = side_faces(m, chord, side);
  if (sf.components != 1) {
    return {Blocker::side_not_connected, "the side has " + std::to_string(sf.components) + " components"};
  }
  const PolyMesh c = contract_chord(m, chord);
  for (std::size_t f = 0; f < c.num_faces(); ++f) {
    std::vector<std::uint32_t> fv(c.face(f).begin(), c.face(f).end());
    std::sort(fv.begin(), fv.end());
    if (std::adjacent_find(fv.begin(), fv.end()) != fv.end()) return {Blocker::degenerate_face, "face " + std::to_string(f)};
  }
  SurfaceMesh cm;
  try {
    cm = SurfaceMesh::from_poly(c);
  } catch (const FormatError& e) {
    return {Blocker::not_simple, e.what()};
  }
  const TopologyReport t = check_topology(cm);
  if (!t.connected || t.genus != 0) return {Blocker::not_simple, "not a connected sphere"};
  if (t.non_simple) return {Blocker::not_simple, *t.non_simple};
  if (t.not_3connected) return {Blocker::not_3connected, *t.not_3connected};
  return {};
}

std::uint32_t origin_chord(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& origin_face, const ChordSet& original,
                           const Chord& c) {
  const HalfedgeId h = c.crossed[0];
  const FaceId f = mesh.face(h);
  const HalfedgeId h0 = mesh.halfedge(f);
  const std::uint32_t slot = (h == h0 || h == mesh.next(mesh.next(h0))) ? 0 : 1;
  return original.face_chords[origin_face[f.idx()]][slot];
}

ContractedSurface contract_with_origins(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& origin_face,
                                        const Chord& chord) {
  ContractedSurface out;
  out.mesh = SurfaceMesh::from_poly(contract_chord(mesh, chord));
  std::vector<char> strip(mesh.num_faces(), 0);
  for (FaceId q : chord.quads) strip[q.idx()] = 1;
  out.origin_face.reserve(out.mesh.num_faces());
  for (std::size_t f = 0; f < origin_face.size(); ++f) {
    if (!strip[f]) out.origin_face.push_back(origin_face[f]);
  }
  return out;
}

PeelSurface make_peel_surface(const SurfaceMesh& mesh) {
  PeelSurface s;
  s.mesh = SurfaceMesh::from_poly(mesh.to_poly());
  s.global.resize(mesh.num_vertices());
  std::iota(s.global.begin(), s.global.end(), 0u);
  s.origin_face.resize(mesh.num_faces());
  std::iota(s.origin_face.begin(), s.origin_face.end(), 0u);
  return s;
}

Sheet eliminate(const PeelSurface& surface, const Chord& chord, Side side, std::uint32_t first_global, int sweeps) {
  const SurfaceMesh& m = surface.mesh;
  {
    const Feasibility f = check_elimination(m, chord, side);
    if (!f.feasible()) throw std::logic_error(std::string("eliminate precondition 'feasible elimination' broken: ") + f.detail);
  }
  const std::size_t nv = m.num_vertices(), nf = m.num_faces(), n = chord.length();
  // Faces: 0 side B, 1 strip, 2 side A (breadth-first from the face across q_0's A side).
  std::vector<char> kind(nf, 0);
  for (FaceId q : chord.quads) kind[q.idx()] = 1;
  std::vector<FaceId> stack{m.face(SurfaceMesh::twin(side_halfedge(m, chord.crossed[0], side)))};
  kind[stack[0].idx()] = 2;
  std::vector<FaceId> side_a;
  while (!stack.empty()) {
    const FaceId f = stack.back();
    stack.pop_back();
    side_a.push_back(f);
    const HalfedgeId f0 = m.halfedge(f);
    HalfedgeId k = f0;
    do {
      const FaceId g = m.face(SurfaceMesh::twin(k));
      if (kind[g.idx()] == 0) {
        kind[g.idx()] = 2;
        stack.push_back(g);
      }
      k = m.next(k);
    } while (k != f0);
  }
  std::sort(side_a.begin(), side_a.end());

  // Vertices of side A: local ids in ascending vertex order; the walk a is fixed.
  const std::uint32_t none = UINT32_MAX;
  std::vector<std::uint32_t> local(nv, none);
  std::vector<VertexId> a_verts;
  for (FaceId f : side_a) {
    for (VertexId v : m.face_vertices(f)) {
      if (local[v.idx()] == none) {
        local[v.idx()] = 0;
        a_verts.push_back(v);
      }
    }
  }
  std::sort(a_verts.begin(), a_verts.end());
  for (std::size_t i = 0; i < a_verts.size(); ++i) local[a_verts[i].idx()] = static_cast<std::uint32_t>(i);
  std::vector<char> fixed(a_verts.size(), 0);
  std::vector<Vec3> disp(a_verts.size());
  std::vector<std::uint32_t> image(nv, none);  // φ(a_i) = b_i as a current vertex id
  for (std::size_t i = 0; i < n; ++i) {
    const HalfedgeId h = chord.crossed[i];
    const VertexId ai = side == Side::left ? m.from(h) : m.to(h);
    const VertexId bi = side == Side::left ? m.to(h) : m.from(h);
    if (local[ai.idx()] == none) throw std::logic_error("eliminate invariant 'walk vertex lies on side A' broken");
    fixed[local[ai.idx()]] = 1;
    disp[local[ai.idx()]] = m.position(bi) - m.position(ai);
    image[ai.idx()] = bi.idx();
  }
  // Graph of side A's edges (CSR), neighbours sorted for a deterministic summation order.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> arcs;
  for (FaceId f : side_a) {
    const HalfedgeId f0 = m.halfedge(f);
    HalfedgeId k = f0;
    do {
      const std::uint32_t u = local[m.from(k).idx()], w = local[m.to(k).idx()];
      arcs.emplace_back(u, w);
      arcs.emplace_back(w, u);
      k = m.next(k);
    } while (k != f0);
  }
  std::sort(arcs.begin(), arcs.end());
  arcs.erase(std::unique(arcs.begin(), arcs.end()), arcs.end());
  std::vector<std::uint32_t> start(a_verts.size() + 1, 0), adj;
  adj.reserve(arcs.size());
  for (const auto& [u, w] : arcs) {
    ++start[u + 1];
    adj.push_back(w);
  }
  for (std::size_t i = 0; i < a_verts.size(); ++i) start[i + 1] += start[i];
  disp = harmonic_extension(start, adj, fixed, std::move(disp), sweeps);
  // Where the contracted edges run along the surface rather than into it (a smooth surface, a
  // flat cap peeled sideways), the harmonic extension alone would leave φ(A) on top of A: give
  // every fresh vertex at least the sheet's mean thickness along its inward normal.
  double thickness = 0;
  for (HalfedgeId h : chord.crossed) thickness += norm(m.position(m.to(h)) - m.position(m.from(h)));
  thickness /= static_cast<double>(n);
  for (std::size_t i = 0; i < a_verts.size(); ++i) {
    if (fixed[i]) continue;
    Vec3 nrm;
    const HalfedgeId h0 = m.halfedge(a_verts[i]);
    HalfedgeId h = h0;
    do {
      nrm += quad_normal(m, m.face(h));
      h = m.rotate(h);
    } while (h != h0);
    const Vec3 inward = -normalized(nrm);
    const double along = dot(disp[i], inward);
    if (along < thickness) disp[i] += inward * (thickness - along);
  }

  // New vertex numbering: surviving vertices (not on side A) ascending, then the fresh copies of
  // A's interior vertices ascending.
  Sheet out;
  out.side_quads = side_a.size();
  std::vector<std::uint32_t> newid(nv, none);
  PolyMesh poly;
  std::uint32_t next = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (local[v] == none) {
      newid[v] = next++;
      poly.points.push_back(m.position(VertexId(v)));
      out.next.global.push_back(surface.global[v]);
    }
  }
  std::vector<std::uint32_t> fresh(nv, none);  // global id of φ(v) for interior v of A
  for (std::size_t i = 0; i < a_verts.size(); ++i) {
    const VertexId v = a_verts[i];
    if (fixed[i]) continue;
    newid[v.idx()] = next++;
    const Vec3 p = m.position(v) + disp[i];
    poly.points.push_back(p);
    fresh[v.idx()] = first_global + static_cast<std::uint32_t>(out.fresh_points.size());
    out.next.global.push_back(fresh[v.idx()]);
    out.fresh_points.push_back(p);
  }
  auto phi_new = [&](VertexId v) { return image[v.idx()] != none ? newid[image[v.idx()]] : newid[v.idx()]; };
  auto phi_global = [&](VertexId v) { return image[v.idx()] != none ? surface.global[image[v.idx()]] : fresh[v.idx()]; };
  std::vector<std::uint32_t> buf;
  for (FaceId f : m.faces()) {
    if (kind[f.idx()] == 1) continue;
    buf.clear();
    const std::vector<VertexId> fv = m.face_vertices(f);
    for (VertexId v : fv) buf.push_back(kind[f.idx()] == 2 ? phi_new(v) : newid[v.idx()]);
    poly.add_face(buf, m.group(f));
    out.next.origin_face.push_back(surface.origin_face[f.idx()]);
    if (kind[f.idx()] == 2) {
      if (fv.size() != 4) throw std::logic_error("eliminate invariant 'all-quad surface' broken");
      const auto g = [&](std::size_t i) { return surface.global[fv[i].idx()]; };
      const auto p = [&](std::size_t i) { return phi_global(fv[i]); };
      out.hexes.push_back({g(0), g(3), g(2), g(1), p(0), p(3), p(2), p(1)});
    }
  }
  // Hexes in ascending face order of side A: the loop above visits faces by ascending id.
  out.next.mesh = SurfaceMesh::from_poly(poly);
  return out;
}

}  // namespace hexcycle::hex
