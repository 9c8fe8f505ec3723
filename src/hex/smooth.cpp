#include "hex/smooth.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include <spdlog/spdlog.h>

#include "core/progress.h"
#include "hex/lbfgs.h"
#include "hex/quality.h"

namespace hexcycle::hex {

namespace {

constexpr std::uint32_t kNotFree = std::numeric_limits<std::uint32_t>::max();

// VTK node i sits at (bit x, bit y, bit z) of the reference cube.
constexpr std::array<std::array<int, 3>, 8> kCubeBits = {
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

// kCornerAxis[c][col]: the hex axis (0 x, 1 y, 2 z) of the edge from corner c to its col-th
// neighbour.
constexpr std::array<std::array<std::size_t, 3>, 8> kCornerAxis = [] {
  std::array<std::array<std::size_t, 3>, 8> t{};
  for (std::size_t c = 0; c < 8; ++c)
    for (std::size_t col = 0; col < 3; ++col) {
      const auto& a = kCubeBits[c];
      const auto& b = kCubeBits[static_cast<std::size_t>(kHexCornerNeighbours[c][col])];
      t[c][col] = a[0] != b[0] ? 0 : (a[1] != b[1] ? 1 : 2);
    }
  return t;
}();

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// χ(D, ε) = (D + sqrt(ε² + D²)) / 2 without cancellation for D <= 0.
double chi(double d, double eps) {
  const double r = std::sqrt(eps * eps + d * d);
  return d > 0 ? 0.5 * (d + r) : 0.5 * eps * eps / (r - d);
}

// Exact signed volume of the trilinear hex: det J integrated with 2×2×2 Gauss points (det J has
// degree <= 2 in each parameter, so the rule is exact). Additive over a conforming mesh.
double trilinear_volume(const std::array<Vec3, 8>& p) {
  const auto& bits = kCubeBits;
  const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  double vol = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) {
        const double t[3] = {g[a], g[b], g[c]};
        Vec3 du, dv, dw;
        for (std::size_t i = 0; i < 8; ++i) {
          double w[3], dwt[3];
          for (int k = 0; k < 3; ++k) {
            w[k] = bits[i][static_cast<std::size_t>(k)] ? t[k] : 1 - t[k];
            dwt[k] = bits[i][static_cast<std::size_t>(k)] ? 1 : -1;
          }
          du += p[i] * (dwt[0] * w[1] * w[2]);
          dv += p[i] * (w[0] * dwt[1] * w[2]);
          dw += p[i] * (w[0] * w[1] * dwt[2]);
        }
        vol += dot(du, cross(dv, dw)) / 8.0;
      }
  return vol;
}

// x^(-1/3) for x > 0 (normal): a bit-level first guess within 4 %, then four Newton steps
// y <- y (4 - x y³) / 3 (quadratic convergence, relative error below 2e-15). No division.
[[gnu::always_inline]] inline double inverse_cbrt(double x) {
  double y = std::bit_cast<double>(std::uint64_t{0x553f000000000000} - std::bit_cast<std::uint64_t>(x) / 3);
  for (int i = 0; i < 4; ++i) y = y * (4.0 - x * y * y * y) * (1.0 / 3.0);
  return y;
}

// f_ε for L corners at once, in structure-of-arrays layout so that the compiler can vectorise
// across corners: j[col][row][lane]. Lanes with sel[lane] == false contribute nothing (their
// values may be anything). Writes e, ∂f/∂J and det per lane. Returns false, with e and dfdj
// unset, when barrier is set and a selected lane has det <= 0.
template <std::size_t L>
[[gnu::always_inline]] inline bool corner_energies(const double (&j)[3][3][L], const bool (&sel)[L], double eps, double theta,
                                                   bool barrier, double (&e)[L], double (&dfdj)[3][3][L], double (&det)[L]) {
  double kc[3][3][L];  // cofactor columns: ∂det/∂j0 = j1×j2, ∂det/∂j1 = j2×j0, ∂det/∂j2 = j0×j1
  double tr[L];
  for (std::size_t c = 0; c < L; ++c) {
    for (std::size_t col = 0; col < 3; ++col) {
      const std::size_t a = (col + 1) % 3, b = (col + 2) % 3;
      kc[col][0][c] = j[a][1][c] * j[b][2][c] - j[a][2][c] * j[b][1][c];
      kc[col][1][c] = j[a][2][c] * j[b][0][c] - j[a][0][c] * j[b][2][c];
      kc[col][2][c] = j[a][0][c] * j[b][1][c] - j[a][1][c] * j[b][0][c];
    }
    det[c] = j[0][0][c] * kc[0][0][c] + j[0][1][c] * kc[0][1][c] + j[0][2][c] * kc[0][2][c];
    double t = 0;
    for (std::size_t col = 0; col < 3; ++col)
      for (std::size_t r = 0; r < 3; ++r) t += j[col][r][c] * j[col][r][c];
    tr[c] = t;
  }
  double c1[L], c3[L];  // χ and χ'; the barrier is the limit ε = 0
  if (barrier) {
    bool ok = true;
    for (std::size_t c = 0; c < L; ++c) ok = ok && !(sel[c] && det[c] <= 0);
    if (!ok) return false;
    for (std::size_t c = 0; c < L; ++c) {
      c1[c] = sel[c] ? det[c] : 1.0;
      c3[c] = 1.0;
    }
  } else {
    // χ = (D + r) / 2 and χ' = (1 + D / r) / 2 with r = sqrt(ε² + D²), without cancellation.
    const double e2 = eps * eps;
    for (std::size_t c = 0; c < L; ++c) {
      const double d = det[c];
      const double r = std::sqrt(e2 + d * d);
      const double neg = 0.5 * e2 / (r - d);
      c1[c] = d > 0 ? 0.5 * (d + r) : neg;
      c3[c] = d > 0 ? 0.5 + 0.5 * d / r : neg / r;
    }
  }
  double q[L];
  for (std::size_t c = 0; c < L; ++c) q[c] = inverse_cbrt(c1[c]);
  const double w_shape = 1 - theta, w_vol = theta;
  for (std::size_t c = 0; c < L; ++c) {
    const double c2inv = q[c] * q[c];  // χ^(-2/3)
    const double c1inv = 1.0 / c1[c];
    const double f = tr[c] * c2inv;
    const double g = (1 + det[c] * det[c]) * c1inv;
    // ∂f/∂J = 2J χ^(-2/3) - (2/3) f χ'/χ K,  ∂g/∂J = (2 D - g χ') / χ K.
    const double a_j = sel[c] ? w_shape * 2 * c2inv : 0.0;
    const double a_k = sel[c] ? (-w_shape * (2.0 / 3.0) * f * c3[c] + w_vol * (2 * det[c] - g * c3[c])) * c1inv : 0.0;
    e[c] = sel[c] ? w_shape * f + w_vol * g : 0.0;
    for (std::size_t col = 0; col < 3; ++col)
      for (std::size_t r = 0; r < 3; ++r) dfdj[col][r][c] = a_j * j[col][r][c] + a_k * kc[col][r][c];
  }
  return true;
}

}  // namespace

double corner_energy(const double (&j)[3][3], double eps, double theta, bool barrier, double (&dfdj)[3][3], double& det) {
  double jl[3][3][1], dl[3][3][1], e[1], dt[1];
  const bool sel[1] = {true};
  for (std::size_t col = 0; col < 3; ++col)
    for (std::size_t r = 0; r < 3; ++r) jl[col][r][0] = j[col][r];
  const bool ok = corner_energies(jl, sel, eps, theta, barrier, e, dl, dt);
  det = dt[0];
  for (std::size_t col = 0; col < 3; ++col)
    for (std::size_t r = 0; r < 3; ++r) dfdj[col][r] = ok ? dl[col][r][0] : 0.0;
  return ok ? e[0] : std::numeric_limits<double>::infinity();
}

namespace {

// Corner matrices of one hex (lane C = corner C) and the scatter of their gradients, unrolled
// at compile time so that every index is a constant.
template <std::size_t C>
[[gnu::always_inline]] inline void gather_corner(const double (&p)[8][3], const double* is, double (&j)[3][3][8]) {
  for (std::size_t col = 0; col < 3; ++col) {
    const std::size_t q = static_cast<std::size_t>(kHexCornerNeighbours[C][col]);
    const double sc = is[kCornerAxis[C][col]];
    for (std::size_t r = 0; r < 3; ++r) j[col][r][C] = (p[q][r] - p[C][r]) * sc;
  }
}
template <std::size_t... C>
[[gnu::always_inline]] inline void gather_corners(const double (&p)[8][3], const double* is, double (&j)[3][3][8],
                                                  std::index_sequence<C...>) {
  (gather_corner<C>(p, is, j), ...);
}
template <std::size_t C>
[[gnu::always_inline]] inline void scatter_corner(const double (&d)[3][3][8], const double* is, double (&g8)[8][3]) {
  for (std::size_t col = 0; col < 3; ++col) {
    const std::size_t q = static_cast<std::size_t>(kHexCornerNeighbours[C][col]);
    const double sc = is[kCornerAxis[C][col]];
    for (std::size_t r = 0; r < 3; ++r) {
      const double v = d[col][r][C] * sc;
      g8[q][r] += v;
      g8[C][r] -= v;
    }
  }
}
template <std::size_t... C>
[[gnu::always_inline]] inline void scatter_corners(const double (&d)[3][3][8], const double* is, double (&g8)[8][3],
                                                   std::index_sequence<C...>) {
  (scatter_corner<C>(d, is, g8), ...);
}

// The hex loop of the energy: sums f over the selected corners of the active hexes and adds
// the gradient into grad (3 per point). Compiled twice on x86-64 GCC (AVX2 and baseline, chosen
// at run time); without FMA contraction or reassociation both give the same bits.
struct HexLoop {
  double energy;
  double dmin;
  std::size_t ninv;
  bool ok;  // false: barrier hit (a selected corner with det <= 0); energy then unset
};
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx2", "default")))
#endif
HexLoop
hex_loop(const std::array<std::uint32_t, 8>* hexes, const std::uint32_t* active, std::size_t nactive, const double* inv_size,
         const std::uint8_t* corner_mask, const double* pos, double* grad, double eps, double theta, bool barrier) {
  double energy = 0;
  double dmin = std::numeric_limits<double>::infinity();
  std::size_t ninv = 0;
  for (std::size_t k = 0; k < nactive; ++k) {
    const auto& hex = hexes[active[k]];
    double p[8][3];
    for (std::size_t i = 0; i < 8; ++i) {
      const double* src = &pos[3 * static_cast<std::size_t>(hex[i])];
      p[i][0] = src[0];
      p[i][1] = src[1];
      p[i][2] = src[2];
    }
    const double* is = &inv_size[3 * k];
    const unsigned mask = corner_mask[k];
    double j[3][3][8];  // j[col][row][corner]: edge to neighbour col over its reference length
    bool sel[8];
    for (std::size_t c = 0; c < 8; ++c) {
      sel[c] = (mask >> c) & 1u;
      for (std::size_t col = 0; col < 3; ++col) {
        const std::size_t q = static_cast<std::size_t>(kHexCornerNeighbours[c][col]);
        const double sc = is[kCornerAxis[c][col]];
        for (std::size_t r = 0; r < 3; ++r) j[col][r][c] = (p[q][r] - p[c][r]) * sc;
      }
    }
    double e[8], dfdj[3][3][8], det[8];
    const bool ok = corner_energies(j, sel, eps, theta, barrier, e, dfdj, det);
    for (std::size_t c = 0; c < 8; ++c) {
      if (!sel[c]) continue;
      dmin = std::min(dmin, det[c]);
      ninv += det[c] <= 0;
    }
    if (!ok) return {0.0, dmin, ninv, false};
    double g8[8][3] = {};
    for (std::size_t c = 0; c < 8; ++c) energy += e[c];
    scatter_corners(dfdj, is, g8, std::make_index_sequence<8>{});
    for (std::size_t i = 0; i < 8; ++i) {
      double* dst = &grad[3 * static_cast<std::size_t>(hex[i])];
      dst[0] += g8[i][0];
      dst[1] += g8[i][1];
      dst[2] += g8[i][2];
    }
  }
  return {energy, dmin, ninv, true};
}

// The optimisation problem over the free points, in normalised coordinates y = (x - c) / L.
struct Problem {
  const HexMesh& mesh;
  std::vector<double> pos;                 // 3 per point, normalised; fixed entries constant
  std::vector<double> grad;                // 3 per point, scratch
  std::vector<std::uint32_t> free_points;  // free index -> point
  std::vector<std::uint32_t> active;       // hexes with a free point
  std::vector<double> ref_size;            // per active hex: s_h
  std::vector<double> inv_size;            // per active hex and axis: 1 / reference edge length
  std::vector<std::uint8_t> corner_mask;   // per active hex: corners with a free point
  std::size_t active_corners = 0;
  double theta = 0.5;
  double eps = 1;
  bool barrier = false;  // ε = 0 and det <= 0 gives +inf
  // Filled by every evaluation.
  double detmin = 0;
  std::size_t inverted = 0;
  int evaluations = 0;

