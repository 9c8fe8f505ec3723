#include "surface/assembly_refine.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "core/union_find.h"

namespace hexcycle::surface {

namespace {

std::uint32_t line_of(const PolyMesh& m, std::size_t f) { return f < m.face_line.size() ? m.face_line[f] : 0; }

}  // namespace

namespace detail {

void copy_regions(const Assembly& in, const std::vector<std::uint32_t>& first_child, Assembly& out) {
  out.regions.clear();
  for (const AssemblyRegion& reg : in.regions) {
    AssemblyRegion o;
    o.name = reg.name;
    o.tag = reg.tag;
    for (std::size_t k = 0; k < reg.faces.size(); ++k) {
      for (std::uint32_t c = first_child[reg.faces[k]]; c < first_child[reg.faces[k] + 1]; ++c) {
        o.faces.push_back(c);
        o.reversed.push_back(reg.reversed[k]);
        o.source.push_back(reg.source[k]);
      }
    }
    out.regions.push_back(std::move(o));
  }
}

}  // namespace detail

using detail::copy_regions;

Assembly split_polygons(const Assembly& a) {
  Assembly out;
  out.mesh.points = a.mesh.points;
  out.mesh.group_names = a.mesh.group_names;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
  const auto mid = [&](std::uint32_t u, std::uint32_t v) {
    const auto key = std::make_pair(std::min(u, v), std::max(u, v));
    const auto [it, fresh] = midpoint.emplace(key, static_cast<std::uint32_t>(out.mesh.points.size()));
    if (fresh) out.mesh.points.push_back(0.5 * (a.mesh.points[u] + a.mesh.points[v]));
    return it->second;
  };
  // Midpoints first (by face, then side), then centres: a face's quads refer to both.
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) (void)mid(fv[i], fv[(i + 1) % fv.size()]);
  }
  std::vector<std::uint32_t> first_child(a.mesh.num_faces() + 1, 0);
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    Vec3 c{0, 0, 0};
    for (std::uint32_t v : fv) c = c + a.mesh.points[v];
    const auto centre = static_cast<std::uint32_t>(out.mesh.points.size());
    out.mesh.points.push_back((1.0 / static_cast<double>(fv.size())) * c);
    const std::size_t n = fv.size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t quad[4] = {fv[i], mid(fv[i], fv[(i + 1) % n]), centre, mid(fv[(i + n - 1) % n], fv[i])};
      out.mesh.add_face(std::span<const std::uint32_t>(quad, 4), a.mesh.face_group[f], line_of(a.mesh, f));
      out.face_side.push_back(a.face_side[f]);
    }
    first_child[f + 1] = first_child[f] + static_cast<std::uint32_t>(n);
  }
  copy_regions(a, first_child, out);
  return out;
}

ChordClasses chord_classes(const Assembly& a) {
  ChordClasses c;
  std::vector<std::uint32_t> parent;
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const auto id = [&](std::uint32_t u, std::uint32_t v) {
    const auto [it, fresh] =
        c.edge_class.emplace(std::make_pair(std::min(u, v), std::max(u, v)), static_cast<std::uint32_t>(parent.size()));
    if (fresh) parent.push_back(it->second);
    return it->second;
  };
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    if (fv.size() != 4) throw std::invalid_argument("chord_classes: face " + std::to_string(f) + " is not a quad");
    for (int side = 0; side < 2; ++side) {
      const std::uint32_t x = find(id(fv[side], fv[side + 1])), y = find(id(fv[side + 2], fv[(side + 3) % 4]));
      if (x != y) parent[std::max(x, y)] = std::min(x, y);
    }
  }
  // Classes numbered by their smallest edge id (first use).
  std::vector<std::uint32_t> number(parent.size(), UINT32_MAX);
  std::vector<std::uint32_t> root(parent.size());
  for (std::uint32_t e = 0; e < parent.size(); ++e) root[e] = find(e);
  for (std::uint32_t e = 0; e < parent.size(); ++e) {
    if (number[root[e]] == UINT32_MAX) number[root[e]] = c.count++;
  }
  for (auto& [edge, e] : c.edge_class) e = number[root[e]];
  return c;
}

