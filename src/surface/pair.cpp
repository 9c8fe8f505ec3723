#include "surface/pair.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "core/topology.h"
#include "matching/bmatching.h"
#include "surface/quadrangulate.h"
#include "surface/regions.h"

namespace hexcycle::surface {

namespace {

using Key = std::pair<std::uint32_t, std::uint32_t>;
Key key(std::uint32_t a, std::uint32_t b) { return a < b ? Key{a, b} : Key{b, a}; }

// A triangle left alone costs more than any pair (at most 4 × 10^4).
constexpr std::int64_t kAlone = 1000000;

double angle(const Vec3& at, const Vec3& p, const Vec3& q) {
  const Vec3 u = p - at, v = q - at;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

struct Triangles {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> corners;
  std::vector<int> group;
  std::vector<std::uint32_t> region;
};

// Triangle k's corners as a SurfaceMesh (groups kept).
SurfaceMesh build(const Triangles& t) {
  PolyMesh p;
  p.points = t.points;
  for (std::size_t k = 0; k < t.corners.size(); ++k) p.add_face({t.corners[k][0], t.corners[k][1], t.corners[k][2]}, t.group[k]);
  return SurfaceMesh::from_poly(p);
}

// A maximum pairing of least cost of t's triangles (see the header), with the edges it removes.
struct Pairing {
  SurfaceMesh mesh;           // the triangles
  std::vector<char> removed;  // per edge of mesh: the common side of a pair
  std::size_t alone = 0;      // triangles in no pair
  std::string failure;        // non-empty: no pairing
};

Pairing solve_pairing(const Triangles& t, const std::map<Key, char>& feature_key, const PairOptions& options, PairStats& st) {
  Pairing out;
  out.mesh = build(t);
  const SurfaceMesh& m = out.mesh;
  std::vector<char> feature(m.num_edges(), 0);
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0);
    feature[e.idx()] = feature_key.count(key(m.from(h).idx(), m.to(h).idx())) > 0;
  }