  explicit Problem(const HexMesh& m) : mesh(m) {}

  void load(std::span<const double> y) {
    for (std::size_t f = 0; f < free_points.size(); ++f) {
      const std::size_t v = free_points[f];
      pos[3 * v] = y[3 * f];
      pos[3 * v + 1] = y[3 * f + 1];
      pos[3 * v + 2] = y[3 * f + 2];
    }
  }

  // The free points' rows of `grad` into gy (the inverse of load). O(free points).
  void store_gradient(std::span<double> gy) const {
    for (std::size_t f = 0; f < free_points.size(); ++f) {
      const std::size_t v = free_points[f];
      gy[3 * f] = grad[3 * v];
      gy[3 * f + 1] = grad[3 * v + 1];
      gy[3 * f + 2] = grad[3 * v + 2];
    }
  }

  // Reference boxes for the quality phase: per active hex, the current mean edge length along
  // each hex axis, rescaled to the hex's reference volume s_h³. A rectangular box of any aspect
  // then has J = I at every corner, so the energy improves angles without forcing cubes.
  void set_box_references() {
    constexpr std::size_t axis_edges[3][4][2] = {
        {{0, 1}, {3, 2}, {4, 5}, {7, 6}}, {{0, 3}, {1, 2}, {4, 7}, {5, 6}}, {{0, 4}, {1, 5}, {2, 6}, {3, 7}}};
    for (std::size_t k = 0; k < active.size(); ++k) {
      const auto& hex = mesh.hexes[active[k]];
      double len[3];
      for (std::size_t a = 0; a < 3; ++a) {
        len[a] = 0;
        for (const auto& e : axis_edges[a]) {
          const double* p = &pos[3 * static_cast<std::size_t>(hex[e[0]])];
          const double* q = &pos[3 * static_cast<std::size_t>(hex[e[1]])];
          len[a] += std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
        }
      }
      const double gm = std::cbrt(len[0] * len[1] * len[2]);
      const bool box = gm > 0 && std::isfinite(gm);  // else keep the cube
      for (std::size_t a = 0; a < 3; ++a) {
        const double ratio = box ? std::clamp(len[a] / gm, 0.1, 10.0) : 1.0;
        inv_size[3 * k + a] = 1.0 / (ref_size[k] * ratio);
      }
    }
  }