Assembly subdivide_classes(const Assembly& a, const ChordClasses& classes, const std::vector<int>& counts) {
  for (int k : counts) {
    if (k < 1) throw std::invalid_argument("subdivide_classes: counts must be at least 1");
  }
  Assembly out;
  out.mesh.points = a.mesh.points;
  out.mesh.group_names = a.mesh.group_names;
  // The k - 1 inner points of each edge, from its smaller end to its larger one.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_first;
  const auto edge_point = [&](std::uint32_t u, std::uint32_t v, std::uint32_t i, std::uint32_t k) {  // i-th of k from u
    const auto key = std::make_pair(std::min(u, v), std::max(u, v));
    const auto [it, fresh] = edge_first.emplace(key, static_cast<std::uint32_t>(out.mesh.points.size()));
    if (fresh) {
      const Vec3 p = a.mesh.points[key.first], q = a.mesh.points[key.second];
      for (std::uint32_t j = 1; j < k; ++j) {
        const double t = static_cast<double>(j) / k;
        out.mesh.points.push_back((1 - t) * p + t * q);
      }
    }
    return it->second + (u == key.first ? i : k - i) - 1;
  };
  std::vector<std::uint32_t> grid;
  std::vector<std::uint32_t> first_child(a.mesh.num_faces() + 1, 0);
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    const std::uint32_t c0 = fv[0], c1 = fv[1], c2 = fv[2], c3 = fv[3];
    const auto ks = static_cast<std::uint32_t>(counts.at(classes.of(c0, c1)));  // along c0 c1 and c3 c2
    const auto kt = static_cast<std::uint32_t>(counts.at(classes.of(c1, c2)));  // along c1 c2 and c0 c3
    grid.assign((ks + 1) * (kt + 1), 0);
    const auto at = [&](std::uint32_t i, std::uint32_t j) -> std::uint32_t& { return grid[j * (ks + 1) + i]; };
    at(0, 0) = c0, at(ks, 0) = c1, at(ks, kt) = c2, at(0, kt) = c3;
    for (std::uint32_t i = 1; i < ks; ++i) {
      at(i, 0) = edge_point(c0, c1, i, ks);
      at(i, kt) = edge_point(c3, c2, i, ks);
    }
    for (std::uint32_t j = 1; j < kt; ++j) {
      at(ks, j) = edge_point(c1, c2, j, kt);
      at(0, j) = edge_point(c0, c3, j, kt);
    }
    const Vec3 p0 = a.mesh.points[c0], p1 = a.mesh.points[c1], p2 = a.mesh.points[c2], p3 = a.mesh.points[c3];
    for (std::uint32_t j = 1; j < kt; ++j) {
      for (std::uint32_t i = 1; i < ks; ++i) {
        const double s = static_cast<double>(i) / ks, t = static_cast<double>(j) / kt;
        at(i, j) = static_cast<std::uint32_t>(out.mesh.points.size());
        out.mesh.points.push_back((1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3);
      }
    }
    for (std::uint32_t j = 0; j < kt; ++j) {
      for (std::uint32_t i = 0; i < ks; ++i) {
        out.mesh.add_face({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, a.mesh.face_group[f], line_of(a.mesh, f));
        out.face_side.push_back(a.face_side[f]);
      }
    }
    first_child[f + 1] = first_child[f] + ks * kt;
  }
  copy_regions(a, first_child, out);
  return out;
}

}  // namespace hexcycle::surface

namespace hexcycle::surface {

namespace {

// The edges of `a` once each (sorted point pairs, ascending) and, per face side, its edge.
struct EdgeTable {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  std::vector<std::uint32_t> side_edge;  // at a.mesh.face_start[f] + i: the edge of side i of face f
};

EdgeTable edge_table(const PolyMesh& m) {
  EdgeTable t;
  const auto key = [](std::uint32_t u, std::uint32_t v) { return std::make_pair(std::min(u, v), std::max(u, v)); };
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) t.edges.push_back(key(fv[i], fv[(i + 1) % fv.size()]));
  }
  std::sort(t.edges.begin(), t.edges.end());
  t.edges.erase(std::unique(t.edges.begin(), t.edges.end()), t.edges.end());
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const auto it = std::lower_bound(t.edges.begin(), t.edges.end(), key(fv[i], fv[(i + 1) % fv.size()]));
      t.side_edge.push_back(static_cast<std::uint32_t>(it - t.edges.begin()));
    }
  }
  return t;
}

}  // namespace

