#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "hex/embed.h"
#include "hex/hex_mesh.h"
#include "hex/lbfgs.h"
#include "hex/quality.h"
#include "hex/smooth.h"

using namespace hexcycle;
using namespace hexcycle::hex;

namespace {

// ---------------------------------------------------------------- L-BFGS on test functions

double rosenbrock(std::span<const double> x, std::span<double> g) {
  double f = 0;
  std::fill(g.begin(), g.end(), 0.0);
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i], b = 1 - x[i];
    f += 100 * a * a + b * b;
    g[i] += -400 * a * x[i] - 2 * b;
    g[i + 1] += 200 * a;
  }
  return f;
}

// ---------------------------------------------------------------- hex meshes built by hand

struct Grid {
  HexMesh mesh;
  std::vector<char> boundary;
};

// n×m×k box of unit cells, VTK order, boundary points flagged.
Grid box_grid(int n, int m, int k) {
  Grid g;
  auto id = [&](int i, int j, int l) { return static_cast<std::uint32_t>((l * (m + 1) + j) * (n + 1) + i); };
  for (int l = 0; l <= k; ++l)
    for (int j = 0; j <= m; ++j)
      for (int i = 0; i <= n; ++i) {
        g.mesh.points.push_back({double(i), double(j), double(l)});
        g.boundary.push_back(i == 0 || i == n || j == 0 || j == m || l == 0 || l == k);
      }
  for (int l = 0; l < k; ++l)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) {
        g.mesh.hexes.push_back({id(i, j, l), id(i + 1, j, l), id(i + 1, j + 1, l), id(i, j + 1, l), id(i, j, l + 1),
                                id(i + 1, j, l + 1), id(i + 1, j + 1, l + 1), id(i, j + 1, l + 1)});
        g.mesh.hex_group.push_back(0);
      }
  return g;
}

// The same mesh with its boundary points numbered first, as in a hex mesh built by peeling.
Grid boundary_first(const Grid& g) {
  std::vector<std::uint32_t> order, new_id(g.mesh.points.size());
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t v = 0; v < g.mesh.points.size(); ++v)
      if (bool(g.boundary[v]) == (pass == 0)) order.push_back(static_cast<std::uint32_t>(v));
  Grid p;
  for (std::size_t k = 0; k < order.size(); ++k) {
    new_id[order[k]] = static_cast<std::uint32_t>(k);
    p.mesh.points.push_back(g.mesh.points[order[k]]);
    p.boundary.push_back(g.boundary[order[k]]);
  }
  for (auto h : g.mesh.hexes) {
    for (auto& v : h) v = new_id[v];
    p.mesh.hexes.push_back(h);
  }
  p.mesh.hex_group = g.mesh.hex_group;
  return p;
}

void perturb_interior(Grid& g, double amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (std::size_t v = 0; v < g.mesh.points.size(); ++v) {
    if (!g.boundary[v]) g.mesh.points[v] += Vec3{u(rng), u(rng), u(rng)};
  }
}

// A 5×5×5 box whose interior points are thrown at random points inside it (badly tangled).
Grid collapsed_box() {
  Grid g = box_grid(5, 5, 5);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.5, 4.5);
  for (std::size_t v = 0; v < g.mesh.points.size(); ++v) {
    if (!g.boundary[v]) g.mesh.points[v] = {u(rng), u(rng), u(rng)};
  }
  return g;
}

