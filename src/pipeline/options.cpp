#include "pipeline/options.h"

namespace hexcycle::pipeline {

const char* to_string(DensityType t) {
  switch (t) {
    case DensityType::keep: return "keep";
    case DensityType::uniform: return "uniform";
    case DensityType::input: return "input";
  }
  return "?";
}

const char* to_string(SparsifyMode m) {
  switch (m) {
    case SparsifyMode::automatic: return "auto";
    case SparsifyMode::always: return "always";
    case SparsifyMode::never: return "never";
  }
  return "?";
}

const char* to_string(CancelMode m) {
  switch (m) {
    case CancelMode::collapse: return "collapse";
    case CancelMode::collapse_split: return "collapse_split";
    case CancelMode::split: return "split";
  }
  return "?";
}

const char* to_string(CoarseMode m) {
  switch (m) {
    case CoarseMode::automatic: return "auto";
    case CoarseMode::split: return "split";
    case CoarseMode::pair: return "pair";
  }
  return "?";
}

surface::DensityField density_field(const DensitySpec& spec, const SurfaceMesh& input) {
  surface::DensityField f;
  f.keep = spec.type == DensityType::keep;
  f.size = spec.size;
  if (spec.type == DensityType::input) f.samples = std::make_shared<const surface::SizeSamples>(input, spec.scale);
  f.group_size = spec.group_size;
  f.attractors = spec.attractors;
  return f;
}

}  // namespace hexcycle::pipeline
