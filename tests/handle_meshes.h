#pragma once
// Closed quad surfaces of solids with handles, generated in code, for the cutting-cycle tests:
// tori of revolution (round and square cross-section), a tube around a trefoil knot, and
// boundaries of voxel blocks with through holes (box with a hole, double torus, plates).
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "core/poly_mesh.h"
#include "core/shapes.h"
#include "core/vec3.h"

namespace hexcycle::test {

// The surface of revolution of the closed profile polygon (ρ, z) around the z axis, n steps.
// Vertex i·|profile| + j is profile point j at azimuth 2πi/n. Not oriented (orient_outward does).
inline PolyMesh revolved(int n, const std::vector<std::pair<double, double>>& profile) {
  PolyMesh p;
  const int m = static_cast<int>(profile.size());
  for (int i = 0; i < n; ++i) {
    const double u = 2 * std::numbers::pi * i / n;
    for (const auto& [rho, z] : profile) p.points.push_back({rho * std::cos(u), rho * std::sin(u), z});
  }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(((i + n) % n) * m + (j + m) % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) p.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return p;
}

// Round torus: tube radius r around the circle of radius R in z = 0; n × m quads
// (hexcycle::torus_surface with these tests' radii).
inline PolyMesh round_torus(int n, int m, double R = 3, double r = 1) { return torus_surface(n, m, R, r); }

// Thick torus with a square cross-section of half-side a around ρ = R, k segments per side.
inline PolyMesh square_torus(int n, int k, double R = 3, double a = 1) {
  std::vector<std::pair<double, double>> profile;
  const double c[4][2] = {{R - a, -a}, {R + a, -a}, {R + a, a}, {R - a, a}};
  for (int s = 0; s < 4; ++s)
    for (int t = 0; t < k; ++t) {
      const double f = static_cast<double>(t) / k;
      profile.push_back({c[s][0] + f * (c[(s + 1) % 4][0] - c[s][0]), c[s][1] + f * (c[(s + 1) % 4][1] - c[s][1])});
    }
  return revolved(n, profile);
}

// The trefoil knot (sin t + 2 sin 2t, cos t − 2 cos 2t, −sin 3t); its tangent is never vertical.
inline Vec3 trefoil(double t) { return {std::sin(t) + 2 * std::sin(2 * t), std::cos(t) - 2 * std::cos(2 * t), -std::sin(3 * t)}; }
inline Vec3 trefoil_tangent(double t) {
  return normalized(Vec3{std::cos(t) + 4 * std::cos(2 * t), -std::sin(t) + 4 * std::sin(2 * t), -3 * std::cos(3 * t)});
}
// The normal frame (N, B) of the tube at t: N = T × z normalised, B = T × N.
inline std::pair<Vec3, Vec3> trefoil_frame(double t) {
  const Vec3 T = trefoil_tangent(t);
  const Vec3 N = normalized(cross(T, Vec3{0, 0, 1}));
  return {N, cross(T, N)};
}
// A tube of radius r around the trefoil: n steps along, m around. Vertex i·m + j is at
// t = 2πi/n, angle 2πj/m around the core. Not oriented.
inline PolyMesh trefoil_tube(int n, int m, double r = 0.4) {
  PolyMesh p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    const auto [N, B] = trefoil_frame(t);
    for (int j = 0; j < m; ++j) {
      const double v = 2 * std::numbers::pi * j / m;
      p.points.push_back(trefoil(t) + r * (std::cos(v) * N + std::sin(v) * B));
    }
  }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(((i + n) % n) * m + (j + m) % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) p.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return p;
}

// Voxel blocks: hexcycle::voxel_surface (core/shapes.h).

// A block of nx × ny × nz unit voxels with vertical through holes at the given (i, j) columns.
struct HoledBlock {
  int nx, ny, nz;
  std::vector<std::pair<int, int>> holes;
  PolyMesh surface(int s = 1) const {
    return voxel_surface(
        nx, ny, nz,
        [this](int i, int j, int) {
          for (const auto& [hi, hj] : holes)
            if (i == hi && j == hj) return false;
          return true;
        },
        s);
  }
  // A closed polygon outside the solid threading hole h once: down the hole's axis, out past
  // the side y = ny, back up (a basis of H1 of the outside, one per hole).
  std::vector<Vec3> threading_loop(std::size_t h) const {
    const double cx = holes[h].first + 0.5, cy = holes[h].second + 0.5;
    return {{cx, cy, nz + 1.0}, {cx, cy, -1.0}, {cx, ny + 1.0, -1.0}, {cx, ny + 1.0, nz + 1.0}};
  }
  // A closed polygon inside the solid around hole h at mid height, a quarter voxel from the
  // hole's walls (a basis of H1 of the solid, one per hole).
  std::vector<Vec3> ring(std::size_t h) const {
    const double x0 = holes[h].first - 0.25, x1 = holes[h].first + 1.25;
    const double y0 = holes[h].second - 0.25, y1 = holes[h].second + 1.25, z = nz / 2.0 + 0.1;
    return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  }
};

