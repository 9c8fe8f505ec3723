// smooth_bench: time and peak memory of hex quality and of smoothing (untangling + quality
// phase) on perturbed structured n×n×n box meshes (interior points displaced so that hexes
// invert, boundary fixed). Each size runs in a child process so that its peak memory is its own.
//   smooth_bench            sizes 22, 47, 100 (about 1e4, 1e5, 1e6 hexes)
//   smooth_bench N...       the given cells per side
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "hex/hex_mesh.h"
#include "hex/quality.h"
#include "hex/smooth.h"

using namespace hexcycle;
using namespace hexcycle::hex;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run(int n) {
  const auto t0 = std::chrono::steady_clock::now();
  HexMesh mesh;
  std::vector<char> fixed;
  const auto np = static_cast<std::size_t>(n + 1);
  mesh.points.reserve(np * np * np);
  fixed.reserve(np * np * np);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-0.45, 0.45);
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const bool b = i == 0 || j == 0 || k == 0 || i == n || j == n || k == n;
        Vec3 p{double(i), double(j), double(k)};
        if (!b) p += Vec3{u(rng), u(rng), u(rng)};
        mesh.points.push_back(p);
        fixed.push_back(b);
      }
  auto id = [np](int i, int j, int k) {
    return static_cast<std::uint32_t>((static_cast<std::size_t>(k) * np + static_cast<std::size_t>(j)) * np +
                                      static_cast<std::size_t>(i));
  };
  mesh.hexes.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        mesh.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                              id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  mesh.hex_group.assign(mesh.hexes.size(), 0);
  const double build_s = since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  const QualitySummary q0 = mesh_quality(mesh);
  const double quality_s = since(t1);

  const SmoothResult r = smooth_hex_mesh(mesh, fixed);
  const QualitySummary q1 = mesh_quality(mesh);
  const int iterations = r.untangle_iterations + r.quality_iterations + r.sj_iterations;
  std::printf(
      "hexes %9zu  build %.2fs  quality %.3fs (%.0f ns/hex)\n"
      "  before: inverted %zu  min SJ %.3f  avg SJ %.3f\n"
      "  smooth %.2fs = untangle %.2fs (%d rounds, %d it) + quality %.2fs (%d + %d SJ it); %d evaluations, %.1f ms/eval, "
      "%.1f ms/iteration\n"
      "  after:  inverted %zu  min SJ %.4f  avg SJ %.4f  avg cond %.4f  max cond %.4f  (Verdict min SJ %.4f)\n",
      mesh.hexes.size(), build_s, quality_s, 1e9 * quality_s / static_cast<double>(mesh.hexes.size()), q0.inverted,
      q0.min_scaled_jacobian, q0.mean_scaled_jacobian, r.seconds, r.untangle_seconds, r.untangle_rounds(), r.untangle_iterations,
      r.quality_seconds, r.quality_iterations, r.sj_iterations, r.evaluations,
      1e3 * (r.untangle_seconds + r.quality_seconds) / std::max(1, r.evaluations),
      1e3 * (r.untangle_seconds + r.quality_seconds) / std::max(1, iterations), q1.inverted, q1.min_scaled_jacobian,
      q1.mean_scaled_jacobian, q1.mean_condition, q1.max_condition, q1.verdict_min_scaled_jacobian);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {22, 47, 100};
  for (int n : sizes) {
    if (n < 1) {
      std::fprintf(stderr, "smooth_bench: sizes must be positive cell counts per side\n");
      return 2;
    }
    const pid_t pid = fork();
    if (pid < 0) {
      std::perror("fork");
      return 1;
    }
    if (pid == 0) {
      run(n);
      std::_Exit(0);
    }
    int status = 0;
    rusage usage{};
    if (wait4(pid, &status, 0, &usage) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::fprintf(stderr, "smooth_bench: size %d failed\n", n);
      return 1;
    }
    std::printf("  peak memory %.0f MB\n", static_cast<double>(usage.ru_maxrss) / 1024.0);
    std::fflush(stdout);
  }
  return 0;
}
