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

// §3.3's first phase: a subdivision parity per edge (a midpoint or none) such that every face
// gets an even number of boundary points, the same on every side of an interface and around a
// branching edge (one value per assembly edge). Every side of a face that is no quad is split
// (its n quads then as split_polygons makes them); a quad has 0, 2 or 4 sides split. Unknowns:
// the quads' other edges. First the branching ones, by Gaussian elimination over GF(2) with one
// equation per patch (quads joined across their non-branching unknown edges: a patch can be made
// even inside exactly when its count of odd quads is even); then in every patch a T-join along a
// spanning tree pairs its odd quads. Free unknowns are 0, so the fewest faces are split that
// the method allows. solved = false when the system has no solution. O(n + patches² · branching / 64).
struct EdgeParity {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;  // every edge once, as sorted point pairs, ascending
  std::vector<char> split;                                     // per edge
  bool solved = false;
  std::size_t patches = 0, branching_unknowns = 0;
};
EdgeParity solve_edge_parity(const Assembly& a);

// The faces split by a parity that solve_edge_parity solved: a quad with two opposite sides split
// into 2 quads, with two adjacent ones into 3 (a centre joined to the corner between them and
// to the opposite corner; or into 4 with a corner quad, where that makes the regions' quad counts
// even: GF(2) over the regions), with four into 4; other faces into their n quads. Points: the
// input's, then one midpoint per split edge (in edge order), then the inner points. O(n + regions² · adjacent / 64).
struct ParitySplitStats {
  std::size_t edges_split = 0, quads_kept = 0, quads_in_two = 0, quads_in_three = 0, quads_in_four = 0, polygons = 0;
  std::size_t quads_in_three_as_four = 0;  // adjacent splits made 4 quads for an even region
};
Assembly split_by_parity(const Assembly& a, const EdgeParity& parity, ParitySplitStats* stats = nullptr);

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

namespace detail {
// The output's regions: each input face's children (first_child[f] .. first_child[f + 1]) in
// its place, with its orientation and source. O(output faces).
void copy_regions(const Assembly& in, const std::vector<std::uint32_t>& first_child, Assembly& out);
// Solves rows · x = rhs over GF(2), each row a bitset over `cols` unknowns (64 per word); free
// unknowns 0. Returns false when the system is inconsistent. O(rows · rows · cols / 64).
bool solve_gf2(std::vector<std::vector<std::uint64_t>> rows, std::vector<char> rhs, std::size_t cols, std::vector<char>& x);
}  // namespace detail

}  // namespace hexcycle::surface