  // Candidate pairs: one per non-feature edge whose quad is allowed.
  struct Candidate {
    EdgeId edge;
    std::int64_t cost;
  };
  std::vector<Candidate> cand;
  const double max_corner = options.max_corner_deg * std::numbers::pi / 180;
  const double max_bend = options.max_bend_deg * std::numbers::pi / 180;
  for (EdgeId e : m.edges()) {
    if (feature[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0), g = SurfaceMesh::twin(h);
    const VertexId a = m.from(h), b = m.to(h), c = m.to(m.next(h)), d = m.to(m.next(g));
    if (m.degree(a) <= 3 || m.degree(b) <= 3) continue;
    const Vec3 &pa = m.position(a), &pb = m.position(b), &pc = m.position(c), &pd = m.position(d);
    const double at_a = angle(pa, pb, pc) + angle(pa, pb, pd), at_b = angle(pb, pa, pc) + angle(pb, pa, pd);
    if (at_a >= max_corner || at_b >= max_corner) continue;
    if (options.max_bend_deg < 180 && angle(Vec3{}, cross(pb - pa, pc - pa), cross(pa - pb, pd - pb)) > max_bend) continue;
    const double bad = 4 - std::sin(at_a) - std::sin(at_b) - std::sin(angle(pc, pa, pb)) - std::sin(angle(pd, pa, pb));
    cand.push_back({e, static_cast<std::int64_t>(std::llround(bad * 10000))});
  }
  std::vector<char> forbidden(cand.size(), 0);
  std::vector<char>& removed = out.removed;
  removed.assign(m.num_edges(), 0);
  int rounds = 0;
  for (;;) {
    if (++rounds > options.max_rounds) {
      out.failure = "the degree-4 rule did not settle in " + std::to_string(options.max_rounds) + " matchings";
      return out;
    }
    ++st.rounds;
    // A maximum matching of least cost: every triangle may instead go to a super node S at a
    // cost above any pairing's (it is then left alone), and S's loop takes what is not used.
    const std::uint32_t tris = static_cast<std::uint32_t>(m.num_faces());
    matching::Problem p;
    p.num_nodes = tris + 1;
    p.b.assign(tris + 1, 1);
    p.b[tris] = tris;  // even: the triangles come in pairs per region after the parity fix
    p.edges.push_back({tris, tris, 0, tris / 2, {}});
    for (std::uint32_t f = 0; f < tris; ++f) p.edges.push_back({f, tris, 0, 1, {{0, 0}, {1, kAlone}}});
    const std::size_t first_pair = p.edges.size();
    std::vector<std::size_t> used;
    for (std::size_t k = 0; k < cand.size(); ++k) {
      if (forbidden[k]) continue;
      const HalfedgeId h = SurfaceMesh::halfedge(cand[k].edge, 0);
      p.edges.push_back({m.face(h).idx(), m.face(SurfaceMesh::twin(h)).idx(), 0, 1, {{0, 0}, {1, cand[k].cost}}});
      used.push_back(k);
    }
    const matching::Solution s = matching::solve_bmatching(p);
    if (s.status != matching::Status::Optimal) {
      out.failure = "the pairing problem has no solution (" + s.infeasibility_reason + ")";
      return out;
    }
    std::fill(removed.begin(), removed.end(), 0);
    std::vector<std::size_t> cand_of_edge(m.num_edges(), SIZE_MAX);
    out.alone = 0;
    for (std::uint32_t f = 0; f < tris; ++f) out.alone += static_cast<std::size_t>(s.x[1 + f]);
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (s.x[first_pair + i] == 0) continue;
      removed[cand[used[i]].edge.idx()] = 1;
      cand_of_edge[cand[used[i]].edge.idx()] = used[i];
    }
    bool again = false;
    for (VertexId v : m.vertices()) {
      if (m.degree(v) != 4) continue;
      std::vector<std::size_t> at;
      HalfedgeId h = m.halfedge(v);
      for (int k = 0; k < 4; ++k, h = m.rotate(h)) {
        if (removed[SurfaceMesh::edge(h).idx()]) at.push_back(cand_of_edge[SurfaceMesh::edge(h).idx()]);
      }
      if (at.size() < 2) continue;
      const std::size_t worse =
          cand[at[0]].cost > cand[at[1]].cost || (cand[at[0]].cost == cand[at[1]].cost && at[0] > at[1]) ? at[0] : at[1];
      forbidden[worse] = 1;
      again = true;
    }
    if (!again) break;
  }
  return out;
}

// t with edge e of m (t's mesh) flipped, when both its triangles lie in one plane (normals within
// options.flip_angle_deg) and one region, the edge is no feature, the quad around it is convex,
// the new diagonal is not an edge yet, its ends keep degree >= 4 and no new angle is below
// options.flip_min_angle_deg; otherwise nothing.
std::optional<Triangles> flip(const Triangles& t, const SurfaceMesh& m, EdgeId e, const std::map<Key, char>& feature_key,
                              const PairOptions& options) {
  const HalfedgeId h = SurfaceMesh::halfedge(e, 0), g = SurfaceMesh::twin(h);
  const VertexId a = m.from(h), b = m.to(h), c = m.to(m.next(h)), d = m.to(m.next(g));
  const FaceId f = m.face(h), fg = m.face(g);
  if (feature_key.count(key(a.idx(), b.idx())) || t.region[f.idx()] != t.region[fg.idx()]) return std::nullopt;
  if (m.degree(a) <= 4 || m.degree(b) <= 4) return std::nullopt;
  for (HalfedgeId k : {m.halfedge(c)}) {
    HalfedgeId r = k;
    do {
      if (m.to(r) == d) return std::nullopt;
      r = m.rotate(r);
    } while (r != k);
  }
  const Vec3 &pa = m.position(a), &pb = m.position(b), &pc = m.position(c), &pd = m.position(d);
  const Vec3 n1 = cross(pb - pa, pc - pa), n2 = cross(pa - pb, pd - pb);
  if (norm(n1) <= 0 || norm(n2) <= 0) return std::nullopt;
  if (angle(Vec3{}, n1, n2) > options.flip_angle_deg * std::numbers::pi / 180) return std::nullopt;
  const double pi = std::numbers::pi, lo = options.flip_min_angle_deg * pi / 180;
  if (angle(pa, pb, pc) + angle(pa, pb, pd) >= pi - lo || angle(pb, pa, pc) + angle(pb, pa, pd) >= pi - lo) return std::nullopt;
  // New triangles (a, d, c) and (d, b, c).
  const double worst = std::min(
      {angle(pa, pd, pc), angle(pd, pc, pa), angle(pc, pa, pd), angle(pd, pb, pc), angle(pb, pc, pd), angle(pc, pd, pb)});
  if (worst < lo) return std::nullopt;
  Triangles out = t;
  out.corners[f.idx()] = {a.idx(), d.idx(), c.idx()};
  out.corners[fg.idx()] = {d.idx(), b.idx(), c.idx()};
  return out;
}

}  // namespace

