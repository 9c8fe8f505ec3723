#include <doctest/doctest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hex/hex_mesh.h"
#include "hex/quality.h"

using namespace hexcycle;
using namespace hexcycle::hex;

namespace {

// VTK numbering: node i sits at (bit x, bit y, bit z) of the unit cube.
constexpr std::array<std::array<int, 3>, 8> kCubeBits = {
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

std::array<Vec3, 8> box(double a, double b, double c) {
  std::array<Vec3, 8> p;
  for (std::size_t i = 0; i < 8; ++i) p[i] = {a * kCubeBits[i][0], b * kCubeBits[i][1], c * kCubeBits[i][2]};
  return p;
}

int node_at(int x, int y, int z) {
  for (int i = 0; i < 8; ++i) {
    if (kCubeBits[static_cast<std::size_t>(i)] == std::array<int, 3>{x, y, z}) return i;
  }
  return -1;
}

double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return dot(a, cross(b, c)); }

std::array<double, 8> corner_sjs(const std::array<Vec3, 8>& p) {
  std::array<double, 8> out{};
  for (std::size_t c = 0; c < 8; ++c) {
    const auto& n = kHexCornerNeighbours[c];
    out[c] = corner_quality(p[static_cast<std::size_t>(n[0])] - p[c], p[static_cast<std::size_t>(n[1])] - p[c],
                            p[static_cast<std::size_t>(n[2])] - p[c])
                 .scaled_jacobian;
  }
  return out;
}

// The 48 symmetries of the cube acting on the VTK labels: signed axis permutations.
struct Symmetry {
  std::array<int, 8> relabel;  // new node i = old node relabel[i]
  bool proper;                 // orientation preserving (a rotation)
};
std::vector<Symmetry> cube_symmetries() {
  std::vector<Symmetry> out;
  std::array<int, 3> perm = {0, 1, 2};
  do {
    for (int flips = 0; flips < 8; ++flips) {
      Symmetry s{};
      for (int i = 0; i < 8; ++i) {
        std::array<int, 3> b = kCubeBits[static_cast<std::size_t>(i)];
        std::array<int, 3> m{};
        for (int k = 0; k < 3; ++k) {
          int v = b[static_cast<std::size_t>(perm[static_cast<std::size_t>(k)])];
          if (flips & (1 << k)) v = 1 - v;
          m[static_cast<std::size_t>(k)] = v;
        }
        s.relabel[static_cast<std::size_t>(i)] = node_at(m[0], m[1], m[2]);
      }
      // Parity of the permutation times the number of flips.
      int inversions = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) inversions += perm[static_cast<std::size_t>(a)] > perm[static_cast<std::size_t>(b)];
      const int nflips = __builtin_popcount(static_cast<unsigned>(flips));
      s.proper = ((inversions + nflips) % 2) == 0;
      out.push_back(s);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return out;
}

}  // namespace

TEST_CASE("corner triples are the edge neighbours, right-handed on the unit cube") {
  const std::array<Vec3, 8> p = box(1, 1, 1);
  for (std::size_t c = 0; c < 8; ++c) {
    const auto& n = kHexCornerNeighbours[c];
    for (int k = 0; k < 3; ++k) {
      // An edge neighbour differs from the corner in exactly one coordinate.
      const Vec3 e = p[static_cast<std::size_t>(n[static_cast<std::size_t>(k)])] - p[c];
      CHECK(dot(e, e) == 1.0);
    }
    CHECK(n[0] != n[1]);
    CHECK(n[1] != n[2]);
    CHECK(n[0] != n[2]);
    const Vec3 e1 = p[static_cast<std::size_t>(n[0])] - p[c];
    const Vec3 e2 = p[static_cast<std::size_t>(n[1])] - p[c];
    const Vec3 e3 = p[static_cast<std::size_t>(n[2])] - p[c];
    CHECK(det3(e1, e2, e3) == 1.0);
  }
}

TEST_CASE("unit cube: scaled Jacobian 1, condition number 3 (Verdict: 1 and 1)") {
  const HexQuality q = hex_quality(box(1, 1, 1));
  CHECK(q.scaled_jacobian == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(q.condition == doctest::Approx(3.0).epsilon(1e-14));
  CHECK(q.verdict_scaled_jacobian == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(q.verdict_condition == doctest::Approx(1.0).epsilon(1e-14));
  CHECK_FALSE(q.degenerate);
  // Scale and translation invariance.
  std::array<Vec3, 8> p = box(1e-6, 1e-6, 1e-6);
  for (Vec3& x : p) x += Vec3{1e3, -2e3, 5};
  const HexQuality s = hex_quality(p);
  CHECK(s.scaled_jacobian == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(s.condition == doctest::Approx(3.0).epsilon(1e-6));
}

TEST_CASE("stretched box: scaled Jacobian 1, condition from the closed form") {
  const double a = 1, b = 2, c = 3;
  const HexQuality q = hex_quality(box(a, b, c));
  CHECK(q.scaled_jacobian == doctest::Approx(1.0));
  const double kappa = std::sqrt(a * a + b * b + c * c) * std::sqrt(1 / (a * a) + 1 / (b * b) + 1 / (c * c));
  CHECK(kappa == doctest::Approx(7.0 * std::sqrt(14.0) / 6.0));
  CHECK(q.condition == doctest::Approx(kappa).epsilon(1e-13));
  CHECK(q.verdict_condition == doctest::Approx(kappa / 3).epsilon(1e-13));
  CHECK(q.verdict_scaled_jacobian == doctest::Approx(1.0));
}

TEST_CASE("sheared box (parallelepiped): SJ = 1/sqrt(1+t^2), condition = 3 + t^2") {
  for (double t : {0.25, 1.0, 3.0}) {
    std::array<Vec3, 8> p = box(1, 1, 1);
    for (Vec3& x : p) x.x += t * x.z;
    const HexQuality q = hex_quality(p);
    CHECK(q.scaled_jacobian == doctest::Approx(1 / std::sqrt(1 + t * t)).epsilon(1e-13));
    CHECK(q.condition == doctest::Approx(3 + t * t).epsilon(1e-13));
    // The principal axes of a parallelepiped are its edge vectors (times 4): same value.
    CHECK(q.verdict_scaled_jacobian == doctest::Approx(q.scaled_jacobian).epsilon(1e-13));
    for (double s : corner_sjs(p)) CHECK(s == doctest::Approx(q.scaled_jacobian).epsilon(1e-13));
  }
}

TEST_CASE("twisted hex: corners 1/sqrt(1+2 sin^2(phi/2)), centre exactly 1") {
  const double phi = std::numbers::pi / 3;
  std::array<Vec3, 8> p;
  for (std::size_t i = 0; i < 8; ++i) {
    const double x = kCubeBits[i][0] - 0.5, y = kCubeBits[i][1] - 0.5;
    const double a = kCubeBits[i][2] ? phi : 0.0;
    p[i] = {std::cos(a) * x - std::sin(a) * y, std::sin(a) * x + std::cos(a) * y, double(kCubeBits[i][2])};
  }
  const double s2 = std::sin(phi / 2) * std::sin(phi / 2);
  const HexQuality q = hex_quality(p);
  CHECK(q.scaled_jacobian == doctest::Approx(1 / std::sqrt(1 + 2 * s2)).epsilon(1e-13));
  CHECK(q.condition == doctest::Approx(3 + 2 * s2).epsilon(1e-13));
  // The centre's axes are orthogonal, so Verdict's min is the corners' min.
  CHECK(q.verdict_scaled_jacobian == doctest::Approx(q.scaled_jacobian).epsilon(1e-13));
}

TEST_CASE("Verdict value: centre included, never above the corner minimum") {
  // A flat hex (top = bottom shifted sideways): every corner and the centre are flat.
  std::array<Vec3, 8> p = box(1, 1, 1);
  for (std::size_t i = 4; i < 8; ++i) p[i] = p[i - 4] + Vec3{0.5, 0, 0};
  const HexQuality q = hex_quality(p);
  CHECK(q.degenerate);
  CHECK(q.scaled_jacobian == -1);
  CHECK(q.verdict_scaled_jacobian == -1);
  // A valid hex: Verdict value never exceeds the corner minimum.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int it = 0; it < 200; ++it) {
    std::array<Vec3, 8> r = box(1, 1, 1);
    for (Vec3& x : r) x += Vec3{u(rng), u(rng), u(rng)};
    const HexQuality h = hex_quality(r);
    CHECK(h.verdict_scaled_jacobian <= h.scaled_jacobian);
    CHECK(h.verdict_condition == doctest::Approx(h.condition < kInfiniteCondition ? h.condition / 3 : h.condition));
  }
}

TEST_CASE("inverted hex: mirrored numbering gives -1 at every corner, infinite condition") {
  std::array<Vec3, 8> p = box(1, 1, 1);
  std::array<Vec3, 8> m;
  for (std::size_t i = 0; i < 8; ++i) m[i] = p[(i + 4) % 8];  // top and bottom swapped
  const HexQuality q = hex_quality(m);
  CHECK(q.scaled_jacobian == doctest::Approx(-1.0));
  CHECK(q.condition == kInfiniteCondition);
  CHECK(q.verdict_condition == kInfiniteCondition);
  CHECK_FALSE(q.degenerate);
  // One corner pushed through the opposite face: only some corners invert.
  p[6] = {0.2, 0.2, 0.2};
  const HexQuality r = hex_quality(p);
  CHECK(r.scaled_jacobian < 0);
  CHECK(r.condition == kInfiniteCondition);
  const auto sj = corner_sjs(p);
  CHECK(sj[0] == doctest::Approx(1.0));  // corner 0 untouched
  CHECK(r.scaled_jacobian == doctest::Approx(*std::min_element(sj.begin(), sj.end())));
}

TEST_CASE("degenerate hexes count as -1, never as good") {
  SUBCASE("zero-length edge") {
    std::array<Vec3, 8> p = box(1, 1, 1);
    p[1] = p[0];
    const HexQuality q = hex_quality(p);
    CHECK(q.degenerate);
    CHECK(q.scaled_jacobian == -1);
    CHECK(q.condition == kInfiniteCondition);
    CHECK(q.worst_corner == 0);
  }
  SUBCASE("flat hex") {
    std::array<Vec3, 8> p = box(1, 1, 0);
    const HexQuality q = hex_quality(p);
    CHECK(q.degenerate);
    CHECK(q.scaled_jacobian == -1);
    CHECK(q.verdict_scaled_jacobian == -1);
  }
  SUBCASE("all nodes at one point") {
    std::array<Vec3, 8> p{};
    const HexQuality q = hex_quality(p);
    CHECK(q.degenerate);
    CHECK(q.scaled_jacobian == -1);
    CHECK(q.verdict_scaled_jacobian == -1);
  }
  SUBCASE("non-finite coordinate") {
    std::array<Vec3, 8> p = box(1, 1, 1);
    p[3].y = std::numeric_limits<double>::quiet_NaN();
    const HexQuality q = hex_quality(p);
    CHECK(q.degenerate);
    CHECK(q.scaled_jacobian == -1);
    CHECK(q.verdict_scaled_jacobian == -1);
  }
  SUBCASE("nearly flat corner") {
    const CornerQuality c = corner_quality({1, 0, 0}, {0, 1, 0}, {1, 1, 1e-14});
    CHECK(c.degenerate);
    CHECK(c.scaled_jacobian == -1);
    const CornerQuality d = corner_quality({1, 0, 0}, {0, 1, 0}, {1, 1, 1e-9});
    CHECK_FALSE(d.degenerate);
    CHECK(d.scaled_jacobian > 0);
    CHECK(d.condition > 1e8);
  }
}

TEST_CASE("permuted node order: rotations keep every value, reflections invert") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::array<Vec3, 8> p = box(1, 1.5, 0.7);
  for (Vec3& x : p) x += Vec3{u(rng), u(rng), u(rng)};
  const HexQuality q = hex_quality(p);
  REQUIRE(q.scaled_jacobian > 0);
  const auto sj = corner_sjs(p);
  const double max_corner = *std::max_element(sj.begin(), sj.end());
  int proper = 0;
  for (const Symmetry& s : cube_symmetries()) {
    std::array<Vec3, 8> r;
    for (std::size_t i = 0; i < 8; ++i) r[i] = p[static_cast<std::size_t>(s.relabel[i])];
    const HexQuality h = hex_quality(r);
    if (s.proper) {
      ++proper;
      CHECK(h.scaled_jacobian == doctest::Approx(q.scaled_jacobian).epsilon(1e-12));
      CHECK(h.condition == doctest::Approx(q.condition).epsilon(1e-12));
      CHECK(h.verdict_scaled_jacobian == doctest::Approx(q.verdict_scaled_jacobian).epsilon(1e-12));
    } else {
      // A reflected numbering reverses each corner's triple: det changes sign.
      CHECK(h.scaled_jacobian == doctest::Approx(-max_corner).epsilon(1e-12));
      CHECK(h.condition == kInfiniteCondition);
    }
  }
  CHECK(proper == 24);
}

TEST_CASE("summary: counts, means, histograms, worst hexes, bad indices") {
  HexMesh m;
  auto add = [&m](const std::array<Vec3, 8>& p) {
    std::array<std::uint32_t, 8> h{};
    for (std::size_t i = 0; i < 8; ++i) {
      h[i] = static_cast<std::uint32_t>(m.points.size());
      m.points.push_back(p[i]);
    }
    m.hexes.push_back(h);
    m.hex_group.push_back(0);
  };
  add(box(1, 1, 1));  // 0: SJ 1, κ 3
  std::array<Vec3, 8> sheared = box(1, 1, 1);
  for (Vec3& x : sheared) x.x += 0.5 * x.z;  // 1: SJ 1/sqrt(1.25), κ 3.25
  add(sheared);
  std::array<Vec3, 8> inv;
  const std::array<Vec3, 8> c = box(1, 1, 1);
  for (std::size_t i = 0; i < 8; ++i) inv[i] = c[(i + 4) % 8];  // 2: SJ -1, κ inf
  add(inv);
  std::array<Vec3, 8> deg = box(1, 1, 1);
  deg[5] = deg[4];  // 3: degenerate
  add(deg);

  const QualitySummary s = mesh_quality(m, 3);
  CHECK(s.hexes == 4);
  CHECK(s.inverted == 2);
  CHECK(s.degenerate == 1);
  CHECK(s.min_scaled_jacobian == doctest::Approx(-1));
  CHECK(s.mean_scaled_jacobian == doctest::Approx((1 + 1 / std::sqrt(1.25) - 1 - 1) / 4));
  CHECK(s.mean_condition == doctest::Approx(3.125));
  CHECK(s.max_condition == kInfiniteCondition);
  CHECK(s.infinite_condition == 2);
  CHECK(s.verdict_mean_condition == doctest::Approx(3.125 / 3));
  CHECK(s.verdict_inverted == 2);
  REQUIRE(s.worst_hexes.size() == 3);
  CHECK(s.worst_hexes[0] == 2);  // ties at -1 broken by id
  CHECK(s.worst_hexes[1] == 3);
  CHECK(s.worst_hexes[2] == 1);

  const Histogram& hs = s.scaled_jacobian_histogram;
  REQUIRE(hs.edges.size() == 21);
  REQUIRE(hs.counts.size() == 20);
  CHECK(hs.edges.front() == -1.0);
  CHECK(hs.edges[10] == 0.0);
  CHECK(hs.edges.back() == 1.0);
  CHECK(std::accumulate(hs.counts.begin(), hs.counts.end(), std::size_t{0}) == 4);
  CHECK(hs.counts[0] == 2);   // [-1, -0.9]
  CHECK(hs.counts[18] == 1);  // (0.8, 0.9] holds 0.894
  CHECK(hs.counts[19] == 1);  // (0.9, 1] holds 1
  const Histogram& hk = s.condition_histogram;
  CHECK(std::accumulate(hk.counts.begin(), hk.counts.end(), std::size_t{0}) == 2);
  CHECK(hk.counts[0] == 2);  // [3, 3.5] holds 3 and 3.25; the infinite ones are not binned

  m.hexes[1][3] = 999;
  CHECK_THROWS_AS(mesh_quality(m), std::invalid_argument);
}

TEST_CASE("empty mesh") {
  const QualitySummary s = mesh_quality(HexMesh{});
  CHECK(s.hexes == 0);
  CHECK(s.inverted == 0);
  CHECK(s.worst_hexes.empty());
}

TEST_CASE("hexcycle quality on a VTK file: JSON with paper and Verdict values; bad file exits 2") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "hexcycle_quality_test";
  fs::create_directories(dir);
  const fs::path vtk = dir / "two.vtk";
  {
    std::ofstream o(vtk);
    o << "# vtk DataFile Version 3.0\ntwo hexes\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 16 double\n";
    const std::array<Vec3, 8> cube = box(1, 1, 1);
    for (const Vec3& p : cube) o << p.x << ' ' << p.y << ' ' << p.z << '\n';
    for (const Vec3& p : cube) o << p.x + 0.5 * p.z + 3 << ' ' << p.y << ' ' << p.z << '\n';  // sheared, t = 0.5
    o << "CELLS 2 18\n8 0 1 2 3 4 5 6 7\n8 8 9 10 11 12 13 14 15\nCELL_TYPES 2\n12\n12\n";
  }
  const fs::path out = dir / "out.json";
  const std::string cmd = std::string(HEXCYCLE_BINARY) + " quality " + vtk.string() + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  REQUIRE(WEXITSTATUS(status) == 0);
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(ss.str());
  CHECK(j["hexes"] == 2);
  CHECK(j["inverted"] == 0);
  CHECK(j["min_scaled_jacobian"].get<double>() == doctest::Approx(1 / std::sqrt(1.25)));
  CHECK(j["avg_scaled_jacobian"].get<double>() == doctest::Approx((1 + 1 / std::sqrt(1.25)) / 2));
  CHECK(j["avg_condition"].get<double>() == doctest::Approx(3.125));
  CHECK(j["max_condition"].get<double>() == doctest::Approx(3.25));
  CHECK(j["verdict"]["avg_condition"].get<double>() == doctest::Approx(3.125 / 3));
  CHECK(j["verdict"]["min_scaled_jacobian"].get<double>() == doctest::Approx(1 / std::sqrt(1.25)));
  CHECK(j["histogram"]["scaled_jacobian"]["counts"].size() == 20);
  CHECK(j["worst_hexes"][0] == 1);

  const fs::path bad = dir / "bad.vtk";
  std::ofstream(bad) << "# vtk DataFile Version 3.0\nbad\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 2 double\n0 0 0\n";
  const std::string cmd2 = std::string(HEXCYCLE_BINARY) + " quality " + bad.string() + " > /dev/null 2>&1";
  CHECK(WEXITSTATUS(std::system(cmd2.c_str())) == 2);
  fs::remove_all(dir);
}
