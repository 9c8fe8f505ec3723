#include "flow/planar_cut.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

namespace hexcycle::flow {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

void validate(const PlanarGraph& g, const std::vector<std::uint8_t>& region) {
  const std::size_t darts = g.tail.size();
  if (darts % 2 || g.next.size() != darts || g.face.size() != darts || g.length.size() != darts / 2)
    throw std::invalid_argument("planar_separating_cut: tail, next and face need one entry per dart, length one per edge");
  if (region.size() != g.num_faces) throw std::invalid_argument("planar_separating_cut: region needs one entry per face");
  std::vector<char> hit(darts, 0);
  for (std::size_t d = 0; d < darts; ++d) {
    if (g.tail[d] >= g.num_vertices || g.face[d] >= g.num_faces || g.next[d] >= darts || hit[g.next[d]]++)
      throw std::invalid_argument("planar_separating_cut: dart " + std::to_string(d) + " has an index out of range or next is not a permutation");
    if (g.face[g.next[d]] != g.face[d] || g.tail[g.next[d]] != g.tail[d ^ 1])
      throw std::invalid_argument("planar_separating_cut: dart " + std::to_string(d) + " and its next do not follow each other on one face");
  }
  for (std::size_t e = 0; e < g.length.size(); ++e)
    if (!(g.length[e] >= 0) || !std::isfinite(g.length[e]))
      throw std::invalid_argument("planar_separating_cut: edge " + std::to_string(e) + " has a negative or non-finite length");
}

}  // namespace

