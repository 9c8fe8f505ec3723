#pragma once
// Refinements of a whole assembly that keep both sides of every interface identical: each
// new point is made once per assembly edge or face, whatever the regions around it, so the
// regions' surfaces agree on every shared face and branching edge by construction.
#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "core/assembly.h"

namespace hexcycle::surface {

// Every n-gon into n quads (corner, the midpoints of its two sides, the centre): the
// quadrangulation of §3.4 step 1 in its simplest form. Each region then has an even number of
// quads (the sum of its faces' sizes is twice its edges). Points: the input's, then one
// midpoint per edge (in order of first use), then one centre per face. O(n).
Assembly split_polygons(const Assembly& a);

// The chord classes of an assembly of quads: its edges joined across the opposite sides of
// every quad, over all regions at once, so a class is a union of chords of the regions (one
// sheet's trace on the glued mesh's surface); class[e] for the assembly's edges as sorted point
// pairs. Precondition: all quads. O(n log n).
struct ChordClasses {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_class;
  std::uint32_t count = 0;
  std::uint32_t of(std::uint32_t u, std::uint32_t v) const { return edge_class.at({std::min(u, v), std::max(u, v)}); }
};
ChordClasses chord_classes(const Assembly& a);

// Every quad into a grid: class c's edges into counts[c] >= 1 segments each, bilinear
// positions. Each chord of class c becomes counts[c] parallel chords, so simple chords stay
// simple, and a region's quad count stays even: it is the sum over pairs of distinct chords of
// count × count × their crossings, and two closed curves on a sphere cross an even number of
// times. Precondition: all quads. O(output).
Assembly subdivide_classes(const Assembly& a, const ChordClasses& classes, const std::vector<int>& counts);

}  // namespace hexcycle::surface
