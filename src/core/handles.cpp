#include "core/handles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/topology.h"

namespace hexcycle {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

std::int64_t sign(HalfedgeId h) { return (h.idx() & 1u) ? -1 : 1; }

// A rooted spanning tree (or forest part) of the primal graph: into[v] is the halfedge from v's
// parent to v (invalid at the root and at vertices not reached), depth[v] its edge count.
struct Tree {
  std::vector<HalfedgeId> into;
  std::vector<std::uint32_t> depth;
};

// The simple cycle closed by the non-tree halfedge h: tree path from the lowest common ancestor
// of from(h) and to(h) down to from(h), h, tree path up from to(h). Precondition: both ends in
// the same tree. O(depth).
CuttingCycle tree_cycle(const SurfaceMesh& m, const Tree& t, HalfedgeId h) {
  std::uint32_t a = m.from(h).idx();
  std::uint32_t b = m.to(h).idx();
  std::vector<HalfedgeId> down_to_a;  // halfedges into a, a's parent, ... (reversed later)
  std::vector<HalfedgeId> up_from_b;  // halfedges from b upwards
  while (t.depth[a] > t.depth[b]) {
    down_to_a.push_back(t.into[a]);
    a = m.from(t.into[a]).idx();
  }
  while (t.depth[b] > t.depth[a]) {
    up_from_b.push_back(SurfaceMesh::twin(t.into[b]));
    b = m.from(t.into[b]).idx();
  }
  while (a != b) {
    down_to_a.push_back(t.into[a]);
    a = m.from(t.into[a]).idx();
    up_from_b.push_back(SurfaceMesh::twin(t.into[b]));
    b = m.from(t.into[b]).idx();
  }
  CuttingCycle c;
  c.halfedges.assign(down_to_a.rbegin(), down_to_a.rend());
  c.halfedges.push_back(h);
  c.halfedges.insert(c.halfedges.end(), up_from_b.begin(), up_from_b.end());
  for (const HalfedgeId x : c.halfedges) c.vertices.push_back(m.from(x));
  return c;
}

// Signed solid angle / 4π of the segment pair (p1,p2), (p3,p4) (Klenin & Langowski, Biopolymers
// 54, 2000): the Gauss linking integral over the two segments, exactly.
double segment_pair_linking(const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& p4) {
  const Vec3 r13 = p3 - p1, r14 = p4 - p1, r23 = p3 - p2, r24 = p4 - p2;
  const Vec3 n1 = normalized(cross(r13, r14));
  const Vec3 n2 = normalized(cross(r14, r24));
  const Vec3 n3 = normalized(cross(r24, r23));
  const Vec3 n4 = normalized(cross(r23, r13));
  auto as = [](double x) { return std::asin(std::clamp(x, -1.0, 1.0)); };
  const double omega = as(dot(n1, n2)) + as(dot(n2, n3)) + as(dot(n3, n4)) + as(dot(n4, n1));
  const double s = dot(cross(p4 - p3, p2 - p1), r13);
  if (s == 0) return 0;
  return (s > 0 ? omega : -omega) / (4 * std::numbers::pi);
}

// Rank over Q of a small integer matrix (rows × cols), by elimination in long double.
std::size_t rational_rank(const std::vector<long>& a, std::size_t rows, std::size_t cols) {
  std::vector<long double> x(a.begin(), a.end());
  std::size_t rank = 0;
  for (std::size_t c = 0; c < cols && rank < rows; ++c) {
    std::size_t piv = rank;
    for (std::size_t r = rank; r < rows; ++r)
      if (std::fabs(x[r * cols + c]) > std::fabs(x[piv * cols + c])) piv = r;
    if (std::fabs(x[piv * cols + c]) < 1e-9L) continue;
    for (std::size_t k = 0; k < cols; ++k) std::swap(x[piv * cols + k], x[rank * cols + k]);
    for (std::size_t r = rank + 1; r < rows; ++r) {
      const long double f = x[r * cols + c] / x[rank * cols + c];
      for (std::size_t k = c; k < cols; ++k) x[r * cols + k] -= f * x[rank * cols + k];
    }
    ++rank;
  }
  return rank;
}

// Vectors over Z2 in echelon form: each row has a pivot no earlier row has, and is zero at the
// pivots of the rows before it.
struct Mod2Basis {
  std::vector<std::vector<std::uint8_t>> rows;
  std::vector<std::size_t> pivots;
  std::vector<std::uint8_t> reduce(std::span<const std::int64_t> x) const {
    std::vector<std::uint8_t> v(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) v[i] = static_cast<std::uint8_t>(x[i] % 2 != 0);
    for (std::size_t r = 0; r < rows.size(); ++r)
      if (v[pivots[r]])
        for (std::size_t i = 0; i < v.size(); ++i) v[i] ^= rows[r][i];
    return v;
  }
  bool independent(std::span<const std::int64_t> x) const {
    const auto v = reduce(x);
    return std::find(v.begin(), v.end(), std::uint8_t{1}) != v.end();
  }
  void add(std::span<const std::int64_t> x) {
    auto v = reduce(x);
    const auto it = std::find(v.begin(), v.end(), std::uint8_t{1});
    if (it == v.end()) throw std::logic_error("Mod2Basis::add: dependent vector");
    pivots.push_back(static_cast<std::size_t>(it - v.begin()));
    rows.push_back(std::move(v));
  }
};

}  // namespace

