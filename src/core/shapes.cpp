#include "core/shapes.h"

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace hexcycle {

namespace {

// Assigns ids to points by an integer key, in order of first use (deterministic).
class PointTable {
 public:
  explicit PointTable(PolyMesh& mesh) : mesh_(mesh) {}
  std::uint32_t get(std::uint64_t key, const Vec3& p) {
    auto [it, inserted] = ids_.try_emplace(key, static_cast<std::uint32_t>(mesh_.points.size()));
    if (inserted) mesh_.points.push_back(p);
    return it->second;
  }

 private:
  PolyMesh& mesh_;
  std::unordered_map<std::uint64_t, std::uint32_t> ids_;
};

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

PolyMesh box_surface(int nx, int ny, int nz, double sx, double sy, double sz) {
  require(nx >= 1 && ny >= 1 && nz >= 1, "box needs at least one cell per direction");
  require(sx > 0 && sy > 0 && sz > 0, "box sizes must be positive");
  PolyMesh m;
  PointTable pts(m);
  const std::uint64_t X = static_cast<std::uint64_t>(nx) + 1, Y = static_cast<std::uint64_t>(ny) + 1;
  auto id = [&](int i, int j, int k) {
    const std::uint64_t key =
        (static_cast<std::uint64_t>(k) * Y + static_cast<std::uint64_t>(j)) * X + static_cast<std::uint64_t>(i);
    return pts.get(key, Vec3{sx * i / nx, sy * j / ny, sz * k / nz});
  };
  // Each side: fixed axis `a` at index `at`, spanning axes b, c; emitted counter-clockwise seen
  // from outside.
  const int n[3] = {nx, ny, nz};
  auto emit = [&](int a, int at, int group) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const bool positive = at != 0;
    for (int u = 0; u < n[b]; ++u) {
      for (int w = 0; w < n[c]; ++w) {
        auto vid = [&](int du, int dw) {
          int ijk[3];
          ijk[a] = at;
          ijk[b] = u + du;
          ijk[c] = w + dw;
          return id(ijk[0], ijk[1], ijk[2]);
        };
        if (positive) {
          m.add_face({vid(0, 0), vid(1, 0), vid(1, 1), vid(0, 1)}, group);
        } else {
          m.add_face({vid(0, 0), vid(0, 1), vid(1, 1), vid(1, 0)}, group);
        }
      }
    }
  };
  for (int a = 0; a < 3; ++a) {
    emit(a, 0, 2 * a + 1);
    emit(a, n[a], 2 * a + 2);
  }
  m.group_names = {{1, "xmin"}, {2, "xmax"}, {3, "ymin"}, {4, "ymax"}, {5, "zmin"}, {6, "zmax"}};
  return m;
}

PolyMesh cubed_sphere(int n, double radius) {
  require(n >= 1, "sphere needs n >= 1");
  require(radius > 0, "sphere radius must be positive");
  PolyMesh m = box_surface(n, n, n, 2, 2, 2);
  for (Vec3& p : m.points) {
    // Equal-angle map of the cube [-1,1]^3 onto the sphere.
    const Vec3 q{std::tan((p.x - 1) * std::numbers::pi / 4), std::tan((p.y - 1) * std::numbers::pi / 4),
                 std::tan((p.z - 1) * std::numbers::pi / 4)};
    p = normalized(q) * radius;
  }
  m.group_names.clear();
  for (int& g : m.face_group) g = 0;
  return m;
}

PolyMesh o_grid_cylinder(int n, int rings, int layers, double radius, double height) {
  require(n >= 1 && rings >= 1 && layers >= 1, "cylinder needs n, rings, layers >= 1");
  require(radius > 0 && height > 0, "cylinder radius and height must be positive");
  PolyMesh m;
  PointTable pts(m);
  const int loop = 4 * n;
  const double s = 0.45 * radius;  // half width of the centre square
  // Index i along the square's boundary loop → grid coordinates (a, b), counter-clockwise from (0, 0).
  auto loop_ab = [&](int i, int& a, int& b) {
    i %= loop;
    if (i < n) {
      a = i;
      b = 0;
    } else if (i < 2 * n) {
      a = n;
      b = i - n;
    } else if (i < 3 * n) {
      a = 3 * n - i;
      b = n;
    } else {
      a = 0;
      b = 4 * n - i;
    }
  };
  const std::uint64_t G = static_cast<std::uint64_t>(n + 1) * static_cast<std::uint64_t>(n + 1);
  const std::uint64_t R = static_cast<std::uint64_t>(rings) * static_cast<std::uint64_t>(loop);
  // Keys: cap c grid point (a, b); cap c ring j ≥ 1 point i; side layer l (0 < l < layers) point i.
  auto grid_pt = [&](int c, int a, int b) {
    const double z = c == 0 ? 0.0 : height;
    const std::uint64_t key =
        static_cast<std::uint64_t>(c) * G + static_cast<std::uint64_t>(b) * (n + 1) + static_cast<std::uint64_t>(a);
    return pts.get(key, Vec3{s * (-1 + 2.0 * a / n), s * (-1 + 2.0 * b / n), z});
  };
  auto ring_pt = [&](int c, int j, int i) {
    i %= loop;
    if (j == 0) {
      int a, b;
      loop_ab(i, a, b);
      return grid_pt(c, a, b);
    }
    int a, b;
    loop_ab(i, a, b);
    const Vec3 sq{s * (-1 + 2.0 * a / n), s * (-1 + 2.0 * b / n), 0};
    const double theta = -0.75 * std::numbers::pi + 2 * std::numbers::pi * i / loop;
    const Vec3 circ{radius * std::cos(theta), radius * std::sin(theta), 0};
    const double t = static_cast<double>(j) / rings;
    Vec3 p = sq * (1 - t) + circ * t;
    p.z = c == 0 ? 0.0 : height;
    const std::uint64_t key =
        2 * G + static_cast<std::uint64_t>(c) * R + static_cast<std::uint64_t>(j - 1) * loop + static_cast<std::uint64_t>(i);
    return pts.get(key, p);
  };
  auto side_pt = [&](int l, int i) {
    if (l == 0) return ring_pt(0, rings, i);
    if (l == layers) return ring_pt(1, rings, i);
    i %= loop;
    const double theta = -0.75 * std::numbers::pi + 2 * std::numbers::pi * i / loop;
    const std::uint64_t key = 2 * G + 2 * R + static_cast<std::uint64_t>(l - 1) * loop + static_cast<std::uint64_t>(i);
    return pts.get(key, Vec3{radius * std::cos(theta), radius * std::sin(theta), height * l / layers});
  };
  for (int c = 0; c < 2; ++c) {
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a)
        m.add_face({grid_pt(c, a, b), grid_pt(c, a + 1, b), grid_pt(c, a + 1, b + 1), grid_pt(c, a, b + 1)}, c + 1);
    for (int j = 0; j < rings; ++j)
      for (int i = 0; i < loop; ++i)
        m.add_face({ring_pt(c, j, i), ring_pt(c, j, i + 1), ring_pt(c, j + 1, i + 1), ring_pt(c, j + 1, i)}, c + 1);
  }
  for (int l = 0; l < layers; ++l)
    for (int i = 0; i < loop; ++i) m.add_face({side_pt(l, i), side_pt(l, i + 1), side_pt(l + 1, i + 1), side_pt(l + 1, i)}, 3);
  orient_outward(m);
  m.group_names = {{1, "bottom"}, {2, "top"}, {3, "side"}};
  return m;
}

