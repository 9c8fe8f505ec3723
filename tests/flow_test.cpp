#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <queue>
#include <random>
#include <sstream>

#include "core/errors.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "flow/maxflow.h"
#include "flow/planar_cut.h"
#include "io/dimacs.h"

using namespace hexcycle;
namespace fs = std::filesystem;

namespace {

// Minimum s-t cut by enumerating every node subset: the independent check of max-flow = min-cut.
std::int64_t brute_min_cut(const flow::FlowProblem& p) {
  std::int64_t best = -1;
  for (std::uint32_t mask = 0; mask < (1u << p.num_nodes); ++mask) {
    if (!(mask >> p.source & 1u) || (mask >> p.sink & 1u)) continue;
    std::int64_t cut = 0;
    for (const flow::Arc& a : p.arcs) {
      if ((mask >> a.from & 1u) && !(mask >> a.to & 1u)) cut += a.capacity;
    }
    if (best < 0 || cut < best) best = cut;
  }
  return best;
}

// No arcs yet: n nodes, a random source and a different random sink.
flow::FlowProblem random_terminals(std::mt19937& rng, std::uint32_t n) {
  flow::FlowProblem p;
  p.num_nodes = n;
  p.source = rng() % n;
  do p.sink = rng() % n;
  while (p.sink == p.source);
  return p;
}

}  // namespace

TEST_CASE("push-relabel and Dinic equal the brute-force minimum cut on 600 random tiny graphs") {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 600; ++trial) {
    flow::FlowProblem p = random_terminals(rng, 2 + rng() % 7);
    const int m = static_cast<int>(rng() % 20);
    for (int i = 0; i < m; ++i) {
      flow::Arc a;
      a.from = rng() % p.num_nodes;
      a.to = rng() % p.num_nodes;  // loops and parallel arcs included
      a.capacity = static_cast<std::int64_t>(rng() % 6);
      p.arcs.push_back(a);
      if (rng() % 3 == 0) p.arcs.push_back({a.to, a.from, static_cast<std::int64_t>(rng() % 6)});
    }
    const std::int64_t best = brute_min_cut(p);
    for (const flow::FlowResult& r : {flow::max_flow(p), flow::max_flow_dinic(p)}) {
      CHECK(flow::verify_flow(p, r) == "");
      CHECK(r.value == best);
    }
    const flow::CutResult c = flow::min_cut(p, true);
    CHECK(flow::verify_cut(p, c) == "");
    CHECK(c.value == best);
    CHECK(flow::min_cut(p).source_side == c.source_side);
  }
}