std::vector<std::int64_t> HomologyBasis::class_of(std::span<const HalfedgeId> path) const {
  std::vector<std::int64_t> x(rank, 0);
  for (const HalfedgeId h : path) {
    const std::size_t e = SurfaceMesh::edge(h).idx();
    for (std::size_t i = 0; i < rank; ++i) x[i] += sign(h) * edge_class[e * rank + i];
  }
  return x;
}

HomologyBasis homology_basis(const SurfaceMesh& m) {
  const std::size_t nv = m.num_vertices(), ne = m.num_edges(), nf = m.num_faces();
  if (nv == 0) throw std::invalid_argument("homology_basis: empty mesh");
  // Primal breadth-first tree from vertex 0.
  Tree t{std::vector<HalfedgeId>(nv), std::vector<std::uint32_t>(nv, kNone)};
  std::vector<std::uint8_t> in_tree(ne, 0);
  std::vector<std::uint32_t> queue{0};
  t.depth[0] = 0;
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    const VertexId v(queue[qi]);
    const HalfedgeId h0 = m.halfedge(v);
    HalfedgeId h = h0;
    std::size_t steps = 0;
    do {
      const VertexId w = m.to(h);
      if (t.depth[w.idx()] == kNone) {
        t.depth[w.idx()] = t.depth[v.idx()] + 1;
        t.into[w.idx()] = h;
        in_tree[SurfaceMesh::edge(h).idx()] = 1;
        queue.push_back(w.idx());
      }
      h = m.rotate(h);
      if (++steps > m.num_halfedges()) throw std::logic_error("homology_basis: vertex fan does not close");
    } while (h != h0);
  }
  if (queue.size() != nv) throw std::invalid_argument("homology_basis: the mesh is not connected");
  // Dual breadth-first tree of the other edges from face 0.
  std::vector<HalfedgeId> parent_side(nf);  // halfedge of f on the edge to its parent face
  std::vector<std::uint8_t> face_seen(nf, 0), in_cotree(ne, 0);
  std::vector<std::uint32_t> order{0};
  face_seen[0] = 1;
  for (std::size_t qi = 0; qi < order.size(); ++qi) {
    const FaceId f(order[qi]);
    const HalfedgeId h0 = m.halfedge(f);
    HalfedgeId h = h0;
    do {
      const EdgeId e = SurfaceMesh::edge(h);
      const FaceId g = m.face(SurfaceMesh::twin(h));
      if (!in_tree[e.idx()] && !face_seen[g.idx()]) {
        face_seen[g.idx()] = 1;
        in_cotree[e.idx()] = 1;
        parent_side[g.idx()] = SurfaceMesh::twin(h);
        order.push_back(g.idx());
      }
      h = m.next(h);
    } while (h != h0);
  }
  HomologyBasis b;
  std::vector<EdgeId> leftover;
  for (const EdgeId e : m.edges())
    if (!in_tree[e.idx()] && !in_cotree[e.idx()]) leftover.push_back(e);
  if (static_cast<long>(leftover.size()) != 2 - m.euler_characteristic())
    throw std::logic_error("homology_basis: tree-cotree leaves " + std::to_string(leftover.size()) + " edges, not 2 - χ");
  b.rank = leftover.size();
  const std::size_t r = b.rank;
  b.edge_class.assign(ne * r, 0);
  for (std::size_t i = 0; i < r; ++i) b.edge_class[leftover[i].idx() * r + i] = 1;
  // Cotree edges, leaves first: each face boundary sums to zero.
  std::vector<std::int64_t> sum(r);
  for (std::size_t k = order.size(); k-- > 1;) {
    const FaceId f(order[k]);
    const HalfedgeId hp = parent_side[f.idx()];
    std::fill(sum.begin(), sum.end(), 0);
    HalfedgeId h = m.next(hp);
    while (h != hp) {
      const std::size_t e = SurfaceMesh::edge(h).idx();
      for (std::size_t i = 0; i < r; ++i) sum[i] += sign(h) * b.edge_class[e * r + i];
      h = m.next(h);
    }
    const std::size_t ep = SurfaceMesh::edge(hp).idx();
    for (std::size_t i = 0; i < r; ++i) b.edge_class[ep * r + i] = -sign(hp) * sum[i];
  }
  for (const EdgeId e : leftover) {
    CuttingCycle c = tree_cycle(m, t, SurfaceMesh::halfedge(e));
    c.cost = static_cast<double>(c.halfedges.size());
    b.cycles.push_back(std::move(c));
  }
  return b;
}

