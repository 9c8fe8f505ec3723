#pragma once
// Built-in closed quad surfaces: test inputs, benchmarks and the bundled models.
// Every shape is returned oriented outward, without duplicated or unused vertices.
#include <functional>
#include <string>
#include <vector>

#include "core/poly_mesh.h"

namespace hexcycle {

// Surface of the box [0,sx]×[0,sy]×[0,sz] with nx×ny×nz cells: 2(nx·ny + ny·nz + nz·nx) quads.
// Face groups 1..6 for the sides -x,+x,-y,+y,-z,+z. Precondition: n* ≥ 1. O(quads).
PolyMesh box_surface(int nx, int ny, int nz, double sx = 1, double sy = 1, double sz = 1);

// Cubed sphere of radius r: the n×n×n box surface mapped by equal angles onto the sphere
// (6n² quads, eight vertices of degree 3). Precondition: n ≥ 1. O(quads).
PolyMesh cubed_sphere(int n, double radius = 1);

// Cylinder of radius r and height h around the z axis with an O-grid-like quad surface: each
// cap is an n×n centre square with `rings` rings of 4n quads around it, the side has
// `layers` rows of 4n quads. Groups: 1 bottom cap, 2 top cap, 3 side. Precondition: n ≥ 1,
// rings ≥ 1, layers ≥ 1. O(quads).
PolyMesh o_grid_cylinder(int n, int rings, int layers, double radius = 1, double height = 2);

// Round torus around the z axis: tube radius r around the circle of radius R in z = 0, n × m
// quads (n around the axis, m around the tube): genus 1. Precondition: n, m ≥ 3, 0 < r < R.
// O(quads).
PolyMesh torus_surface(int n, int m, double big_radius = 2, double tube_radius = 0.75);

// The boundary quads of the union of unit cubes (i, j, k) in [0,nx)×[0,ny)×[0,nz) with
// solid(i, j, k), each cube split s×s×s (edges of length 1/s); outward, vertices numbered by
// first use. Precondition: the union's boundary is a manifold. O(nx·ny·nz·s³).
PolyMesh voxel_surface(int nx, int ny, int nz, const std::function<bool(int, int, int)>& solid, int s = 1);

// A plate of (2·holes + 1) × 3 × 1 unit cubes with `holes` square through holes of one unit in
// a row (genus = holes), each unit cube's faces split s × s. Precondition: holes ≥ 0, s ≥ 1.
// O(quads).
PolyMesh holed_plate(int holes, int s = 1);

// Names accepted by make_shape, for messages.
std::vector<std::string> shape_names();

// A shape by name ("box", "sphere", "cylinder") with integer resolution parameters and
// sizes; throws std::invalid_argument on an unknown name or a bad parameter.
struct ShapeParams {
  std::string name = "box";
  int nx = 2, ny = 2, nz = 2;     // box cells; sphere uses nx; cylinder: nx = n, ny = rings, nz = layers;
                                  // torus: nx × ny quads; plate: nx holes, ny splits per unit
  double sx = 1, sy = 1, sz = 1;  // box sizes; sphere radius sx; cylinder radius sx, height sz; torus radii sx, sy
};
PolyMesh make_shape(const ShapeParams& p);

// The parameters a shape takes when none are given, where ShapeParams' own defaults do not
// fit it: torus 16 × 8 quads with radii 2 and 0.75, plate one hole, no split; the others as
// ShapeParams has them. Shared by `hexcycle shape` and job files. O(1).
ShapeParams shape_defaults(const std::string& name);

// The quads make_shape(p) makes, computed without making them (as a double: no overflow). O(1).
double shape_quads(const ShapeParams& p);

}  // namespace hexcycle
