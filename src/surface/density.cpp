#include "surface/density.h"

#include <algorithm>
#include <cmath>

namespace hexcycle::surface {

SizeSamples::SizeSamples(const SurfaceMesh& surface, double scale) {
  double total = 0;
  for (VertexId v : surface.vertices()) {
    double sum = 0;
    std::size_t n = 0;
    HalfedgeId h = surface.halfedge(v);
    const HalfedgeId h0 = h;
    do {
      sum += norm(surface.position(surface.to(h)) - surface.position(v));
      ++n;
      h = surface.rotate(h);
    } while (h != h0 && n <= surface.num_halfedges());
    points_.push_back(surface.position(v));
    sizes_.push_back(scale * sum / static_cast<double>(n));
    total += sum / static_cast<double>(n);
  }
  Vec3 hi = points_.front();
  lo_ = hi;
  for (const Vec3& q : points_) {
    lo_ = {std::min(lo_.x, q.x), std::min(lo_.y, q.y), std::min(lo_.z, q.z)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
  }
  // Buckets of the mean edge length, made larger while there are more than a few per sample.
  const auto grid = [&] {
    std::size_t buckets = 1;
    for (int d = 0; d < 3; ++d) {
      n_[d] = std::clamp(static_cast<int>((hi[d] - lo_[d]) / cell_) + 1, 1, 1024);
      buckets *= static_cast<std::size_t>(n_[d]);
    }
    return buckets;
  };
  cell_ = std::max(total / static_cast<double>(points_.size()), 1e-12 * (norm(hi - lo_) + 1e-300));
  std::size_t buckets = grid();
  while (buckets > 4 * points_.size() + 64) {
    cell_ *= 1.5;
    buckets = grid();
  }
  std::vector<std::uint32_t> bucket_of(points_.size());
  start_.assign(buckets + 1, 0);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    std::size_t b = 0;
    for (int d = 2; d >= 0; --d) {
      const int c = std::clamp(static_cast<int>((points_[i][d] - lo_[d]) / cell_), 0, n_[d] - 1);
      b = b * static_cast<std::size_t>(n_[d]) + static_cast<std::size_t>(c);
    }
    bucket_of[i] = static_cast<std::uint32_t>(b);
    ++start_[b + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  items_.resize(points_.size());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < points_.size(); ++i) items_[fill[bucket_of[i]]++] = static_cast<std::uint32_t>(i);
}

double SizeSamples::at(const Vec3& p) const {
  int c[3];
  for (int d = 0; d < 3; ++d) c[d] = std::clamp(static_cast<int>(std::floor((p[d] - lo_[d]) / cell_)), 0, n_[d] - 1);
  double best = 1e300;
  std::uint32_t arg = 0;
  const int rmax = std::max({n_[0], n_[1], n_[2]});
  for (int r = 0; r <= rmax; ++r) {
    // Every sample in a bucket of ring r + 1 or beyond is at least r · cell away from p's bucket.
    if (best < static_cast<double>(r - 1) * cell_) break;
    for (int x = c[0] - r; x <= c[0] + r; ++x) {
      if (x < 0 || x >= n_[0]) continue;
      for (int y = c[1] - r; y <= c[1] + r; ++y) {
        if (y < 0 || y >= n_[1]) continue;
        for (int z = c[2] - r; z <= c[2] + r; ++z) {
          if (z < 0 || z >= n_[2]) continue;
          if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r) continue;
          const std::size_t b = (static_cast<std::size_t>(z) * static_cast<std::size_t>(n_[1]) + static_cast<std::size_t>(y)) *
                                    static_cast<std::size_t>(n_[0]) +
                                static_cast<std::size_t>(x);
          for (std::uint32_t k = start_[b]; k < start_[b + 1]; ++k) {
            const std::uint32_t i = items_[k];
            const double dist = norm(points_[i] - p);
            if (dist < best || (dist == best && i < arg)) {
              best = dist;
              arg = i;
            }
          }
        }
      }
    }
  }
  return sizes_[arg];
}

double DensityField::size_at(const Vec3& p, int group) const {
  const auto it = group_size.find(group);
  double h = it != group_size.end() ? it->second : (samples ? samples->at(p) : size);
  for (const Attractor& a : attractors) {
    double d = 0;
    if (a.kind == Attractor::Kind::point) {
      d = std::max(0.0, norm(p - a.a) - a.radius);
    } else {
      const Vec3 q{std::clamp(p.x, a.a.x, a.b.x), std::clamp(p.y, a.a.y, a.b.y), std::clamp(p.z, a.a.z, a.b.z)};
      d = norm(p - q);
    }
    h = std::min(h, a.size + (a.growth - 1) * d);
  }
  return h;
}

std::vector<double> length_ratios(const SurfaceMesh& m, const DensityField& field) {
  std::vector<double> r;
  r.reserve(m.num_edges());
  for (EdgeId e : m.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const Vec3 a = m.position(m.from(h)), b = m.position(m.to(h));
    r.push_back(norm(b - a) / field.size_at((a + b) * 0.5, m.group(m.face(h))));
  }
  return r;
}

}  // namespace hexcycle::surface
