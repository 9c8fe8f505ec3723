// hex_bench: hexahedral meshing by cycle elimination on box surfaces giving 1e4, 1e5 and 1e6
// hexes and on the bundled ball: seconds of the scheme search, the sheet build (contractions
// and initial embedding), the combinatorial checks and the smoothing, and peak memory. Each case
// runs in its own child process so that its peak resident memory is its own.
//   hex_bench [--max-hexes N] [--no-smooth]

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench_util.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "pipeline/hex_stage.h"

using namespace hexcycle;

namespace {

struct Case {
  std::string name;
  PolyMesh (*make)(int);
  int n;
};

PolyMesh box(int n) { return box_surface(n, n, n, 1.0 * n, 1.0 * n, 1.0 * n); }
PolyMesh ball(int n) { return cubed_sphere(n, 1.0); }

void run_case(const Case& c, bool smooth) {
  bench::Stopwatch total;
  PolyMesh p = c.make(c.n);
  orient_outward(p);
  const SurfaceMesh m = SurfaceMesh::from_poly(p);
  pipeline::HexStageOptions o;
  o.mesh.component = c.name;
  o.mesh.embed.smooth = smooth;
  const pipeline::HexStageResult stage = pipeline::run_hex_stage(m, o, std::nullopt);
  if (!stage.mesh) {
    std::printf("%-14s failed: %s\n", c.name.c_str(), stage.failure->what.c_str());
    return;
  }
  const hex::MeshComponentResult& r = *stage.mesh;
  std::printf("%-14s %8zu %9zu %5zu %9.2f %9.2f %9.2f %9.2f %9.2f %8.0f %7.3f %7.3f %8.2f\n", c.name.c_str(), m.num_faces(),
              r.mesh.hexes.size(), r.stats.eliminations, r.stats.search_seconds, r.stats.build_seconds, r.stats.check_seconds,
              r.stats.smooth_seconds, total.seconds(), bench::peak_rss_mib(), r.quality.min_scaled_jacobian,
              r.quality.mean_scaled_jacobian, r.quality.max_condition);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t max_hexes = 1000000;
  bool smooth = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--max-hexes") && i + 1 < argc) max_hexes = std::stoul(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-smooth")) smooth = false;
    else {
      std::fprintf(stderr, "usage: hex_bench [--max-hexes N] [--no-smooth]\n");
      return 2;
    }
  }
  std::vector<Case> cases{{"ball n=4", ball, 4}, {"ball n=16", ball, 16}};
  for (int n : {22, 46, 100}) {
    if (static_cast<std::size_t>(n) * n * n <= max_hexes) cases.push_back({"box " + std::to_string(n) + "^3", box, n});
  }
  std::printf("%-14s %8s %9s %5s %9s %9s %9s %9s %9s %8s %7s %7s %8s\n", "case", "quads", "hexes", "elim", "search_s", "build_s",
              "check_s", "smooth_s", "total_s", "peak_MiB", "min_sj", "avg_sj", "max_cond");
  for (const Case& c : cases) {
    bench::run_in_child(c.name, 14, [&] { run_case(c, smooth); });
  }
  return 0;
}