namespace detail {

bool solve_gf2(std::vector<std::vector<std::uint64_t>> rows, std::vector<char> rhs, std::size_t cols, std::vector<char>& x) {
  x.assign(cols, 0);
  std::vector<std::size_t> pivot_col;
  std::size_t rank = 0;
  for (std::size_t c = 0; c < cols && rank < rows.size(); ++c) {
    const std::size_t word = c / 64;
    const std::uint64_t bit = std::uint64_t{1} << (c % 64);
    std::size_t r = rank;
    while (r < rows.size() && !(rows[r][word] & bit)) ++r;
    if (r == rows.size()) continue;
    std::swap(rows[r], rows[rank]);
    std::swap(rhs[r], rhs[rank]);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (k == rank || !(rows[k][word] & bit)) continue;
      for (std::size_t w = word; w < rows[k].size(); ++w) rows[k][w] ^= rows[rank][w];
      rhs[k] ^= rhs[rank];
    }
    pivot_col.push_back(c);
    ++rank;
  }
  for (std::size_t r = rank; r < rows.size(); ++r) {
    if (rhs[r]) return false;  // 0 = 1
  }
  for (std::size_t r = 0; r < rank; ++r) x[pivot_col[r]] = rhs[r];  // reduced rows: the free unknowns are 0
  return true;
}

}  // namespace detail

using detail::solve_gf2;

EdgeParity solve_edge_parity(const Assembly& a) {
  const PolyMesh& m = a.mesh;
  const std::size_t nf = m.num_faces();
  const EdgeTable t = edge_table(m);
  EdgeParity out;
  out.edges = t.edges;
  const std::size_t ne = t.edges.size();
  std::vector<std::vector<std::uint32_t>> faces_of(ne);
  for (std::size_t f = 0; f < nf; ++f) {
    for (std::size_t k = m.face_start[f]; k < m.face_start[f + 1]; ++k)
      faces_of[t.side_edge[k]].push_back(static_cast<std::uint32_t>(f));
  }
  // Every side of a face that is no quad is split; the quads' other edges are unknown.
  out.split.assign(ne, 0);
  std::vector<char> known(ne, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (m.face(f).size() == 4) continue;
    for (std::size_t k = m.face_start[f]; k < m.face_start[f + 1]; ++k) known[t.side_edge[k]] = out.split[t.side_edge[k]] = 1;
  }
  std::vector<char> odd(nf, 0);  // per quad: the parity of its split sides so far
  const auto toggle = [&](std::uint32_t e) {
    for (std::uint32_t f : faces_of[e]) odd[f] ^= 1;
  };
  for (std::size_t e = 0; e < ne; ++e) {
    if (out.split[e]) toggle(static_cast<std::uint32_t>(e));
  }
  // Patches: the quads joined across their non-branching unknown edges.
  UnionFind patch(nf);
  std::vector<std::uint32_t> branching;  // unknown edges in three or more faces
  for (std::size_t e = 0; e < ne; ++e) {
    if (known[e]) continue;
    if (faces_of[e].size() == 2) {
      patch.unite(faces_of[e][0], faces_of[e][1]);
    } else {
      branching.push_back(static_cast<std::uint32_t>(e));
    }
  }
  std::vector<std::uint32_t> patch_of(nf, UINT32_MAX), roots;
  for (std::size_t f = 0; f < nf; ++f) {
    if (m.face(f).size() != 4) continue;
    const std::uint32_t r = patch.find(static_cast<std::uint32_t>(f));
    if (patch_of[r] == UINT32_MAX) {
      patch_of[r] = static_cast<std::uint32_t>(roots.size());
      roots.push_back(r);
    }
    patch_of[f] = patch_of[r];
  }
  out.patches = roots.size();
  out.branching_unknowns = branching.size();
  // Phase 1: a patch is even inside exactly when its odd quads are even in number; the branching
  // unknowns each change the parity of the patches holding an odd number of its faces.
  const std::size_t words = (branching.size() + 63) / 64;
  std::vector<std::vector<std::uint64_t>> rows(roots.size(), std::vector<std::uint64_t>(words, 0));
  std::vector<char> rhs(roots.size(), 0);
  for (std::size_t f = 0; f < nf; ++f) {
    if (patch_of[f] != UINT32_MAX && odd[f]) rhs[patch_of[f]] ^= 1;
  }
  for (std::size_t b = 0; b < branching.size(); ++b) {
    for (std::uint32_t f : faces_of[branching[b]]) {
      if (patch_of[f] != UINT32_MAX) rows[patch_of[f]][b / 64] ^= std::uint64_t{1} << (b % 64);
    }
  }
  std::vector<char> x;
  if (!solve_gf2(std::move(rows), std::move(rhs), branching.size(), x)) return out;
  for (std::size_t b = 0; b < branching.size(); ++b) {
    known[branching[b]] = 1;
    if (x[b]) {
      out.split[branching[b]] = 1;
      toggle(branching[b]);
    }
  }
  // Phase 2: in each patch, a breadth-first spanning tree; from the leaves up, an odd quad splits
  // the edge to its parent (the root ends even: its patch has an even number of odd quads).
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> next(nf);  // (neighbour quad, edge)
  for (std::size_t e = 0; e < ne; ++e) {
    if (known[e]) continue;
    const std::uint32_t f = faces_of[e][0], g = faces_of[e][1];
    next[f].emplace_back(g, static_cast<std::uint32_t>(e));
    next[g].emplace_back(f, static_cast<std::uint32_t>(e));
  }
  std::vector<std::uint32_t> order, parent_edge(nf, UINT32_MAX), parent(nf, UINT32_MAX);
  std::vector<char> seen(nf, 0);
  for (std::size_t f0 = 0; f0 < nf; ++f0) {
    if (patch_of[f0] == UINT32_MAX || seen[f0]) continue;
    seen[f0] = 1;
    std::size_t head = order.size();
    order.push_back(static_cast<std::uint32_t>(f0));
    while (head < order.size()) {
      const std::uint32_t f = order[head++];
      for (const auto& [g, e] : next[f]) {
        if (seen[g]) continue;
        seen[g] = 1;
        parent[g] = f;
        parent_edge[g] = e;
        order.push_back(g);
      }
    }
  }
  for (std::size_t k = order.size(); k-- > 0;) {
    const std::uint32_t f = order[k];
    if (!odd[f] || parent[f] == UINT32_MAX) continue;
    out.split[parent_edge[f]] = 1;
    odd[f] ^= 1;
    odd[parent[f]] ^= 1;
  }
  for (std::size_t f = 0; f < nf; ++f) {
    if (m.face(f).size() == 4 && odd[f]) throw std::logic_error("solve_edge_parity: quad " + std::to_string(f) + " left odd");
  }
  out.solved = true;
  return out;
}