PolyMesh torus_surface(int n, int m, double big_radius, double tube_radius) {
  if (n < 3 || m < 3 || !(tube_radius > 0) || !(tube_radius < big_radius))
    throw std::invalid_argument("torus: needs at least 3 × 3 quads and 0 < tube radius < radius");
  PolyMesh p;
  for (int i = 0; i < n; ++i) {
    const double u = 2 * std::numbers::pi * i / n;
    for (int j = 0; j < m; ++j) {
      const double v = 2 * std::numbers::pi * j / m, rho = big_radius + tube_radius * std::cos(v);
      p.points.push_back({rho * std::cos(u), rho * std::sin(u), tube_radius * std::sin(v)});
    }
  }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>((i % n) * m + j % m); };
  // (u, v) → outward normal: ∂u × ∂v points out of the tube for this order.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) p.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return p;
}

PolyMesh voxel_surface(int nx, int ny, int nz, const std::function<bool(int, int, int)>& solid, int s) {
  const int NX = nx * s, NY = ny * s, NZ = nz * s;
  auto in = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < NX && j < NY && k < NZ && solid(i / s, j / s, k / s);
  };
  std::vector<std::uint32_t> ids(static_cast<std::size_t>(NX + 1) * (NY + 1) * (NZ + 1), UINT32_MAX);
  PolyMesh p;
  auto vid = [&](int i, int j, int k) {
    std::uint32_t& x = ids[(static_cast<std::size_t>(k) * (NY + 1) + j) * (NX + 1) + i];
    if (x == UINT32_MAX) {
      x = static_cast<std::uint32_t>(p.points.size());
      p.points.push_back({static_cast<double>(i) / s, static_cast<double>(j) / s, static_cast<double>(k) / s});
    }
    return x;
  };
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i) {
        if (!in(i, j, k)) continue;
        if (!in(i - 1, j, k)) p.add_face({vid(i, j, k), vid(i, j, k + 1), vid(i, j + 1, k + 1), vid(i, j + 1, k)});
        if (!in(i + 1, j, k))
          p.add_face({vid(i + 1, j, k), vid(i + 1, j + 1, k), vid(i + 1, j + 1, k + 1), vid(i + 1, j, k + 1)});
        if (!in(i, j - 1, k)) p.add_face({vid(i, j, k), vid(i + 1, j, k), vid(i + 1, j, k + 1), vid(i, j, k + 1)});
        if (!in(i, j + 1, k))
          p.add_face({vid(i, j + 1, k), vid(i, j + 1, k + 1), vid(i + 1, j + 1, k + 1), vid(i + 1, j + 1, k)});
        if (!in(i, j, k - 1)) p.add_face({vid(i, j, k), vid(i, j + 1, k), vid(i + 1, j + 1, k), vid(i + 1, j, k)});
        if (!in(i, j, k + 1))
          p.add_face({vid(i, j, k + 1), vid(i + 1, j, k + 1), vid(i + 1, j + 1, k + 1), vid(i, j + 1, k + 1)});
      }
  return p;
}

