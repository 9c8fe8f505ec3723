#include "pipeline/limits.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexcycle::pipeline {

SizeEstimate estimate_size(const SurfaceMesh& mesh, const surface::DensityField& field, bool self_intersecting) {
  SizeEstimate e;
  double area = 0, volume = 0;
  e.smallest_size = field.keep ? 0 : std::numeric_limits<double>::infinity();
  for (FaceId f : mesh.faces()) {
    const std::vector<VertexId> v = mesh.face_vertices(f);
    const Vec3& p0 = mesh.position(v[0]);
    Vec3 centroid;
    for (VertexId w : v) centroid += mesh.position(w);
    centroid = centroid * (1.0 / static_cast<double>(v.size()));
    double a = 0;
    for (std::size_t i = 1; i + 1 < v.size(); ++i) {
      const Vec3 &p1 = mesh.position(v[i]), &p2 = mesh.position(v[i + 1]);
      a += 0.5 * norm(cross(p1 - p0, p2 - p0));
      volume += dot(p0, cross(p1, p2)) / 6;
    }
    area += a;
    if (field.keep) {
      e.quads += v.size() == 4 ? (self_intersecting ? 4 : 1) : static_cast<double>(v.size());
    } else {
      const double s = field.size_at(centroid, mesh.group(f));
      e.smallest_size = std::min(e.smallest_size, s);
      e.quads += a / (s * s);
    }
  }
  e.hexes = area > 0 ? std::pow(e.quads, 1.5) * std::abs(volume) / std::pow(area, 1.5) : 0;
  return e;
}

}  // namespace hexcycle::pipeline
