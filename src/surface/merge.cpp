#include "surface/merge.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <queue>
#include <set>
#include <stdexcept>
#include <tuple>

#include "surface/quadrangulate.h"

namespace hexcycle::surface {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The split quality of a polygon as quadrangulate() splits it (a triangle around triangle_centre()).
double face_split_sine(const std::vector<Vec3>& p) {
  const Vec3 n = newell_normal(p);
  if (p.size() == 3) return split_sine(p, triangle_centre(p[0], p[1], p[2]), n);
  return polygon_split_sine(p, n);
}

}  // namespace

double polygon_split_sine(const std::vector<Vec3>& p, const Vec3& n) {
  Vec3 c;
  for (const Vec3& x : p) c += x;
  return split_sine(p, c / static_cast<double>(p.size()), n);
}

std::size_t split_self_crossings(const SurfaceMesh& polygons) {
  constexpr std::uint32_t kNone = UINT32_MAX;
  std::vector<std::uint32_t> orbit(polygons.num_halfedges(), kNone);
  std::uint32_t next_orbit = 0;
  for (HalfedgeId h : polygons.halfedges()) {
    if (orbit[h.idx()] != kNone) continue;
    for (HalfedgeId g = h; orbit[g.idx()] == kNone; g = polygons.next(SurfaceMesh::twin(polygons.next(g))))
      orbit[g.idx()] = next_orbit;
    ++next_orbit;
  }
  std::size_t crossings = 0;
  for (HalfedgeId h : polygons.halfedges()) crossings += orbit[h.idx()] == orbit[polygons.next(h).idx()] ? 1 : 0;
  return crossings;
}