PlanarCut planar_separating_cut(const PlanarGraph& g, const std::vector<std::uint8_t>& region) {
  validate(g, region);
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t nv = g.num_vertices, nf = g.num_faces;
  const auto ne = static_cast<std::uint32_t>(g.length.size());
  std::vector<std::vector<std::uint32_t>> face_darts(nf);
  for (std::uint32_t d = 0; d < 2 * ne; ++d) face_darts[g.face[d]].push_back(d);
  for (std::uint32_t f = 0; f < nf; ++f)
    if (region[f] > 2) throw std::invalid_argument("planar_separating_cut: region of face " + std::to_string(f) + " is not 0, 1 or 2");
  for (std::uint8_t r : {std::uint8_t{1}, std::uint8_t{2}}) {
    // Connected through its own edges: one search from its first face reaches all of it.
    std::vector<char> in(nf, 0);
    std::vector<std::uint32_t> queue;
    for (std::uint32_t f = 0; f < nf && queue.empty(); ++f)
      if (region[f] == r) in[f] = 1, queue.push_back(f);
    if (queue.empty()) throw std::invalid_argument("planar_separating_cut: region " + std::to_string(r) + " is empty");
    for (std::size_t qh = 0; qh < queue.size(); ++qh)
      for (std::uint32_t d : face_darts[queue[qh]]) {
        const std::uint32_t f2 = g.face[d ^ 1];
        if (!in[f2] && region[f2] == r) in[f2] = 1, queue.push_back(f2);
      }
    for (std::uint32_t f = 0; f < nf; ++f)
      if (region[f] == r && !in[f])
        throw std::invalid_argument("planar_separating_cut: region " + std::to_string(r) + " is not connected through its own edges");
  }
  PlanarCut out;
  // γ: a dual breadth-first path from S to T through free faces; X are the edges it crosses.
  std::vector<std::uint32_t> parent(nf, kNone);  // dart crossed into the face
  std::vector<char> seen(nf, 0);
  std::vector<std::uint32_t> queue;
  for (std::uint32_t f = 0; f < nf; ++f)
    if (region[f] == 1) seen[f] = 1, queue.push_back(f);
  std::uint32_t target = kNone;
  for (std::size_t qh = 0; qh < queue.size() && target == kNone; ++qh) {
    const std::uint32_t f = queue[qh];
    for (std::uint32_t d : face_darts[f]) {
      const std::uint32_t f2 = g.face[d ^ 1];
      if (seen[f2]) continue;
      seen[f2] = 1;
      parent[f2] = d;
      if (region[f2] == 2) {
        target = f2;
        break;
      }
      queue.push_back(f2);
    }
  }
  if (target == kNone) throw std::invalid_argument("planar_separating_cut: T cannot be reached from S (graph not connected)");
  std::vector<char> in_x(ne, 0);
  std::vector<std::uint32_t> crossed;
  for (std::uint32_t f = target; parent[f] != kNone; f = g.face[parent[f]]) {
    in_x[parent[f] >> 1] = 1;
    crossed.push_back(parent[f] >> 1);
  }
  out.stats.crossings = crossed.size();
  // G': the edges not inside S nor inside T, as vertex adjacency (CSR of darts by tail).
  std::vector<std::uint32_t> start(nv + 1, 0), adj;
  auto kept = [&](std::uint32_t e) {
    const std::uint8_t a = region[g.face[2 * e]], b = region[g.face[2 * e + 1]];
    return !(a == b && a != 0);
  };
  for (std::uint32_t d = 0; d < 2 * ne; ++d)
    if (kept(d >> 1)) ++start[g.tail[d] + 1];
  for (std::uint32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  adj.resize(start[nv]);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t d = 0; d < 2 * ne; ++d)
      if (kept(d >> 1)) adj[fill[g.tail[d]]++] = d;
  }
  // Dijkstra on the double cover: state 2v + parity; dart d leads from (tail, p) to
  // (tail[d ^ 1], p xor in_x).
  std::vector<double> dist(2 * static_cast<std::size_t>(nv), std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> via(2 * static_cast<std::size_t>(nv), kNone), touched;
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::uint32_t> best_walk;
  for (std::uint32_t e : crossed) {
    const std::uint32_t u = g.tail[2 * e], w = g.tail[2 * e + 1];
    const double le = g.length[e];
    if (le >= best) continue;
    ++out.stats.searches;
    for (std::uint32_t x : touched) dist[x] = std::numeric_limits<double>::infinity(), via[x] = kNone;
    touched.clear();
    heap = {};
    const std::uint32_t src = 2 * w, dst = 2 * u;
    dist[src] = 0;
    touched.push_back(src);
    heap.push({0, src});
    while (!heap.empty()) {
      const auto [d, x] = heap.top();
      heap.pop();
      if (d > dist[x]) continue;
      if (d + le >= best) break;
      ++out.stats.settled;
      if (x == dst) {
        best = d + le;
        best_walk.assign(1, e);
        for (std::uint32_t y = dst; y != src;) {
          const std::uint32_t dart = via[y];
          best_walk.push_back(dart >> 1);
          y = 2 * g.tail[dart] + ((y & 1u) ^ in_x[dart >> 1]);
        }
        break;
      }
      const std::uint32_t v = x >> 1, p = x & 1u;
      for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) {
        const std::uint32_t dart = adj[k];
        const std::uint32_t y = 2 * g.tail[dart ^ 1] + (p ^ in_x[dart >> 1]);
        const double nd = d + g.length[dart >> 1];
        if (nd < dist[y]) {
          if (via[y] == kNone && dist[y] == std::numeric_limits<double>::infinity()) touched.push_back(y);
          dist[y] = nd;
          via[y] = dart;
          heap.push({nd, y});
        }
      }
    }
  }
  if (best_walk.empty()) throw std::logic_error("planar_separating_cut: no cycle of odd parity (S and T not separable)");
  // Sides: the faces reached from S without crossing an edge the walk uses an odd number of
  // times (an even subgraph of odd parity, so T is on the other side).
  std::vector<char> odd(ne, 0);
  for (std::uint32_t e : best_walk) odd[e] ^= 1;
  std::vector<char> side0(nf, 0);
  queue.clear();
  for (std::uint32_t f = 0; f < nf; ++f)
    if (region[f] == 1) side0[f] = 1, queue.push_back(f);
  for (std::size_t qh = 0; qh < queue.size(); ++qh)
    for (std::uint32_t d : face_darts[queue[qh]]) {
      const std::uint32_t f2 = g.face[d ^ 1];
      if (!side0[f2] && !odd[d >> 1]) side0[f2] = 1, queue.push_back(f2);
    }
  out.face_side.resize(nf);
  for (std::uint32_t f = 0; f < nf; ++f) {
    out.face_side[f] = side0[f] ? 0 : 1;
    if (region[f] == 2 && side0[f]) throw std::logic_error("planar_separating_cut: the odd cycle does not separate S from T");
  }
  for (std::uint32_t e = 0; e < ne; ++e)
    if (out.face_side[g.face[2 * e]] != out.face_side[g.face[2 * e + 1]]) out.edges.push_back(e), out.cost += g.length[e];
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace hexcycle::flow