long linking_number(std::span<const Vec3> a, std::span<const Vec3> b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      s += segment_pair_linking(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()]);
  const double r = std::round(s);
  if (!std::isfinite(s) || std::fabs(s - r) > 0.1)
    throw std::domain_error("linking_number: Gauss sum " + std::to_string(s) + " is not near an integer (the polygons touch)");
  return static_cast<long>(r);
}

std::vector<Vec3> push_off(const SurfaceMesh& m, std::span<const VertexId> cycle, double side) {
  std::vector<Vec3> out;
  out.reserve(cycle.size());
  for (const VertexId v : cycle) {
    const Vec3& p = m.position(v);
    Vec3 n;
    double shortest = std::numeric_limits<double>::infinity();
    const HalfedgeId h0 = m.halfedge(v);
    HalfedgeId h = h0;
    std::size_t steps = 0;
    do {
      const Vec3 to_next = m.position(m.to(h)) - p;
      const Vec3 to_prev = m.position(m.from(m.prev(h))) - p;
      n += cross(to_next, to_prev);
      shortest = std::min(shortest, norm(to_next));
      h = m.rotate(h);
      if (++steps > m.num_halfedges()) throw std::logic_error("push_off: vertex fan does not close");
    } while (h != h0);
    const Vec3 u = normalized(n);
    if (u == Vec3{}) throw std::domain_error("push_off: vertex " + std::to_string(v.idx()) + " has a zero normal");
    out.push_back(p + u * (side * shortest));
  }
  return out;
}

bool SolidHomology::bounds_in_solid(std::span<const HalfedgeId> path) const {
  const auto x = basis.class_of(path);
  const std::size_t r = basis.rank;
  for (std::size_t j = 0; j < r; ++j) {
    std::int64_t s = 0;
    for (std::size_t i = 0; i < r; ++i) s += x[i] * linking[i * r + j];
    if (s != 0) return false;
  }
  return true;
}

SolidHomology solid_homology(const SurfaceMesh& m, double push) {
  SolidHomology sh;
  sh.basis = homology_basis(m);
  const std::size_t r = sh.basis.rank;
  std::vector<std::vector<Vec3>> in, out;
  for (const CuttingCycle& c : sh.basis.cycles) {
    in.push_back(push_off(m, c.vertices, -push));
    out.push_back(push_off(m, c.vertices, push));
  }
  sh.linking.assign(r * r, 0);
  for (std::size_t i = 0; i < r; ++i)
    for (std::size_t j = 0; j < r; ++j) sh.linking[i * r + j] = linking_number(in[i], out[j]);
  sh.kernel_rank = r - rational_rank(sh.linking, r, r);
  if (2 * sh.kernel_rank != r)
    throw std::runtime_error("cutting cycles: the linking matrix has kernel rank " + std::to_string(sh.kernel_rank) +
                             ", not the genus " + std::to_string(r / 2) +
                             " (a self-intersecting surface, or features thinner than the push)");
  return sh;
}

