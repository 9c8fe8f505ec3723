#pragma once
// Internals of sparsify(): the triangle soup it edits in place, and its conversions.
#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/poly_mesh.h"
#include "core/surface_mesh.h"
#include "surface/project.h"

namespace hexcycle::surface::detail {

using Tri = std::array<std::uint32_t, 3>;

// The angle at a between b and c (0 when degenerate).
double angle_at(const Vec3& a, const Vec3& b, const Vec3& c);

// The smallest angle of triangle (a, b, c).
inline double min_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::min({angle_at(a, b, c), angle_at(b, c, a), angle_at(c, a, b)});
}

// A triangle soup with vertex-to-triangle lists, edited in place by vertex removals and flips. Triangles
// keep their orientation; a dead triangle stays in `tris` with alive = 0.
class TriSurface {
 public:
  std::vector<Vec3> p;
  std::vector<Tri> tris;
  std::vector<int> group;
  std::vector<char> alive;
  std::vector<std::vector<std::uint32_t>> at;  // alive triangles at each vertex
  std::vector<char> vertex_alive;
  std::size_t vertices_alive = 0;
  bool track = false;                             // approximation (set by the Sparsifier): keep `under` and `patch`
  std::vector<std::vector<std::uint32_t>> under;  // per triangle: the removed vertices it stands for
  std::vector<std::uint32_t> patch;               // per triangle: its region between feature lines

  std::uint32_t add(Tri t, int g, std::uint32_t region = 0) {
    const auto id = static_cast<std::uint32_t>(tris.size());
    tris.push_back(t);
    group.push_back(g);
    alive.push_back(1);
    if (track) {
      under.emplace_back();
      patch.push_back(region);
    }
    for (std::uint32_t v : t) at[v].push_back(id);
    return id;
  }

  // Distance from point v to triangle t.
  double distance(std::uint32_t v, const Tri& t) const {
    return norm(closest_point_on_triangle(p[v], p[t[0]], p[t[1]], p[t[2]]) - p[v]);
  }

  Vec3 area_vector(const Tri& t) const { return cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]); }

  double min_angle(const Tri& t) const { return detail::min_angle(p[t[0]], p[t[1]], p[t[2]]); }

  std::vector<std::uint32_t> neighbours(std::uint32_t u) const {
    std::vector<std::uint32_t> n;
    for (std::uint32_t t : at[u]) {
      for (std::uint32_t w : tris[t]) {
        if (w != u) n.push_back(w);
      }
    }
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }

  // The alive triangle with the directed edge a -> b, or UINT32_MAX.
  std::uint32_t triangle_with(std::uint32_t a, std::uint32_t b) const {
    for (std::uint32_t t : at[a]) {
      const Tri& x = tris[t];
      for (int k = 0; k < 3; ++k) {
        if (x[k] == a && x[(k + 1) % 3] == b) return t;
      }
    }
    return UINT32_MAX;
  }

  static bool contains(const Tri& t, std::uint32_t v) { return t[0] == v || t[1] == v || t[2] == v; }
  // The two corners after v in triangle t (which contains v), in its order.
  static std::pair<std::uint32_t, std::uint32_t> after(const Tri& t, std::uint32_t v) {
    const int k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
    return {t[(k + 1) % 3], t[(k + 2) % 3]};
  }

  void detach(std::uint32_t v, std::uint32_t t) {
    auto& l = at[v];
    l.erase(std::find(l.begin(), l.end(), t));
  }
};

// The alive triangles of s as a closed surface mesh, checked: manifold, simple, of genus 0 and
// with no degenerate triangle (otherwise std::logic_error "`who`: the output ..." naming the
// check). With `feature`: each face's patch (s.track) and, per edge, whether feature(u, w) holds
// for its ends' ids in s. O(n).
struct CheckedMesh {
  PolyMesh poly;  // to_poly(s)
  SurfaceMesh mesh;
  double min_angle = 0;  // smallest triangle angle, radians
  std::vector<std::uint32_t> face_patch;
  std::vector<char> feature_edge;
};
// `euler`: the Euler characteristic the output must keep (its input's; 2 for a ball).
CheckedMesh checked_mesh(const TriSurface& s, const std::string& who,
                         const std::function<bool(std::uint32_t, std::uint32_t)>& feature = {}, long euler = 2);

// Every face of m as triangles (a quad along a diagonal whose two triangles face the quad's
// way, the shorter one when both do; an n-gon as a fan around its centroid, a new point). O(n).
TriSurface triangulate(const SurfaceMesh& m);
// The alive triangles' total area. O(n).
double area(const TriSurface& s);
// The alive vertices (in id order) and triangles as a face list. O(n).
PolyMesh to_poly(const TriSurface& s);

}  // namespace hexcycle::surface::detail
