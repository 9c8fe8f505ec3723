// assembly_bench: three unit cubes meeting along a branching edge (tests/assembly_meshes.h),
// meshed into one conforming hex mesh by pipeline::mesh_assembly: the input kept at n × n quads
// per cube side, and a coarse input (2 × 2) refined by a size to the same output. Prints
// output quads, hexes, seconds and peak memory; each case in its own child process.
//   assembly_bench [--n N ...]   (default: 20 40 80; 80 gives about 10^5 quads)

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include "../tests/assembly_meshes.h"
#include "bench_util.h"
#include "core/assembly.h"
#include "pipeline/assembly.h"

using namespace hexcycle;

int main(int argc, char** argv) {
  std::vector<int> ns;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--n") == 0 && i + 1 < argc) ns.push_back(std::atoi(argv[++i]));
  }
  if (ns.empty()) ns = {20, 40, 80};
  std::printf("%-24s %10s %10s %9s %9s\n", "case", "quads", "hexes", "seconds", "peak MiB");
  for (int n : ns) {
    for (const bool refine : {false, true}) {
      const std::string label = "3 cubes " + std::to_string(n) + (refine ? " (2, size)" : " (kept)");
      bench::run_in_child(label, 24, [&] {
        std::optional<Assembly> a =
            assembly_from_groups(test::cube_assembly({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, refine ? 2 : n), "c");
        orient_assembly(*a, true);
        pipeline::Options options;
        if (refine) {
          options.density.type = pipeline::DensityType::uniform;
          options.density.size = 1.0 / n;
        }
        spdlog::set_level(spdlog::level::warn);
        const bench::Stopwatch clock;
        const pipeline::AssemblyResult r = pipeline::mesh_assembly(*a, "bench", options);
        std::printf("%-24s %10zu %10zu %9.2f %9.1f\n", label.c_str(), r.steps.quads, r.mesh ? r.mesh->hexes.size() : 0,
                    clock.seconds(), bench::peak_rss_mib());
      });
    }
  }
  return 0;
}
