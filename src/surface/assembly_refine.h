#pragma once
// Refinements of a whole assembly that keep both sides of every interface identical: each
// new point is made once per assembly edge or face, whatever the regions around it, so the
// regions' surfaces agree on every shared face and branching edge by construction.
#include <cstdint>
#include <vector>

#include "core/assembly.h"

namespace hexcycle::surface {

struct AssemblyRefinement {
  Assembly assembly;
  std::vector<std::uint32_t> origin;  // per output face: the input face it lies in
};

// Every n-gon into n quads (corner, the midpoints of its two sides, the centre): the
// quadrangulation of §3.4 step 1 in its simplest form. Each region then has an even number of
// quads (the sum of its faces' sizes is twice its edges). Points: the input's, then one
// midpoint per edge (in order of first use), then one centre per face. O(n).
AssemblyRefinement split_polygons(const Assembly& a);

// Every quad into k × k quads, bilinear positions; k >= 1 (1 returns a copy). Each chord of a
// region becomes k parallel chords, so simple chords stay simple. Precondition: all quads.
// O(k² n).
AssemblyRefinement subdivide_quads(const Assembly& a, int k);

}  // namespace hexcycle::surface