TEST_CASE("push-relabel agrees with Dinic on random sparse graphs and grids, certificates checked") {
  std::mt19937 rng(2026);
  int reversed = 0, forward_after_restart = 0;  // min_cut finishing reversed, and forward after two restarts: both met
  auto check = [&](const flow::FlowProblem& p) {
    const flow::FlowResult a = flow::max_flow(p), b = flow::max_flow_dinic(p);
    const flow::CutResult c = flow::min_cut(p, true);
    reversed += c.stats.reversed;
    forward_after_restart += !c.stats.reversed && c.stats.restarts > 0;
    CHECK(flow::verify_flow(p, a) == "");
    CHECK(flow::verify_flow(p, b) == "");
    CHECK(flow::verify_cut(p, c) == "");
    CHECK(a.value == b.value);
    CHECK(c.value == b.value);
    CHECK(a.source_side == b.source_side);
    CHECK(c.source_side == b.source_side);
  };
  for (int trial = 0; trial < 60; ++trial) {
    flow::FlowProblem p = random_terminals(rng, 20 + rng() % 400);
    const std::uint32_t m = p.num_nodes * (1 + rng() % 6);
    // Many equal labels, or few; every fifth with capacities past 32 bits (64-bit residual arcs).
    const std::int64_t max_cap = trial % 3 == 0 ? 3 : trial % 5 == 1 ? std::int64_t{1} << 40 : 1000000;
    for (std::uint32_t i = 0; i < m; ++i) {
      const flow::Arc a{static_cast<std::uint32_t>(rng() % p.num_nodes), static_cast<std::uint32_t>(rng() % p.num_nodes),
                        static_cast<std::int64_t>(rng() % max_cap)};
      p.arcs.push_back(a);
      // Half of them followed by their reverse (one residual pair in push-relabel).
      if (rng() % 2) p.arcs.push_back({a.to, a.from, static_cast<std::int64_t>(rng() % max_cap)});
    }
    check(p);
  }
  // W x H grids, s feeding the left column and t fed by the right (the shape of bench/flow_bench).
  for (std::uint32_t w : {2u, 7u, 31u, 90u}) {
    const std::uint32_t h = 3 + w / 2;
    flow::FlowProblem p;
    p.num_nodes = w * h + 2;
    p.source = w * h;
    p.sink = w * h + 1;
    auto id = [&](std::uint32_t x, std::uint32_t y) { return y * w + x; };
    for (std::uint32_t y = 0; y < h; ++y)
      for (std::uint32_t x = 0; x < w; ++x) {
        if (x + 1 < w) {
          p.arcs.push_back({id(x, y), id(x + 1, y), 1 + static_cast<std::int64_t>(rng() % 100)});
          p.arcs.push_back({id(x + 1, y), id(x, y), 1 + static_cast<std::int64_t>(rng() % 100)});
        }
        if (y + 1 < h) {
          p.arcs.push_back({id(x, y), id(x, y + 1), 1 + static_cast<std::int64_t>(rng() % 100)});
          p.arcs.push_back({id(x, y + 1), id(x, y), 1 + static_cast<std::int64_t>(rng() % 100)});
        }
      }
    for (std::uint32_t y = 0; y < h; ++y) {
      p.arcs.push_back({p.source, id(0, y), 1000});
      p.arcs.push_back({id(w - 1, y), p.sink, 1000});
    }
    check(p);
  }
  CHECK(reversed > 0);
  CHECK(forward_after_restart > 0);
}

TEST_CASE("classic instance and certificate") {
  // CLRS figure 26.1: max flow 23.
  flow::FlowProblem p;
  p.num_nodes = 6;
  p.source = 0;
  p.sink = 5;
  p.arcs = {{0, 1, 16}, {0, 2, 13}, {2, 1, 4}, {1, 3, 12}, {3, 2, 9}, {2, 4, 14}, {4, 3, 7}, {3, 5, 20}, {4, 5, 4}};
  const flow::FlowResult r = flow::max_flow(p);
  CHECK(r.value == 23);
  CHECK(flow::verify_flow(p, r) == "");
  CHECK(flow::max_flow_dinic(p).value == 23);
  // A broken certificate is caught.
  flow::FlowResult bad = r;
  bad.flow[0] += 1;
  CHECK(flow::verify_flow(p, bad) != "");
  // So is a minimum cut that is not the residual reachable set of s: on s -> a -> t with unit
  // capacities both {s} and {s, a} are minimum cuts; the certificate is {s}.
  flow::FlowProblem path;
  path.num_nodes = 3;
  path.source = 0;
  path.sink = 2;
  path.arcs = {{0, 1, 1}, {1, 2, 1}};
  flow::FlowResult wider = flow::max_flow(path);
  CHECK(flow::verify_flow(path, wider) == "");
  wider.source_side[1] = 1;
  CHECK(flow::verify_flow(path, wider).find("reachable") != std::string::npos);
  // min_cut's certificate: a preflow of the reversed problem, so node 3 of the CLRS instance
  // may send out more than it receives but never less.
  flow::CutResult c = flow::min_cut(p, true);
  CHECK(c.value == 23);
  CHECK(flow::verify_cut(p, c) == "");
  CHECK(c.source_side == r.source_side);
  flow::CutResult more = c;
  more.value += 1;
  CHECK(flow::verify_cut(p, more) != "");
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    if (c.preflow[i] == 0 || p.arcs[i].from == p.source || p.arcs[i].to == p.sink) continue;
    flow::CutResult gains = c;
    gains.preflow[i] -= 1;  // its head now receives less than it sends: allowed only at s and t
    const std::string why = flow::verify_cut(p, gains);
    CHECK(why.find("receives more than it sends") != std::string::npos);
    break;
  }
  CHECK(flow::verify_cut(path, flow::min_cut(path, true)) == "");
  CHECK(flow::min_cut(path).source_side == std::vector<char>{1, 0, 0});
}