  // Σ over the active corners of 1/(s - sj_floor), s the corner's scaled Jacobian (+inf once
  // some s <= sj_floor), and its gradient: ∂s/∂a_i = K_i / (l1 l2 l3) - s a_i / l_i², K_i =
  // ∂det/∂a_i. Sets min_sj to the smallest s met (before any early return).
  double sj_floor = 0;
  double min_sj = 1;
  double evaluate_sj(std::span<const double> y, std::span<double> gy) {
    ++evaluations;
    load(y);
    std::fill(grad.begin(), grad.end(), 0.0);
    double total = 0;
    min_sj = 1;
    for (std::size_t k = 0; k < active.size(); ++k) {
      const auto& hex = mesh.hexes[active[k]];
      const unsigned mask = corner_mask[k];
      for (std::size_t c = 0; c < 8; ++c) {
        if (!((mask >> c) & 1u)) continue;
        const double* x = &pos[3 * static_cast<std::size_t>(hex[c])];
        double a[3][3], len[3];
        for (std::size_t col = 0; col < 3; ++col) {
          const double* q = &pos[3 * static_cast<std::size_t>(hex[static_cast<std::size_t>(kHexCornerNeighbours[c][col])])];
          for (std::size_t r = 0; r < 3; ++r) a[col][r] = q[r] - x[r];
          len[col] = std::sqrt(a[col][0] * a[col][0] + a[col][1] * a[col][1] + a[col][2] * a[col][2]);
        }
        double kc[3][3];
        for (std::size_t col = 0; col < 3; ++col) {
          const std::size_t u = (col + 1) % 3, w = (col + 2) % 3;
          kc[col][0] = a[u][1] * a[w][2] - a[u][2] * a[w][1];
          kc[col][1] = a[u][2] * a[w][0] - a[u][0] * a[w][2];
          kc[col][2] = a[u][0] * a[w][1] - a[u][1] * a[w][0];
        }
        const double det = a[0][0] * kc[0][0] + a[0][1] * kc[0][1] + a[0][2] * kc[0][2];
        const double lll = len[0] * len[1] * len[2];
        if (!(lll > 0) || !(det > 0)) return std::numeric_limits<double>::infinity();
        const double sj = det / lll;
        min_sj = std::min(min_sj, sj);
        if (!(sj > sj_floor)) return std::numeric_limits<double>::infinity();
        const double gap = sj - sj_floor;
        total += 1 / gap;
        const double dphi = -1 / (gap * gap);
        for (std::size_t col = 0; col < 3; ++col) {
          double* gq = &grad[3 * static_cast<std::size_t>(hex[static_cast<std::size_t>(kHexCornerNeighbours[c][col])])];
          double* gc = &grad[3 * static_cast<std::size_t>(hex[c])];
          for (std::size_t r = 0; r < 3; ++r) {
            const double d = dphi * (kc[col][r] / lll - sj * a[col][r] / (len[col] * len[col]));
            gq[r] += d;
            gc[r] -= d;
          }
        }
      }
    }
    store_gradient(gy);
    return total;
  }

