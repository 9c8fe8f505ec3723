// §3.2.2: decomposing the b-matching into simple cycles and paths of multiplicity two, simulated on
// the dual graph (no multigraph is built).
#include <algorithm>
#include <stdexcept>

#include "surface/refine_detail.h"

namespace hexcycle::surface::detail {

namespace {

enum class Turn : std::uint8_t { none, left, right };

struct Walker {
  const SurfaceMesh& m;
  std::vector<std::int64_t>& x;    // remaining matching value per coarse edge
  std::vector<std::int64_t> bsum;  // remaining Σ x over the sides of each quad
  Decomposition& out;

  // The current partial path: nodes[i] entered through in[i] (invalid for i = 0), left through
  // exit[i] for i < size - 1; turn[i] is the last turn taken up to node i.
  std::vector<FaceId> nodes;
  std::vector<HalfedgeId> in, exit;
  std::vector<Turn> turn;
  std::vector<std::int32_t> pos;  // index of a quad on the path, -1 if not on it

  std::int64_t& rem(HalfedgeId h) { return x[SurfaceMesh::edge(h).idx()]; }
  void take(HalfedgeId h, std::int64_t amount) {
    rem(h) -= amount;
    bsum[m.face(h).idx()] -= amount;
    bsum[m.face(SurfaceMesh::twin(h)).idx()] -= amount;
  }
  bool on_path(HalfedgeId h) const {
    // The only path edges at the current node are its entry (and none at the start).
    return !in.empty() && in.back().valid() && SurfaceMesh::edge(h) == SurfaceMesh::edge(in.back());
  }
  bool eligible(HalfedgeId h) { return rem(h) > 0 && !on_path(h); }

  // Selection rules: straight through the quad if possible (rule 1), else turn to the side of the
  // previous turn (rule 2), else the other side. At a start, the first eligible side.
  HalfedgeId select(Turn* taken) {
    const FaceId f = nodes.back();
    const HalfedgeId h_in = in.back();
    *taken = Turn::none;
    if (!h_in.valid()) {
      HalfedgeId h = m.halfedge(f);
      for (int k = 0; k < 4; ++k, h = m.next(h)) {
        if (eligible(h)) return h;
      }
      return {};
    }
    const HalfedgeId straight = m.next(m.next(h_in));
    if (eligible(straight)) return straight;
    const HalfedgeId right = m.next(h_in), left = m.prev(h_in);
    const Turn last = turn.back();
    const HalfedgeId first = last == Turn::left ? left : right, second = last == Turn::left ? right : left;
    if (eligible(first)) {
      *taken = last == Turn::left ? Turn::left : Turn::right;
      return first;
    }
    if (eligible(second)) {
      *taken = last == Turn::left ? Turn::right : Turn::left;
      return second;
    }
    return {};
  }

  void truncate(std::size_t k) {
    for (std::size_t i = k + 1; i < nodes.size(); ++i) pos[nodes[i].idx()] = -1;
    nodes.resize(k + 1);
    in.resize(k + 1);
    turn.resize(k + 1);
    exit.resize(k);
  }

  // The cycle nodes[k..] closed by `h` (leaving the last node back into nodes[k]).
  void close_cycle(std::size_t k, HalfedgeId h) {
    Curve c;
    c.kind = Curve::Kind::cycle;
    std::int64_t r = rem(h);
    for (std::size_t i = k; i + 1 < nodes.size(); ++i) r = std::min(r, rem(exit[i]));
    const std::size_t n = nodes.size() - k;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = k + i;
      const HalfedgeId hin = i == 0 ? SurfaceMesh::twin(h) : in[j];
      const HalfedgeId hout = j + 1 < nodes.size() ? exit[j] : h;
      c.passes.push_back({nodes[j], hin, hout});
      if (m.next(m.next(hin)) != hout) ++c.turns;
    }
    for (const Pass& p : c.passes) take(p.out, r);
    c.copies = r;
    out.curves.push_back(std::move(c));
    truncate(k);
  }

  // Stuck at the last node: the maximal suffix with x >= 2 as a path of multiplicity two.
  void close_path() {
    std::size_t k = nodes.size() - 1;
    while (k > 0 && rem(exit[k - 1]) >= 2) --k;
    if (k == nodes.size() - 1)
      throw std::logic_error("decomposition invariant 'the last edge of a stuck path carries x >= 2' broken");
    Curve c;
    c.kind = Curve::Kind::path;
    std::int64_t r = INT64_MAX;
    for (std::size_t j = k; j + 1 < nodes.size(); ++j) r = std::min(r, rem(exit[j]) / 2);
    for (std::size_t j = k; j < nodes.size(); ++j) {
      const HalfedgeId hin = j == k ? HalfedgeId() : in[j];
      const HalfedgeId hout = j + 1 < nodes.size() ? exit[j] : HalfedgeId();
      c.passes.push_back({nodes[j], hin, hout});
      if (hin.valid() && hout.valid() && m.next(m.next(hin)) != hout) ++c.turns;
    }
    for (std::size_t j = k; j + 1 < nodes.size(); ++j) take(exit[j], 2 * r);
    c.copies = r;
    push_split(std::move(c));
    truncate(k);
  }