// A box with one through hole (genus 1), a double torus (genus 2), a plate with three holes (genus 3).
inline HoledBlock box_with_hole() { return {3, 3, 2, {{1, 1}}}; }
inline HoledBlock double_torus_block() { return {5, 3, 1, {{1, 1}, {3, 1}}}; }
inline HoledBlock plate_with_three_holes() { return {7, 3, 1, {{1, 1}, {3, 1}, {5, 1}}}; }

// A hollow pipe tee (genus 2): square pipes of one-voxel channels and walls, a horizontal one
// along x over [0, 9) and a branch up from x ∈ [3, 6) to z = 7; the channels meet at (4, 1, 1).
inline PolyMesh pipe_tee(int s = 1) {
  return voxel_surface(
      9, 3, 7,
      [](int i, int j, int k) {
        const bool outer = k < 3 || (i >= 3 && i < 6);
        const bool channel = (j == 1 && k == 1) || (i == 4 && j == 1 && k >= 1);
        return outer && !channel;
      },
      s);
}
// A square ring (7 × 7 voxels around a one-voxel hole, 3 high) with a groove one voxel wide and
// two deep around its top: its meridians run round a U-shaped section, so a disc spanning one
// straight across the U passes through the groove, outside the solid (genus 1).
inline PolyMesh grooved_ring(int s = 1) {
  return voxel_surface(
      7, 7, 3,
      [](int i, int j, int k) {
        const int ring = std::max(std::abs(i - 3), std::abs(j - 3));
        return ring > 0 && !(k >= 1 && ring == 2);
      },
      s);
}
// An assembly of voxel regions: region L ≥ 1 is the union of the unit cubes with label(i, j, k)
// = L, as face group L (voxel_surface's quads, each cube split s × s × s), points shared on the
// lattice; a face between two regions is written once per region. Precondition: every region's
// boundary is a manifold.
inline PolyMesh voxel_assembly(int nx, int ny, int nz, const std::function<int(int, int, int)>& label, int regions, int s = 1) {
  PolyMesh m;
  std::map<std::array<long, 3>, std::uint32_t> id;
  for (int r = 1; r <= regions; ++r) {
    const PolyMesh part = voxel_surface(
        nx, ny, nz, [&](int i, int j, int k) { return label(i, j, k) == r; }, s);
    std::vector<std::uint32_t> to(part.points.size());
    for (std::size_t v = 0; v < part.points.size(); ++v) {
      const Vec3 p = part.points[v];
      const std::array<long, 3> key{std::lround(p.x * s), std::lround(p.y * s), std::lround(p.z * s)};
      const auto [it, fresh] = id.emplace(key, static_cast<std::uint32_t>(m.points.size()));
      if (fresh) m.points.push_back(p);
      to[v] = it->second;
    }
    for (std::size_t f = 0; f < part.num_faces(); ++f) {
      std::vector<std::uint32_t> q;
      for (std::uint32_t v : part.face(f)) q.push_back(to[v]);
      m.add_face(q, r);
    }
  }
  return m;
}

// A plate of 3 × 3 voxels with a one-voxel hole (region 1, genus 1) and a block of 3 × 1 × 1 on
// one edge of it (region 2, a ball): they share three faces.
inline PolyMesh holed_plate_and_block(int s = 1) {
  return voxel_assembly(
      3, 3, 2,
      [](int i, int j, int k) {
        if (k == 0) return i == 1 && j == 1 ? 0 : 1;
        return j == 0 ? 2 : 0;
      },
      2, s);
}

// Closed polygons outside the tee through its channels: left end to right end, left end to top.
inline std::vector<std::vector<Vec3>> pipe_tee_threading() {
  return {{{-1, 1.5, 1.5}, {10, 1.5, 1.5}, {10, 1.5, -2}, {-1, 1.5, -2}},
          {{-1, 1.5, 1.5}, {4.5, 1.5, 1.5}, {4.5, 1.5, 8}, {-1, 1.5, 8}}};
}
// Closed polygons inside the tee's walls around its left and right arms (a basis of H1(tee)).
inline std::vector<std::vector<Vec3>> pipe_tee_rings() {
  auto around = [](double x) { return std::vector<Vec3>{{x, 0.5, 0.5}, {x, 2.5, 0.5}, {x, 2.5, 2.5}, {x, 0.5, 2.5}}; };
  return {around(1.5), around(7.5)};
}

}  // namespace hexcycle::test