  // Energy (sum over the active corners) and its gradient with respect to y.
  double evaluate(std::span<const double> y, std::span<double> gy) {
    ++evaluations;
    load(y);
    std::fill(grad.begin(), grad.end(), 0.0);
    const HexLoop loop = hex_loop(mesh.hexes.data(), active.data(), active.size(), inv_size.data(), corner_mask.data(),
                                  pos.data(), grad.data(), eps, theta, barrier);
    detmin = loop.dmin;
    inverted = loop.ninv;
    if (!loop.ok) return std::numeric_limits<double>::infinity();
    const double energy = loop.energy;
    store_gradient(gy);
    return energy;
  }
};

struct QualityStats {
  std::size_t inverted = 0;
  double min_sj = 1, mean_sj = 1;
  std::vector<std::uint32_t> worst;
};
QualityStats quality_stats(const HexMesh& mesh) {
  const QualitySummary s = mesh_quality(mesh, 10);
  return {s.inverted, s.min_scaled_jacobian, s.mean_scaled_jacobian, s.worst_hexes};
}

void check_input(const HexMesh& mesh, const std::vector<char>& fixed, const SmoothOptions& o) {
  if (fixed.size() != mesh.points.size()) {
    throw std::invalid_argument("smooth_hex_mesh: fixed has " + std::to_string(fixed.size()) + " entries for " +
                                std::to_string(mesh.points.size()) + " points");
  }
  if (!(o.theta >= 0 && o.theta < 1) || !(o.quality_theta >= 0 && o.quality_theta < 1)) {
    throw std::invalid_argument("smooth_hex_mesh: theta and quality_theta must be in [0, 1)");
  }
  if (!(o.floor_fraction >= 0 && o.floor_fraction < 1)) {
    throw std::invalid_argument("smooth_hex_mesh: floor_fraction must be in [0, 1)");
  }
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    for (std::uint32_t v : mesh.hexes[h]) {
      if (v >= mesh.points.size()) {
        throw std::invalid_argument("smooth_hex_mesh: hex " + std::to_string(h) + " references point " + std::to_string(v) +
                                    " of " + std::to_string(mesh.points.size()));
      }
      if (!is_finite(mesh.points[v])) {
        throw std::invalid_argument("smooth_hex_mesh: point " + std::to_string(v) + " has a non-finite coordinate");
      }
    }
  }
}

// L-BFGS settings of one smoothing phase. O(1).
LbfgsOptions lbfgs_options(const SmoothOptions& options, int iterations) {
  LbfgsOptions lo;
  lo.memory = options.lbfgs_memory;
  lo.max_iterations = iterations;
  lo.gradient_tolerance = options.gradient_tolerance;
  lo.relative_decrease = options.relative_decrease;
  return lo;
}

}  // namespace

