// Linear-time checks of the foundation on box and sphere surfaces of 1e4, 1e5 and 1e6 quads:
// half-edge build, chord extraction, 3-connectivity. Prints one row per surface.
// Run: ./build/bench/core_bench [max_quads]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench_util.h"
#include "core/chords.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "core/topology.h"

using namespace hexcycle;

int main(int argc, char** argv) {
  const double max_quads = argc > 1 ? std::atof(argv[1]) : 1.1e6;
  std::printf("%-8s %10s %10s %10s %10s %10s %10s %10s\n", "surface", "quads", "build_s", "chords_s", "3conn_s", "simple_s",
              "chords", "peak_MiB");
  struct Case {
    const char* name;
    int n;
  };
  // box n×n×n has 6n² quads: n = 41, 129, 408 give about 1e4, 1e5, 1e6.
  for (const Case c :
       {Case{"box", 41}, Case{"box", 129}, Case{"box", 408}, Case{"sphere", 41}, Case{"sphere", 129}, Case{"sphere", 408}}) {
    if (6.0 * c.n * c.n > max_quads) continue;
    const PolyMesh poly = std::string(c.name) == "box" ? box_surface(c.n, c.n, c.n) : cubed_sphere(c.n);
    bench::Stopwatch tb;
    const SurfaceMesh mesh = SurfaceMesh::from_poly(poly);
    const double build = tb.seconds();
    bench::Stopwatch tc;
    const ChordSet chords = compute_chords(mesh);
    const double tchords = tc.seconds();
    bench::Stopwatch t3;
    const auto violation = find_3connectivity_violation(mesh);
    const double t3conn = t3.seconds();
    bench::Stopwatch ts;
    const auto non_simple = find_non_simple(mesh);
    const double tsimple = ts.seconds();
    if (violation || non_simple || chords.self_intersecting() != 0) {
      std::fprintf(stderr, "unexpected result on %s %d\n", c.name, c.n);
      return 1;
    }
    std::printf("%-8s %10zu %10.4f %10.4f %10.4f %10.4f %10zu %10.0f\n", c.name, mesh.num_faces(), build, tchords, t3conn,
                tsimple, chords.chords.size(), bench::peak_rss_mib());
  }
  return 0;
}
