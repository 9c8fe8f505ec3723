#pragma once
// Target edge length over the surface: a background (uniform or per face group) and attractors
// that shrink it near a point or a box and let it grow back linearly with a growth rate, like
// Gmsh's Ball and Box fields (size + (growth - 1) * distance outside, capped by the background).
#include <map>
#include <memory>
#include <vector>

#include "core/surface_mesh.h"
#include "core/vec3.h"

namespace hexcycle::surface {

struct Attractor {
  enum class Kind { point, box } kind = Kind::point;
  Vec3 a, b;            // point: a = centre; box: a = min corner, b = max corner
  double radius = 0;    // point: the size holds within this distance
  double size = 1;      // target edge length inside
  double growth = 1.2;  // ratio of neighbouring edge lengths outside (>= 1)
};

// A background size sampled at points: the size at p is that of the sample nearest to p (ties:
// the smaller index), found in a uniform grid of buckets.
class SizeSamples {
 public:
  // Samples at the vertices of `surface`: scale × the mean length of each vertex's edges.
  // Precondition: scale > 0, at least one vertex. O(n).
  SizeSamples(const SurfaceMesh& surface, double scale);
  // The nearest sample's size. O(samples in the buckets around p) for p inside the samples' box.
  double at(const Vec3& p) const;
  std::size_t size() const { return points_.size(); }

 private:
  std::vector<Vec3> points_;
  std::vector<double> sizes_;
  Vec3 lo_;
  double cell_ = 1;
  int n_[3] = {1, 1, 1};
  std::vector<std::uint32_t> start_, items_;  // bucket b holds items_[start_[b] .. start_[b+1])
};

struct DensityField {
  bool keep = true;                            // true: no refinement at all (the input density is kept)
  double size = 1;                             // background target edge length (unless `samples`)
  std::shared_ptr<const SizeSamples> samples;  // a sampled background instead of `size`
  std::map<int, double> group_size;            // per face group, overriding `size`
  std::vector<Attractor> attractors;

  // Target edge length at p on a face of `group`. Precondition: !keep. O(#attractors).
  double size_at(const Vec3& p, int group) const;
  // A uniform field of target edge length `size` (not keep). O(1).
  static DensityField uniform(double size) {
    DensityField f;
    f.keep = false;
    f.size = size;
    return f;
  }
  // One size everywhere: no samples, no group sizes, no attractors.
  bool is_uniform() const { return !keep && !samples && group_size.empty() && attractors.empty(); }
};

// Length / target size of every edge of m, in edge order: the target at the edge's midpoint, in
// the group of the face of its first halfedge. Precondition: !field.keep. O(edges · attractors).
std::vector<double> length_ratios(const SurfaceMesh& m, const DensityField& field);

}  // namespace hexcycle::surface