// O-grid cylinder of radius 1 and height h: a central square block of n×n cells and four outer
// blocks of n×r cells blending the square's sides to the circle, extruded in `layers` layers.
Grid o_grid_cylinder(int n, int r, int layers, double height) {
  std::vector<std::pair<double, double>> pts2;
  std::map<std::pair<long long, long long>, std::uint32_t> index;
  auto point = [&](double x, double y) {
    const std::pair<long long, long long> key{std::llround(x * 1e9), std::llround(y * 1e9)};
    auto [it, inserted] = index.emplace(key, static_cast<std::uint32_t>(pts2.size()));
    if (inserted) pts2.push_back({x, y});
    return it->second;
  };
  const double a = 0.45;  // half side of the inner square
  std::vector<std::array<std::uint32_t, 4>> quads;
  auto add_quad = [&](std::array<std::uint32_t, 4> q) {
    const auto& p0 = pts2[q[0]];
    double area = 0;
    for (int i = 0; i < 4; ++i) {
      const auto& s = pts2[q[static_cast<std::size_t>(i)]];
      const auto& t = pts2[q[static_cast<std::size_t>((i + 1) % 4)]];
      area += (s.first - p0.first) * (t.second - p0.second) - (t.first - p0.first) * (s.second - p0.second);
    }
    if (area < 0) std::swap(q[1], q[3]);
    quads.push_back(q);
  };
  std::vector<std::vector<std::uint32_t>> inner(static_cast<std::size_t>(n + 1),
                                                std::vector<std::uint32_t>(static_cast<std::size_t>(n + 1)));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      inner[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = point(-a + 2 * a * i / n, -a + 2 * a * j / n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const auto I = static_cast<std::size_t>(i), J = static_cast<std::size_t>(j);
      add_quad({inner[I][J], inner[I + 1][J], inner[I + 1][J + 1], inner[I][J + 1]});
    }
  for (int side = 0; side < 4; ++side) {
    const double phi0 = side * std::numbers::pi / 2;  // outward direction of this side
    const double c = std::cos(phi0), s = std::sin(phi0);
    auto blend = [&](int t, int l) {
      const double u = -1 + 2.0 * t / n;  // along the side
      const double w = static_cast<double>(l) / r;
      const double sx = a, sy = a * u;  // square side point before rotation
      const double ang = u * std::numbers::pi / 4;
      const double cx = std::cos(ang), cy = std::sin(ang);
      const double x = (1 - w) * sx + w * cx, y = (1 - w) * sy + w * cy;
      return point(c * x - s * y, s * x + c * y);
    };
    for (int t = 0; t < n; ++t)
      for (int l = 0; l < r; ++l) add_quad({blend(t, l), blend(t + 1, l), blend(t + 1, l + 1), blend(t, l + 1)});
  }
  // Boundary in 2D: points on the circle.
  Grid g;
  const std::size_t n2 = pts2.size();
  for (int l = 0; l <= layers; ++l) {
    for (std::size_t v = 0; v < n2; ++v) {
      const auto [x, y] = pts2[v];
      g.mesh.points.push_back({x, y, height * l / layers});
      g.boundary.push_back(l == 0 || l == layers || std::abs(std::hypot(x, y) - 1) < 1e-9);
    }
  }
  for (int l = 0; l < layers; ++l) {
    const auto off = static_cast<std::uint32_t>(static_cast<std::size_t>(l) * n2);
    const auto up = static_cast<std::uint32_t>(static_cast<std::size_t>(l + 1) * n2);
    for (const auto& q : quads) {
      g.mesh.hexes.push_back({q[0] + off, q[1] + off, q[2] + off, q[3] + off, q[0] + up, q[1] + up, q[2] + up, q[3] + up});
      g.mesh.hex_group.push_back(0);
    }
  }
  return g;
}

bool boundary_bit_identical(const Grid& before, const HexMesh& after) {
  for (std::size_t v = 0; v < before.mesh.points.size(); ++v) {
    if (before.boundary[v] && std::memcmp(&before.mesh.points[v], &after.points[v], sizeof(Vec3)) != 0) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("L-BFGS: Rosenbrock in 2 and 40 dimensions") {
  for (std::size_t n : {std::size_t{2}, std::size_t{40}}) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = i % 2 == 0 ? -1.2 : 1.0;
    int calls = 0;
    const LbfgsObjective f = [&calls](std::span<const double> xx, std::span<double> g) {
      ++calls;
      return rosenbrock(xx, g);
    };
    LbfgsOptions o;
    o.gradient_tolerance = 1e-9;
    o.relative_decrease = 0;
    const LbfgsResult r = minimize_lbfgs(f, x, o);
    CAPTURE(n);
    CHECK(r.status == LbfgsStatus::gradient_small);
    CHECK(r.evaluations == calls);
    CHECK(r.f < 1e-16);
    for (double v : x) CHECK(v == doctest::Approx(1.0).epsilon(1e-7));
    CHECK(r.iterations < 400);
  }
}

TEST_CASE("L-BFGS: ill-conditioned convex quadratic") {
  // f = 1/2 xᵀAx - bᵀx, A = tridiag(-1, 2, -1) + diag(1e-3 · i), so A x = b at the minimum.
  const std::size_t n = 200;
  std::vector<double> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = std::sin(0.1 * static_cast<double>(i));
  auto apply = [n](std::span<const double> x, std::span<double> y) {
    for (std::size_t i = 0; i < n; ++i) {
      double v = (2 + 1e-3 * static_cast<double>(i)) * x[i];
      if (i > 0) v -= x[i - 1];
      if (i + 1 < n) v -= x[i + 1];
      y[i] = v;
    }
  };
  const LbfgsObjective f = [&](std::span<const double> x, std::span<double> g) {
    apply(x, g);
    double v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      v += 0.5 * x[i] * g[i] - b[i] * x[i];
      g[i] -= b[i];
    }
    return v;
  };
  std::vector<double> x(n, 0.0), ax(n);
  LbfgsOptions o;
  o.gradient_tolerance = 1e-10;
  o.relative_decrease = 0;
  o.max_iterations = 5000;
  const LbfgsResult r = minimize_lbfgs(f, x, o);
  CHECK(r.status == LbfgsStatus::gradient_small);
  apply(x, ax);
  double res = 0;
  for (std::size_t i = 0; i < n; ++i) res = std::max(res, std::abs(ax[i] - b[i]));
  CHECK(res <= 1e-10);
}

TEST_CASE("L-BFGS: barrier objective that is infinite outside its domain") {
  // f = Σ (x_i - log x_i), +inf for x_i <= 0; minimum at x = 1.
  const LbfgsObjective f = [](std::span<const double> x, std::span<double> g) {
    double v = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i] <= 0) return std::numeric_limits<double>::infinity();
      v += x[i] - std::log(x[i]);
      g[i] = 1 - 1 / x[i];
    }
    return v;
  };
  std::vector<double> x = {0.01, 5.0, 40.0, 1e-4};
  LbfgsOptions o;
  o.relative_decrease = 0;
  o.gradient_tolerance = 1e-10;
  const LbfgsResult r = minimize_lbfgs(f, x, o);
  CHECK(r.status == LbfgsStatus::gradient_small);
  for (double v : x) CHECK(v == doctest::Approx(1.0).epsilon(1e-7));
}

