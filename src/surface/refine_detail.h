#pragma once
// Internals of refine(): the model, the decomposition and the layout, exposed for the tests.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/chords.h"
#include "core/surface_mesh.h"
#include "matching/bmatching.h"
#include "surface/density.h"
#include "surface/refine.h"

namespace hexcycle::surface::detail {

// §3.2.1: one node per quad, one edge per coarse edge (dual edge, input order = edge id), then one
// loop per node. targets[e] = wanted added points (length / size - 1, may be negative).
struct Model {
  matching::Problem problem;
  std::vector<double> targets;
  std::vector<char> frozen_chord;  // per coarse chord: every edge fixed to 0
};
// `two_copies` (empty, or one flag per coarse chord): chords that get lower bound 2 and are never
// frozen, whatever the field (refine's answer to a straight corner beside them).
Model build_model(const SurfaceMesh& mesh, const ChordSet& chords, const DensityField& field, const RefineOptions& options,
                  const std::vector<char>& two_copies = {});

// A curve of the decomposition passing quads: it enters pass.quad through `in` and leaves
// through `out` (halfedges of that quad). A cycle's passes close up; a path's first pass has no
// `in` and its last no `out` (the closed curve of a path of multiplicity two turns back there).
struct Pass {
  FaceId quad;
  HalfedgeId in, out;
};
struct Curve {
  enum class Kind : std::uint8_t { canonical, cycle, path } kind = Kind::cycle;
  std::uint32_t chord = UINT32_MAX;  // canonical: the coarse chord it copies
  std::int64_t copies = 1;           // residual capacity r(P): that many parallel curves
  std::vector<Pass> passes;
  std::size_t turns = 0;
};
struct Decomposition {
  std::vector<Curve> curves;    // insertion order
  std::size_t path_splits = 0;  // cuts of turning paths at their turns (§3.2.3), each counted once
};

// §3.2.2. Phase 1: every coarse chord whose edges all carry x_e >= 1 as a first-rule cycle with
// r = min x_e. Phase 2: the rest, walking on the dual graph with both selection rules; every path
// found is split at its turns into straight paths (§3.2.3 splits alternating ones).
// Precondition: x from a feasible model (even sum per quad). O(Σ x-weighted path lengths).
Decomposition decompose(const SurfaceMesh& mesh, const ChordSet& chords, std::vector<std::int64_t> x);

// The layout of §3.2.3 for a decomposition of x (every x_e curves cross coarse edge e besides its
// chord). Returns ok = false with the failed check instead of a mesh it cannot build.
struct Layout {
  bool ok = false;
  std::string reason;
  SurfaceMesh mesh;
  std::vector<FaceId> coarse_face;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> inserted_edge;  // one refined edge per inserted curve, insertion order
  std::vector<std::pair<std::uint32_t, std::uint32_t>> chord_edge;     // one refined edge per coarse chord
};
Layout layout(const SurfaceMesh& mesh, const ChordSet& chords, const std::vector<std::int64_t>& x, const Decomposition& d);

}  // namespace hexcycle::surface::detail