Assembly split_by_parity(const Assembly& a, const EdgeParity& parity, ParitySplitStats* stats) {
  const PolyMesh& m = a.mesh;
  const EdgeTable t = edge_table(m);
  if (t.edges != parity.edges || !parity.solved)
    throw std::invalid_argument("split_by_parity: not a solved parity of this assembly");
  ParitySplitStats st;
  Assembly out;
  out.mesh.points = m.points;
  out.mesh.group_names = m.group_names;
  std::vector<std::uint32_t> mid(t.edges.size(), UINT32_MAX);
  for (std::size_t e = 0; e < t.edges.size(); ++e) {
    if (!parity.split[e]) continue;
    mid[e] = static_cast<std::uint32_t>(out.mesh.points.size());
    out.mesh.points.push_back(0.5 * (m.points[t.edges[e].first] + m.points[t.edges[e].second]));
    ++st.edges_split;
  }
  // A quad with two adjacent sides split becomes 3 quads, or 4 (a second inner point at its
  // corner): the choice that makes every region's quad count even (GF(2), one equation per
  // region), when there is one.
  const auto split_sides = [&](std::size_t f) {
    std::vector<char> sides;
    for (std::size_t k = m.face_start[f]; k < m.face_start[f + 1]; ++k) sides.push_back(parity.split[t.side_edge[k]]);
    return sides;
  };
  std::vector<char> four_way(m.num_faces(), 0);
  {
    std::vector<std::uint32_t> adjacent;
    std::vector<char> odd(a.regions.size(), 0);
    for (std::size_t f = 0; f < m.num_faces(); ++f) {
      const std::vector<char> sd = split_sides(f);
      const std::size_t k = static_cast<std::size_t>(std::count(sd.begin(), sd.end(), 1));
      std::size_t children = sd.size() == 4 && k == 0 ? 1 : (sd.size() == 4 && k == 2 ? (sd[0] == sd[2] ? 2 : 3) : sd.size());
      if (sd.size() == 4 && k == 2 && sd[0] != sd[2]) adjacent.push_back(static_cast<std::uint32_t>(f));
      for (std::int32_t r : a.face_side[f]) {
        if (r >= 0 && children % 2 == 1) odd[static_cast<std::size_t>(r)] ^= 1;
      }
    }
    if (std::find(odd.begin(), odd.end(), 1) != odd.end()) {
      const std::size_t words = (adjacent.size() + 63) / 64;
      std::vector<std::vector<std::uint64_t>> rows(a.regions.size(), std::vector<std::uint64_t>(words, 0));
      for (std::size_t j = 0; j < adjacent.size(); ++j) {
        for (std::int32_t r : a.face_side[adjacent[j]]) {
          if (r >= 0) rows[static_cast<std::size_t>(r)][j / 64] |= std::uint64_t{1} << (j % 64);
        }
      }
      std::vector<char> x;
      if (solve_gf2(std::move(rows), odd, adjacent.size(), x)) {
        for (std::size_t j = 0; j < adjacent.size(); ++j) four_way[adjacent[j]] = x[j];
      }
    }
  }
  std::vector<std::uint32_t> first_child(m.num_faces() + 1, 0);
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto fv = m.face(f);
    const std::size_t n = fv.size();
    std::vector<std::uint32_t> s(n);  // midpoint of side i, or UINT32_MAX
    std::size_t split = 0;
    for (std::size_t i = 0; i < n; ++i) {
      s[i] = mid[t.side_edge[m.face_start[f] + i]];
      split += s[i] != UINT32_MAX ? 1 : 0;
    }
    const auto add = [&](std::initializer_list<std::uint32_t> q) {
      out.mesh.add_face(q, m.face_group[f], line_of(m, f));
      out.face_side.push_back(a.face_side[f]);
    };
    const auto centre = [&]() {
      Vec3 c{0, 0, 0};
      for (std::uint32_t v : fv) c = c + m.points[v];
      out.mesh.points.push_back((1.0 / static_cast<double>(n)) * c);
      return static_cast<std::uint32_t>(out.mesh.points.size() - 1);
    };
    const std::size_t before = out.mesh.num_faces();
    if (n == 4 && split == 0) {
      add({fv[0], fv[1], fv[2], fv[3]});
      ++st.quads_kept;
    } else if (n == 4 && split == 2) {
      std::size_t i = 0;
      while (s[i] == UINT32_MAX) ++i;
      if (i == 0 && s[3] != UINT32_MAX) i = 3;  // the first of the two in cyclic order
      const auto v = [&](std::size_t k) { return fv[(i + k) % 4]; };
      const auto sm = [&](std::size_t k) { return s[(i + k) % 4]; };
      if (sm(2) != UINT32_MAX) {  // opposite sides i and i + 2
        add({v(0), sm(0), sm(2), v(3)});
        add({sm(0), v(1), v(2), sm(2)});
        ++st.quads_in_two;
      } else if (!four_way[f]) {  // adjacent sides i and i + 1, meeting at v(1)
        const std::uint32_t o = centre();
        add({v(0), sm(0), o, v(3)});
        add({sm(0), v(1), sm(1), o});
        add({sm(1), v(2), v(3), o});
        ++st.quads_in_three;
      } else {  // the same with a corner quad at v(1), its inner corner halfway to the centre
        const std::uint32_t o = centre();
        out.mesh.points.push_back(0.5 * (m.points[v(1)] + out.mesh.points[o]));
        const auto o2 = static_cast<std::uint32_t>(out.mesh.points.size() - 1);
        add({sm(0), v(1), sm(1), o2});
        add({v(0), sm(0), o2, o});
        add({o2, sm(1), v(2), o});
        add({v(2), v(3), v(0), o});
        ++st.quads_in_three_as_four;
      }
    } else if (split == n) {
      const std::uint32_t o = centre();
      for (std::size_t i = 0; i < n; ++i) add({fv[i], s[i], o, s[(i + n - 1) % n]});
      if (n == 4) {
        ++st.quads_in_four;
      } else {
        ++st.polygons;
      }
    } else {
      throw std::logic_error("split_by_parity: face " + std::to_string(f) + " has " + std::to_string(split) + " of " +
                             std::to_string(n) + " sides split");
    }
    first_child[f + 1] = first_child[f] + static_cast<std::uint32_t>(out.mesh.num_faces() - before);
  }
  copy_regions(a, first_child, out);
  if (stats) *stats = st;
  return out;
}

}  // namespace hexcycle::surface