TEST_CASE("L-BFGS: non-finite start and bad options") {
  const LbfgsObjective nan_f = [](std::span<const double>, std::span<double> g) {
    std::fill(g.begin(), g.end(), 0.0);
    return std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<double> x = {1, 2};
  CHECK(minimize_lbfgs(nan_f, x, {}).status == LbfgsStatus::non_finite_start);
  LbfgsOptions o;
  o.memory = 0;
  CHECK_THROWS_AS(minimize_lbfgs(nan_f, x, o), std::invalid_argument);
}

TEST_CASE("corner energy: gradient matches central differences, ideal corner is the minimum") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int it = 0; it < 60; ++it) {
    double j[3][3];
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) j[c][r] = (c == r ? 1.0 : 0.0) + u(rng);
    const bool barrier = it % 3 == 2;
    const double eps = barrier ? 0.0 : (it % 3 == 0 ? 0.5 : 1e-3);
    double d[3][3], det = 0;
    const double f = corner_energy(j, eps, 0.5, barrier, d, det);
    if (barrier && det <= 0) {
      CHECK(std::isinf(f));
      continue;
    }
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) {
        const double h = 1e-6;
        double jp[3][3], jm[3][3], dd[3][3], dt = 0;
        std::memcpy(jp, j, sizeof j);
        std::memcpy(jm, j, sizeof j);
        jp[c][r] += h;
        jm[c][r] -= h;
        const double fd = (corner_energy(jp, eps, 0.5, barrier, dd, dt) - corner_energy(jm, eps, 0.5, barrier, dd, dt)) / (2 * h);
        CHECK(d[c][r] == doctest::Approx(fd).epsilon(1e-5).scale(std::abs(f)));
      }
  }
  const double id[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double d[3][3], det = 0;
  CHECK(corner_energy(id, 0, 0.5, true, d, det) == doctest::Approx(2.5));  // (1-θ)·3 + θ·2
  for (const auto& row : d)
    for (double v : row) CHECK(v == doctest::Approx(0.0).epsilon(1e-14));
  // An inverted corner: finite for ε > 0, infinite for the barrier.
  const double inv[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}};
  CHECK(std::isfinite(corner_energy(inv, 0.1, 0.5, false, d, det)));
  CHECK(det == -1);
  CHECK(std::isinf(corner_energy(inv, 0, 0.5, true, d, det)));
}

