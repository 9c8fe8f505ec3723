#pragma once
// The graded refinement instances shared by surface_test's sweep test and
// bench/surface_bench --sweep: one of a few coarse meshes and one or two point/box attractors of
// random place, size, radius and growth drawn from the seed, so a seed names the same instance
// in both.
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/poly_mesh.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "surface/density.h"

namespace hexcycle::test {

// The sweep's coarse meshes, named, oriented outward. O(size).
inline std::vector<std::pair<std::string, SurfaceMesh>> graded_meshes() {
  const std::vector<std::pair<std::string, PolyMesh>> shapes = {{"box 3x2x2", box_surface(3, 2, 2, 3, 2, 2)},
                                                                {"box 2^3", box_surface(2, 2, 2, 2, 2, 2)},
                                                                {"box 4x3x2", box_surface(4, 3, 2, 2, 1.5, 1)},
                                                                {"sphere 2", cubed_sphere(2)},
                                                                {"sphere 3", cubed_sphere(3)},
                                                                {"cylinder", o_grid_cylinder(2, 1, 2)}};
  std::vector<std::pair<std::string, SurfaceMesh>> out;
  for (const auto& [name, p] : shapes) {
    PolyMesh q = p;
    orient_outward(q);
    out.emplace_back(name, SurfaceMesh::from_poly(q));
  }
  return out;
}

struct GradedInstance {
  std::size_t mesh = 0;  // index into graded_meshes()
  surface::DensityField field;
};

// Instance `seed` over `meshes` (graded_meshes()). O(1).
inline GradedInstance graded_instance(const std::vector<std::pair<std::string, SurfaceMesh>>& meshes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  GradedInstance g;
  g.mesh = seed % meshes.size();
  g.field.keep = false;
  g.field.size = 0.3 + 0.3 * u01(rng);
  const SurfaceMesh& m = meshes[g.mesh].second;
  const int na = 1 + (u01(rng) < 0.3);
  for (int i = 0; i < na; ++i) {
    surface::Attractor a;
    a.kind = u01(rng) < 0.5 ? surface::Attractor::Kind::point : surface::Attractor::Kind::box;
    const Vec3 p = m.position(VertexId(static_cast<std::uint32_t>(rng() % m.num_vertices())));
    a.a = p + Vec3{0.4 * u01(rng) - 0.2, 0.4 * u01(rng) - 0.2, 0.4 * u01(rng) - 0.2};
    a.b = a.a + Vec3{0.5 * u01(rng), 0.5 * u01(rng), 0.5 * u01(rng)};
    a.radius = 0.3 * u01(rng);
    a.size = 0.03 + 0.12 * u01(rng);
    a.growth = 1.1 + 0.4 * u01(rng);
    g.field.attractors.push_back(a);
  }
  return g;
}

}  // namespace hexcycle::test
