#include "hex/handle_cut.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "core/handles.h"
#include "core/poly_mesh.h"
#include "core/topology.h"
#include "core/union_find.h"
#include "hex/elimination.h"
#include "hex/split.h"

namespace hexcycle::hex {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

[[noreturn]] void fail_check(const std::string& check, const std::string& what) {
  throw HandleCutError("handle cut check '" + check + "' failed: " + what);
}

// Whether chords a and b pass a common quad (ChordSet::crossings is sorted by (a, b)).
bool cross(const ChordSet& chords, std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  const auto it =
      std::lower_bound(chords.crossings.begin(), chords.crossings.end(), ChordCrossing{a, b, 0},
                       [](const ChordCrossing& x, const ChordCrossing& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  return it != chords.crossings.end() && it->a == a && it->b == b;
}

// The smallest turn of a cutting cycle where a disc quad has its corner alone (a grid's
// corner): that quad's angle there is π − turn, and both its sides there are fixed on S, so a
// cycle that runs (nearly) straight gives every hex on that quad a flat corner no smoothing
// can open.
constexpr double kMinCornerTurn = 0.25;
constexpr double kPi = std::numbers::pi;

// The cycle's turning angle at each vertex towards the disc it bounds: π − the disc's angle
// there. The disc runs into the solid, so its angle between the cycle's two edges at v is the
// smaller one, θ = acos(û · ŵ), when their bisector points inside (against S's normal at v, the
// mean of its faces' normals), else 2π − θ: local, so a cycle that is far from planar is
// judged where it turns.
std::vector<double> signed_turns(const SurfaceMesh& s, const CuttingCycle& c) {
  const std::size_t len = c.vertices.size();
  std::vector<double> turn(len, 0);
  for (std::size_t i = 0; i < len; ++i) {
    const VertexId v = c.vertices[i];
    const Vec3 q = s.position(v);
    const Vec3 u = s.position(c.vertices[(i + len - 1) % len]) - q, w = s.position(c.vertices[(i + 1) % len]) - q;
    if (!(norm(u) > 0 && norm(w) > 0)) continue;
    const Vec3 uu = u / norm(u), ww = w / norm(w);
    const double theta = std::acos(std::clamp(dot(uu, ww), -1.0, 1.0));
    Vec3 normal;
    const HalfedgeId h0 = s.halfedge(v);
    HalfedgeId h = h0;
    do {
      normal += quad_area_normal(s, s.face(h));
      h = s.rotate(h);
    } while (h != h0);
    const double angle = dot(uu + ww, normal) < 0 ? theta : 2 * kPi - theta;
    turn[i] = kPi - angle;
  }
  return turn;
}

// The label of every chord (HandleCut's file comment): itself, or the smaller id of its pair.
// `parity[x]` holds chord x's crossing counts mod 2 per cycle; `first[x]` = (cycle, position) of
// its first crossing. Throws HandleCutError when an odd chord finds no partner.
std::vector<std::uint32_t> group_chords(const ChordSet& chords, const std::vector<std::vector<std::uint8_t>>& parity,
                                        const std::vector<std::pair<std::uint32_t, std::uint32_t>>& first,
                                        const std::vector<std::size_t>& length, std::vector<std::size_t>& paired) {
  const std::size_t nc = chords.chords.size();
  std::vector<std::uint32_t> label(nc);
  std::vector<std::uint32_t> odd;
  for (std::uint32_t x = 0; x < nc; ++x) {
    label[x] = x;
    if (std::find(parity[x].begin(), parity[x].end(), 1) != parity[x].end()) odd.push_back(x);
  }
  std::sort(odd.begin(), odd.end(), [&](std::uint32_t a, std::uint32_t b) { return first[a] < first[b]; });
  std::vector<char> done(nc, 0);
  for (std::size_t i = 0; i < odd.size(); ++i) {
    const std::uint32_t x = odd[i];
    if (done[x]) continue;
    const auto [k, pos] = first[x];
    const std::size_t len = length[k];
    const std::size_t want = (pos + len / 2) % len;
    std::uint32_t best = kNone;
    std::size_t best_distance = 0;
    for (std::size_t j = i + 1; j < odd.size(); ++j) {
      const std::uint32_t y = odd[j];
      if (done[y] || parity[y] != parity[x] || cross(chords, x, y)) continue;
      // Distance on cycle k from the point opposite x (y's first crossing is on cycle k too, or
      // on a later cycle: then it ranks behind every chord that crosses k).
      std::size_t d = len + first[y].first;
      if (first[y].first == k) {
        const std::size_t p = first[y].second;
        d = std::min((p + len - want) % len, (want + len - p) % len);
      }
      if (best == kNone || d < best_distance) best = y, best_distance = d;
    }
    if (best == kNone) {
      throw HandleCutError("chord " + std::to_string(x) + " crosses cutting cycle " + std::to_string(k) +
                           " an odd number of times and no chord of the same crossing parities that does not cross it "
                           "is left to pair it with");
    }
    done[x] = done[best] = 1;
    label[x] = label[best] = std::min(x, best);
    paired[k] += 2;
  }
  return label;
}

// A structured a × b grid disc on cycle k starting at boundary vertex r (HandleCut's file
// comment): grid point (u, v), 0 ≤ u ≤ a, 0 ≤ v ≤ b; the boundary walks (0,0) → (a,0) → (a,b) →
// (0,b) → (0,0), boundary vertex r + t for step t. Column u pairs boundary edge r + u with
// r + 2a + b − 1 − u, row v pairs r + a + v with r + 2a + 2b − 1 − v (mod ℓ).
struct GridDisc {
  std::size_t a = 0, b = 0, r = 0;
};

std::size_t grid_edge(const GridDisc& d, std::size_t len, bool column, std::size_t i, int end) {
  const std::size_t t = column ? (end == 0 ? i : 2 * d.a + d.b - 1 - i) : (end == 0 ? d.a + i : 2 * d.a + 2 * d.b - 1 - i);
  return (d.r + t) % len;
}

// The grid point of boundary step t (0 ≤ t < ℓ).
std::pair<std::size_t, std::size_t> grid_boundary_point(const GridDisc& d, std::size_t t) {
  if (t < d.a) return {t, 0};
  if (t < d.a + d.b) return {d.a, t - d.a};
  if (t < 2 * d.a + d.b) return {d.a - (t - d.a - d.b), d.b};
  return {0, d.b - (t - 2 * d.a - d.b)};
}

// The grid's quads and interior positions (a Coons patch of the boundary), in DiscMesh's
// convention: boundary vertex i < ℓ is the cycle's vertex i, interior grid point (u, v) is
// ℓ + (v − 1)(a − 1) + (u − 1).
DiscMesh grid_disc_mesh(const GridDisc& d, const std::vector<Vec3>& boundary) {
  const std::size_t len = boundary.size(), a = d.a, b = d.b;
  std::vector<std::uint32_t> id((a + 1) * (b + 1));
  auto at = [&](std::size_t u, std::size_t v) -> std::uint32_t& { return id[v * (a + 1) + u]; };
  for (std::size_t t = 0; t < len; ++t) {
    const auto [u, v] = grid_boundary_point(d, t);
    at(u, v) = static_cast<std::uint32_t>((d.r + t) % len);
  }
  DiscMesh out;
  auto pos_of = [&](std::size_t u, std::size_t v) { return boundary[at(u, v)]; };
  for (std::size_t v = 1; v < b; ++v)
    for (std::size_t u = 1; u < a; ++u) {
      at(u, v) = static_cast<std::uint32_t>(len + out.interior++);
      const double s = static_cast<double>(u) / static_cast<double>(a), w = static_cast<double>(v) / static_cast<double>(b);
      const Vec3 p =
          (1 - w) * pos_of(u, 0) + w * pos_of(u, b) + (1 - s) * pos_of(0, v) + s * pos_of(a, v) -
          ((1 - s) * (1 - w) * pos_of(0, 0) + s * (1 - w) * pos_of(a, 0) + s * w * pos_of(a, b) + (1 - s) * w * pos_of(0, b));
      out.interior_positions.push_back(p);
    }
  for (std::size_t v = 0; v < b; ++v)
    for (std::size_t u = 0; u < a; ++u) out.quads.push_back({at(u, v), at(u + 1, v), at(u + 1, v + 1), at(u, v + 1)});
  return out;
}

// The grid disc of cycle k whose corners turn most (less a penalty for long grids; ties:
// squarer, then smaller r) among those
// that keep every ball chord simple with the discs already chosen (`uf` their unions, `apart`
// the chord pairs whose disc paths cross), or nullopt; `turn` is signed_turns(s, c).
// Conservative: chords are united whole.
std::optional<GridDisc> choose_grid_disc(const SurfaceMesh& s, const ChordSet& chords, const CuttingCycle& c,
                                         const std::vector<double>& turn, UnionFind& uf,
                                         std::vector<std::array<std::uint32_t, 2>>& apart) {
  const std::size_t len = c.halfedges.size();
  struct Candidate {
    double score;
    std::size_t skew;
    GridDisc d;
  };
  // A corner where the cycle turns inside one face (both its edges there on one side) would give
  // the disc's corner quad three vertices of that face: the ball would not be 3-connected.
  std::vector<char> inside_turn(len, 0);
  for (std::size_t i = 0; i < len; ++i) {
    const HalfedgeId in = c.halfedges[(i + len - 1) % len], out = c.halfedges[i];
    inside_turn[i] = s.next(in) == out || s.next(SurfaceMesh::twin(out)) == SurfaceMesh::twin(in);
  }
  std::vector<Candidate> cand;
  for (std::size_t a = 1; 2 * a < len; ++a) {
    const std::size_t b = len / 2 - a;
    for (std::size_t r = 0; r < len; ++r) {
      const std::array<std::size_t, 4> corner{r, (r + a) % len, (r + a + b) % len, (r + 2 * a + b) % len};
      if (std::any_of(corner.begin(), corner.end(), [&](std::size_t i) { return inside_turn[i] || turn[i] < kMinCornerTurn; }))
        continue;
      // The corners' turning angles, less half a radian for a grid as long as it can be: on a
      // round section (all turns alike) the squarest grid wins, on a bar its corners do.
      const double skew = static_cast<double>(a > b ? a - b : b - a) / static_cast<double>(a + b);
      const double score = turn[corner[0]] + turn[corner[1]] + turn[corner[2]] + turn[corner[3]] - 0.5 * skew;
      cand.push_back({score, a > b ? a - b : b - a, {a, b, r}});
    }
  }
  std::stable_sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) {
    if (std::abs(x.score - y.score) > 1e-9) return x.score > y.score;
    return x.skew < y.skew;
  });
  auto chord_of = [&](std::size_t edge) { return chords.edge_chord[SurfaceMesh::edge(c.halfedges[edge]).idx()]; };
  constexpr std::size_t kMaxTried = 64;
  for (std::size_t k = 0; k < cand.size() && k < kMaxTried; ++k) {
    const GridDisc& d = cand[k].d;
    UnionFind t = uf;
    std::vector<std::uint32_t> col, row;
    for (std::size_t u = 0; u < d.a; ++u) {
      col.push_back(chord_of(grid_edge(d, len, true, u, 0)));
      t.unite(col.back(), chord_of(grid_edge(d, len, true, u, 1)));
    }
    for (std::size_t v = 0; v < d.b; ++v) {
      row.push_back(chord_of(grid_edge(d, len, false, v, 0)));
      t.unite(row.back(), chord_of(grid_edge(d, len, false, v, 1)));
    }
    bool ok = true;
    for (const auto& [x, y] : apart) ok = ok && t.find(x) != t.find(y);
    for (std::size_t i = 0; ok && i < col.size(); ++i)
      for (std::size_t j = 0; ok && j < row.size(); ++j) ok = t.find(col[i]) != t.find(row[j]);
    for (std::size_t i = 0; ok && i < chords.crossings.size(); ++i)
      ok = t.find(chords.crossings[i].a) != t.find(chords.crossings[i].b);
    if (!ok) continue;
    uf = std::move(t);
    for (std::uint32_t x : col)
      for (std::uint32_t y : row) apart.push_back({x, y});
    return d;
  }
  return std::nullopt;
}

}  // namespace

