#include "hex/embed.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "hex/complex.h"

namespace hexcycle::hex {

std::vector<Vec3> harmonic_extension(const std::vector<std::uint32_t>& start, const std::vector<std::uint32_t>& adj,
                                     const std::vector<char>& fixed, std::vector<Vec3> values, int sweeps) {
  const std::size_t n = values.size();
  if (start.size() != n + 1 || fixed.size() != n || start.back() != adj.size()) {
    throw std::invalid_argument("harmonic_extension: CSR arrays, fixed flags and values disagree in size");
  }
  Vec3 mean;
  std::size_t nfixed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (fixed[i]) {
      mean += values[i];
      ++nfixed;
    }
  }
  if (nfixed > 0) mean = mean / static_cast<double>(nfixed);
  for (std::size_t i = 0; i < n; ++i) {
    if (!fixed[i]) values[i] = mean;
  }
  std::vector<Vec3> next = values;
  for (int s = 0; s < sweeps; ++s) {
    for (std::size_t i = 0; i < n; ++i) {
      if (fixed[i] || start[i] == start[i + 1]) continue;
      Vec3 sum;
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) sum += values[adj[k]];
      next[i] = sum / static_cast<double>(start[i + 1] - start[i]);
    }
    values.swap(next);
    for (std::size_t i = 0; i < n; ++i) {
      if (fixed[i]) next[i] = values[i];
    }
  }
  return values;
}

HarmonicStats harmonic_positions(HexMesh& mesh, const std::vector<char>& fixed, int max_iterations, double tolerance) {
  const std::size_t np = mesh.points.size();
  if (fixed.size() != np) {
    throw std::invalid_argument("harmonic_positions: fixed has " + std::to_string(fixed.size()) + " entries for " +
                                std::to_string(np) + " points");
  }
  // Hex edges as sorted unique pairs, then CSR adjacency (neighbours ascending).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> arcs;
  arcs.reserve(mesh.hexes.size() * 24);
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    for (std::uint32_t v : mesh.hexes[h]) {
      if (v >= np) {
        throw std::invalid_argument("harmonic_positions: hex " + std::to_string(h) + " references point " + std::to_string(v) +
                                    " of " + std::to_string(np));
      }
    }
    for (const auto& e : kHexEdges) {
      const std::uint32_t a = mesh.hexes[h][static_cast<std::size_t>(e[0])], b = mesh.hexes[h][static_cast<std::size_t>(e[1])];
      arcs.emplace_back(a, b);
      arcs.emplace_back(b, a);
    }
  }
  std::sort(arcs.begin(), arcs.end());
  arcs.erase(std::unique(arcs.begin(), arcs.end()), arcs.end());
  std::vector<std::uint32_t> start(np + 1, 0), adj;
  adj.reserve(arcs.size());
  for (const auto& [u, w] : arcs) {
    ++start[u + 1];
    adj.push_back(w);
  }
  for (std::size_t i = 0; i < np; ++i) start[i + 1] += start[i];

  // Unknowns: free points connected to some fixed point (others would make L singular).
  std::vector<char> reach(np, 0);
  std::vector<std::uint32_t> stack;
  for (std::size_t v = 0; v < np; ++v) {
    if (fixed[v] && start[v] < start[v + 1]) {
      reach[v] = 1;
      stack.push_back(static_cast<std::uint32_t>(v));
    }
  }
  while (!stack.empty()) {
    const std::uint32_t v = stack.back();
    stack.pop_back();
    for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) {
      if (!reach[adj[k]]) {
        reach[adj[k]] = 1;
        stack.push_back(adj[k]);
      }
    }
  }
  std::vector<std::uint32_t> unknown_of(np, UINT32_MAX), unknowns;
  for (std::size_t v = 0; v < np; ++v) {
    if (!fixed[v] && reach[v]) {
      unknown_of[v] = static_cast<std::uint32_t>(unknowns.size());
      unknowns.push_back(static_cast<std::uint32_t>(v));
    }
  }
  HarmonicStats st;
  const std::size_t n = unknowns.size();
  if (n == 0) return st;

  // L x = b with (L x)_i = deg_i x_i - Σ_{free j ~ i} x_j and b_i = Σ_{fixed j ~ i} p_j, the three
  // coordinates as independent CG runs in lockstep.
  auto apply = [&](const std::vector<Vec3>& x, std::vector<Vec3>& y) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t v = unknowns[i];
      Vec3 s = x[i] * static_cast<double>(start[v + 1] - start[v]);
      for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) {
        const std::uint32_t j = unknown_of[adj[k]];
        if (j != UINT32_MAX) s -= x[j];
      }
      y[i] = s;
    }
  };
  std::vector<Vec3> x(n), b(n), r(n), p(n), q(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t v = unknowns[i];
    x[i] = mesh.points[v];
    for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) {
      if (unknown_of[adj[k]] == UINT32_MAX) b[i] += mesh.points[adj[k]];
    }
  }
  auto dots = [&](const std::vector<Vec3>& a, const std::vector<Vec3>& c) {
    std::array<double, 3> d{0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
      d[0] += a[i].x * c[i].x;
      d[1] += a[i].y * c[i].y;
      d[2] += a[i].z * c[i].z;
    }
    return d;
  };
  apply(x, q);
  for (std::size_t i = 0; i < n; ++i) r[i] = b[i] - q[i];
  p = r;
  const std::array<double, 3> bb = dots(b, b);
  std::array<double, 3> rr = dots(r, r);
  auto converged = [&] {
    double worst = 0;
    for (int c = 0; c < 3; ++c) {
      const double scale = bb[static_cast<std::size_t>(c)] > 0 ? bb[static_cast<std::size_t>(c)] : 1.0;
      worst = std::max(worst, std::sqrt(rr[static_cast<std::size_t>(c)] / scale));
    }
    st.residual = worst;
    return worst <= tolerance;
  };
  while (!converged() && st.iterations < max_iterations) {
    ++st.iterations;
    apply(p, q);
    const std::array<double, 3> pq = dots(p, q);
    std::array<double, 3> alpha{0, 0, 0};
    for (std::size_t c = 0; c < 3; ++c) alpha[c] = pq[c] > 0 ? rr[c] / pq[c] : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += Vec3{alpha[0] * p[i].x, alpha[1] * p[i].y, alpha[2] * p[i].z};
      r[i] -= Vec3{alpha[0] * q[i].x, alpha[1] * q[i].y, alpha[2] * q[i].z};
    }
    const std::array<double, 3> rr_next = dots(r, r);
    std::array<double, 3> beta{0, 0, 0};
    for (std::size_t c = 0; c < 3; ++c) beta[c] = rr[c] > 0 ? rr_next[c] / rr[c] : 0.0;
    for (std::size_t i = 0; i < n; ++i) p[i] = r[i] + Vec3{beta[0] * p[i].x, beta[1] * p[i].y, beta[2] * p[i].z};
    rr = rr_next;
  }
  for (std::size_t i = 0; i < n; ++i) mesh.points[unknowns[i]] = x[i];
  return st;
}