TEST_CASE("perturbed box: untangles to all SJ > 0, boundary bit-identical") {
  Grid g = box_grid(6, 5, 4);
  perturb_interior(g, 0.7, 5);
  const Grid before = g;
  REQUIRE(mesh_quality(g.mesh).inverted > 10);
  const SmoothResult r = smooth_hex_mesh(g.mesh, g.boundary);
  CHECK(r.inverted_before > 10);
  CHECK(r.min_sj_before < 0);
  CHECK(r.untangled);
  CHECK(r.inverted_after == 0);
  CHECK(r.min_sj_after > 0.5);
  CHECK(r.energy_after < r.energy_before);
  CHECK(r.free_points == 5 * 4 * 3);
  CHECK(boundary_bit_identical(before, g.mesh));
  const QualitySummary q = mesh_quality(g.mesh);
  CHECK(q.inverted == 0);
  CHECK(q.min_scaled_jacobian == doctest::Approx(r.min_sj_after));
  // The unique energy minimum with this boundary is the regular grid.
  CHECK(q.min_scaled_jacobian > 0.99);
  CHECK(q.mean_condition < 3.01);
}

TEST_CASE("strongly tangled box: interior collapsed to random points inside") {
  Grid g = collapsed_box();
  const Grid before = g;
  const SmoothResult r = smooth_hex_mesh(g.mesh, g.boundary);
  CHECK(r.inverted_before > 20);
  CHECK(r.untangled);
  CHECK(mesh_quality(g.mesh).inverted == 0);
  CHECK(boundary_bit_identical(before, g.mesh));
}

TEST_CASE("already good meshes do not get worse") {
  SUBCASE("regular grid stays regular") {
    Grid g = box_grid(4, 4, 4);
    const Grid before = g;
    const SmoothResult r = smooth_hex_mesh(g.mesh, g.boundary);
    CHECK(r.untangle_rounds() == 0);
    CHECK(r.min_sj_after == doctest::Approx(1.0).epsilon(1e-9));
    for (std::size_t v = 0; v < g.mesh.points.size(); ++v) {
      CHECK(norm(g.mesh.points[v] - before.mesh.points[v]) < 1e-7);
    }
  }
  SUBCASE("mildly perturbed grid improves") {
    Grid g = box_grid(5, 5, 5);
    perturb_interior(g, 0.15, 9);
    const QualitySummary q0 = mesh_quality(g.mesh);
    REQUIRE(q0.inverted == 0);
    const SmoothResult r = smooth_hex_mesh(g.mesh, g.boundary);
    CHECK(r.untangle_rounds() == 0);
    CHECK(r.min_sj_after >= q0.min_scaled_jacobian);
    CHECK(r.mean_sj_after > q0.mean_scaled_jacobian);
    CHECK(r.min_sj_after > 0.99);
  }
}

TEST_CASE("O-grid cylinder: valid, not worse, and untangles when its interior is scrambled") {
  Grid g = o_grid_cylinder(4, 3, 3, 1.0);
  const QualitySummary q0 = mesh_quality(g.mesh);
  REQUIRE(q0.inverted == 0);
  Grid smooth = g;
  const SmoothResult r = smooth_hex_mesh(smooth.mesh, smooth.boundary);
  CHECK(r.untangled);
  CHECK(r.min_sj_after >= q0.min_scaled_jacobian - 1e-12);
  CHECK(boundary_bit_identical(g, smooth.mesh));
  // Without the guard the quality phase stays close: within 0.01 on the min, not worse on the mean.
  SmoothOptions free_run;
  free_run.never_worsen = false;
  Grid unguarded = g;
  const SmoothResult ru = smooth_hex_mesh(unguarded.mesh, unguarded.boundary, free_run);
  CHECK(ru.min_sj_after > q0.min_scaled_jacobian - 0.01);
  CHECK(ru.mean_sj_after >= q0.mean_scaled_jacobian);
  CHECK(ru.energy_after < ru.energy_before);
  CHECK(r.kept_input == (ru.min_sj_after < q0.min_scaled_jacobian));
  CHECK(ru.untangled);

  Grid tangled = g;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  for (std::size_t v = 0; v < tangled.mesh.points.size(); ++v) {
    if (!tangled.boundary[v]) tangled.mesh.points[v] += Vec3{u(rng), u(rng), u(rng) * 0.3};
  }
  REQUIRE(mesh_quality(tangled.mesh).inverted > 0);
  const Grid before = tangled;
  const SmoothResult t = smooth_hex_mesh(tangled.mesh, tangled.boundary);
  CHECK(t.untangled);
  CHECK(t.min_sj_after > 0.2);
  CHECK(boundary_bit_identical(before, tangled.mesh));
}