MergeResult merge_coplanar(const SurfaceMesh& m, const std::vector<char>& feature_edge, const MergeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nf = m.num_faces();
  if (!feature_edge.empty() && feature_edge.size() != m.num_edges()) {
    throw std::logic_error("merge_coplanar: feature_edge does not have one flag per edge");
  }
  const double cos_plane = std::cos(options.plane_angle_deg * kPi / 180);
  const double min_turn = std::sin((180 - options.max_corner_deg) * kPi / 180);  // sine of the smallest turn at a corner

  // Each face's polygon (named by its smallest face), the polygon's faces and boundary as
  // halfedges in order, and a version that changes when it grows.
  std::vector<std::uint32_t> owner(nf);
  std::vector<std::vector<std::uint32_t>> members(nf);
  std::vector<std::vector<HalfedgeId>> cycle(nf);
  std::vector<std::uint32_t> version(nf, 0);
  std::vector<Vec3> normal(nf);
  std::vector<double> quality(nf);
  for (FaceId f : m.faces()) {
    owner[f.idx()] = f.idx();
    members[f.idx()] = {f.idx()};
    HalfedgeId h = m.halfedge(f);
    std::vector<Vec3> p;
    for (std::uint32_t k = 0; k < m.valence(f); ++k, h = m.next(h)) {
      cycle[f.idx()].push_back(h);
      p.push_back(m.position(m.from(h)));
    }
    normal[f.idx()] = newell_normal(p);
    quality[f.idx()] = face_split_sine(p);
  }
  const std::vector<double> face_quality = quality;  // a face's own, restored when it is split back

  // The polygons' boundaries as links between the input's halfedges (kNone: a removed edge).
  // The chords of their split are the orbits of h -> link(twin(link(h))) (merge.h); the count
  // of corners (h, link(h)) whose two sides lie on one chord.
  constexpr std::uint32_t kNone = UINT32_MAX;
  std::vector<std::uint32_t> link(m.num_halfedges()), back(m.num_halfedges());
  for (HalfedgeId h : m.halfedges()) {
    link[h.idx()] = m.next(h).idx();
    back[h.idx()] = m.prev(h).idx();
  }
  std::vector<std::uint32_t> orbit(m.num_halfedges());
  const auto self_crossing_corners = [&] {
    std::fill(orbit.begin(), orbit.end(), kNone);
    std::uint32_t next_orbit = 0;
    for (std::uint32_t h = 0; h < link.size(); ++h) {
      if (link[h] == kNone || orbit[h] != kNone) continue;
      for (std::uint32_t g = h; orbit[g] == kNone; g = link[link[g] ^ 1u]) orbit[g] = next_orbit;
      ++next_orbit;
    }
    std::size_t bad = 0;
    for (std::uint32_t h = 0; h < link.size(); ++h) bad += link[h] != kNone && orbit[h] == orbit[link[h]] ? 1 : 0;
    return bad;
  };
  // Removes edge e from the links: its two polygons' boundaries become one.
  const auto unlink = [&](EdgeId e) {
    const std::uint32_t h = SurfaceMesh::halfedge(e).idx(), t = h ^ 1u;
    const std::uint32_t a = back[h], b = link[h], c = back[t], d = link[t];
    link[a] = d, back[d] = a, link[c] = b, back[b] = c;
    link[h] = link[t] = back[h] = back[t] = kNone;
  };

  // The merge across edge e, if allowed: the merged cycle and its split sine.
  struct Merge {
    std::vector<HalfedgeId> cycle;
    double sine = 0;
  };
  const auto evaluate = [&](EdgeId e) -> std::optional<Merge> {
    const HalfedgeId h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const std::uint32_t fp = m.face(h).idx(), fq = m.face(t).idx();
    const std::uint32_t p = owner[fp], q = owner[fq];
    if (p == q || (!feature_edge.empty() && feature_edge[e.idx()])) return std::nullopt;
    if (m.group(m.face(h)) != m.group(m.face(t))) return std::nullopt;
    if (dot(normal[fp], normal[fq]) < cos_plane || dot(normal[p], normal[q]) < cos_plane) return std::nullopt;
    if (cycle[p].size() + cycle[q].size() - 2 > options.max_sides) return std::nullopt;
    Merge r;
    const auto append_after = [&](const std::vector<HalfedgeId>& c, HalfedgeId skip) {
      const auto at = static_cast<std::size_t>(std::find(c.begin(), c.end(), skip) - c.begin());
      for (std::size_t k = 1; k < c.size(); ++k) r.cycle.push_back(c[(at + k) % c.size()]);
    };
    append_after(cycle[p], h);
    append_after(cycle[q], t);
    // No repeated vertex, no second edge with itself or with a neighbour.
    std::vector<std::uint32_t> verts, neighbours;
    for (HalfedgeId g : r.cycle) {
      verts.push_back(m.from(g).idx());
      const std::uint32_t o = owner[m.face(SurfaceMesh::twin(g)).idx()];
      if (o == p || o == q) return std::nullopt;
      neighbours.push_back(o);
    }
    std::sort(verts.begin(), verts.end());
    std::sort(neighbours.begin(), neighbours.end());
    if (std::adjacent_find(verts.begin(), verts.end()) != verts.end()) return std::nullopt;
    if (std::adjacent_find(neighbours.begin(), neighbours.end()) != neighbours.end()) return std::nullopt;
    // Convex, every corner turning by more than 180° - max_corner_deg.
    std::vector<Vec3> pts;
    for (HalfedgeId g : r.cycle) pts.push_back(m.position(m.from(g)));
    const Vec3 n = normal[p];
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Vec3 a = pts[k] - pts[(k + pts.size() - 1) % pts.size()], b = pts[(k + 1) % pts.size()] - pts[k];
      const Vec3 x = cross(a, b);
      if (!(dot(x, n) > min_turn * norm(a) * norm(b))) return std::nullopt;
    }
    r.sine = polygon_split_sine(pts, n);
    if (r.sine < std::min(options.min_split_sine, std::min(quality[p], quality[q]))) return std::nullopt;
    return r;
  };

  // Best split first, then the smaller edge id; an entry is stale when a side grew since.
  using Entry = std::tuple<double, std::uint32_t, std::uint32_t, std::uint32_t>;  // sine, -edge order, versions
  const auto cmp = [](const Entry& a, const Entry& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
    return std::get<1>(a) > std::get<1>(b);
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(cmp)> queue(cmp);
  const auto push = [&](EdgeId e) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    if (auto r = evaluate(e)) {
      const std::uint32_t p = owner[m.face(h).idx()], q = owner[m.face(SurfaceMesh::twin(h)).idx()];
      queue.emplace(r->sine, e.idx(), version[p], version[q]);
    }
  };
  MergeResult res;
  res.stats.faces_before = nf;
  {
    for (EdgeId e : m.edges()) push(e);
    while (!queue.empty()) {
      const auto [sine, ei, vp, vq] = queue.top();
      queue.pop();
      const EdgeId e(ei);
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const std::uint32_t p = owner[m.face(h).idx()], q = owner[m.face(SurfaceMesh::twin(h)).idx()];
      if (p == q || version[p] != vp || version[q] != vq) continue;
      auto r = evaluate(e);
      if (!r) continue;  // a neighbour's merge made it invalid: it stays so
      unlink(e);
      const std::uint32_t keep = std::min(p, q), gone = std::max(p, q);
      for (std::uint32_t f : members[gone]) owner[f] = keep;
      members[keep].insert(members[keep].end(), members[gone].begin(), members[gone].end());
      members[gone].clear();
      cycle[keep] = std::move(r->cycle);
      cycle[gone].clear();
      quality[keep] = r->sine;
      normal[keep] = normal[p];
      ++version[keep];
      ++res.stats.merges;
      for (HalfedgeId g : cycle[keep]) push(SurfaceMesh::edge(g));
    }
  }

  // Then, while a chord crosses itself, merged polygons are split back into their faces: in
  // each round, for every chord that crosses itself, the merged polygon with the most corners
  // where it does (ties: the smaller id). A chord crossing itself has a passage in a merged
  // polygon (through triangles only it runs around a vertex), so each round splits one back.
  const auto restore_links = [&](std::uint32_t r) {
    for (std::uint32_t f : members[r]) {
      HalfedgeId h = m.halfedge(FaceId(f));
      for (std::uint32_t k = 0; k < m.valence(FaceId(f)); ++k, h = m.next(h)) {
        link[h.idx()] = m.next(h).idx();
        back[h.idx()] = m.prev(h).idx();
      }
    }
  };
  res.stats.merges_first = res.stats.merges;
  std::size_t work = 0;
  while (self_crossing_corners() > 0) {
    // Per self-crossing chord: its corners per merged polygon, and whether it crosses itself.
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> corners;  // (chord, polygon) -> corners
    std::vector<char> bad(link.size(), 0);
    for (std::uint32_t h = 0; h < link.size(); ++h) {
      if (link[h] == kNone || orbit[h] != orbit[link[h]]) continue;
      bad[orbit[h]] = 1;
      const std::uint32_t r = owner[m.face(HalfedgeId(h)).idx()];
      if (members[r].size() > 1) ++corners[{orbit[h], r}];
    }
    std::map<std::uint32_t, std::pair<std::size_t, std::uint32_t>> pick;  // chord -> (corners, polygon)
    for (const auto& [key, count] : corners) {
      auto it = pick.find(key.first);
      if (it == pick.end() || count > it->second.first) pick[key.first] = {count, key.second};
    }
    for (std::uint32_t h = 0; h < link.size(); ++h) {  // crossings in triangles only: the chord's first merged polygon
      const std::uint32_t r = owner[m.face(HalfedgeId(h)).idx()];
      if (link[h] != kNone && bad[orbit[h]] && members[r].size() > 1 && !pick.count(orbit[h])) pick[orbit[h]] = {0, r};
    }
    std::set<std::uint32_t> split;
    for (std::uint32_t c = 0; c < link.size(); ++c) {
      if (bad[c] && !pick.count(c)) throw std::logic_error("merge_coplanar: a chord crosses itself through unmerged faces only");
    }
    for (const auto& [chord, choice] : pick) split.insert(choice.second);
    if (work > options.max_work) {
      // Past the last bound, every merged polygon goes: the input comes back.
      res.stats.gave_up = true;
      for (std::uint32_t r = 0; r < nf; ++r) {
        if (owner[r] == r && members[r].size() > 1) split.insert(r);
      }
    } else if (work > options.gentle_work) {
      // Past the budget, every merged polygon with such a corner goes at once, and every merged
      // polygon on a chord whose crossings are all in triangles.
      for (const auto& [key, count] : corners) split.insert(key.second);
      for (std::uint32_t h = 0; h < link.size(); ++h) {
        const std::uint32_t r = owner[m.face(HalfedgeId(h)).idx()];
        if (link[h] != kNone && bad[orbit[h]] && members[r].size() > 1 && pick.at(orbit[h]).first == 0) split.insert(r);
      }
    }
    work += link.size();
    for (const std::uint32_t best : split) {
      restore_links(best);
      res.stats.merges -= members[best].size() - 1;
      ++res.stats.split_back;
      for (std::uint32_t f : std::vector<std::uint32_t>(members[best])) {
        owner[f] = f;
        members[f] = {f};
        quality[f] = face_quality[f];
      }
    }
    ++res.stats.split_rounds;
  }

  // The output: polygons in order of their first face; an unmerged face keeps its start.
  PolyMesh out;
  for (VertexId v : m.vertices()) out.points.push_back(m.position(v));
  std::vector<std::uint32_t> index(nf, UINT32_MAX);
  res.polygon.resize(nf);
  res.stats.min_split_sine = 1;
  for (FaceId f : m.faces()) {
    const std::uint32_t r = owner[f.idx()];
    if (index[r] == UINT32_MAX) {
      index[r] = static_cast<std::uint32_t>(out.num_faces());
      std::vector<std::uint32_t> vs;
      if (members[r].size() == 1) {
        for (VertexId v : m.face_vertices(FaceId(r))) vs.push_back(v.idx());
      } else {
        std::vector<HalfedgeId> c = cycle[r];
        std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
        for (HalfedgeId g : c) vs.push_back(m.from(g).idx());
      }
      out.add_face(vs, m.group(FaceId(r)));
      res.stats.max_sides = std::max(res.stats.max_sides, vs.size());
      res.stats.min_split_sine = std::min(res.stats.min_split_sine, quality[r]);
    }
    res.polygon[f.idx()] = index[r];
  }
  res.mesh = SurfaceMesh::from_poly(out);
  res.mesh.validate();
  if (res.mesh.num_vertices() != m.num_vertices() || res.mesh.euler_characteristic() != m.euler_characteristic()) {
    throw std::logic_error("merge_coplanar: the merged mesh lost a vertex or changed its Euler characteristic");
  }
  if (split_self_crossings(res.mesh) != 0)
    throw std::logic_error("merge_coplanar: a chord of the merged mesh's split crosses itself");
  if (!feature_edge.empty()) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, char> flag;
    for (EdgeId e : m.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const std::uint32_t a = m.from(h).idx(), b = m.to(h).idx();
      flag[{std::min(a, b), std::max(a, b)}] = feature_edge[e.idx()];
    }
    for (EdgeId e : res.mesh.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const std::uint32_t a = res.mesh.from(h).idx(), b = res.mesh.to(h).idx();
      res.feature_edge.push_back(flag.at({std::min(a, b), std::max(a, b)}));
    }
  }
  res.stats.polygons = res.mesh.num_faces();
  res.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace hexcycle::surface