PairOutcome pair_triangles(const SurfaceMesh& tri, const std::vector<char>& feature_edge, const PairOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  PairOutcome out;
  PairStats& st = out.stats;
  st.triangles = tri.num_faces();
  const auto fail = [&](std::string why) {
    out.failure = std::move(why);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  };
  for (FaceId f : tri.faces()) {
    if (tri.valence(f) != 3) return fail("face " + std::to_string(f.idx()) + " is not a triangle");
  }
  Triangles t;
  for (VertexId v : tri.vertices()) t.points.push_back(tri.position(v));
  std::vector<char> sharp = sharp_edges(tri, options.sharp_angle_deg);
  for (std::size_t e = 0; e < feature_edge.size(); ++e) sharp[e] = sharp[e] || feature_edge[e];
  t.region = face_regions(tri, sharp);
  std::uint32_t regions = 0;
  for (std::uint32_t r : t.region) regions = std::max(regions, r + 1);
  st.regions = regions;
  for (FaceId f : tri.faces()) {
    const auto v = tri.face_vertices(f);
    t.corners.push_back({v[0].idx(), v[1].idx(), v[2].idx()});
    t.group.push_back(tri.group(f));
  }
  std::vector<std::size_t> count(regions, 0);
  for (std::uint32_t r : t.region) ++count[r];
  for (std::size_t c : count) st.odd_regions += c % 2;

  // Parity: a T-join of the odd regions along a spanning tree of the regions' adjacency; on each
  // tree edge it uses, the longest feature edge between the two regions is halved.
  std::map<Key, std::pair<double, EdgeId>> between;  // region pair -> its longest feature edge
  for (EdgeId e : tri.edges()) {
    if (!sharp[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0);
    const std::uint32_t p = t.region[tri.face(h).idx()], q = t.region[tri.face(SurfaceMesh::twin(h)).idx()];
    if (p == q) continue;
    const double len = norm(tri.position(tri.to(h)) - tri.position(tri.from(h)));
    auto [it, fresh] = between.try_emplace(key(p, q), len, e);
    if (!fresh && len > it->second.first) it->second = {len, e};
  }
  std::vector<std::vector<std::pair<std::uint32_t, EdgeId>>> adj(regions);
  for (const auto& [pq, le] : between) {
    adj[pq.first].push_back({pq.second, le.second});
    adj[pq.second].push_back({pq.first, le.second});
  }
  std::vector<std::uint32_t> parent(regions, UINT32_MAX), order;
  std::vector<EdgeId> parent_edge(regions);
  std::vector<char> seen(regions, 0);
  for (std::uint32_t root = 0; root < regions; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    const std::size_t first = order.size();
    order.push_back(root);
    for (std::size_t i = first; i < order.size(); ++i) {
      for (const auto& [q, e] : adj[order[i]]) {
        if (seen[q]) continue;
        seen[q] = 1;
        parent[q] = order[i];
        parent_edge[q] = e;
        order.push_back(q);
      }
    }
  }
  std::vector<char> odd(regions);
  for (std::uint32_t r = 0; r < regions; ++r) odd[r] = count[r] % 2;
  std::vector<EdgeId> halve;
  for (std::size_t i = order.size(); i-- > 0;) {
    const std::uint32_t r = order[i];
    if (!odd[r]) continue;
    if (parent[r] == UINT32_MAX)
      return fail("region " + std::to_string(r) + " has an odd number of triangles and no odd partner");
    halve.push_back(parent_edge[r]);
    odd[r] = 0;
    odd[parent[r]] ^= 1;
  }
  std::sort(halve.begin(), halve.end());
  std::map<Key, char> feature_key;  // feature edges of the triangles after halving, by their ends
  for (EdgeId e : tri.edges()) {
    if (sharp[e.idx()])
      feature_key[key(tri.from(SurfaceMesh::halfedge(e, 0)).idx(), tri.to(SurfaceMesh::halfedge(e, 0)).idx())] = 1;
  }
  // The triangles now covering each input triangle (a triangle with two halved sides is split twice).
  std::vector<std::vector<std::size_t>> pieces(tri.num_faces());
  for (std::size_t k = 0; k < tri.num_faces(); ++k) pieces[k] = {k};
  for (EdgeId e : halve) {
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0);
    const std::uint32_t a = tri.from(h).idx(), b = tri.to(h).idx();
    const std::uint32_t m = static_cast<std::uint32_t>(t.points.size());
    t.points.push_back((t.points[a] + t.points[b]) * 0.5);
    for (const FaceId side : {tri.face(h), tri.face(SurfaceMesh::twin(h))}) {
      std::vector<std::size_t>& mine = pieces[side.idx()];
      for (std::size_t j = 0, n = mine.size(); j < n; ++j) {
        const std::size_t k = mine[j];
        auto& c = t.corners[k];
        int i = 0;
        while (i < 3 && key(c[i], c[(i + 1) % 3]) != key(a, b)) ++i;
        if (i == 3) continue;
        const std::uint32_t x = c[i], y = c[(i + 1) % 3], z = c[(i + 2) % 3];
        c = {x, m, z};
        mine.push_back(t.corners.size());
        t.corners.push_back({m, y, z});
        t.group.push_back(t.group[k]);
        t.region.push_back(t.region[k]);
        break;
      }
    }
    feature_key.erase(key(a, b));
    feature_key[key(a, m)] = 1;
    feature_key[key(m, b)] = 1;
  }
  st.midpoints = halve.size();
  Pairing best = solve_pairing(t, feature_key, options, st);
  if (!best.failure.empty()) return fail(best.failure);
  // Flips inside a plane change which triangles neighbour a lone one: a flip is kept when the
  // pairing then leaves fewer alone.
  std::size_t trials = 0;
  const std::size_t max_trials =
      std::min(options.max_flip_trials, options.max_flip_work / std::max<std::size_t>(1, best.mesh.num_faces()));
  for (bool improved = true; improved && best.alone > 0 && trials < max_trials;) {
    improved = false;
    const SurfaceMesh& m = best.mesh;
    std::vector<char> lone(m.num_faces(), 1);
    for (EdgeId e : m.edges()) {
      if (!best.removed[e.idx()]) continue;
      lone[m.face(SurfaceMesh::halfedge(e, 0)).idx()] = lone[m.face(SurfaceMesh::halfedge(e, 1)).idx()] = 0;
    }
    // The edges of the lone triangles and of their neighbours, by id.
    std::vector<char> near(m.num_edges(), 0);
    for (FaceId f : m.faces()) {
      if (!lone[f.idx()]) continue;
      HalfedgeId h = m.halfedge(f);
      for (int k = 0; k < 3; ++k, h = m.next(h)) {
        const FaceId g = m.face(SurfaceMesh::twin(h));
        HalfedgeId hg = m.halfedge(g);
        for (int i = 0; i < 3; ++i, hg = m.next(hg)) near[SurfaceMesh::edge(hg).idx()] = 1;
      }
    }
    for (EdgeId e : m.edges()) {
      if (!near[e.idx()] || trials >= max_trials) continue;
      std::optional<Triangles> flipped = flip(t, m, e, feature_key, options);
      if (!flipped) continue;
      ++trials;
      Pairing p = solve_pairing(*flipped, feature_key, options, st);
      if (!p.failure.empty() || p.alone >= best.alone) continue;
      t = std::move(*flipped);
      best = std::move(p);
      ++st.flips;
      improved = true;
      break;
    }
  }
  st.flip_trials = trials;
  const SurfaceMesh& m = best.mesh;
  const std::vector<char>& removed = best.removed;

  // The mixed mesh: a quad (a, d, b, c) per removed edge a-b (c after it, d after its twin) and
  // the triangles left alone.
  PolyMesh mixed;
  mixed.points = t.points;
  std::vector<std::uint32_t> mixed_region;
  std::vector<char> paired(m.num_faces(), 0);
  for (EdgeId e : m.edges()) {
    if (!removed[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0), g = SurfaceMesh::twin(h);
    const VertexId a = m.from(h), b = m.to(h), c = m.to(m.next(h)), d = m.to(m.next(g));
    mixed.add_face({a.idx(), d.idx(), b.idx(), c.idx()}, m.group(m.face(h)));
    mixed_region.push_back(t.region[m.face(h).idx()]);
    paired[m.face(h).idx()] = paired[m.face(g).idx()] = 1;
  }
  for (FaceId f : m.faces()) {
    if (paired[f.idx()]) continue;
    mixed.add_face({t.corners[f.idx()][0], t.corners[f.idx()][1], t.corners[f.idx()][2]}, m.group(f));
    mixed_region.push_back(t.region[f.idx()]);
    ++st.alone;
  }
  const SurfaceMesh x = SurfaceMesh::from_poly(mixed);
  // Lanes: from each side of a lone triangle across quads, through opposite sides, to a side of
  // a lone triangle (the walk is reversible, so it cannot close up before). Each edge lies on
  // one lane at most, and every edge a lane crosses gets a midpoint.
  std::vector<char> lane(x.num_edges(), 0);
  for (FaceId f : x.faces()) {
    if (x.valence(f) != 3) continue;
    HalfedgeId h = x.halfedge(f);
    for (int k = 0; k < 3; ++k, h = x.next(h)) {
      for (HalfedgeId cur = h; !lane[SurfaceMesh::edge(cur).idx()];) {
        lane[SurfaceMesh::edge(cur).idx()] = 1;
        ++st.lane_edges;
        const HalfedgeId in = SurfaceMesh::twin(cur);
        if (x.valence(x.face(in)) == 3) break;
        cur = x.next(x.next(in));
      }
    }
  }
  // The all-quad mesh: a lone triangle in three quads around its centre, a quad in two across a
  // lane or in four around its centre where two lanes cross.
  PolyMesh q;
  q.points = t.points;
  std::vector<std::uint32_t> mid(x.num_edges(), UINT32_MAX);
  std::map<Key, char> out_feature;
  for (EdgeId e : x.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0);
    const std::uint32_t a = x.from(h).idx(), b = x.to(h).idx();
    const bool feat = feature_key.count(key(a, b)) > 0;
    if (!lane[e.idx()]) {
      if (feat) out_feature[key(a, b)] = 1;
      continue;
    }
    mid[e.idx()] = static_cast<std::uint32_t>(q.points.size());
    q.points.push_back((t.points[a] + t.points[b]) * 0.5);
    if (feat) out_feature[key(a, mid[e.idx()])] = out_feature[key(mid[e.idx()], b)] = 1;
  }
  std::vector<std::uint32_t> region;
  for (FaceId f : x.faces()) {
    std::vector<std::uint32_t> v, md;
    HalfedgeId h = x.halfedge(f);
    for (std::uint32_t k = 0; k < x.valence(f); ++k, h = x.next(h)) {
      v.push_back(x.from(h).idx());
      md.push_back(mid[SurfaceMesh::edge(h).idx()]);
    }
    const int g = x.group(f);
    const std::uint32_t rg = mixed_region[f.idx()];
    const auto add = [&](std::initializer_list<std::uint32_t> c) {
      q.add_face(c, g);
      region.push_back(rg);
    };
    const auto centre = [&](const Vec3& p) {
      q.points.push_back(p);
      return static_cast<std::uint32_t>(q.points.size() - 1);
    };
    if (v.size() == 3) {
      const std::uint32_t c = centre(triangle_centre(t.points[v[0]], t.points[v[1]], t.points[v[2]]));
      for (int k = 0; k < 3; ++k) add({v[k], md[k], c, md[(k + 2) % 3]});
      continue;
    }
    const bool l0 = md[0] != UINT32_MAX, l1 = md[1] != UINT32_MAX;
    if ((md[2] != UINT32_MAX) != l0 || (md[3] != UINT32_MAX) != l1) {
      throw std::logic_error("pair_triangles: a lane leaves a quad through a side that is not opposite");
    }
    if (l0 && l1) {
      const std::uint32_t c = centre((q.points[md[0]] + q.points[md[1]] + q.points[md[2]] + q.points[md[3]]) * 0.25);
      for (int k = 0; k < 4; ++k) add({v[k], md[k], c, md[(k + 3) % 4]});
    } else if (l0) {
      add({v[0], md[0], md[2], v[3]});
      add({md[0], v[1], v[2], md[2]});
    } else if (l1) {
      add({v[0], v[1], md[1], md[3]});
      add({md[3], md[1], v[2], v[3]});
    } else {
      add({v[0], v[1], v[2], v[3]});
    }
  }
  PairResult r;
  r.mesh = SurfaceMesh::from_poly(q);
  r.face_region = std::move(region);
  r.triangle_region.assign(t.region.begin(), t.region.begin() + static_cast<std::ptrdiff_t>(tri.num_faces()));
  if (!is_connected(r.mesh) || genus(r.mesh) != 0) return fail("the paired mesh is not a sphere");
  if (auto bad = find_non_simple(r.mesh)) return fail("the paired mesh is not simple: " + *bad);
  if (auto bad = find_3connectivity_violation(r.mesh)) return fail("the paired mesh is not 3-connected: " + *bad);
  r.feature_edge.assign(r.mesh.num_edges(), 0);
  for (EdgeId e : r.mesh.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e, 0);
    r.feature_edge[e.idx()] = out_feature.count(key(r.mesh.from(h).idx(), r.mesh.to(h).idx())) > 0;
  }
  for (FaceId f : r.mesh.faces()) {
    const auto v = r.mesh.face_vertices(f);
    for (int k = 0; k < 4; ++k) {
      const Vec3 &p0 = r.mesh.position(v[(k + 3) % 4]), &p1 = r.mesh.position(v[k]), &p2 = r.mesh.position(v[(k + 1) % 4]);
      st.min_corner_sine = std::min(st.min_corner_sine, std::sin(angle(p1, p0, p2)));
    }
  }
  st.quads = r.mesh.num_faces();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.stats = st;
  out.stats = st;
  out.result = std::move(r);
  return out;
}

}  // namespace hexcycle::surface