TEST_CASE("deterministic: same input, same bits") {
  Grid a = box_grid(5, 4, 3);
  perturb_interior(a, 0.6, 21);
  Grid b = a;
  const SmoothResult ra = smooth_hex_mesh(a.mesh, a.boundary);
  const SmoothResult rb = smooth_hex_mesh(b.mesh, b.boundary);
  CHECK(ra.evaluations == rb.evaluations);
  CHECK(std::memcmp(a.mesh.points.data(), b.mesh.points.data(), a.mesh.points.size() * sizeof(Vec3)) == 0);
}

TEST_CASE("cannot untangle an inverted hex whose points are all fixed; says so") {
  Grid g = box_grid(3, 1, 1);  // every point is on the boundary
  std::swap(g.mesh.hexes[1][0], g.mesh.hexes[1][4]);
  std::swap(g.mesh.hexes[1][1], g.mesh.hexes[1][5]);
  std::swap(g.mesh.hexes[1][2], g.mesh.hexes[1][6]);
  std::swap(g.mesh.hexes[1][3], g.mesh.hexes[1][7]);
  const SmoothResult r = smooth_hex_mesh(g.mesh, g.boundary);
  CHECK_FALSE(r.untangled);
  CHECK(r.free_points == 0);
  CHECK(r.inverted_after == 1);
  REQUIRE_FALSE(r.worst_hexes.empty());
  CHECK(r.worst_hexes[0] == 1);

  Grid h = box_grid(3, 3, 3);
  std::swap(h.mesh.hexes[0][0], h.mesh.hexes[0][4]);  // corner hex: no free point in corner 0
  std::swap(h.mesh.hexes[0][1], h.mesh.hexes[0][5]);
  std::swap(h.mesh.hexes[0][2], h.mesh.hexes[0][6]);
  std::swap(h.mesh.hexes[0][3], h.mesh.hexes[0][7]);
  SmoothOptions o;
  o.max_untangle_rounds = 5;
  const SmoothResult s = smooth_hex_mesh(h.mesh, h.boundary, o);
  CHECK_FALSE(s.untangled);
  CHECK(s.fixed_inverted_corners > 0);
  CHECK(s.worst_hexes[0] == 0);
  CHECK(s.infeasible_hexes == std::vector<std::uint32_t>{0});
  CHECK(s.untangle_rounds() == 0);  // no valid mesh exists: nothing is tried
  CHECK(s.evaluations == 0);
}

TEST_CASE("harmonic positions: a box grid's interior is recovered from any start") {
  Grid g = box_grid(6, 5, 4);
  const Grid exact = g;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-40, 40);
  for (std::size_t v = 0; v < g.mesh.points.size(); ++v) {
    if (!g.boundary[v]) g.mesh.points[v] = Vec3{u(rng), u(rng), u(rng)};
  }
  const HarmonicStats st = harmonic_positions(g.mesh, g.boundary);
  CHECK(st.residual <= 1e-9);
  CHECK(st.iterations > 0);
  double err = 0;
  for (std::size_t v = 0; v < g.mesh.points.size(); ++v) err = std::max(err, norm(g.mesh.points[v] - exact.mesh.points[v]));
  CHECK(err < 1e-6);  // a uniform grid is harmonic for the uniform Laplacian
  CHECK(boundary_bit_identical(exact, g.mesh));
  std::vector<char> short_fixed(3, 1);
  CHECK_THROWS_AS(harmonic_positions(g.mesh, short_fixed), std::invalid_argument);
}