  // §3.2.3 splits a path with alternating turns into subpaths without alternating turns. We
  // split every turning path at each of its turns: each piece ends (and the next starts) at the
  // quad of a turn, so every path is straight and is laid out as in Fig. 7, straddling its chord.
  // (A turning path has to run on one side of the chords it follows, and its inner lane must
  // then cross the chord of an end edge near that edge, a quad with three corners on one coarse
  // edge unless another curve passes in between.)
  void push_split(Curve c) {
    std::size_t start = 0;
    auto emit = [&](std::size_t end) {  // passes[start..end] as one path
      Curve piece;
      piece.kind = Curve::Kind::path;
      piece.copies = c.copies;
      piece.passes.assign(c.passes.begin() + static_cast<long>(start), c.passes.begin() + static_cast<long>(end) + 1);
      piece.passes.front().in = HalfedgeId();
      piece.passes.back().out = HalfedgeId();
      for (const Pass& p : piece.passes) piece.turns += p.in.valid() && p.out.valid() && m.next(m.next(p.in)) != p.out;
      out.curves.push_back(std::move(piece));
    };
    for (std::size_t i = 1; i + 1 < c.passes.size(); ++i) {
      const Pass& p = c.passes[i];
      if (p.out == m.next(m.next(p.in))) continue;  // straight
      emit(i);
      start = i;
      ++out.path_splits;
    }
    if (start == 0) {
      out.curves.push_back(std::move(c));
      return;
    }
    emit(c.passes.size() - 1);
  }

  void run() {
    pos.assign(m.num_faces(), -1);
    for (FaceId start : m.faces()) {
      while (bsum[start.idx()] > 0) {
        nodes = {start};
        in = {HalfedgeId()};
        turn = {Turn::none};
        exit.clear();
        pos[start.idx()] = 0;
        while (true) {
          Turn t = Turn::none;
          const HalfedgeId h = select(&t);
          if (!h.valid()) {
            if (nodes.size() == 1) break;  // start exhausted
            close_path();
            continue;
          }
          const FaceId next = m.face(SurfaceMesh::twin(h));
          if (pos[next.idx()] >= 0) {
            close_cycle(static_cast<std::size_t>(pos[next.idx()]), h);
            continue;
          }
          exit.push_back(h);
          pos[next.idx()] = static_cast<std::int32_t>(nodes.size());
          nodes.push_back(next);
          in.push_back(SurfaceMesh::twin(h));
          turn.push_back(t == Turn::none ? turn.back() : t);
        }
        pos[start.idx()] = -1;
        if (bsum[start.idx()] != 0) throw std::logic_error("decomposition invariant 'a start node is exhausted' broken");
      }
    }
  }
};

}  // namespace

Decomposition decompose(const SurfaceMesh& mesh, const ChordSet& chords, std::vector<std::int64_t> x) {
  Decomposition d;
  // Phase 1: first-rule cycles along the coarse chords.
  for (std::size_t c = 0; c < chords.chords.size(); ++c) {
    const Chord& ch = chords.chords[c];
    std::int64_t r = INT64_MAX;
    for (HalfedgeId h : ch.crossed) r = std::min(r, x[SurfaceMesh::edge(h).idx()]);
    if (r <= 0) continue;
    Curve cv;
    cv.kind = Curve::Kind::canonical;
    cv.chord = static_cast<std::uint32_t>(c);
    cv.copies = r;
    for (HalfedgeId h : ch.crossed) {
      cv.passes.push_back({mesh.face(h), h, mesh.next(mesh.next(h))});
      x[SurfaceMesh::edge(h).idx()] -= r;
    }
    d.curves.push_back(std::move(cv));
  }
  // Phase 2.
  Walker w{mesh, x, std::vector<std::int64_t>(mesh.num_faces(), 0), d, {}, {}, {}, {}, {}};
  for (FaceId f : mesh.faces()) {
    HalfedgeId h = mesh.halfedge(f);
    for (int k = 0; k < 4; ++k, h = mesh.next(h)) {
      if (x[SurfaceMesh::edge(h).idx()] < 0) throw std::invalid_argument("decompose: negative matching value");
      w.bsum[f.idx()] += x[SurfaceMesh::edge(h).idx()];
    }
    if (w.bsum[f.idx()] % 2) throw std::invalid_argument("decompose: odd matching sum at quad " + std::to_string(f.idx()));
  }
  w.run();
  return d;
}

}  // namespace hexcycle::surface::detail
