#include "surface/handle_parity.h"

#include <algorithm>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "core/assembly.h"
#include "core/chords.h"
#include "core/topology.h"
#include "surface/assembly_refine.h"

namespace hexcycle::surface {

namespace {

// Z/2 vectors in 64-bit words.
using Bits = std::vector<std::uint64_t>;
bool test_bit(const Bits& b, std::size_t i) { return (b[i / 64] >> (i % 64) & 1) != 0; }
void flip_bit(Bits& b, std::size_t i) { b[i / 64] ^= std::uint64_t{1} << (i % 64); }
void add_bits(Bits& a, const Bits& b) {
  for (std::size_t w = 0; w < a.size(); ++w) a[w] ^= b[w];
}

// Unknowns whose vectors (`width` bits each) sum to `target`, from a basis built from `order`
// first to last (so earlier unknowns are preferred), as a set over the unknowns; nullopt if
// `target` is not in their span. O(unknowns · width² / 64).
std::optional<Bits> solve_in_order(const std::vector<Bits>& vec, const Bits& target, const std::vector<std::uint32_t>& order,
                                   std::size_t width) {
  const std::size_t unknowns = vec.size(), set_words = (unknowns + 63) / 64;
  std::vector<Bits> basis(width), sets(width);
  std::size_t rank = 0;
  for (std::uint32_t x : order) {
    if (rank == width) break;
    Bits v = vec[x], set(set_words, 0);
    flip_bit(set, x);
    for (std::size_t b = width; b-- > 0;) {
      if (!test_bit(v, b)) continue;
      if (basis[b].empty()) {
        basis[b] = std::move(v);
        sets[b] = std::move(set);
        ++rank;
        break;
      }
      add_bits(v, basis[b]);
      add_bits(set, sets[b]);
    }
  }
  Bits t = target, pick(set_words, 0);
  for (std::size_t b = width; b-- > 0;) {
    if (!test_bit(t, b)) continue;
    if (basis[b].empty()) return std::nullopt;
    add_bits(t, basis[b]);
    add_bits(pick, sets[b]);
  }
  return pick;
}

}  // namespace

std::string odd_region(const Assembly& a, std::size_t r) {
  const RegionSurface s = region_surface(a, r);
  const std::string who = "region '" + a.regions[r].name + "'";
  if (s.mesh.num_faces() % 2 != 0) return who + " has an odd number of quads (" + std::to_string(s.mesh.num_faces()) + ")";
  if (genus(s.mesh) == 0) return "";
  const std::vector<CuttingCycle> cycles = cutting_cycles(s.mesh);
  for (std::size_t k = 0; k < cycles.size(); ++k) {
    if (cycles[k].halfedges.size() % 2 != 0)
      return who + ": cutting cycle " + std::to_string(k) + " has odd length " + std::to_string(cycles[k].halfedges.size());
  }
  return "";
}

AssemblyParityFix even_handles(const Assembly& a) {
  AssemblyParityFix out;
  out.quads_before = out.quads_after = a.mesh.num_faces();
  const ChordClasses classes = chord_classes(a);
  // Rows: per region with handles, its quad count, then its cycles' lengths.
  std::vector<Bits> vec;
  Bits target;
  std::size_t width = 0;
  std::vector<std::pair<std::size_t, std::uint32_t>> entries;  // (row, class): one flip of the row's coefficient
  std::vector<char> rhs;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    const RegionSurface s = region_surface(a, r);
    if (genus(s.mesh) == 0) continue;
    ++out.regions_with_handles;
    // Doubling class c adds a quad to every quad with one side pair in c (three where both are).
    const std::size_t quad_row = width++;
    rhs.push_back(static_cast<char>(s.mesh.num_faces() % 2));
    for (std::uint32_t f : a.regions[r].faces) {
      const auto fv = a.mesh.face(f);
      const std::uint32_t c0 = classes.of(fv[0], fv[1]), c1 = classes.of(fv[1], fv[2]);
      entries.push_back({quad_row, c0});
      if (c1 != c0) entries.push_back({quad_row, c1});
    }
    for (const CuttingCycle& c : cutting_cycles(s.mesh)) {
      const std::size_t row = width++;
      rhs.push_back(static_cast<char>(c.halfedges.size() % 2));
      for (HalfedgeId h : c.halfedges)
        entries.push_back({row, classes.of(s.point[s.mesh.from(h).idx()], s.point[s.mesh.to(h).idx()])});
    }
  }
  if (out.regions_with_handles == 0 || std::find(rhs.begin(), rhs.end(), 1) == rhs.end()) {
    out.assembly = a;
    return out;
  }
  const std::size_t words = (width + 63) / 64;
  vec.assign(classes.count, Bits(words, 0));
  target.assign(words, 0);
  for (const auto& [row, c] : entries) flip_bit(vec[c], row);
  for (std::size_t row = 0; row < width; ++row)
    if (rhs[row]) flip_bit(target, row);
  // Fewest quads added first.
  std::vector<std::size_t> size(classes.count, 0);
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    ++size[classes.of(fv[0], fv[1])];
    ++size[classes.of(fv[1], fv[2])];
  }
  std::vector<std::uint32_t> order(classes.count);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return size[x] < size[y]; });
  const auto odd_somewhere = [](const Assembly& m) {
    for (std::size_t r = 0; r < m.regions.size(); ++r) {
      std::string why = odd_region(m, r);
      if (!why.empty()) return why;
    }
    return std::string();
  };
  std::vector<int> counts(classes.count, 1);
  if (const std::optional<Bits> pick = solve_in_order(vec, target, order, width)) {
    for (std::uint32_t c = 0; c < classes.count; ++c)
      if (test_bit(*pick, c)) counts[c] = 2, ++out.doubled;
    out.assembly = subdivide_classes(a, classes, counts);
  }
  if (out.doubled == 0 || !odd_somewhere(out.assembly).empty()) {
    out.all_doubled = true;
    out.doubled = classes.count;
    counts.assign(classes.count, 2);
    out.assembly = subdivide_classes(a, classes, counts);
    const std::string why = odd_somewhere(out.assembly);
    if (!why.empty()) throw std::logic_error("even_handles: " + why + " after every chord class was doubled");
  }
  out.quads_after = out.assembly.mesh.num_faces();
  return out;
}

Assembly single_region(const SurfaceMesh& mesh) {
  Assembly a;
  a.mesh = mesh.to_poly();
  AssemblyRegion r;
  r.name = "surface";
  r.tag = 1;
  for (std::uint32_t f = 0; f < mesh.num_faces(); ++f) {
    r.faces.push_back(f);
    r.reversed.push_back(0);
    r.source.push_back(f);
    a.face_side.push_back({0, -1});
  }
  a.regions.push_back(std::move(r));
  return a;
}

}  // namespace hexcycle::surface