// The failure of deep peeling: sheets built off a folded surface throw interior points far
// outside the solid (models/cylinder.obj --size 0.25 and the Gmsh boss of tests/data/hex had
// points 10-30 part sizes out, and the untangler alone stalled there; hex_parts_test meshes the
// boss). smooth_interior then starts from the harmonic embedding, which has fewer inverted hexes.
TEST_CASE("smooth_interior: interior points thrown far outside start from the harmonic embedding") {
  Grid p = boundary_first(o_grid_cylinder(4, 3, 4, 1.0));
  std::size_t nb = 0;
  while (nb < p.boundary.size() && p.boundary[nb]) ++nb;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-12, 12);
  for (std::size_t v = nb; v < p.mesh.points.size(); ++v) p.mesh.points[v] = Vec3{u(rng), u(rng), u(rng)};
  const Grid before = p;

  EmbedOptions o;
  o.smoothing.max_untangle_rounds = 10;
  o.harmonic_start = false;
  HexMesh plain = p.mesh;
  const EmbedResult rp = smooth_interior(plain, nb, o);
  CHECK(rp.start == EmbedStart::peel);
  CHECK(rp.attempts == 1);
  CHECK(rp.harmonic_inverted == 0);  // not computed

  o.harmonic_start = true;
  HexMesh m = p.mesh;
  const EmbedResult r = smooth_interior(m, nb, o);
  CHECK(r.peel_inverted > 0);
  CHECK(r.harmonic_inverted < r.peel_inverted);
  CHECK(r.start == EmbedStart::harmonic);
  CHECK(r.quality.inverted == 0);
  CHECK(r.attempts == 1);
  CHECK(r.quality.min_scaled_jacobian > 0.3);
  CHECK(r.smoothing.untangled);
  CHECK(r.smoothing.untangle_rounds() < rp.smoothing.untangle_rounds());
  CHECK(boundary_bit_identical(before, m));
}

TEST_CASE("untangling stops at the first round without inverted corner") {
  Grid g = box_grid(6, 5, 4);
  perturb_interior(g, 0.7, 5);
  Grid h = g;
  SmoothOptions old_rule;
  old_rule.stop_when_untangled = false;
  const SmoothResult a = smooth_hex_mesh(g.mesh, g.boundary);
  const SmoothResult b = smooth_hex_mesh(h.mesh, h.boundary, old_rule);
  CHECK(a.untangled);
  CHECK(b.untangled);
  CHECK(a.untangle_rounds() <= b.untangle_rounds());
  CHECK(a.min_sj_after > 0.99);  // the quality phase still reaches the grid
}

TEST_CASE("untangling records its inverted corners per round and can give up at a given round") {
  Grid g = collapsed_box();
  Grid full = g, early = g, late = g;
  SmoothOptions o;
  o.untangle_iterations = 10;  // several rounds
  const SmoothResult a = smooth_hex_mesh(full.mesh, full.boundary, o);
  REQUIRE(a.untangled);
  REQUIRE(a.untangle_rounds() > 1);
  CHECK(a.inverted_corners.front() > 0);
  CHECK(a.inverted_corners.back() == 0);
  CHECK_FALSE(a.abandoned);

  o.abandon_round = 1;
  o.abandon_above = a.inverted_corners.front() - 1;  // round 1 ends above it: give up
  const SmoothResult b = smooth_hex_mesh(early.mesh, early.boundary, o);
  CHECK(b.abandoned);
  CHECK(b.untangle_rounds() == 1);
  CHECK_FALSE(b.untangled);
  CHECK(b.quality_iterations == 0);  // no quality phase from a tangled point
  CHECK(b.inverted_corners == std::vector<std::size_t>{a.inverted_corners.front()});

  o.abandon_above = a.inverted_corners.front();  // not above: the run goes on exactly as without the option
  const SmoothResult c = smooth_hex_mesh(late.mesh, late.boundary, o);
  CHECK_FALSE(c.abandoned);
  CHECK(c.untangle_rounds() == a.untangle_rounds());
  CHECK(late.mesh.points == full.mesh.points);
}