SmoothResult smooth_hex_mesh(HexMesh& mesh, const std::vector<char>& fixed, const SmoothOptions& options) {
  const auto t0 = Clock::now();
  check_input(mesh, fixed, options);
  SmoothResult res;
  {
    const QualityStats q = quality_stats(mesh);
    res.inverted_before = q.inverted;
    res.min_sj_before = q.min_sj;
    res.mean_sj_before = q.mean_sj;
    res.worst_hexes = q.worst;
  }
  res.inverted_after = res.inverted_before;
  res.min_sj_after = res.min_sj_before;
  res.mean_sj_after = res.mean_sj_before;

  const std::size_t np = mesh.points.size();
  Problem pb(mesh);
  pb.theta = options.theta;

  // Free points: not fixed and used by some hex, numbered by ascending point id.
  std::vector<std::uint32_t> free_of(np, kNotFree);
  {
    std::vector<char> used(np, 0);
    for (const auto& h : mesh.hexes)
      for (std::uint32_t v : h) used[v] = 1;
    for (std::size_t v = 0; v < np; ++v) {
      if (used[v] && !fixed[v]) {
        free_of[v] = static_cast<std::uint32_t>(pb.free_points.size());
        pb.free_points.push_back(static_cast<std::uint32_t>(v));
      }
    }
  }
  res.free_points = pb.free_points.size();

  // Normalisation: centre and mean edge length.
  Vec3 centre;
  double edge_sum = 0;
  std::size_t edge_count = 0;
  for (const auto& h : mesh.hexes) {
    for (std::size_t c = 0; c < 8; ++c) {
      for (int k = 0; k < 3; ++k) {
        const std::size_t q = static_cast<std::size_t>(kHexCornerNeighbours[c][static_cast<std::size_t>(k)]);
        if (q > c) {  // each of the 12 edges once
          edge_sum += norm(mesh.points[h[q]] - mesh.points[h[c]]);
          ++edge_count;
        }
      }
    }
  }
  for (const Vec3& p : mesh.points) centre += p;
  if (np > 0) centre = centre / static_cast<double>(np);
  const double scale = edge_count > 0 && edge_sum > 0 ? edge_sum / static_cast<double>(edge_count) : 1.0;

  if (pb.free_points.empty() || mesh.hexes.empty()) {
    res.untangled = res.inverted_after == 0;
    res.seconds = seconds_since(t0);
    return res;
  }

  pb.pos.resize(3 * np);
  pb.grad.resize(3 * np);
  for (std::size_t v = 0; v < np; ++v) {
    const Vec3 y = (mesh.points[v] - centre) / scale;
    pb.pos[3 * v] = y.x;
    pb.pos[3 * v + 1] = y.y;
    pb.pos[3 * v + 2] = y.z;
  }

  // Reference sizes: ℓ_h = mean edge length of h, smoothed over hexes sharing points (a low-pass
  // filter that keeps grading but drops the noise of a tangled start), then s_h = r · ℓ_h with
  // r chosen so that the reference cubes fill the mesh's exact signed volume.
  const std::size_t nh = mesh.hexes.size();
  std::vector<double> ell(nh);
  double vol_sum = 0;
  for (std::size_t h = 0; h < nh; ++h) {
    const auto& hex = mesh.hexes[h];
    std::array<Vec3, 8> p;
    for (std::size_t i = 0; i < 8; ++i) p[i] = (mesh.points[hex[i]] - centre) / scale;
    double len = 0;
    for (std::size_t c = 0; c < 8; ++c)
      for (int k = 0; k < 3; ++k) {
        const std::size_t q = static_cast<std::size_t>(kHexCornerNeighbours[c][static_cast<std::size_t>(k)]);
        if (q > c) len += norm(p[q] - p[c]);
      }
    ell[h] = len / 12;
    vol_sum += trilinear_volume(p);
  }
  {
    std::vector<double> at_point(np);
    std::vector<std::uint32_t> count(np);
    for (int pass = 0; pass < options.size_smoothing_passes; ++pass) {
      std::fill(at_point.begin(), at_point.end(), 0.0);
      std::fill(count.begin(), count.end(), 0u);
      for (std::size_t h = 0; h < nh; ++h)
        for (std::uint32_t v : mesh.hexes[h]) {
          at_point[v] += ell[h];
          ++count[v];
        }
      for (std::size_t h = 0; h < nh; ++h) {
        double sum = 0;
        for (std::uint32_t v : mesh.hexes[h]) sum += at_point[v] / count[v];
        ell[h] = sum / 8;
      }
    }
  }
  double ell3_sum = 0;
  for (double l : ell) ell3_sum += l * l * l;
  double r = 1;
  if (vol_sum > 0 && ell3_sum > 0) r = std::clamp(std::cbrt(vol_sum / ell3_sum), 0.5, 2.0);

  // Active hexes (some free point) and their corner masks (corners touching a free point).
  for (std::size_t h = 0; h < nh; ++h) {
    const auto& hex = mesh.hexes[h];
    unsigned mask = 0;
    for (std::size_t c = 0; c < 8; ++c) {
      const auto& nb = kHexCornerNeighbours[c];
      bool any = free_of[hex[c]] != kNotFree;
      for (int k = 0; k < 3; ++k)
        any = any || free_of[hex[static_cast<std::size_t>(nb[static_cast<std::size_t>(k)])]] != kNotFree;
      if (any) {
        mask |= 1u << c;
        continue;
      }
      const Vec3& x = mesh.points[hex[c]];
      const CornerQuality cq = corner_quality(mesh.points[hex[static_cast<std::size_t>(nb[0])]] - x,
                                              mesh.points[hex[static_cast<std::size_t>(nb[1])]] - x,
                                              mesh.points[hex[static_cast<std::size_t>(nb[2])]] - x);
      if (cq.scaled_jacobian <= 0) {
        ++res.fixed_inverted_corners;
        if (res.infeasible_hexes.size() < 10 && (res.infeasible_hexes.empty() || res.infeasible_hexes.back() != h)) {
          res.infeasible_hexes.push_back(static_cast<std::uint32_t>(h));
        }
      }
    }
    if (mask == 0) continue;
    pb.active.push_back(static_cast<std::uint32_t>(h));
    pb.corner_mask.push_back(static_cast<std::uint8_t>(mask));
    const double sh = ell[h] > 1e-12 ? r * ell[h] : r;
    pb.ref_size.push_back(sh);
    for (int a = 0; a < 3; ++a) pb.inv_size.push_back(1.0 / sh);
    pb.active_corners += static_cast<std::size_t>(__builtin_popcount(mask));
  }
  res.active_hexes = pb.active.size();
  if (res.fixed_inverted_corners > 0) {  // no valid mesh exists: keep the input, say why
    res.untangled = false;
    res.seconds = seconds_since(t0);
    return res;
  }

  const std::size_t nvar = 3 * pb.free_points.size();
  std::vector<double> y(nvar), g(nvar);
  for (std::size_t f = 0; f < pb.free_points.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k) y[3 * f + k] = pb.pos[3 * pb.free_points[f] + k];
  const std::vector<double> y_input = y;
  const double ncorners = static_cast<double>(std::max<std::size_t>(pb.active_corners, 1));
  const LbfgsObjective objective = [&pb](std::span<const double> x, std::span<double> grad) { return pb.evaluate(x, grad); };

  // Phase 1: untangling with the ε schedule of the paper (§ "Choice of ε").
  const auto t1 = Clock::now();
  // energy_before: the quality-phase energy (ε = 0) of a valid start, else f_ε of round one.
  pb.barrier = true;
  pb.theta = options.quality_theta;
  if (options.anisotropic_quality) pb.set_box_references();
  double e = pb.evaluate(y, g);
  const bool tangled = !std::isfinite(e);
  pb.barrier = false;
  pb.theta = options.theta;
  pb.eps = 1.0;
  if (tangled) {
    for (std::size_t k = 0; k < pb.ref_size.size(); ++k)
      for (std::size_t a = 0; a < 3; ++a) pb.inv_size[3 * k + a] = 1.0 / pb.ref_size[k];
    e = pb.evaluate(y, g);
  }
  res.energy_before = e / ncorners;
  if (tangled) {
    const LbfgsOptions lo = lbfgs_options(options, options.untangle_iterations);
    // Rounds since the fewest inverted corners so far (stall_rounds), and the longest such run.
    std::size_t stall = 0, longest = 0, low = SIZE_MAX;
    for (int round = 0; round < options.max_untangle_rounds; ++round) {
      if (progress::active()) progress::step("hex: untangling round " + std::to_string(round + 1));
      const double e_prev = pb.evaluate(y, g);
      const LbfgsResult lr = minimize_lbfgs(objective, y, lo);
      res.untangle_iterations += lr.iterations;
      e = pb.evaluate(y, g);  // also refreshes detmin at the accepted point
      const double sigma = std::max(1.0 - e / e_prev, 0.1);
      const double mu = (1 - sigma) * chi(pb.detmin, pb.eps);
      if (pb.detmin < mu) {
        pb.eps = 2 * std::sqrt(mu * (mu - pb.detmin));
      } else {
        pb.eps = 1e-10;
      }
      res.inverted_corners.push_back(pb.inverted);
      if (pb.detmin > 0 && (options.stop_when_untangled || std::abs(e_prev - e) <= options.round_tolerance * std::abs(e))) break;
      if (options.abandon_round > 0 && round + 1 == options.abandon_round && pb.inverted > options.abandon_above) {
        res.abandoned = true;
        break;
      }
      stall = pb.inverted < low ? 0 : stall + 1;
      low = std::min(low, pb.inverted);
      longest = std::max(longest, stall);
      if (options.stall_rounds > 0 && stall >= static_cast<std::size_t>(options.stall_rounds)) {
        res.stalled = true;
        break;
      }
    }
    spdlog::debug("untangling: {} rounds, {} -> {} inverted corners, longest stall {} rounds, {}{}", res.inverted_corners.size(),
                  res.inverted_corners.empty() ? 0 : res.inverted_corners.front(),
                  res.inverted_corners.empty() ? 0 : res.inverted_corners.back(), longest,
                  pb.detmin > 0 ? "untangled" : "still tangled", res.stalled ? " (stalled)" : "");
  }
  res.untangle_seconds = seconds_since(t1);

  // Phase 2: quality with the barrier energy (ε = 0), only from a point without inverted corner.
  const auto t2 = Clock::now();
  const double untangle_eps = pb.eps;
  pb.barrier = true;
  pb.eps = 0;
  pb.theta = options.quality_theta;
  pb.load(y);
  if (options.anisotropic_quality) pb.set_box_references();
  e = pb.evaluate(y, g);
  if (std::isfinite(e) && options.quality_iterations > 0) {
    const LbfgsOptions lo = lbfgs_options(options, options.quality_iterations);
    const LbfgsResult lr = minimize_lbfgs(objective, y, lo);
    res.quality_iterations = lr.iterations;
    e = pb.evaluate(y, g);
  }
  // Phases 3 and 4: phase 2's energy plus sj_weight times the corner barrier (evaluate_sj).
  std::vector<double> g2(nvar);
  const double mu = options.sj_weight;
  const LbfgsObjective sj_objective = [&pb, &g2, mu](std::span<const double> x, std::span<double> grad) {
    const double a = pb.evaluate(x, grad);
    if (!std::isfinite(a)) return a;
    const double b = pb.evaluate_sj(x, g2);
    for (std::size_t i = 0; i < grad.size(); ++i) grad[i] += mu * g2[i];
    return a + mu * b;
  };
  if (std::isfinite(e) && options.sj_iterations > 0) {
    const LbfgsOptions lo = lbfgs_options(options, options.sj_iterations);
    const LbfgsResult lr = minimize_lbfgs(sj_objective, y, lo);
    res.sj_iterations = lr.iterations;
    e = pb.evaluate(y, g);
  }
  // Phase 4: the barrier of phase 3 shifted up to a floor below the smallest corner scaled
  // Jacobian, round after round. The sum of phase 3 is dominated by the many fair corners, so it
  // leaves the worst few where they are; 1/(s - t) with t close to the smallest s puts the weight
  // on those, and no corner can fall below t, so the smallest only rises (a max-min in the limit,
  // as the ε rule of phase 1 is for untangling).
  if (std::isfinite(e) && options.floor_rounds > 0) {
    const LbfgsOptions lf = lbfgs_options(options, options.floor_iterations);
    for (int round = 0; round < options.floor_rounds; ++round) {
      pb.sj_floor = 0;
      if (!std::isfinite(pb.evaluate_sj(y, g2)) || !(pb.min_sj > 0)) break;
      pb.sj_floor = options.floor_fraction * pb.min_sj;
      const LbfgsResult fr = minimize_lbfgs(sj_objective, y, lf);
      res.floor_iterations += fr.iterations;
    }
    pb.sj_floor = 0;
    e = pb.evaluate(y, g);
  }
  if (!std::isfinite(e)) {  // still tangled: report the regularised energy at the last ε
    pb.barrier = false;
    pb.eps = untangle_eps;
    pb.theta = options.theta;
    e = pb.evaluate(y, g);
  }
  res.final_epsilon = pb.barrier ? 0.0 : pb.eps;
  res.energy_after = e / ncorners;
  res.quality_seconds = seconds_since(t2);

  // Write back the free points only; fixed points keep their bits.
  auto write_back = [&](const std::vector<double>& src) {
    for (std::size_t f = 0; f < pb.free_points.size(); ++f) {
      const Vec3 yv{src[3 * f], src[3 * f + 1], src[3 * f + 2]};
      mesh.points[pb.free_points[f]] = centre + yv * scale;
    }
  };
  const std::vector<Vec3> original = [&] {
    std::vector<Vec3> o(pb.free_points.size());
    for (std::size_t f = 0; f < pb.free_points.size(); ++f) o[f] = mesh.points[pb.free_points[f]];
    return o;
  }();
  write_back(y);
  QualityStats q = quality_stats(mesh);
  if (options.never_worsen && res.inverted_before == 0 && q.min_sj < res.min_sj_before) {
    for (std::size_t f = 0; f < pb.free_points.size(); ++f) mesh.points[pb.free_points[f]] = original[f];
    res.kept_input = true;
    q = quality_stats(mesh);
    pb.barrier = true;
    res.final_epsilon = 0;
    res.energy_after = pb.evaluate(y_input, g) / ncorners;
  }
  res.inverted_after = q.inverted;
  res.min_sj_after = q.min_sj;
  res.mean_sj_after = q.mean_sj;
  res.worst_hexes = q.worst;
  res.untangled = q.inverted == 0;
  res.evaluations = pb.evaluations;
  res.seconds = seconds_since(t0);
  return res;
}

}  // namespace hexcycle::hex
