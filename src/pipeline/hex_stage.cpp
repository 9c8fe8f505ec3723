#include "pipeline/hex_stage.h"

#include <spdlog/fmt/fmt.h>

namespace hexcycle::pipeline {

namespace {

enum class Rung : std::uint8_t { first, valence, lemma5_first, no_split };

// The order of the rungs (hex_stage.h says when each is taken).
constexpr Rung kFailureLadder[] = {Rung::first, Rung::valence, Rung::lemma5_first, Rung::no_split};

// The ladder's outcome at one valence weight.
struct Outcome {
  std::optional<hex::MeshComponentResult> mesh;
  std::optional<Failure> failure;
  std::string valence_retry, lemma5_retry, split_failure;  // HexStageResult's notes
};

// The failure ladder with `options`; `valence_retry` is the weight of rung 2 (0: no rung 2).
Outcome run_ladder(const SurfaceMesh& surface, const hex::HexOptions& options, double valence_retry,
                   const std::optional<hex::Scheme>& external) {
  Outcome out;
  hex::MeshAttempt first;
  // The latest failure; each rung that fails puts its own in front of it.
  Stage stage = Stage::hex_scheme;
  std::string why;
  const auto before = [&]() { return std::string("stage ") + to_string(stage) + ": " + why; };
  // One more attempt with `o`: true when it meshed (its note, why the ones before failed, in
  // out.*note); else its failure goes in front of those before, after `in_front_of`.
  const auto attempt = [&](const hex::HexOptions& o, std::string Outcome::*note, const char* in_front_of) {
    hex::MeshAttempt a = hex::mesh_attempt(surface, o, external);
    if (a.result) {
      out.mesh = std::move(a.result);
      out.*note = before();
      return true;
    }
    why = a.failure->why() + in_front_of + before();
    stage = a.failure->stage();
    return false;
  };
  for (const Rung rung : kFailureLadder) {
    switch (rung) {
      case Rung::first: {
        first = hex::mesh_attempt(surface, options, external);
        if (first.result) {
          out.mesh = std::move(first.result);
          return out;
        }
        stage = first.failure->stage();
        why = first.failure->why();
        break;
      }
      case Rung::valence: {
        if (first.failure->stage() != Stage::hex_smoothing || !(valence_retry > options.scheme.valence_weight)) break;
        hex::HexOptions v = options;
        v.scheme.valence_weight = valence_retry;
        Outcome r = run_ladder(surface, v, 0, external);
        if (r.mesh) {
          r.valence_retry = before();
          return r;
        }
        why = r.failure->why + "; before that, with the valence weight " + fmt::format("{:g}", options.scheme.valence_weight) +
              ", " + before();
        stage = r.failure->stage;
        break;
      }
      case Rung::lemma5_first: {
        // Without the coarse mesh's complex there is none, and putting it first would repeat the
        // attempt that just failed.
        if (!(external && external->inserted > 0 && !first.lemma5_glued && !options.lemma5_first)) break;
        if (first.lemma5_coarse_failed) {
          why += "; no retry with the Lemma 5 complex first: the coarse mesh found no complex";
          break;
        }
        hex::HexOptions l5 = options;
        l5.lemma5_first = true;
        if (attempt(l5, &Outcome::lemma5_retry, "; before that, without the Lemma 5 complex, ")) return out;
        break;
      }
      case Rung::no_split: {
        if (first.splits == 0) break;
        hex::HexOptions whole = options;
        whole.split = hex::SplitMode::never;
        if (attempt(whole, &Outcome::split_failure, "; before that, with §4 splits, ")) return out;
        break;
      }
    }
  }
  out.failure = Failure::of(MeshingError(options.component, stage, why));
  return out;
}

// The attempts, and the retry for quality, without raise_smallest.
HexStageResult choose_mesh(const SurfaceMesh& surface, const HexStageOptions& options,
                           const std::optional<hex::Scheme>& external) {
  const hex::HexOptions& o = options.mesh;
  Outcome first = run_ladder(surface, o, options.valence_retry, external);
  HexStageResult out;
  out.valence_retry = std::move(first.valence_retry);
  out.lemma5_retry = std::move(first.lemma5_retry);
  out.split_failure = std::move(first.split_failure);
  if (!first.mesh) {
    out.failure = std::move(first.failure);
    return out;
  }
  // For quality: the valence weight of the retry gives complexes of their own (fewer layers
  // squeezed against the surface, fewer interior points where dozens of hexes meet); neither
  // weight is better on every part, so both are made and the better kept.
  const double sj = first.mesh->quality.min_scaled_jacobian;
  out.mesh = std::move(first.mesh);
  if (!(sj < options.valence_retry_sj) || !(options.valence_retry > o.scheme.valence_weight) || !out.valence_retry.empty()) {
    return out;
  }
  const std::string weights = fmt::format("the smallest scaled Jacobian at valence weight {:g} is {:.3g}; at {:g}, ",
                                          o.scheme.valence_weight, sj, options.valence_retry);
  hex::HexOptions v = o;
  v.scheme.valence_weight = options.valence_retry;
  Outcome r = run_ladder(surface, v, 0, external);
  out.valence_quality_min_sj = sj;
  if (!r.mesh) {
    out.valence_quality = weights + "no mesh (stage " + to_string(r.failure->stage) + ": " + r.failure->why + "): not kept";
    return out;
  }
  if (!(r.mesh->quality.min_scaled_jacobian > sj)) {
    out.valence_quality = weights + fmt::format("{:.3g}: not kept", r.mesh->quality.min_scaled_jacobian);
    return out;
  }
  HexStageResult kept;
  kept.mesh = std::move(r.mesh);
  kept.valence_retry = std::move(r.valence_retry);
  kept.lemma5_retry = std::move(r.lemma5_retry);
  kept.split_failure = std::move(r.split_failure);
  kept.valence_quality = weights + fmt::format("{:.3g}: kept", kept.mesh->quality.min_scaled_jacobian);
  kept.valence_quality_min_sj = sj;
  kept.valence_quality_kept = true;
  return kept;
}

}  // namespace

HexStageResult run_hex_stage(const SurfaceMesh& surface, const HexStageOptions& options,
                             const std::optional<hex::Scheme>& external) {
  HexStageResult out = choose_mesh(surface, options, external);
  if (out.mesh) {
    // Every attempt was smoothed alike; the one kept has its smallest scaled Jacobian raised.
    // The points the mesh was smoothed with fixed: `surface`'s, or a glued solid's (HexOptions::glue).
    hex::MeshComponentResult& m = *out.mesh;
    const std::size_t boundary = m.mesh.points.size() - m.stats.interior_points;
    m.stats.floor = hex::raise_smallest(m.mesh, boundary, options.mesh.embed);
    if (m.stats.floor.floor_iterations > 0) {
      m.stats.smooth_seconds += m.stats.floor.seconds;
      m.quality = hex::mesh_quality(m.mesh);
    }
  }
  return out;
}

}  // namespace hexcycle::pipeline