// A surface that folds through itself (a boundary point pushed out through the opposite face)
// bounds no valid mesh, whatever the start. Both starts fail; the second (the peel embedding, its
// interior points thrown far outside) is far behind the first after the probe rounds and is
// dropped there, so the failing run costs one smoothing, with the same outcome.
TEST_CASE("smooth_interior: a second start far behind the first is dropped after the probe") {
  Grid g = box_grid(6, 6, 6);
  for (std::size_t v = 0; v < g.mesh.points.size(); ++v) {
    const Vec3 p = g.mesh.points[v];
    if (p.x == 3 && p.y == 3 && p.z == 0) g.mesh.points[v].z = 7.5;  // through the top face z = 6
  }
  HexMesh m = boundary_first(g).mesh;
  const auto nb = static_cast<std::size_t>(std::count(g.boundary.begin(), g.boundary.end(), 1));
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-30, 30);
  for (std::size_t v = nb; v < m.points.size(); ++v) m.points[v] = Vec3{u(rng), u(rng), u(rng)};

  EmbedOptions o;
  o.smoothing.max_untangle_rounds = 20;
  HexMesh probed = m, both = m;
  const EmbedResult r = smooth_interior(probed, nb, o);
  REQUIRE(r.harmonic_inverted < r.peel_inverted);
  CHECK(r.start == EmbedStart::harmonic);
  CHECK(r.attempts == 2);
  CHECK(r.second_abandoned);
  CHECK(r.quality.inverted > 0);
  CHECK_FALSE(r.smoothing.untangled);

  o.second_start_probe = 0;  // the second start runs all its rounds, and loses
  const EmbedResult s = smooth_interior(both, nb, o);
  CHECK(s.attempts == 2);
  CHECK_FALSE(s.second_abandoned);
  CHECK(s.start == EmbedStart::harmonic);
  CHECK(s.quality.inverted == r.quality.inverted);
  CHECK(both.points == probed.points);
}

TEST_CASE("bad input is rejected") {
  Grid g = box_grid(2, 2, 2);
  std::vector<char> short_fixed(3, 1);
  CHECK_THROWS_AS(smooth_hex_mesh(g.mesh, short_fixed), std::invalid_argument);
  SmoothOptions o;
  o.theta = 1.0;
  CHECK_THROWS_AS(smooth_hex_mesh(g.mesh, g.boundary, o), std::invalid_argument);
  Grid n = g;
  n.mesh.points[13].x = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(smooth_hex_mesh(n.mesh, n.boundary), std::invalid_argument);
  Grid m = g;
  m.mesh.hexes[0][0] = 1000;
  CHECK_THROWS_AS(smooth_hex_mesh(m.mesh, m.boundary), std::invalid_argument);
}