TEST_CASE("invalid problems are rejected") {
  flow::FlowProblem p;
  p.num_nodes = 2;
  p.source = 0;
  p.sink = 0;
  CHECK_THROWS_AS(flow::max_flow(p), std::invalid_argument);
  p.sink = 1;
  p.arcs = {{0, 2, 1}};
  CHECK_THROWS_AS(flow::max_flow(p), std::invalid_argument);
  p.arcs = {{0, 1, -1}};
  CHECK_THROWS_AS(flow::max_flow(p), std::invalid_argument);
}

TEST_CASE("DIMACS reader: good file and bad lines with their line numbers") {
  const fs::path dir = fs::temp_directory_path() / "hexcycle_flow_test";
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string good = write("good.max", "c example\np max 4 5\nn 1 s\nn 4 t\na 1 2 3\na 1 3 2\na 2 3 1\na 2 4 2\na 3 4 3\n");
  const flow::FlowProblem p = io::read_dimacs_max(good);
  CHECK(p.num_nodes == 4);
  CHECK(p.arcs.size() == 5);
  CHECK(flow::max_flow(p).value == 5);

  auto line_of = [&](const std::string& text) -> std::size_t {
    try {
      io::read_dimacs_max(write("bad.max", text));
    } catch (const InputError& e) {
      return e.line();
    }
    return 999;
  };
  CHECK(line_of("a 1 2 3\n") == 1);
  CHECK(line_of("p max 3 1\nn 1 s\nn 3 t\na 1 4 3\n") == 4);
  CHECK(line_of("p max 3 1\nn 1 s\nn 3 t\na 1 2 -3\n") == 4);
  CHECK(line_of("p max 3 1\nn 1 s\nn 3 t\na 1 2 x\n") == 4);
  CHECK(line_of("p max 3 1\nn 1 s\nx 3 t\n") == 3);
  CHECK(line_of("p max 3 1\nn 1 s\nn 3 t\n") == 0);  // declared 1 arc, none given
  CHECK(line_of("p max 3 0\nn 1 s\n") == 0);         // no sink
  // Counts that would allocate without bound are refused on the problem line, naming the limit.
  auto message_of = [&](const std::string& text) -> std::string {
    try {
      io::read_dimacs_max(write("big.max", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "<no error>";
  };
  const std::string arcs = "n 1 s\nn 2 t\na 1 2 3\n";
  CHECK(message_of("p max 4 1000000000000000000\n" + arcs).find(":1: the problem line declares 1000000000000000000 arcs") !=
        std::string::npos);
  CHECK(message_of("p max 4 2147484648\n" + arcs).find("a file of this size holds at most") != std::string::npos);
  CHECK(message_of("p max 4294967280 1\n" + arcs).find(":1: node count 4294967280 is above the limit") != std::string::npos);
  CHECK(message_of("p max 4 2\nn 1 s\nn 2 t\na 1 2 9223372036854775807\na 2 3 1\n").find(":5: capacities sum past") !=
        std::string::npos);

  // The executable prints the fixed JSON of DESIGN.md.
  const std::string outf = (dir / "out.json").string();
  const std::string cmd = std::string(HEXCYCLE_BINARY) + " maxflow " + good + " > " + outf;
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(outf);
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK(ss.str() == "{\"flow\":5,\"source_side\":[1]}\n");
  const std::string badcmd = std::string(HEXCYCLE_BINARY) + " maxflow " + (dir / "bad.max").string() + " 2>/dev/null";
  CHECK(WEXITSTATUS(std::system(badcmd.c_str())) == 2);
}

namespace {

// The dart structure of a closed surface mesh (halfedge h is dart h: twins are h ^ 1).
flow::PlanarGraph planar_graph(const SurfaceMesh& m, const std::vector<std::int64_t>& length) {
  flow::PlanarGraph g;
  g.num_vertices = static_cast<std::uint32_t>(m.num_vertices());
  g.num_faces = static_cast<std::uint32_t>(m.num_faces());
  for (HalfedgeId h : m.halfedges()) {
    g.tail.push_back(m.from(h).idx());
    g.next.push_back(m.next(h).idx());
    g.face.push_back(m.face(h).idx());
  }
  g.length = length;
  return g;
}

// Faces within `radius` dual steps of face f.
std::vector<std::uint32_t> face_ball(const flow::PlanarGraph& g, std::uint32_t f, int radius) {
  std::vector<int> d(g.num_faces, -1);
  std::vector<std::uint32_t> order{f};
  d[f] = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::uint32_t x = order[i];
    if (d[x] == radius) continue;
    for (std::uint32_t k = 0; k < g.face.size(); ++k) {
      if (g.face[k] != x || d[g.face[k ^ 1]] >= 0) continue;
      d[g.face[k ^ 1]] = d[x] + 1;
      order.push_back(g.face[k ^ 1]);
    }
  }
  return order;
}

// The minimum cut between the contracted regions by Dinic on the dual.
std::int64_t dual_min_cut(const flow::PlanarGraph& g, const std::vector<std::uint8_t>& region) {
  flow::FlowProblem p;
  p.num_nodes = g.num_faces + 2;
  p.source = g.num_faces;
  p.sink = g.num_faces + 1;
  auto node = [&](std::uint32_t f) { return region[f] == 1 ? p.source : region[f] == 2 ? p.sink : f; };
  for (std::uint32_t e = 0; e < g.length.size(); ++e) {
    p.arcs.push_back({node(g.face[2 * e]), node(g.face[2 * e + 1]), g.length[e]});
    p.arcs.push_back({node(g.face[2 * e + 1]), node(g.face[2 * e]), g.length[e]});
  }
  const flow::FlowResult r = flow::max_flow_dinic(p);
  REQUIRE(flow::verify_flow(p, r) == "");
  return r.value;
}

// The primal view, independent of any flow: the shortest cycle separating S from T. A dual
// breadth-first path from S to T crosses edges X; in the graph without the edges inside S or
// inside T a closed walk separates them iff it uses an odd number of X edges, so the answer is
// the least length(e) + shortest even-parity u-w path over e = (u, w) in X (Dijkstra on the
// parity double cover). Needs S and T each connected through their own edges; -1 if T is not
// reachable.
std::int64_t shortest_separating_cycle(const flow::PlanarGraph& g, const std::vector<std::uint8_t>& region) {
  const std::uint32_t nv = g.num_vertices, nf = g.num_faces;
  const auto ne = static_cast<std::uint32_t>(g.length.size());
  std::vector<std::vector<std::uint32_t>> face_darts(nf);
  for (std::uint32_t d = 0; d < 2 * ne; ++d) face_darts[g.face[d]].push_back(d);
  std::vector<std::uint32_t> parent(nf, UINT32_MAX), queue;
  std::vector<char> seen(nf, 0);
  for (std::uint32_t f = 0; f < nf; ++f)
    if (region[f] == 1) seen[f] = 1, queue.push_back(f);
  std::uint32_t target = UINT32_MAX;
  for (std::size_t qh = 0; qh < queue.size() && target == UINT32_MAX; ++qh)
    for (std::uint32_t d : face_darts[queue[qh]]) {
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
  if (target == UINT32_MAX) return -1;
  std::vector<char> in_x(ne, 0);
  std::vector<std::uint32_t> crossed;
  for (std::uint32_t f = target; parent[f] != UINT32_MAX; f = g.face[parent[f]])
    in_x[parent[f] >> 1] = 1, crossed.push_back(parent[f] >> 1);
  std::vector<std::vector<std::uint32_t>> out(nv);
  for (std::uint32_t d = 0; d < 2 * ne; ++d) {
    const std::uint8_t a = region[g.face[d]], b = region[g.face[d ^ 1]];
    if (!(a == b && a != 0)) out[g.tail[d]].push_back(d);
  }
  std::int64_t best = INT64_MAX;
  for (std::uint32_t e : crossed) {
    std::vector<std::int64_t> dist(2 * nv, INT64_MAX);
    using Item = std::pair<std::int64_t, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    const std::uint32_t src = 2 * g.tail[2 * e + 1], dst = 2 * g.tail[2 * e];
    dist[src] = 0;
    heap.push({0, src});
    while (!heap.empty()) {
      const auto [d, x] = heap.top();
      heap.pop();
      if (d > dist[x]) continue;
      if (x == dst) {
        best = std::min(best, d + g.length[e]);
        break;
      }
      for (std::uint32_t dart : out[x >> 1]) {
        const std::uint32_t y = 2 * g.tail[dart ^ 1] + ((x & 1u) ^ in_x[dart >> 1]);
        if (d + g.length[dart >> 1] < dist[y]) dist[y] = d + g.length[dart >> 1], heap.push({dist[y], y});
      }
    }
  }
  return best;
}

// Whether every face with region r is reached from the first one through faces of region r.
bool connected_region(const flow::PlanarGraph& g, const std::vector<std::uint8_t>& region, std::uint8_t r) {
  std::vector<char> in(g.num_faces, 0);
  std::vector<std::uint32_t> queue;
  for (std::uint32_t f = 0; f < g.num_faces && queue.empty(); ++f)
    if (region[f] == r) in[f] = 1, queue.push_back(f);
  for (std::size_t qh = 0; qh < queue.size(); ++qh)
    for (std::uint32_t d = 0; d < g.face.size(); ++d)
      if (g.face[d] == queue[qh] && region[g.face[d ^ 1]] == r && !in[g.face[d ^ 1]])
        in[g.face[d ^ 1]] = 1, queue.push_back(g.face[d ^ 1]);
  for (std::uint32_t f = 0; f < g.num_faces; ++f)
    if (region[f] == r && !in[f]) return false;
  return true;
}

// The cut's own consistency: S on side 0, T on side 1, edges exactly those between the sides.
std::string check_planar_cut(const flow::PlanarGraph& g, const std::vector<std::uint8_t>& region, const flow::PlanarCut& c) {
  if (c.face_side.size() != g.num_faces) return "face_side size";
  for (std::uint32_t f = 0; f < g.num_faces; ++f)
    if ((region[f] == 1 && c.face_side[f] != 0) || (region[f] == 2 && c.face_side[f] != 1)) return "region on the wrong side";
  std::vector<std::uint32_t> edges;
  std::int64_t cost = 0;
  for (std::uint32_t e = 0; e < g.length.size(); ++e)
    if (c.face_side[g.face[2 * e]] != c.face_side[g.face[2 * e + 1]]) edges.push_back(e), cost += g.length[e];
  if (edges != c.edges) return "edges are not those between the sides";
  if (cost != c.cost) return "cost is not the sum of the edges' lengths";
  return "";
}

}  // namespace

TEST_CASE("planar separating cut: brute force on tiny spheres, shortest cycles and Dinic on random ones") {
  std::mt19937 rng(7);
  int brute = 0, cycles = 0, scattered = 0;
  for (int trial = 0; trial < 160; ++trial) {
    const int n = trial < 60 ? 1 + trial % 2 : 2 + trial % 6;
    const SurfaceMesh m = SurfaceMesh::from_poly(cubed_sphere(n));
    std::vector<std::int64_t> length(m.num_edges());
    for (std::int64_t& l : length) l = trial % 4 == 0 ? 1 : trial % 7 == 3 ? static_cast<std::int64_t>(rng() % 3) : 1 + rng() % 9;
    const flow::PlanarGraph g = planar_graph(m, length);
    std::vector<std::uint8_t> region(g.num_faces, 0);
    if (trial % 5 == 4) {
      // Scattered faces: S and T not connected, S enclosing free faces.
      for (std::uint32_t f = 0; f < g.num_faces; ++f) region[f] = rng() % 4 == 0 ? 1 : rng() % 4 == 0 ? 2 : 0;
      region[rng() % g.num_faces] = 1;
      std::uint32_t b = rng() % g.num_faces;
      while (region[b] == 1) b = (b + 1) % g.num_faces;
      region[b] = 2;
    } else {
      const std::uint32_t a = rng() % g.num_faces;
      std::uint32_t b = rng() % g.num_faces;
      const int ra = n == 1 ? 0 : static_cast<int>(rng() % n), rb = n == 1 ? 0 : static_cast<int>(rng() % n);
      for (std::uint32_t f : face_ball(g, a, ra)) region[f] = 1;
      while (region[b]) b = (b + 1) % g.num_faces;
      for (std::uint32_t f : face_ball(g, b, rb))
        if (!region[f]) region[f] = 2;
    }
    CAPTURE(trial);
    const flow::PlanarSeparator sep(g);
    const flow::PlanarCut c = sep.cut(region, true);
    CHECK(check_planar_cut(g, region, c) == "");
    CHECK(c.cost == flow::planar_separating_cut(g, region).cost);
    CHECK(c.face_side == sep.cut(region).face_side);  // the same cut with or without the certificate
    std::vector<std::uint32_t> free;
    for (std::uint32_t f = 0; f < g.num_faces; ++f)
      if (!region[f]) free.push_back(f);
    if (free.size() <= 16) {
      // Every assignment of the free faces.
      std::int64_t best = INT64_MAX;
      std::vector<std::uint8_t> side(g.num_faces);
      for (std::uint32_t mask = 0; mask < (1u << free.size()); ++mask) {
        for (std::uint32_t f = 0; f < g.num_faces; ++f) side[f] = region[f] == 2;
        for (std::size_t i = 0; i < free.size(); ++i) side[free[i]] = mask >> i & 1u;
        std::int64_t cut = 0;
        for (std::uint32_t e = 0; e < length.size(); ++e) cut += side[g.face[2 * e]] != side[g.face[2 * e + 1]] ? length[e] : 0;
        best = std::min(best, cut);
      }
      CHECK(c.cost == best);
      ++brute;
    }
    CHECK(c.cost == dual_min_cut(g, region));
    if (connected_region(g, region, 1) && connected_region(g, region, 2)) {
      CHECK(c.cost == shortest_separating_cycle(g, region));
      ++cycles;
    } else {
      ++scattered;
    }
  }
  CHECK(brute > 40);
  CHECK(cycles > 100);
  CHECK(scattered > 20);
}

TEST_CASE("planar separating cut: faces only S encloses stay with S; bad input is refused") {
  const SurfaceMesh m = SurfaceMesh::from_poly(cubed_sphere(3));
  flow::PlanarGraph g = planar_graph(m, std::vector<std::int64_t>(m.num_edges(), 1));
  // S: the 8 faces around face 0's ball of radius 1, without face 0 itself; T far away.
  std::vector<std::uint8_t> region(g.num_faces, 0);
  const std::vector<std::uint32_t> ring = face_ball(g, 0, 1);
  for (std::uint32_t f : ring) region[f] = 1;
  region[0] = 0;
  const std::vector<std::uint32_t> far = face_ball(g, 0, 100);
  region[far.back()] = 2;
  const flow::PlanarCut c = flow::planar_separating_cut(g, region);
  CHECK(c.face_side[0] == 0);
  CHECK(check_planar_cut(g, region, c) == "");
  CHECK(c.cost == 4);  // T's quad

  std::fill(region.begin(), region.end(), 0);
  region[0] = 1;
  CHECK_THROWS_AS(flow::planar_separating_cut(g, region), std::invalid_argument);  // no T
  region[5] = 2;
  CHECK(flow::planar_separating_cut(g, region).cost == 4);  // a quad's four sides
  region[6] = 3;
  CHECK_THROWS_AS(flow::planar_separating_cut(g, region), std::invalid_argument);
  region[6] = 0;
  std::vector<std::uint8_t> short_region(3, 0);
  CHECK_THROWS_AS(flow::planar_separating_cut(g, short_region), std::invalid_argument);
  g.length[0] = -1;
  CHECK_THROWS_AS(flow::PlanarSeparator{g}, std::invalid_argument);
  g.length[0] = 1;
  std::swap(g.next[0], g.next[1]);
  CHECK_THROWS_AS(flow::PlanarSeparator{g}, std::invalid_argument);
}