HandleCut cut_open(const SurfaceMesh& s, const ChordSet& chords, const std::vector<CuttingCycle>& cycles) {
  if (!s.is_quad_mesh()) throw std::invalid_argument("cut_open: the surface is not a closed quad mesh");
  const std::size_t n = s.num_vertices(), g = cycles.size();
  if (chords.edge_chord.size() != s.num_edges()) throw std::invalid_argument("cut_open: chords of another mesh");
  // The right-hand copy of each cycle vertex (kNone: on no cycle).
  std::vector<std::uint32_t> right_copy(n, kNone);
  std::vector<std::size_t> length(g);
  std::uint32_t next_id = static_cast<std::uint32_t>(n);
  for (std::size_t k = 0; k < g; ++k) {
    const CuttingCycle& c = cycles[k];
    length[k] = c.halfedges.size();
    if (length[k] < 3 || c.vertices.size() != length[k])
      throw std::invalid_argument("cut_open: cycle " + std::to_string(k) + " is too short");
    for (std::size_t i = 0; i < length[k]; ++i) {
      const HalfedgeId h = c.halfedges[i];
      if (s.from(h) != c.vertices[i] || s.to(h) != c.vertices[(i + 1) % length[k]]) {
        throw std::invalid_argument("cut_open: cycle " + std::to_string(k) + " is not a closed path at edge " +
                                    std::to_string(i));
      }
      const std::uint32_t v = c.vertices[i].idx();
      if (right_copy[v] != kNone)
        throw std::invalid_argument("cut_open: vertex " + std::to_string(v) + " is on two cycles or twice on one");
      right_copy[v] = next_id++;
    }
    if (length[k] % 2 != 0) {
      throw HandleCutError("cutting cycle " + std::to_string(k) + " has odd length " + std::to_string(length[k]) +
                           ": a cycle of odd length bounds a disc in the solid, so this surface bounds no hex mesh");
    }
  }
  // The outgoing halfedges of each cycle vertex on the cycle's left: from h_i, rotating, up to
  // (not including) the twin of h_{i-1}.
  std::vector<char> left(2 * s.num_edges(), 0);
  for (std::size_t k = 0; k < g; ++k) {
    const CuttingCycle& c = cycles[k];
    for (std::size_t i = 0; i < length[k]; ++i) {
      const HalfedgeId stop = SurfaceMesh::twin(c.halfedges[(i + length[k] - 1) % length[k]]);
      HalfedgeId h = c.halfedges[i];
      std::size_t steps = 0;
      while (h != stop) {
        left[h.idx()] = 1;
        h = s.rotate(h);
        if (++steps > 2 * s.num_edges()) throw std::logic_error("cut_open: a vertex fan does not close");
      }
    }
  }
  std::vector<std::vector<double>> turn(g);
  for (std::size_t k = 0; k < g; ++k) turn[k] = signed_turns(s, cycles[k]);
  // The discs: structured grids when every cycle has one that keeps the ball's chords simple,
  // else Algorithm 1's discs on the chord groups.
  std::vector<DiscMesh> disc(g);
  std::vector<HandleDisc> info(g);
  bool gridded = false;
  {
    UnionFind uf(chords.chords.size());
    std::vector<std::array<std::uint32_t, 2>> apart;
    std::vector<GridDisc> grid;
    for (std::size_t k = 0; k < g; ++k) {
      const std::optional<GridDisc> d = choose_grid_disc(s, chords, cycles[k], turn[k], uf, apart);
      if (!d) break;
      grid.push_back(*d);
    }
    gridded = grid.size() == g;
    for (std::size_t k = 0; k < g && gridded; ++k) {
      std::vector<Vec3> boundary;
      for (VertexId v : cycles[k].vertices) boundary.push_back(s.position(v));
      disc[k] = grid_disc_mesh(grid[k], boundary);
      info[k].grid_a = grid[k].a;
      info[k].grid_b = grid[k].b;
    }
  }
  if (!gridded) {
    // Crossing parities and first crossings per chord.
    const std::size_t nc = chords.chords.size();
    std::vector<std::vector<std::uint8_t>> parity(nc, std::vector<std::uint8_t>(g, 0));
    std::vector<std::pair<std::uint32_t, std::uint32_t>> first(nc, {kNone, kNone});
    for (std::size_t k = 0; k < g; ++k)
      for (std::size_t i = 0; i < length[k]; ++i) {
        const std::uint32_t x = chords.edge_chord[SurfaceMesh::edge(cycles[k].halfedges[i]).idx()];
        parity[x][k] ^= 1;
        if (first[x].first == kNone) first[x] = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(i)};
      }
    std::vector<std::size_t> paired(g, 0);
    const std::vector<std::uint32_t> label = group_chords(chords, parity, first, length, paired);
    for (std::size_t k = 0; k < g; ++k) {
      const CuttingCycle& c = cycles[k];
      std::vector<std::uint32_t> lab(length[k]);
      std::vector<Vec3> boundary(length[k]);
      for (std::size_t i = 0; i < length[k]; ++i) {
        lab[i] = label[chords.edge_chord[SurfaceMesh::edge(c.halfedges[i]).idx()]];
        boundary[i] = s.position(c.vertices[i]);
      }
      try {
        disc[k] = algorithm1_disc(lab, boundary);
      } catch (const DegenerateDisc& e) {
        throw HandleCutError("the disc of cutting cycle " + std::to_string(k) + " is degenerate: " + e.what());
      }
      std::sort(lab.begin(), lab.end());
      info[k].groups = static_cast<std::size_t>(std::unique(lab.begin(), lab.end()) - lab.begin());
      info[k].paired = paired[k];
      info[k].corner_quads = disc[k].corner_quads;
    }
  }
  // A disc quad alone at a cycle vertex takes the disc's whole angle there (π − turn), between
  // two sides fixed on S: where the cycle runs straight that corner, and every hex on it, is flat.
  for (std::size_t k = 0; k < g; ++k) {
    std::vector<std::size_t> quads_at(length[k], 0);
    for (const auto& q : disc[k].quads)
      for (std::uint32_t v : q)
        if (v < length[k]) ++quads_at[v];
    for (std::size_t i = 0; i < length[k]; ++i) {
      if (quads_at[i] == 0 || (kPi - turn[k][i]) / static_cast<double>(quads_at[i]) <= kPi - kMinCornerTurn) continue;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.0f", (kPi - turn[k][i]) * 180 / kPi);
      throw HandleCutError("the disc of cutting cycle " + std::to_string(k) + " has " + std::to_string(quads_at[i]) +
                           " quad(s) at vertex " + std::to_string(cycles[k].vertices[i].idx()) + ", where its angle is " + buf +
                           " degrees: the hexes on them would have a flat corner between points fixed on the surface");
    }
  }
  HandleCut out;
  out.solid = s;
  out.euler = 1 - static_cast<long>(g);
  PolyMesh poly;
  for (VertexId v : s.vertices()) poly.points.push_back(s.position(v));
  for (std::size_t k = 0; k < g; ++k)
    for (VertexId v : cycles[k].vertices) poly.points.push_back(s.position(v));
  out.glue.resize(next_id);
  for (std::uint32_t v = 0; v < n; ++v) {
    out.glue[v] = v;
    if (right_copy[v] != kNone) out.glue[right_copy[v]] = v;
  }
  for (FaceId f : s.faces()) {
    std::vector<std::uint32_t> vs;
    const HalfedgeId h0 = s.halfedge(f);
    HalfedgeId h = h0;
    do {
      const std::uint32_t v = s.from(h).idx();
      vs.push_back(right_copy[v] != kNone && !left[h.idx()] ? right_copy[v] : v);
      h = s.next(h);
    } while (h != h0);
    poly.add_face(vs, s.group(f));
  }
  for (std::size_t k = 0; k < g; ++k) {
    const CuttingCycle& c = cycles[k];
    const DiscMesh& d = disc[k];
    info[k].boundary = length[k];
    info[k].quads = d.quads.size();
    info[k].interior = d.interior;
    out.discs.push_back(info[k]);
    const auto disc_base = static_cast<std::uint32_t>(n + out.disc_points);
    out.disc_points += d.interior;
    // Left copy: the disc reversed, on the cycle vertices themselves; right copy: as it is, on
    // the right-hand copies.
    for (int side = 0; side < 2; ++side) {
      const auto base = static_cast<std::uint32_t>(poly.points.size());
      for (std::size_t j = 0; j < d.interior; ++j) {
        poly.points.push_back(d.interior_positions[j]);
        out.glue.push_back(disc_base + static_cast<std::uint32_t>(j));
      }
      for (const auto& q : d.quads) {
        std::vector<std::uint32_t> vs;
        for (std::uint32_t v : q) {
          if (v >= length[k]) {
            vs.push_back(base + (v - static_cast<std::uint32_t>(length[k])));
          } else {
            const std::uint32_t cv = c.vertices[v].idx();
            vs.push_back(side == 0 ? cv : right_copy[cv]);
          }
        }
        if (side == 0) std::reverse(vs.begin(), vs.end());
        poly.add_face(vs, 0);
      }
    }
  }
  try {
    out.ball = SurfaceMesh::from_poly(poly);
  } catch (const std::exception& e) {
    fail_check("manifold", e.what());
  }
  const SurfaceMesh& b = out.ball;
  if (!is_connected(b) || genus(b) != 0) fail_check("ball", "genus " + std::to_string(genus(b)) + " or not connected");
  if (auto why = find_non_simple(b)) fail_check("simple", *why);
  if (auto why = find_3connectivity_violation(b)) fail_check("3-connected", *why);
  const ChordSet bc = compute_chords(b);
  if (bc.self_intersecting() != 0) fail_check("chords", std::to_string(bc.self_intersecting()) + " self-intersecting chords");
  return out;
}

