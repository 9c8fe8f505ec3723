// planar_cut_bench: CPU time of flow::PlanarSeparator::cut (without and with its certificate)
// against flow::max_flow (push-relabel, both phases) on the same contracted dual, on the §4
// separator's kind of instance, cubed spheres of 6 n² quads.
//   planar_cut_bench [N ...]     (default: 41 129 409, about 10^4, 10^5 and 10^6 quads)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_util.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "flow/maxflow.h"
#include "flow/planar_cut.h"

using namespace hexcycle;

namespace {

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// The §4 separator's cut on a cubed sphere of 6 n² quads: S and T are the 30% of the faces
// nearest to face 0 and to the face farthest from it (dual breadth-first order), edge lengths
// round(1000 · length / mean length). The separator is built once (outside the times); both
// exact, so the values must agree.
void run_sphere(int n) {
  bench::run_in_child("sphere n=" + std::to_string(n), 22, [&] {
    const SurfaceMesh m = SurfaceMesh::from_poly(cubed_sphere(n));
    const auto nf = static_cast<std::uint32_t>(m.num_faces());
    flow::PlanarGraph g;
    g.num_vertices = static_cast<std::uint32_t>(m.num_vertices());
    g.num_faces = nf;
    for (HalfedgeId h : m.halfedges()) {
      g.tail.push_back(m.from(h).idx());
      g.next.push_back(m.next(h).idx());
      g.face.push_back(m.face(h).idx());
    }
    std::vector<double> length;
    double mean = 0;
    for (EdgeId e : m.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e, 0);
      length.push_back(norm(m.position(m.to(h)) - m.position(m.from(h))));
      mean += length.back();
    }
    mean /= static_cast<double>(length.size());
    for (double l : length) g.length.push_back(std::max<std::int64_t>(1, std::llround(1000 * l / mean)));
    auto order_from = [&](std::uint32_t f0) {
      std::vector<std::uint32_t> order{f0};
      std::vector<char> seen(nf, 0);
      seen[f0] = 1;
      for (std::size_t i = 0; i < order.size(); ++i) {
        const HalfedgeId h0 = m.halfedge(FaceId(order[i]));
        HalfedgeId h = h0;
        do {
          const std::uint32_t f2 = m.face(SurfaceMesh::twin(h)).idx();
          if (!seen[f2]) seen[f2] = 1, order.push_back(f2);
          h = m.next(h);
        } while (h != h0);
      }
      return order;
    };
    const std::vector<std::uint32_t> from0 = order_from(0);
    const std::vector<std::uint32_t> from_far = order_from(from0.back());
    std::vector<std::uint8_t> region(nf, 0);
    const auto take = static_cast<std::size_t>(0.3 * nf);
    for (std::size_t i = 0; i < take; ++i) region[from0[i]] = 1;
    for (std::size_t i = 0, got = 0; got < take && i < nf; ++i)
      if (!region[from_far[i]]) region[from_far[i]] = 2, ++got;
    const flow::PlanarSeparator separator(g);
    const double c0 = cpu_now();
    const flow::PlanarCut cut = separator.cut(region);
    const double planar = cpu_now() - c0;
    const double k0 = cpu_now();
    const flow::PlanarCut certified = separator.cut(region, true);
    const double planar_certified = cpu_now() - k0;
    if (certified.face_side != cut.face_side) throw std::runtime_error("the certified cut differs");
    flow::FlowProblem p;
    p.num_nodes = nf + 2;
    p.source = nf;
    p.sink = nf + 1;
    auto node = [&](std::uint32_t f) { return region[f] == 1 ? p.source : region[f] == 2 ? p.sink : f; };
    for (std::uint32_t e = 0; e < g.length.size(); ++e) {
      const std::uint32_t a = node(g.face[2 * e]), b = node(g.face[2 * e + 1]);
      if (a == b) continue;
      const std::int64_t c = g.length[e];
      p.arcs.push_back({a, b, c});
      p.arcs.push_back({b, a, c});
    }
    const double f0 = cpu_now();
    const flow::FlowResult r = flow::max_flow(p);
    const double pr = cpu_now() - f0;
    if (r.value != cut.cost) throw std::runtime_error("planar cut and max flow differ");
    std::printf(
        "%-22s %9u quads, cut %lld (%zu edges): planar cut %.3f s, certified %.3f s (%zu nodes, %zu relabels), "
        "min_cut %.3f s wall (residual graph %.3f s CPU, %zu restarts), max_flow %.3f s, %.0f MiB\n",
        ("sphere n=" + std::to_string(n)).c_str(), nf, static_cast<long long>(cut.cost), cut.edges.size(), planar,
        planar_certified, cut.stats.nodes, cut.stats.flow.relabels, cut.stats.flow.seconds, cut.stats.flow.build_seconds,
        cut.stats.flow.restarts, pr, bench::peak_rss_mib());
  });
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {41, 129, 409};
  for (int n : sizes) run_sphere(n);
  return 0;
}
