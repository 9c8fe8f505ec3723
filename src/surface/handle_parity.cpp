#include "surface/handle_parity.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "core/assembly.h"
#include "core/chords.h"
#include "surface/assembly_refine.h"

namespace hexcycle::surface {

std::vector<std::uint32_t> parity_chords(const SurfaceMesh& mesh, const std::vector<CuttingCycle>& cycles) {
  if (!mesh.is_quad_mesh()) throw std::invalid_argument("parity_chords: not a quad mesh");
  const ChordSet chords = compute_chords(mesh);
  const std::size_t g = cycles.size(), width = g + 1, nc = chords.chords.size();
  if (width > 64) throw std::invalid_argument("parity_chords: more than 63 cycles");
  // Bit k < g: crossings with cycle k mod 2; bit g: length mod 2.
  std::vector<std::uint64_t> vec(nc, 0);
  std::uint64_t target = 0;
  for (std::size_t k = 0; k < g; ++k) {
    for (HalfedgeId h : cycles[k].halfedges) vec[chords.edge_chord[SurfaceMesh::edge(h).idx()]] ^= std::uint64_t{1} << k;
    if (cycles[k].halfedges.size() % 2 != 0) target |= std::uint64_t{1} << k;
  }
  for (std::size_t x = 0; x < nc; ++x)
    if (chords.chords[x].length() % 2 != 0) vec[x] |= std::uint64_t{1} << g;
  if (mesh.num_faces() % 2 != 0) target |= std::uint64_t{1} << g;
  if (target == 0) return {};
  // Basis over Z/2 from the shortest chords first; each basis vector remembers its chord set.
  std::vector<std::uint32_t> order(nc);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return chords.chords[a].length() < chords.chords[b].length(); });
  std::vector<std::uint64_t> basis(width, 0);
  std::vector<std::vector<std::uint32_t>> sets(width);
  for (std::uint32_t x : order) {
    std::uint64_t v = vec[x];
    std::vector<std::uint32_t> set{x};
    for (std::size_t bit = width; bit-- > 0;) {
      if (!(v >> bit & 1)) continue;
      if (basis[bit] == 0) {
        basis[bit] = v;
        sets[bit] = std::move(set);
        break;
      }
      v ^= basis[bit];
      set.insert(set.end(), sets[bit].begin(), sets[bit].end());
    }
  }
  std::vector<std::uint32_t> pick;
  std::uint64_t t = target;
  for (std::size_t bit = width; bit-- > 0;) {
    if (!(t >> bit & 1)) continue;
    if (basis[bit] == 0) throw std::logic_error("parity_chords: no solution (every chord doubled is one)");
    t ^= basis[bit];
    pick.insert(pick.end(), sets[bit].begin(), sets[bit].end());
  }
  // A chord used an even number of times cancels.
  std::sort(pick.begin(), pick.end());
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < pick.size();) {
    std::size_t j = i;
    while (j < pick.size() && pick[j] == pick[i]) ++j;
    if ((j - i) % 2 != 0) out.push_back(pick[i]);
    i = j;
  }
  return out;
}

SurfaceMesh double_chords(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& doubled) {
  const ChordSet chords = compute_chords(mesh);
  Assembly a;
  a.mesh = mesh.to_poly();
  AssemblyRegion r;
  r.name = "surface";
  for (std::uint32_t f = 0; f < mesh.num_faces(); ++f) {
    r.faces.push_back(f);
    r.reversed.push_back(0);
    r.source.push_back(f);
    a.face_side.push_back({0, -1});
  }
  a.regions.push_back(std::move(r));
  const ChordClasses classes = chord_classes(a);
  std::vector<int> counts(classes.count, 1);
  for (std::uint32_t x : doubled) {
    const HalfedgeId h = chords.chords.at(x).crossed.front();
    counts[classes.of(mesh.from(h).idx(), mesh.to(h).idx())] = 2;
  }
  const Assembly out = subdivide_classes(a, classes, counts);
  return SurfaceMesh::from_poly(out.mesh);
}

}  // namespace hexcycle::surface