std::string disc_outside_solid(const HandleCut& cut, const std::vector<Vec3>& points) {
  std::size_t at = cut.solid.num_vertices();
  for (std::size_t k = 0; k < cut.discs.size(); ++k) {
    std::size_t outside = 0;
    for (std::size_t j = 0; j < cut.discs[k].interior; ++j)
      if (at + j < points.size() && winding_number(cut.solid, points[at + j]) == 0) ++outside;
    if (outside > 0) {
      return "the disc of cutting cycle " + std::to_string(k) + " leaves the solid: " + std::to_string(outside) + " of its " +
             std::to_string(cut.discs[k].interior) + " points lie outside the surface";
    }
    at += cut.discs[k].interior;
  }
  return "";
}

HexMesh glue_ball_mesh(const HexMesh& ball_mesh, const HandleCut& cut) {
  const std::size_t nb = cut.glue.size();
  if (ball_mesh.points.size() < nb) throw std::invalid_argument("glue_ball_mesh: fewer points than the ball has vertices");
  const std::size_t first_interior = cut.solid.num_vertices() + cut.disc_points;
  std::vector<std::uint32_t> id(ball_mesh.points.size());
  HexMesh out;
  out.points.resize(first_interior);
  for (std::size_t p = 0; p < nb; ++p) {
    id[p] = cut.glue[p];
    out.points[id[p]] = ball_mesh.points[p];
  }
  for (std::size_t p = nb; p < ball_mesh.points.size(); ++p) {
    id[p] = static_cast<std::uint32_t>(out.points.size());
    out.points.push_back(ball_mesh.points[p]);
  }
  out.hexes.reserve(ball_mesh.hexes.size());
  for (const auto& h : ball_mesh.hexes) {
    std::array<std::uint32_t, 8> q{};
    for (int c = 0; c < 8; ++c) q[c] = id[h[c]];
    out.hexes.push_back(q);
  }
  out.hex_group = ball_mesh.hex_group;
  out.group_names = ball_mesh.group_names;
  return out;
}

}  // namespace hexcycle::hex
