// flow_bench: CPU time of flow::max_flow (push-relabel, what `hexcycle maxflow` runs) against
// LEMON's Preflow (both phases: the flow, not only the cut) on the same instances, in one run,
// and Dinic (flow::max_flow_dinic) up to --dinic-max nodes (default 200000).
//   flow_bench [--grid W H] [--random N] [--seed S] [--dinic-max N] [--no-lemon]
// Without --grid/--random: grids of 10^4, 10^5 and 10^6 nodes and random sparse graphs of
// 10^4 and 10^5 nodes. (The planar separating cut on surfaces: planar_cut_bench.) Grids: W x H nodes, arcs both ways between 4-neighbours with capacities
// uniform in 1..10^4, s feeding every node of the left column and t fed by every node of the
// right one (capacity 10^6). Random sparse: N nodes, 4N arcs between uniform random ends,
// capacities 1..10^4, s feeding and t fed by 100 random nodes each (capacity 10^6).
// CPU times of the solve: ours includes building its residual graph from the arc list and
// returning the flow per arc and the cut; lemon_cpu is Preflow's constructor and run() on a
// SmartDigraph built beforehand, lemon_all adds building that graph and its capacity map from
// the same arc list; ratio = LEMON / ours. Every result of ours passes verify_flow, and the
// values must agree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "bench_util.h"
#include "flow/maxflow.h"

#ifdef HEXCYCLE_HAVE_LEMON
#include <lemon/preflow.h>
#include <lemon/smart_graph.h>
#endif

using namespace hexcycle;

namespace {

flow::FlowProblem grid(std::uint32_t w, std::uint32_t h, std::mt19937& rng) {
  flow::FlowProblem p;
  p.num_nodes = w * h + 2;
  p.source = w * h;
  p.sink = w * h + 1;
  std::uniform_int_distribution<std::int64_t> cap(1, 10000);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::uint32_t v = y * w + x;
      if (x + 1 < w) p.arcs.push_back({v, v + 1, cap(rng)}), p.arcs.push_back({v + 1, v, cap(rng)});
      if (y + 1 < h) p.arcs.push_back({v, v + w, cap(rng)}), p.arcs.push_back({v + w, v, cap(rng)});
    }
  for (std::uint32_t y = 0; y < h; ++y) {
    p.arcs.push_back({p.source, y * w, 1000000});
    p.arcs.push_back({y * w + w - 1, p.sink, 1000000});
  }
  return p;
}

flow::FlowProblem random_sparse(std::uint32_t n, std::mt19937& rng) {
  flow::FlowProblem p;
  p.num_nodes = n + 2;
  p.source = n;
  p.sink = n + 1;
  std::uniform_int_distribution<std::uint32_t> node(0, n - 1);
  std::uniform_int_distribution<std::int64_t> cap(1, 10000);
  for (std::uint32_t i = 0; i < 4 * n; ++i) p.arcs.push_back({node(rng), node(rng), cap(rng)});
  for (int i = 0; i < 100; ++i) {
    p.arcs.push_back({p.source, node(rng), 1000000});
    p.arcs.push_back({node(rng), p.sink, 1000000});
  }
  return p;
}

double cpu_now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

#ifdef HEXCYCLE_HAVE_LEMON
// cpu: Preflow alone; total: building the SmartDigraph and its capacity map too (from the
// same arc list our solver starts from).
std::int64_t lemon_preflow(const flow::FlowProblem& p, double& cpu, double& total) {
  using namespace lemon;
  const double b0 = cpu_now();
  SmartDigraph g;
  g.reserveNode(static_cast<int>(p.num_nodes));
  g.reserveArc(static_cast<int>(p.arcs.size()));
  std::vector<SmartDigraph::Node> nodes;
  for (std::uint32_t v = 0; v < p.num_nodes; ++v) nodes.push_back(g.addNode());
  SmartDigraph::ArcMap<std::int64_t> cap(g);
  for (const flow::Arc& a : p.arcs) cap[g.addArc(nodes[a.from], nodes[a.to])] = a.capacity;
  const double c0 = cpu_now();
  Preflow<SmartDigraph, SmartDigraph::ArcMap<std::int64_t>> pf(g, cap, nodes[p.source], nodes[p.sink]);
  pf.run();
  cpu = cpu_now() - c0;
  total = cpu_now() - b0;
  return pf.flowValue();
}
#endif

