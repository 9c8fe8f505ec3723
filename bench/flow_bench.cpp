// flow_bench: CPU time of flow::min_cut (what `hexcycle maxflow` runs: the value and the cut)
// against LEMON's Preflow::runMinCut (its first phase), and of flow::max_flow (a flow per arc
// too) against Preflow::run (both phases), on the same instances in one run; Dinic
// (flow::max_flow_dinic) up to --dinic-max nodes (default 200000).
//   flow_bench [--grid W H] [--random N] [--seed S] [--seeds K] [--dinic-max N] [--repeat R]
//              [--no-lemon]
// --seeds K: K random graphs per size (seeds S .. S+K-1) and a row of their sums; --repeat R:
// every timing is the least of R runs, each in a fresh process (default 1). Without
// --grid/--random: grids of 10^4, 10^5 and 10^6 nodes and random sparse graphs of 10^4 and 10^5
// nodes (the planar separating cut on surfaces: planar_cut_bench).
// Grids: W x H nodes, arcs both ways between 4-neighbours with capacities uniform in 1..10^4, s
// feeding every node of the left column and t fed by every node of the right one (capacity
// 10^6). Random sparse: N nodes, 4N arcs between uniform random ends, capacities 1..10^4, s
// feeding and t fed by 100 random nodes each (capacity 10^6).
// Columns: ours from the arc list (building the residual graph included), solve without that
// build; LEMON's Preflow (constructor and runMinCut() or run()) on a SmartDigraph built
// beforehand, l_bld building that graph and its capacity map from the same arc list;
// x = LEMON / solve, x_all = (LEMON + l_bld) / ours. Every result of ours passes verify_cut or
// verify_flow, the cuts of min_cut and max_flow are the same, and the values agree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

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
struct LemonTimes {
  double build = 0, min_cut = 0, run = 0;
};

// run_min_cut: runMinCut(), else run(); returns the value.
std::int64_t lemon_preflow(const flow::FlowProblem& p, bool run_min_cut, LemonTimes& times) {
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
  times.build = c0 - b0;
  Preflow<SmartDigraph, SmartDigraph::ArcMap<std::int64_t>> pf(g, cap, nodes[p.source], nodes[p.sink]);
  if (run_min_cut) pf.runMinCut();
  else pf.run();
  (run_min_cut ? times.min_cut : times.run) = cpu_now() - c0;
  return pf.flowValue();
}
#endif

struct Options {
  std::uint32_t dinic_max = 200000;  // Dinic takes about 430 s on the 10^6-node grid
  bool lemon = true;
};

// What one timed run in a child process reports.
struct Timed {
  double seconds = std::nan(""), build = 0, rss_mib = 0;
};

// fn() in a fresh child process, so that no solver starts on memory an earlier one freed (a
// first touch of a page is slow in a virtual machine, and solvers run later would be favoured);
// the result comes back through a pipe (seconds NaN if it threw).
template <class Fn>
Timed in_fresh_process_once(Fn&& fn) {
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    Timed out;
    try {
      out = fn();
      out.rss_mib = bench::peak_rss_mib();
    } catch (const std::exception& e) {
      std::printf("failed: %s\n", e.what());
      std::fflush(stdout);
    }
    const ssize_t w = write(fd[1], &out, sizeof out);
    _exit(w == static_cast<ssize_t>(sizeof out) ? 0 : 1);
  }
  close(fd[1]);
  Timed out;
  if (read(fd[0], &out, sizeof out) != static_cast<ssize_t>(sizeof out)) out = Timed{};
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return out;
}

int g_repeat = 1;  // --repeat

// The least time of g_repeat fresh processes (the machine is shared: the least disturbed run).
template <class Fn>
Timed in_fresh_process(Fn&& fn) {
  Timed best;
  for (int i = 0; i < g_repeat; ++i) {
    const Timed r = in_fresh_process_once(fn);
    if (std::isnan(r.seconds)) throw std::runtime_error("a timed run failed");
    if (std::isnan(best.seconds) || r.seconds < best.seconds) best = r;
  }
  return best;
}

// Seconds per column of one instance; sums over the random instances of one size.
struct Row {
  double cut = 0, cut_solve = 0, lemon_cut = 0, flow = 0, flow_solve = 0, lemon_flow = 0, lemon_build = 0, dinic = 0;
  void add(const Row& o) {
    cut += o.cut, cut_solve += o.cut_solve, lemon_cut += o.lemon_cut, flow += o.flow, flow_solve += o.flow_solve;
    lemon_flow += o.lemon_flow, lemon_build += o.lemon_build, dinic += o.dinic;
  }
};

