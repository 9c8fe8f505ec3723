#include "surface/quadrangulate.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <vector>

#include "core/errors.h"
#include "core/topology.h"

namespace hexcycle::surface {

namespace {

void check_coarse(const SurfaceMesh& m, const std::string& name, const char* what) {
  if (!is_connected(m)) throw MeshingError(name, Stage::quadrangulate, std::string(what) + " is not connected");
  if (auto bad = find_non_simple(m)) throw MeshingError(name, Stage::quadrangulate, std::string(what) + ": " + *bad);
  if (auto bad = find_3connectivity_violation(m)) throw MeshingError(name, Stage::quadrangulate, std::string(what) + ": " + *bad);
}

}  // namespace

double split_sine(const std::vector<Vec3>& p, const Vec3& c, const Vec3& n) {
  const std::size_t s = p.size();
  double worst = 1;
  for (std::size_t k = 0; k < s; ++k) {
    const std::array<Vec3, 4> q{p[k], (p[k] + p[(k + 1) % s]) * 0.5, c, (p[k] + p[(k + s - 1) % s]) * 0.5};
    for (int i = 0; i < 4; ++i) {
      const Vec3 a = q[(i + 1) % 4] - q[i], b = q[(i + 3) % 4] - q[i];
      const Vec3 x = cross(a, b);
      if (!(dot(x, n) > 0)) return 0;
      if (i > 0) worst = std::min(worst, norm(x) / (norm(a) * norm(b)));
    }
  }
  return worst;
}

Vec3 triangle_centre(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 centroid = (a + b + c) / 3.0;
  // Incentre: the sides' lengths as weights. Circumcentre: the point whose spokes to the side
  // midpoints are perpendicular to the sides (inside only for an acute triangle).
  const double la = norm(b - c), lb = norm(c - a), lc = norm(a - b);
  const Vec3 incentre = (a * la + b * lb + c * lc) / (la + lb + lc);
  const Vec3 u = b - a, v = c - a, n = cross(u, v);
  const double nn = dot(n, n);
  std::vector<Vec3> candidates{centroid, incentre};
  if (nn > 0) {
    const Vec3 circum = a + (cross(n, u) * dot(v, v) + cross(v, n) * dot(u, u)) / (2 * nn);
    for (double t : {1.0, 0.75, 0.5, 0.25}) {
      candidates.push_back(circum * t + centroid * (1 - t));
      candidates.push_back(circum * t + incentre * (1 - t));
    }
  }
  Vec3 best = centroid;
  double best_q = -1;  // every candidate is scored once, the centroid first (it wins ties)
  for (const Vec3& x : candidates) {
    const double q = split_sine({a, b, c}, x, n);
    if (q > best_q) {
      best_q = q;
      best = x;
    }
  }
  return best;
}

QuadrangulateResult quadrangulate(const SurfaceMesh& input, const QuadrangulateOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  QuadrangulateResult r;
  r.stats.input_faces = input.num_faces();
  for (FaceId f : input.faces()) {
    const std::uint32_t n = input.valence(f);
    if (n == 3) ++r.stats.input_triangles;
    else if (n == 4) ++r.stats.input_quads;
    else ++r.stats.input_polygons;
  }
  if (!is_connected(input)) throw MeshingError(options.name, Stage::quadrangulate, "the surface is not connected");
  const bool all_quads = r.stats.input_quads == r.stats.input_faces;
  if (all_quads && !options.split_quads) {
    r.mesh = input;
  } else {
    PolyMesh p;
    const std::size_t nv = input.num_vertices(), ne = input.num_edges();
    p.points.reserve(nv + ne + input.num_faces());
    for (VertexId v : input.vertices()) p.points.push_back(input.position(v));
    for (EdgeId e : input.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      p.points.push_back((input.position(input.from(h)) + input.position(input.to(h))) * 0.5);
    }
    for (FaceId f : input.faces()) {
      Vec3 c;
      const std::vector<VertexId> vs = input.face_vertices(f);
      for (VertexId v : vs) c += input.position(v);
      p.points.push_back(vs.size() == 3 && options.shaped_triangles
                             ? triangle_centre(input.position(vs[0]), input.position(vs[1]), input.position(vs[2]))
                             : c / static_cast<double>(vs.size()));
    }
    for (FaceId f : input.faces()) {
      const auto centre = static_cast<std::uint32_t>(nv + ne + f.idx());
      const HalfedgeId h0 = input.halfedge(f);
      HalfedgeId h = h0;
      do {
        const auto mid = static_cast<std::uint32_t>(nv + SurfaceMesh::edge(h).idx());
        const auto mid_prev = static_cast<std::uint32_t>(nv + SurfaceMesh::edge(input.prev(h)).idx());
        p.add_face({input.from(h).idx(), mid, centre, mid_prev}, input.group(f));
        h = input.next(h);
      } while (h != h0);
    }
    r.mesh = SurfaceMesh::from_poly(p);
    r.stats.split = true;
  }
  r.mesh.validate();
  check_coarse(r.mesh, options.name, r.stats.split ? "the quadrangulated surface" : "the surface");
  r.stats.output_quads = r.mesh.num_faces();
  r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexcycle::surface
