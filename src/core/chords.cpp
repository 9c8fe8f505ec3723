#include "core/chords.h"

#include <algorithm>
#include <stdexcept>

namespace hexcycle {

std::size_t ChordSet::self_intersecting() const {
  std::size_t n = 0;
  for (const Chord& c : chords) n += c.simple() ? 0 : 1;
  return n;
}

ChordSet compute_chords(const SurfaceMesh& mesh) {
  for (FaceId f : mesh.faces()) {
    if (mesh.valence(f) != 4) {
      throw std::invalid_argument("face " + std::to_string(f.idx()) + " has " + std::to_string(mesh.valence(f)) +
                                  " sides; chords need an all-quad mesh");
    }
  }
  ChordSet set;
  const std::uint32_t none = UINT32_MAX;
  set.edge_chord.assign(mesh.num_edges(), none);
  set.face_chords.assign(mesh.num_faces(), {none, none});
  // Pair index of a halfedge inside its quad: 0 for halfedge(f) and its opposite, 1 otherwise.
  auto pair_slot = [&](HalfedgeId h) {
    const HalfedgeId h0 = mesh.halfedge(mesh.face(h));
    return (h == h0 || h == mesh.next(mesh.next(h0))) ? 0 : 1;
  };
  for (EdgeId e : mesh.edges()) {
    if (set.edge_chord[e.idx()] != none) continue;
    const std::uint32_t c = static_cast<std::uint32_t>(set.chords.size());
    Chord chord;
    const HalfedgeId start = SurfaceMesh::halfedge(e, 0);
    HalfedgeId h = start;
    std::size_t guard = 0;
    do {
      set.edge_chord[SurfaceMesh::edge(h).idx()] = c;
      const FaceId f = mesh.face(h);
      chord.crossed.push_back(h);
      chord.quads.push_back(f);
      auto& slot = set.face_chords[f.idx()][pair_slot(h)];
      if (slot != none) throw std::logic_error("chord invariant 'each quad pair traversed once' broken");
      slot = c;
      h = SurfaceMesh::twin(mesh.next(mesh.next(h)));
      if (++guard > mesh.num_halfedges()) throw std::logic_error("chord invariant 'chord closes' broken");
    } while (h != start);
    set.chords.push_back(std::move(chord));
  }
  std::vector<ChordCrossing> pairs;
  for (FaceId f : mesh.faces()) {
    const auto [a, b] = set.face_chords[f.idx()];
    if (a == b) {
      Chord& ch = set.chords[a];
      ++ch.self_crossings;
      ch.self_crossing_quads.push_back(f);
    } else {
      pairs.push_back({std::min(a, b), std::max(a, b), 1});
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const ChordCrossing& p, const ChordCrossing& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; });
  for (const ChordCrossing& p : pairs) {
    if (!set.crossings.empty() && set.crossings.back().a == p.a && set.crossings.back().b == p.b) {
      ++set.crossings.back().count;
    } else {
      set.crossings.push_back(p);
    }
  }
  return set;
}

}  // namespace hexcycle