namespace {

// One round's search state: the graph without the chosen cycles' vertices and the data of the
// class tests.
struct Search {
  const SurfaceMesh& m;
  std::span<const double> cost;
  const std::vector<std::uint8_t>& alive;
  const std::vector<std::int64_t>& cls;  // per edge, rank: class of halfedge(e, 0)
  const std::vector<std::int64_t>& psi;  // per edge, rank: its class times L
  const Mod2Basis& chosen;
  std::size_t r;
  // Per root, reused:
  Tree t;
  std::vector<double> dist;
  std::vector<std::int64_t> phi, big_psi;  // per vertex, rank: along the tree path from the root

  // The root's candidate (nullopt if none); fills dist. O(n log n + m · rank).
  std::optional<CuttingCycle> from_root(VertexId root) {
    const std::size_t nv = m.num_vertices();
    const double inf = std::numeric_limits<double>::infinity();
    t.into.assign(nv, HalfedgeId());
    t.depth.assign(nv, kNone);
    dist.assign(nv, inf);
    phi.assign(nv * r, 0);
    big_psi.assign(nv * r, 0);
    std::vector<std::uint8_t> done(nv, 0);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    dist[root.idx()] = 0;
    t.depth[root.idx()] = 0;
    pq.push({0.0, root.idx()});
    while (!pq.empty()) {
      const auto [d, vi] = pq.top();
      pq.pop();
      if (done[vi]) continue;
      done[vi] = 1;
      if (vi != root.idx()) {
        const HalfedgeId in = t.into[vi];
        const std::size_t p = m.from(in).idx(), e = SurfaceMesh::edge(in).idx();
        for (std::size_t i = 0; i < r; ++i) {
          phi[vi * r + i] = phi[p * r + i] + sign(in) * cls[e * r + i];
          big_psi[vi * r + i] = big_psi[p * r + i] + sign(in) * psi[e * r + i];
        }
      }
      const HalfedgeId h0 = m.halfedge(VertexId(vi));
      HalfedgeId h = h0;
      do {
        const std::uint32_t w = m.to(h).idx();
        const double nd = d + cost[SurfaceMesh::edge(h).idx()];
        if (alive[w] && !done[w] && nd < dist[w]) {
          dist[w] = nd;
          t.into[w] = h;
          t.depth[w] = t.depth[vi] + 1;
          pq.push({nd, w});
        }
        h = m.rotate(h);
      } while (h != h0);
    }
    double best_key = inf;
    HalfedgeId best;
    std::vector<std::int64_t> x(r);
    for (const EdgeId e : m.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const std::uint32_t u = m.from(h).idx(), v = m.to(h).idx();
      if (!done[u] || !done[v]) continue;
      if ((t.into[u].valid() && SurfaceMesh::edge(t.into[u]) == e) || (t.into[v].valid() && SurfaceMesh::edge(t.into[v]) == e))
        continue;
      const double key = dist[u] + cost[e.idx()] + dist[v];
      if (!(key < best_key)) continue;
      bool bounds = true;
      for (std::size_t i = 0; i < r && bounds; ++i) bounds = big_psi[u * r + i] + psi[e.idx() * r + i] - big_psi[v * r + i] == 0;
      if (!bounds) continue;
      for (std::size_t i = 0; i < r; ++i) x[i] = phi[u * r + i] + cls[e.idx() * r + i] - phi[v * r + i];
      if (!chosen.independent(x)) continue;
      best_key = key;
      best = h;
    }
    if (!best.valid()) return std::nullopt;
    CuttingCycle c = tree_cycle(m, t, best);
    for (const HalfedgeId h : c.halfedges) c.cost += cost[SurfaceMesh::edge(h).idx()];
    return c;
  }
};

}  // namespace