struct Options {
  std::uint32_t dinic_max = 200000;  // Dinic takes about 430 s on the 10^6-node grid
  bool lemon = true;
};

void run_case(const std::string& label, const flow::FlowProblem& p, const Options& opt) {
  bench::run_in_child(label, 22, [&] {
    const double c0 = cpu_now();
    const flow::FlowResult r = flow::max_flow(p);
    const double ours = cpu_now() - c0;
    const std::string bad = flow::verify_flow(p, r);
    if (!bad.empty()) throw std::runtime_error("certificate: " + bad);
    std::string dinic = "-", lemon = "-", ratio = "-", lemon_total = "-", ratio_total = "-";
    char buf[96];
    if (p.num_nodes <= opt.dinic_max) {
      const double d0 = cpu_now();
      const flow::FlowResult d = flow::max_flow_dinic(p);
      std::snprintf(buf, sizeof buf, "%.3f", cpu_now() - d0);
      dinic = buf;
      if (d.value != r.value) throw std::runtime_error("Dinic's value differs");
    }
#ifdef HEXCYCLE_HAVE_LEMON
    if (opt.lemon) {
      double cpu = 0, total = 0;
      if (lemon_preflow(p, cpu, total) != r.value) throw std::runtime_error("LEMON's value differs");
      std::snprintf(buf, sizeof buf, "%.3f", cpu);
      lemon = buf;
      std::snprintf(buf, sizeof buf, "%.1f", cpu / std::max(ours, 1e-6));
      ratio = buf;
      std::snprintf(buf, sizeof buf, "%.3f", total);
      lemon_total = buf;
      std::snprintf(buf, sizeof buf, "%.1f", total / std::max(ours, 1e-6));
      ratio_total = buf;
    }
#endif
    std::printf("%-22s %9u %9zu %14lld %9.3f %9s %9s %6s %9s %6s %9zu %7zu %5zu %8.0f\n", label.c_str(), p.num_nodes,
                p.arcs.size(), static_cast<long long>(r.value), ours, dinic.c_str(), lemon.c_str(), ratio.c_str(),
                lemon_total.c_str(), ratio_total.c_str(), r.stats.relabels, r.stats.global_relabels, r.stats.gaps,
                bench::peak_rss_mib());
  });
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  unsigned seed = 1;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> grids;
  std::vector<std::uint32_t> randoms;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--grid" && i + 2 < argc) {
      grids.push_back({static_cast<std::uint32_t>(std::atoi(argv[i + 1])), static_cast<std::uint32_t>(std::atoi(argv[i + 2]))});
      i += 2;
    } else if (a == "--random" && i + 1 < argc) {
      randoms.push_back(static_cast<std::uint32_t>(std::atoi(argv[++i])));
    } else if (a == "--seed" && i + 1 < argc) {
      seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (a == "--dinic-max" && i + 1 < argc) {
      opt.dinic_max = static_cast<std::uint32_t>(std::atoi(argv[++i]));
    } else if (a == "--no-lemon") {
      opt.lemon = false;
    } else {
      std::fprintf(stderr, "usage: flow_bench [--grid W H] [--random N] [--seed S] [--dinic-max N] [--no-lemon]\n");
      return 2;
    }
  }
  if (grids.empty() && randoms.empty()) {
    grids = {{100, 100}, {316, 316}, {1000, 1000}};
    randoms = {10000, 100000};
  }
#ifndef HEXCYCLE_HAVE_LEMON
  std::printf("(LEMON not found: no peer column)\n");
#endif
  std::printf("%-22s %9s %9s %14s %9s %9s %9s %6s %9s %6s %9s %7s %5s %8s\n", "instance", "nodes", "arcs", "flow", "ours_cpu",
              "dinic_cpu", "lemon_cpu", "ratio", "lemon_all", "ratio", "relabels", "global", "gaps", "peak_MiB");
  for (const auto& [w, h] : grids) {
    std::mt19937 rng(seed);
    run_case("grid " + std::to_string(w) + "x" + std::to_string(h), grid(w, h, rng), opt);
  }
  for (std::uint32_t n : randoms) {
    std::mt19937 rng(seed);
    run_case("random " + std::to_string(n), random_sparse(n, rng), opt);
  }
  return 0;
}
