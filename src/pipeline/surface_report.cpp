#include "pipeline/surface_report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/chords.h"

namespace hexcycle::pipeline {

ChordCounts chord_counts(const SurfaceMesh& mesh) {
  const ChordSet chords = compute_chords(mesh);
  ChordCounts c;
  c.count = chords.chords.size();
  c.self_intersecting = chords.self_intersecting();
  c.crossing_pairs = chords.crossings.size();
  c.min_length = chords.chords.empty() ? 0 : SIZE_MAX;
  for (const Chord& ch : chords.chords) {
    c.min_length = std::min(c.min_length, ch.length());
    c.max_length = std::max(c.max_length, ch.length());
  }
  return c;
}

LengthFit length_fit(const SurfaceMesh& mesh, const surface::DensityField& field) {
  std::vector<double> r = surface::length_ratios(mesh, field);
  std::sort(r.begin(), r.end());
  auto q = [&](double t) {
    return r.empty() ? 0.0 : r[static_cast<std::size_t>(std::floor(t * static_cast<double>(r.size() - 1)))];
  };
  double log_sum = 0;
  std::size_t in_band = 0;
  for (double x : r) {
    log_sum += std::abs(std::log(x));
    in_band += x >= 0.8 && x <= 1.25 ? 1 : 0;
  }
  const double n = r.empty() ? 1.0 : static_cast<double>(r.size());
  return {q(0), q(0.1), q(0.5), q(0.9), q(1), log_sum / n, static_cast<double>(in_band) / n};
}

double min_corner_sine(const SurfaceMesh& m) {
  double worst = 1;
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> v = m.face_vertices(f);
    const Vec3 n = face_normal(m, f);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Vec3 a = m.position(v[(i + 1) % v.size()]) - m.position(v[i]),
                 b = m.position(v[(i + v.size() - 1) % v.size()]) - m.position(v[i]);
      const double len = norm(a) * norm(b);
      worst = std::min(worst, len > 0 ? dot(cross(a, b), n) / len : -1.0);
    }
  }
  return worst;
}

const char* to_string(CoarseChoice c) {
  switch (c) {
    case CoarseChoice::split: return "split";
    case CoarseChoice::merged: return "merged";
    case CoarseChoice::pair: return "pair";
    case CoarseChoice::coarsened: return "coarsened";
  }
  return "?";
}

}  // namespace hexcycle::pipeline