namespace {

// The O-grid cylinder with its interior points moved at random (seed 11), untangled but unfair.
Grid jittered_o_grid() {
  Grid g = o_grid_cylinder(4, 3, 3, 1.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (std::size_t v = 0; v < g.mesh.points.size(); ++v) {
    if (!g.boundary[v]) g.mesh.points[v] += Vec3{u(rng), u(rng), u(rng) * 0.3};
  }
  return g;
}

}  // namespace

TEST_CASE("phase 3 (scaled-Jacobian term) lifts the worst corner and keeps the mesh valid") {
  Grid g = jittered_o_grid();
  SmoothOptions without;
  without.sj_iterations = 0;
  without.never_worsen = false;
  SmoothOptions with = without;
  with.sj_iterations = 300;
  Grid a = g, b = g;
  const SmoothResult ra = smooth_hex_mesh(a.mesh, a.boundary, without);
  const SmoothResult rb = smooth_hex_mesh(b.mesh, b.boundary, with);
  REQUIRE(ra.untangled);
  CHECK(ra.sj_iterations == 0);
  CHECK(rb.untangled);
  CHECK(rb.sj_iterations > 0);
  CHECK(rb.min_sj_after > ra.min_sj_after + 0.002);  // a good O-grid: little to gain (the parts of hex_parts_test gain 0.05)
  CHECK(rb.mean_sj_after >= ra.mean_sj_after - 0.01);
  CHECK(mesh_quality(b.mesh).max_condition < 2 * mesh_quality(a.mesh).max_condition);  // no collapsed edges
  CHECK(boundary_bit_identical(g, b.mesh));
  MESSAGE("O-grid cylinder min SJ " << ra.min_sj_after << " -> " << rb.min_sj_after << ", mean " << ra.mean_sj_after << " -> "
                                    << rb.mean_sj_after);
}

TEST_CASE("phase 4 (shifted barrier) lifts the smallest scaled Jacobian past phase 3's, the mesh valid, the boundary kept") {
  Grid g = jittered_o_grid();
  SmoothOptions without;
  without.never_worsen = false;
  SmoothOptions with = without;
  with.floor_rounds = 5;
  Grid a = g, b = g;
  const SmoothResult ra = smooth_hex_mesh(a.mesh, a.boundary, without);
  const SmoothResult rb = smooth_hex_mesh(b.mesh, b.boundary, with);
  REQUIRE(ra.untangled);
  CHECK(ra.floor_iterations == 0);
  CHECK(rb.untangled);
  CHECK(rb.floor_iterations > 0);
  // A good O-grid (phase 3 converged on it, its sum dominated by the fair corners): the floor
  // still lifts the worst corner past it.
  CHECK(rb.min_sj_after > ra.min_sj_after + 0.005);
  CHECK(boundary_bit_identical(g, b.mesh));
  SmoothOptions bad;
  bad.floor_fraction = 1.0;
  CHECK_THROWS_AS(smooth_hex_mesh(b.mesh, b.boundary, bad), std::invalid_argument);
  MESSAGE("O-grid cylinder min SJ " << ra.min_sj_after << " -> " << rb.min_sj_after << ", mean " << ra.mean_sj_after << " -> "
                                    << rb.mean_sj_after);
}

TEST_CASE("raise_smallest: the smallest scaled Jacobian rises, the mean and the condition numbers within their bounds") {
  Grid g = boundary_first(o_grid_cylinder(4, 3, 3, 1.0));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (std::size_t v = 0; v < g.mesh.points.size(); ++v) {
    if (!g.boundary[v]) g.mesh.points[v] += Vec3{u(rng), u(rng), u(rng) * 0.3};
  }
  const std::size_t nb = static_cast<std::size_t>(std::count(g.boundary.begin(), g.boundary.end(), 1));
  EmbedOptions eo;
  HexMesh smoothed = g.mesh;
  REQUIRE(smooth_interior(smoothed, nb, eo).quality.inverted == 0);
  const QualitySummary before = mesh_quality(smoothed);
  Grid b = g;
  b.mesh = smoothed;
  const SmoothResult r = raise_smallest(b.mesh, nb, eo);
  const QualitySummary after = mesh_quality(b.mesh);
  CHECK(after.inverted == 0);
  CHECK(r.min_sj_before == doctest::Approx(before.min_scaled_jacobian));
  CHECK(r.min_sj_after == doctest::Approx(after.min_scaled_jacobian));
  CHECK(after.min_scaled_jacobian >= before.min_scaled_jacobian);
  CHECK(after.mean_scaled_jacobian >= before.mean_scaled_jacobian - eo.floor_mean_slack);
  CHECK(after.mean_condition <= before.mean_condition * eo.floor_condition_growth);
  CHECK(after.max_condition <= before.max_condition * eo.floor_max_condition_growth);
  CHECK(r.floor_iterations > 0);
  CHECK(after.min_scaled_jacobian > before.min_scaled_jacobian + 0.005);
  for (std::size_t v = 0; v < nb; ++v) CHECK(std::memcmp(&b.mesh.points[v], &smoothed.points[v], sizeof(Vec3)) == 0);
  // Bounds that no round can meet (the mean would have to rise by 1): nothing moves.
  EmbedOptions strict = eo;
  strict.floor_mean_slack = -1.0;
  HexMesh c = smoothed;
  const SmoothResult rc = raise_smallest(c, nb, strict);
  CHECK(rc.floor_iterations == 0);
  CHECK(c.points == smoothed.points);
  EmbedOptions off = eo;
  off.floor_rounds = 0;
  HexMesh d = smoothed;
  CHECK(raise_smallest(d, nb, off).floor_iterations == 0);
  CHECK(d.points == smoothed.points);
  MESSAGE("raise_smallest: min SJ " << before.min_scaled_jacobian << " -> " << after.min_scaled_jacobian << ", mean "
                                    << before.mean_scaled_jacobian << " -> " << after.mean_scaled_jacobian << ", iterations "
                                    << r.floor_iterations);
}