std::vector<CuttingCycle> cutting_cycles(const SurfaceMesh& m, std::span<const double> edge_cost, const CuttingOptions& options) {
  if (options.max_roots == 0) throw std::invalid_argument("cutting_cycles: max_roots must be at least 1");
  if (!is_connected(m)) throw std::invalid_argument("cutting_cycles: the surface is not connected");
  std::vector<double> cost;
  if (edge_cost.empty()) {
    for (const EdgeId e : m.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      cost.push_back(norm(m.position(m.to(h)) - m.position(m.from(h))));
    }
  } else {
    if (edge_cost.size() != m.num_edges())
      throw std::invalid_argument("cutting_cycles: " + std::to_string(edge_cost.size()) + " edge costs for " +
                                  std::to_string(m.num_edges()) + " edges");
    for (std::size_t e = 0; e < edge_cost.size(); ++e)
      if (!std::isfinite(edge_cost[e]) || edge_cost[e] < 0)
        throw std::invalid_argument("cutting_cycles: edge " + std::to_string(e) + " has cost " + std::to_string(edge_cost[e]) +
                                    " (costs must be finite and >= 0)");
    cost.assign(edge_cost.begin(), edge_cost.end());
  }
  const long g = genus(m);
  if (g <= 0) return {};
  const SolidHomology sh = solid_homology(m, options.push);
  const std::size_t r = sh.basis.rank, ne = m.num_edges(), nv = m.num_vertices();
  std::vector<std::int64_t> psi(ne * r, 0);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t j = 0; j < r; ++j)
      for (std::size_t i = 0; i < r; ++i) psi[e * r + j] += sh.basis.edge_class[e * r + i] * sh.linking[i * r + j];
  std::vector<std::uint8_t> alive(nv, 1);
  Mod2Basis chosen;
  Search s{m, cost, alive, sh.basis.edge_class, psi, chosen, r, {}, {}, {}, {}};
  std::vector<CuttingCycle> result;
  for (long round = 0; round < g; ++round) {
    std::optional<CuttingCycle> best;
    auto consider = [&](VertexId root) {
      auto c = s.from_root(root);
      if (c && (!best || c->cost < best->cost)) best = std::move(c);
    };
    // Farthest-point roots: the next root is the alive vertex farthest from the roots so far
    // (unreached ones first, ties by id).
    std::vector<double> mind(nv, std::numeric_limits<double>::infinity());
    std::vector<std::uint8_t> is_root(nv, 0);
    for (std::size_t k = 0; k < options.max_roots; ++k) {
      std::uint32_t root = kNone;
      for (std::uint32_t v = 0; v < nv; ++v)
        if (alive[v] && !is_root[v] && (root == kNone || mind[v] > mind[root])) root = v;
      if (root == kNone) break;
      is_root[root] = 1;
      consider(VertexId(root));
      for (std::uint32_t v = 0; v < nv; ++v) mind[v] = std::min(mind[v], s.dist[v]);
    }
    // Re-rooting at the best candidate's vertices: a loop is cheapest from a root on it.
    if (best) {
      const std::vector<VertexId> on_best = best->vertices;
      for (std::size_t k = 0; k < on_best.size() && k < options.max_roots; ++k)
        if (!is_root[on_best[k].idx()]) consider(on_best[k]);
    }
    if (!best)
      throw std::runtime_error("cutting cycles: no cycle " + std::to_string(round + 1) + " of " + std::to_string(g) +
                               " disjoint from the ones chosen, bounding in the solid and independent, within " +
                               std::to_string(options.max_roots) + " roots (refine the surface)");
    for (const VertexId v : best->vertices) alive[v.idx()] = 0;
    chosen.add(sh.basis.class_of(best->halfedges));
    result.push_back(std::move(*best));
  }
  return result;
}

long winding_number(const SurfaceMesh& m, const Vec3& p) {
  double total = 0;
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> v = m.face_vertices(f);
    for (std::size_t k = 1; k + 1 < v.size(); ++k) {
      // Van Oosterom–Strackee: the solid angle of triangle (a, b, c) seen from p.
      const Vec3 a = m.position(v[0]) - p, b = m.position(v[k]) - p, c = m.position(v[k + 1]) - p;
      const double la = norm(a), lb = norm(b), lc = norm(c);
      const double num = dot(a, cross(b, c));
      const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
      total += 2 * std::atan2(num, den);
    }
  }
  return std::lround(total / (4 * std::numbers::pi));
}

}  // namespace hexcycle