PolyMesh holed_plate(int holes, int s) {
  if (holes < 0 || s < 1) throw std::invalid_argument("plate: needs holes ≥ 0 and s ≥ 1");
  return voxel_surface(
      2 * holes + 1, 3, 1, [](int i, int j, int) { return !(j == 1 && i % 2 == 1); }, s);
}

std::vector<std::string> shape_names() { return {"box", "sphere", "cylinder", "torus", "plate"}; }

double shape_quads(const ShapeParams& p) {
  const double x = p.nx, y = p.ny, z = p.nz;
  if (p.name == "box") return 2 * (x * y + y * z + z * x);
  if (p.name == "sphere") return 6 * x * x;
  if (p.name == "cylinder") return 2 * (x * x + 4 * x * y) + 4 * x * z;
  if (p.name == "torus") return x * y;
  if (p.name == "plate") return (2 * (3 * (2 * x + 1) - x) + 2 * (2 * x + 1 + 3) + 4 * x) * y * y;
  throw std::invalid_argument("unknown shape '" + p.name + "' (known: box, sphere, cylinder, torus, plate)");
}

ShapeParams shape_defaults(const std::string& name) {
  ShapeParams p;
  p.name = name;
  if (name == "torus" || name == "plate") {
    p.nx = name == "torus" ? 16 : 1;
    p.ny = name == "torus" ? 8 : 1;
    p.sx = 2, p.sy = 0.75;
  }
  return p;
}

PolyMesh make_shape(const ShapeParams& p) {
  if (p.name == "box") return box_surface(p.nx, p.ny, p.nz, p.sx, p.sy, p.sz);
  if (p.name == "sphere") return cubed_sphere(p.nx, p.sx);
  if (p.name == "cylinder") return o_grid_cylinder(p.nx, p.ny, p.nz, p.sx, p.sz);
  if (p.name == "torus") return torus_surface(p.nx, p.ny, p.sx, p.sy);
  if (p.name == "plate") return holed_plate(p.nx, p.ny);
  throw std::invalid_argument("unknown shape '" + p.name + "' (known: box, sphere, cylinder, torus, plate)");
}

}  // namespace hexcycle
