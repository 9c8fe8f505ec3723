#pragma once
// Parity of surfaces with handles (hex/handle_cut.h): a quad surface bounds a hex mesh of its
// solid only if it has an even number of quads and every cycle bounding a disc inside is even.
// Both are homological mod 2 (a quad's boundary is even; a closed curve's length mod 2 depends
// only on its Z/2 class), so they are decided by the g cutting cycles. Doubling a chord X (each
// of its quads cut in two along it) adds |X| quads and one edge on a cycle per crossing with X,
// so a set of chords to double is, up to the quads where two doubled chords cross (four there,
// not three), a solution over Z/2 of: Σ_X x_X · cross(C_k, X) ≡ |C_k| for every k and
// Σ_X x_X · |X| ≡ |Q|. Doubling every chord makes everything even (each quad into four, each
// edge into two), so a fix always exists. A surface is the assembly of one region
// (single_region), so components and assemblies share the code below.
#include <cstdint>
#include <string>
#include <vector>

#include "core/assembly.h"
#include "core/handles.h"
#include "core/surface_mesh.h"

namespace hexcycle::surface {

// `mesh` as an assembly of one region (named "surface", tag 1): faces and points in its order.
Assembly single_region(const SurfaceMesh& mesh);

// Why region r of an all-quad assembly bounds no hex mesh by parity, or "": an odd number of
// quads, or (genus > 0) a cutting cycle of odd length. O(region · g).
std::string odd_region(const Assembly& a, std::size_t r);

// The regions with handles of an all-quad assembly made even, over all regions at once: the
// chord classes (surface/assembly_refine.h) to double so that every region of genus > 0 has an
// even number of quads and even cutting cycles, by the elimination above over the classes,
// fewest quads first (a region of genus 0 stays even whatever is doubled: two closed curves on
// a sphere cross an even number of times). Two doubled classes crossing in a quad make four
// quads there, not three; when that leaves a region odd, every class is doubled instead (each
// quad into four, each edge into two, so every count is even). Shared faces stay one.
// Throws std::logic_error if a region is still odd. O(classes · rows² / 64 + output).
struct AssemblyParityFix {
  Assembly assembly;                     // the input when nothing was odd
  std::size_t regions_with_handles = 0;  // regions of genus > 0
  std::size_t doubled = 0;               // classes doubled (0: none was needed)
  bool all_doubled = false;              // the fallback above was taken
  std::size_t quads_before = 0, quads_after = 0;
};
AssemblyParityFix even_handles(const Assembly& a);

}  // namespace hexcycle::surface