const char* to_string(EmbedStart s) { return s == EmbedStart::peel ? "peel" : "harmonic"; }

EmbedResult smooth_interior(HexMesh& mesh, std::size_t boundary_points, const EmbedOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  EmbedResult r;
  if (options.smooth) {
    std::vector<char> fixed(mesh.points.size(), 0);
    for (std::size_t i = 0; i < boundary_points && i < fixed.size(); ++i) fixed[i] = 1;
    r.peel_inverted = mesh_quality(mesh, 0).inverted;
    if (r.peel_inverted == 0 || !options.harmonic_start) {
      r.smoothing = smooth_hex_mesh(mesh, fixed, options.smoothing);
      r.attempts = 1;
    } else {
      HexMesh harmonic = mesh;
      harmonic_positions(harmonic, fixed);
      r.harmonic_inverted = mesh_quality(harmonic, 0).inverted;
      std::array<std::pair<EmbedStart, HexMesh>, 2> starts = {std::pair{EmbedStart::peel, std::move(mesh)},
                                                              std::pair{EmbedStart::harmonic, std::move(harmonic)}};
      if (r.harmonic_inverted < r.peel_inverted) std::swap(starts[0], starts[1]);
      SmoothResult first = smooth_hex_mesh(starts[0].second, fixed, options.smoothing);
      r.attempts = 1;
      std::size_t keep = 0;
      if (!first.untangled && first.fixed_inverted_corners == 0) {
        SmoothOptions so = options.smoothing;
        const auto probe = static_cast<std::size_t>(options.second_start_probe);
        if (probe > 0 && first.inverted_corners.size() >= probe) {  // the first start's count at that round
          so.abandon_round = options.second_start_probe;
          so.abandon_above = 2 * first.inverted_corners[probe - 1];
        }
        SmoothResult second = smooth_hex_mesh(starts[1].second, fixed, so);
        r.attempts = 2;
        r.second_abandoned = second.abandoned;
        if (!second.abandoned && (second.untangled || second.inverted_after < first.inverted_after)) {
          keep = 1;
          first = std::move(second);
        }
      }
      r.smoothing = std::move(first);
      r.start = starts[keep].first;
      mesh = std::move(starts[keep].second);
    }
  }
  r.quality = mesh_quality(mesh);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

SmoothResult raise_smallest(HexMesh& mesh, std::size_t boundary_points, const EmbedOptions& options) {
  SmoothResult total;
  if (!options.smooth || options.floor_rounds <= 0) return total;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<char> fixed(mesh.points.size(), 0);
  for (std::size_t i = 0; i < boundary_points && i < fixed.size(); ++i) fixed[i] = 1;
  SmoothOptions so = options.smoothing;
  so.quality_iterations = 0;
  so.sj_iterations = 0;
  so.floor_rounds = 1;
  const QualitySummary start = mesh_quality(mesh, 0);
  total.min_sj_before = total.min_sj_after = start.min_scaled_jacobian;
  total.mean_sj_before = total.mean_sj_after = start.mean_scaled_jacobian;
  total.inverted_before = total.inverted_after = start.inverted;
  total.untangled = start.inverted == 0;
  // A round is kept only while the mean scaled Jacobian does not fall and the condition numbers
  // stay near the start's: lifting a corner's angles can stretch its hex (the barrier sees angles,
  // not edge lengths), and a few worse corners are not worth a worse mesh.
  for (int round = 0; round < options.floor_rounds && start.inverted == 0; ++round) {
    const std::vector<Vec3> previous = mesh.points;
    const SmoothResult r = smooth_hex_mesh(mesh, fixed, so);
    const QualitySummary q = mesh_quality(mesh, 0);
    const bool better = q.inverted == 0 && q.min_scaled_jacobian > total.min_sj_after &&
                        q.mean_scaled_jacobian >= start.mean_scaled_jacobian - options.floor_mean_slack &&
                        q.mean_condition <= start.mean_condition * options.floor_condition_growth &&
                        q.max_condition <= start.max_condition * options.floor_max_condition_growth;
    if (!better) {
      mesh.points = previous;
      break;
    }
    total.floor_iterations += r.floor_iterations;
    total.evaluations += r.evaluations;
    total.min_sj_after = q.min_scaled_jacobian;
    total.mean_sj_after = q.mean_scaled_jacobian;
  }
  total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return total;
}

}  // namespace hexcycle::hex