std::string fixed(double x, const char* format = "%.3f") {
  char buf[32];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

void print_row(const std::string& label, const std::string& sizes, const Row& t, bool lemon, bool dinic,
               const std::string& counters) {
  auto ratio = [](double a, double b) { return fixed(a / std::max(b, 1e-6), "%.1f"); };
  auto col = [&](bool on, double x) { return on ? fixed(x) : std::string("-"); };
  std::printf("%-16s %s | %6.3f %6.3f %6s %4s %4s | %6.3f %6.3f %6s %4s %4s | %6s %6s |%s\n", label.c_str(), sizes.c_str(), t.cut,
              t.cut_solve, col(lemon, t.lemon_cut).c_str(), lemon ? ratio(t.lemon_cut, t.cut_solve).c_str() : "-",
              lemon ? ratio(t.lemon_cut + t.lemon_build, t.cut).c_str() : "-", t.flow, t.flow_solve,
              col(lemon, t.lemon_flow).c_str(), lemon ? ratio(t.lemon_flow, t.flow_solve).c_str() : "-",
              lemon ? ratio(t.lemon_flow + t.lemon_build, t.flow).c_str() : "-", col(lemon, t.lemon_build).c_str(),
              col(dinic, t.dinic).c_str(), counters.c_str());
}

Row run_case(const std::string& label, const flow::FlowProblem& p, const Options& opt) {
  Row t;
  const Timed cut_run = in_fresh_process([&] {
    const double c0 = cpu_now();
    const flow::CutResult c = flow::min_cut(p);
    return Timed{cpu_now() - c0, c.stats.build_seconds, 0};
  });
  const Timed flow_run = in_fresh_process([&] {
    const double c0 = cpu_now();
    const flow::FlowResult f = flow::max_flow(p);
    return Timed{cpu_now() - c0, f.stats.build_seconds, 0};
  });
  t.cut = cut_run.seconds, t.cut_solve = cut_run.seconds - cut_run.build;
  t.flow = flow_run.seconds, t.flow_solve = flow_run.seconds - flow_run.build;
  const flow::CutResult cut = flow::min_cut(p, true);
  const flow::FlowResult r = flow::max_flow(p);
  if (const std::string bad = flow::verify_flow(p, r); !bad.empty()) throw std::runtime_error("certificate: " + bad);
  if (const std::string bad = flow::verify_cut(p, cut); !bad.empty()) throw std::runtime_error("cut certificate: " + bad);
  if (cut.value != r.value || cut.source_side != r.source_side) throw std::runtime_error("min_cut and max_flow differ");
  const bool dinic = p.num_nodes <= opt.dinic_max;
  if (dinic) {
    const double d0 = cpu_now();
    if (flow::max_flow_dinic(p).value != r.value) throw std::runtime_error("Dinic's value differs");
    t.dinic = cpu_now() - d0;
  }
  bool lemon = false;
#ifdef HEXCYCLE_HAVE_LEMON
  lemon = opt.lemon;
  if (lemon) {
    for (const bool only_cut : {true, false}) {
      const Timed l = in_fresh_process([&] {
        LemonTimes lt;
        if (lemon_preflow(p, only_cut, lt) != r.value) throw std::runtime_error("LEMON's value differs");
        return Timed{only_cut ? lt.min_cut : lt.run, lt.build, 0};
      });
      (only_cut ? t.lemon_cut : t.lemon_flow) = l.seconds;
      t.lemon_build = l.build;
    }
  }
#endif
  char sizes[64], counters[96];
  std::snprintf(sizes, sizeof sizes, "%8u %8zu %10lld", p.num_nodes, p.arcs.size(), static_cast<long long>(r.value));
  std::snprintf(counters, sizeof counters, " %8zu %6zu %5zu %6.0f", cut.stats.relabels, cut.stats.global_relabels, cut.stats.gaps,
                cut_run.rss_mib);
  print_row(label, sizes, t, lemon, dinic, counters);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  unsigned seed = 1, seeds = 1;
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
    } else if (a == "--repeat" && i + 1 < argc) {
      g_repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--seeds" && i + 1 < argc) {
      seeds = static_cast<unsigned>(std::max(1, std::atoi(argv[++i])));
    } else if (a == "--no-lemon") {
      opt.lemon = false;
    } else {
      std::fprintf(
          stderr,
          "usage: flow_bench [--grid W H] [--random N] [--seed S] [--seeds K] [--dinic-max N] [--repeat R] [--no-lemon]\n");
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
  std::printf("%-16s %8s %8s %10s | %-32s | %-32s | %13s |\n", "", "", "", "", "min_cut (hexcycle maxflow)",
              "max_flow (a flow per arc too)", "");
  std::printf("%-16s %8s %8s %10s | %6s %6s %6s %4s %4s | %6s %6s %6s %4s %4s | %6s %6s | %8s %6s %5s %6s\n", "instance", "nodes",
              "arcs", "flow", "ours", "solve", "lemon", "x", "x_all", "ours", "solve", "lemon", "x", "x_all", "l_bld", "dinic",
              "relabels", "global", "gaps", "MiB");
  for (const auto& [w, h] : grids) {
    std::mt19937 rng(seed);
    const std::string label = "grid " + std::to_string(w) + "x" + std::to_string(h);
    try {
      run_case(label, grid(w, h, rng), opt);
    } catch (const std::exception& e) {
      std::printf("%-16s failed: %s\n", label.c_str(), e.what());
    }
  }
  for (std::uint32_t n : randoms) {
    Row sum;
    for (unsigned k = 0; k < seeds; ++k) {
      std::mt19937 rng(seed + k);
      const std::string label = "random " + std::to_string(n) + (seeds > 1 ? " s" + std::to_string(seed + k) : "");
      try {
        sum.add(run_case(label, random_sparse(n, rng), opt));
      } catch (const std::exception& e) {
        std::printf("%-16s failed: %s\n", label.c_str(), e.what());
      }
    }
    if (seeds > 1)
      print_row("random " + std::to_string(n) + " sum", std::string(28, ' '), sum, opt.lemon, n <= opt.dinic_max, "");
  }
  return 0;
}
