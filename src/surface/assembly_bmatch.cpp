#include "surface/assembly_bmatch.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <stdexcept>

#include "core/chords.h"
#include "core/topology.h"
#include "core/union_find.h"
#include "matching/bmatching.h"
#include "surface/assembly_refine.h"

namespace hexcycle::surface {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;
EdgeKey key(std::uint32_t u, std::uint32_t v) { return {std::min(u, v), std::max(u, v)}; }

std::uint32_t line_of(const PolyMesh& m, std::size_t f) { return f < m.face_line.size() ? m.face_line[f] : 0; }

// The edges of `a` once each (sorted, ascending), per face side its edge, per edge its faces.
struct Edges {
  std::vector<EdgeKey> edges;
  std::vector<std::uint32_t> side_edge;  // at a.mesh.face_start[f] + i
  std::vector<std::vector<std::uint32_t>> faces;
};

Edges edges_of(const PolyMesh& m) {
  Edges t;
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) t.edges.push_back(key(fv[i], fv[(i + 1) % fv.size()]));
  }
  std::sort(t.edges.begin(), t.edges.end());
  t.edges.erase(std::unique(t.edges.begin(), t.edges.end()), t.edges.end());
  t.faces.resize(t.edges.size());
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const auto e = static_cast<std::uint32_t>(
          std::lower_bound(t.edges.begin(), t.edges.end(), key(fv[i], fv[(i + 1) % fv.size()])) - t.edges.begin());
      t.side_edge.push_back(e);
      t.faces[e].push_back(static_cast<std::uint32_t>(f));
    }
  }
  return t;
}

// ∫ ds / h along the edge (Simpson's rule on 8 intervals), with the smallest size of its faces' groups.
double segments_wanted(const Assembly& a, const EdgeKey& e, const std::vector<std::uint32_t>& faces, const DensityField& field) {
  const Vec3 p = a.mesh.points[e.first], q = a.mesh.points[e.second];
  constexpr int n = 8;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const Vec3 s = p + (q - p) * (static_cast<double>(i) / n);
    double h = INFINITY;
    for (std::uint32_t f : faces) h = std::min(h, field.size_at(s, a.mesh.face_group[f]));
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    sum += w / std::max(h, 1e-300);
  }
  return norm(q - p) * sum / (3.0 * n);
}

// The half count's cost: slope w per unit of y (two segments) away from the half target τ,
// convex through lower, floor τ, ceil τ, upper (as refine_model.cpp's).
std::vector<matching::CostPoint> half_cost(double tau, std::int64_t lower, std::int64_t upper, std::int64_t w) {
  const double tc = std::clamp(tau, static_cast<double>(lower), static_cast<double>(upper));
  const auto fl = static_cast<std::int64_t>(std::floor(tc)), ce = static_cast<std::int64_t>(std::ceil(tc));
  const std::int64_t cfl = std::llround(static_cast<double>(w) * (tc - static_cast<double>(fl)));
  const std::int64_t cce = std::llround(static_cast<double>(w) * (static_cast<double>(ce) - tc));
  const std::int64_t base = std::llround(static_cast<double>(w) * std::max(0.0, static_cast<double>(lower) - tau));
  std::vector<matching::CostPoint> pts;
  const auto add = [&](std::int64_t x, std::int64_t c) {
    if (pts.empty() || pts.back().x < x) pts.push_back({x, c});
  };
  add(lower, base + cfl + w * (fl - lower));
  add(fl, base + cfl);
  add(ce, base + cce);
  add(upper, base + cce + w * (upper - ce));
  return pts;
}

std::int64_t cost_at(const std::vector<matching::CostPoint>& c, std::int64_t x) {
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    if (x <= c[i + 1].x) return c[i].cost + (c[i + 1].cost - c[i].cost) * (x - c[i].x) / (c[i + 1].x - c[i].x);
  }
  return c.back().cost;
}

std::string fmt_quads(double estimate, double limit) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "the refinement stays within the quad limit (about %.3g quads, limit %.3g)", estimate, limit);
  return buf;
}

// One face's level picture (coordinates × 4: crossings at even values, caps at odd ones).
struct Seg {
  std::int64_t at, lo, hi;  // vertical: X = at, Y in [lo, hi]; horizontal: Y = at, X in [lo, hi]
};

}  // namespace

AssemblyLayout layout_assembly(const Assembly& a, const std::vector<EdgeKey>& edges, const std::vector<std::int64_t>& x,
                               bool near_side) {
  AssemblyLayout out;
  const PolyMesh& m = a.mesh;
  const Edges t = edges_of(m);
  if (t.edges != edges || x.size() != edges.size()) throw std::invalid_argument("layout_assembly: not this assembly's edges");
  Assembly& o = out.assembly;
  o.mesh.points = m.points;
  o.mesh.group_names = m.group_names;
  std::vector<std::uint32_t> edge_first(edges.size(), UINT32_MAX);
  // Point k (1..x_e) of edge e counted from point u.
  const auto edge_point = [&](std::uint32_t u, std::uint32_t v, std::int64_t k) -> std::uint32_t {
    const std::size_t e = static_cast<std::size_t>(std::lower_bound(edges.begin(), edges.end(), key(u, v)) - edges.begin());
    const std::int64_t n = x[e];
    if (k == 0) return u;
    if (k == n + 1) return v;
    if (edge_first[e] == UINT32_MAX) {
      edge_first[e] = static_cast<std::uint32_t>(o.mesh.points.size());
      const Vec3 p = m.points[edges[e].first], q = m.points[edges[e].second];
      for (std::int64_t j = 1; j <= n; ++j) {
        const double s = static_cast<double>(j) / static_cast<double>(n + 1);
        o.mesh.points.push_back((1 - s) * p + s * q);
      }
    }
    const std::int64_t from_first = u == edges[e].first ? k : n + 1 - k;
    return edge_first[e] + static_cast<std::uint32_t>(from_first - 1);
  };
  std::vector<std::uint32_t> first_child(m.num_faces() + 1, 0);
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    const auto fv = m.face(f);
    if (fv.size() != 4) throw std::invalid_argument("layout_assembly: face " + std::to_string(f) + " is not a quad");
    std::int64_t xs[4];
    for (int i = 0; i < 4; ++i) xs[i] = x[t.side_edge[m.face_start[f] + static_cast<std::size_t>(i)]];
    if ((xs[0] - xs[2]) % 2 != 0 || (xs[1] - xs[3]) % 2 != 0) {
      out.reason = "opposite sides of every quad have numbers of one parity (" + m.face_label(f) + ")";
      return out;
    }
    const std::int64_t big = 4 * (std::max({xs[0], xs[1], xs[2], xs[3]}) / 2 + 2);
    std::vector<Seg> vert, hor;
    std::size_t caps = 0;
    // Direction A (sides 0 bottom, 2 top: vertical lanes) and B (sides 1 right, 3 left: horizontal).
    for (int dir = 0; dir < 2; ++dir) {
      const std::int64_t lo_side = xs[dir], hi_side = xs[dir + 2];
      const std::int64_t mn = std::min(lo_side, hi_side), mx = std::max(lo_side, hi_side);
      std::vector<Seg>& along = dir == 0 ? vert : hor;
      std::vector<Seg>& across = dir == 0 ? hor : vert;
      for (std::int64_t k = 0; k <= mn; ++k) along.push_back({4 * k - 2 * mn, -big, big});
      // Caps from the larger side: side 0 (bottom, Y = -big) or side 1 (right, X = +big); the
      // opposite sides mirrored.
      const bool from_low = dir == 0 ? lo_side > hi_side : lo_side > hi_side;
      // For A the "low" side is the bottom (Y = -big); for B it is the right (X = +big).
      const std::int64_t mp = std::min(xs[1 - dir], xs[3 - dir]);
      // The k-th cap at base + 4k - 1 from the larger side: just past the first perpendicular
      // through lane (near_side), or just past the centre lanes of its own direction.
      const std::int64_t base = near_side ? -2 * mp : 2 * mn;
      for (std::int64_t l2 = mn + 2; l2 <= mx; l2 += 2) {  // l2 = 2l, the cap level doubled
        const std::int64_t L = 2 * l2;                     // 4l
        const std::int64_t off = base + 2 * (l2 - mn) - 1;
        std::int64_t cap;
        Seg leg_a, leg_b;
        if (dir == 0) {
          cap = from_low ? off : -off;
          leg_a = from_low ? Seg{-L, -big, cap} : Seg{-L, cap, big};
          leg_b = from_low ? Seg{L, -big, cap} : Seg{L, cap, big};
        } else {
          cap = from_low ? -off : off;
          leg_a = from_low ? Seg{-L, cap, big} : Seg{-L, -big, cap};
          leg_b = from_low ? Seg{L, cap, big} : Seg{L, -big, cap};
        }
        along.push_back(leg_a);
        along.push_back(leg_b);
        across.push_back({cap, -L, L});
        ++caps;
      }
    }
    out.caps += caps;
    // The grid of all coordinates; cells between consecutive ones.
    std::vector<std::int64_t> gx{-big, big}, gy{-big, big};
    for (const Seg& s : vert) gx.push_back(s.at), gy.push_back(s.lo), gy.push_back(s.hi);
    for (const Seg& s : hor) gy.push_back(s.at), gx.push_back(s.lo), gx.push_back(s.hi);
    for (auto* g : {&gx, &gy}) {
      std::sort(g->begin(), g->end());
      g->erase(std::unique(g->begin(), g->end()), g->end());
    }
    const auto ix = [&](std::int64_t v) {
      return static_cast<std::size_t>(std::lower_bound(gx.begin(), gx.end(), v) - gx.begin());
    };
    const auto iy = [&](std::int64_t v) {
      return static_cast<std::size_t>(std::lower_bound(gy.begin(), gy.end(), v) - gy.begin());
    };
    const std::size_t nx = gx.size() - 1, ny = gy.size() - 1;
    const auto cell = [&](std::size_t i, std::size_t j) { return static_cast<std::uint32_t>(j * nx + i); };
    // vblock[j * (nx + 1) + i]: the line X = gx[i] is a curve between rows j and j + 1.
    std::vector<char> vblock((nx + 1) * ny, 0), hblock((ny + 1) * nx, 0);
    for (const Seg& s : vert) {
      for (std::size_t j = iy(s.lo); j < iy(s.hi); ++j) vblock[j * (nx + 1) + ix(s.at)] = 1;
    }
    for (const Seg& s : hor) {
      for (std::size_t i = ix(s.lo); i < ix(s.hi); ++i) hblock[iy(s.at) * nx + i] = 1;
    }
    UnionFind uf(nx * ny);
    for (std::size_t j = 0; j < ny; ++j) {
      for (std::size_t i = 0; i < nx; ++i) {
        if (i + 1 < nx && !vblock[j * (nx + 1) + i + 1]) uf.unite(cell(i, j), cell(i + 1, j));
        if (j + 1 < ny && !hblock[(j + 1) * nx + i]) uf.unite(cell(i, j), cell(i, j + 1));
      }
    }
    // Boundary contacts: the points of the sides between their crossings.
    std::vector<std::uint32_t> vertex(nx * ny, UINT32_MAX);  // per class root
    const auto contact = [&](std::uint32_t c, std::uint32_t v) {
      std::uint32_t& slot = vertex[uf.find(c)];
      if (slot != UINT32_MAX && slot != v) return false;
      slot = v;
      return true;
    };
    // The point of side s between its crossings at `twice_mid` (twice a coordinate ×4): the
    // number of crossings before it along the side from fv[s].
    const auto gap = [&](int s, std::int64_t twice_mid) {
      const std::int64_t n = xs[s];
      std::int64_t k = 0;
      for (std::int64_t c = 0; c <= n; ++c) {
        const std::int64_t lev = 4 * c - 2 * n;
        k += (s == 0 || s == 1) ? 2 * lev < twice_mid : 2 * lev > twice_mid;
      }
      return edge_point(fv[static_cast<std::size_t>(s)], fv[static_cast<std::size_t>((s + 1) % 4)], k);
    };
    bool ok = true;
    for (std::size_t i = 0; i < nx && ok; ++i) {
      ok = contact(cell(i, 0), gap(0, gx[i] + gx[i + 1])) && contact(cell(i, ny - 1), gap(2, gx[i] + gx[i + 1]));
    }
    for (std::size_t j = 0; j < ny && ok; ++j) {
      ok = contact(cell(nx - 1, j), gap(1, gy[j] + gy[j + 1])) && contact(cell(0, j), gap(3, gy[j] + gy[j + 1]));
    }
    if (!ok) {
      out.reason = "no vertex of the layout touches two points of a side (" + m.face_label(f) + ")";
      return out;
    }
    // The sides' points at their parameters in (u, v).
    std::map<std::uint32_t, std::array<double, 2>> fixed;
    const auto side_param = [&](int s, std::int64_t k) {  // point k of side s from fv[s]
      const double p = static_cast<double>(k) / static_cast<double>(xs[s] + 1);
      switch (s) {
        case 0: return std::array<double, 2>{p, 0};
        case 1: return std::array<double, 2>{1, p};
        case 2: return std::array<double, 2>{1 - p, 1};
        default: return std::array<double, 2>{0, 1 - p};
      }
    };
    for (int s = 0; s < 4; ++s) {
      for (std::int64_t k = 0; k <= xs[s]; ++k)
        fixed[edge_point(fv[static_cast<std::size_t>(s)], fv[static_cast<std::size_t>((s + 1) % 4)], k)] = side_param(s, k);
    }
    // Inner points: classes without contact, at the mean of their cells' centres mapped to the
    // quad's (u, v) through the sides' uniform crossings.
    const std::uint32_t first_inner = static_cast<std::uint32_t>(o.mesh.points.size());
    std::vector<double> su(nx * ny, 0), sv(nx * ny, 0), cnt(nx * ny, 0);
    for (std::size_t j = 0; j < ny; ++j) {
      for (std::size_t i = 0; i < nx; ++i) {
        const std::uint32_t r = uf.find(cell(i, j));
        if (vertex[r] != UINT32_MAX && vertex[r] < first_inner) continue;
        su[r] += 0.125 * static_cast<double>(gx[i] + gx[i + 1]);  // level units
        sv[r] += 0.125 * static_cast<double>(gy[j] + gy[j + 1]);
        cnt[r] += 1;
      }
    }
    const auto param = [](double level, std::int64_t n) {
      return std::clamp((level + 0.5 * static_cast<double>(n + 1)) / static_cast<double>(n + 1), 0.0, 1.0);
    };
    std::vector<std::uint32_t> inner;  // class roots of inner points, in cell order
    std::vector<std::array<double, 2>> uv;
    for (std::size_t c = 0; c < nx * ny; ++c) {
      const std::uint32_t r = uf.find(static_cast<std::uint32_t>(c));
      if (vertex[r] != UINT32_MAX) continue;
      vertex[r] = static_cast<std::uint32_t>(o.mesh.points.size());
      const double X = su[r] / cnt[r], Y = sv[r] / cnt[r];
      const double ub = param(X, xs[0]), ut = param(X, xs[2]), vl = param(Y, xs[3]), vr = param(Y, xs[1]);
      double u = 0.5 * (ub + ut), v = 0.5 * (vl + vr);
      for (int it = 0; it < 4; ++it) {
        u = (1 - v) * ub + v * ut;
        v = (1 - u) * vl + u * vr;
      }
      inner.push_back(r);
      uv.push_back({u, v});
      o.mesh.points.push_back({0, 0, 0});
    }
    // Crossings: a refined quad each, corners SW, SE, NE, NW (the coarse face's orientation).
    std::vector<std::array<std::uint32_t, 4>> quads;
    for (const Seg& v : vert) {
      for (const Seg& h : hor) {
        if (!(v.lo < h.at && h.at < v.hi && h.lo < v.at && v.at < h.hi)) continue;
        const std::size_t i = ix(v.at), j = iy(h.at);
        quads.push_back({vertex[uf.find(cell(i - 1, j - 1))], vertex[uf.find(cell(i, j - 1))], vertex[uf.find(cell(i, j))],
                         vertex[uf.find(cell(i - 1, j))]});
      }
    }
    std::sort(quads.begin(), quads.end());  // deterministic whatever the segment order
    // Positions in (u, v): boundary points fixed, inner ones relaxed (mean of their
    // quad neighbours) where the face has caps, until no quad folds.
    const auto at = [&](std::uint32_t p) -> std::array<double, 2> {
      if (p >= first_inner) return uv[p - first_inner];
      return fixed.at(p);
    };
    const auto folds = [&]() {
      for (const auto& q : quads) {
        for (int k = 0; k < 4; ++k) {
          const auto a0 = at(q[static_cast<std::size_t>(k)]), a1 = at(q[static_cast<std::size_t>((k + 1) % 4)]),
                     a2 = at(q[static_cast<std::size_t>((k + 3) % 4)]);
          if ((a1[0] - a0[0]) * (a2[1] - a0[1]) - (a1[1] - a0[1]) * (a2[0] - a0[0]) <= 0.0) return true;
        }
      }
      return false;
    };
    if (caps > 0 && !inner.empty()) {
      ++out.relaxed_faces;
      std::vector<std::vector<std::uint32_t>> nbr(inner.size());
      for (const auto& q : quads) {
        for (int k = 0; k < 4; ++k) {
          const std::uint32_t p = q[static_cast<std::size_t>(k)], n = q[static_cast<std::size_t>((k + 1) % 4)];
          if (p >= first_inner) nbr[p - first_inner].push_back(n);
          if (n >= first_inner) nbr[n - first_inner].push_back(p);
        }
      }
      for (auto& nb : nbr) {
        std::sort(nb.begin(), nb.end());
        nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      }
      for (int sweep = 0; sweep < 400; ++sweep) {
        if (sweep >= 20 && sweep % 20 == 0 && !folds()) break;
        for (std::size_t p = 0; p < inner.size(); ++p) {
          std::array<double, 2> s{0, 0};
          for (std::uint32_t n : nbr[p]) {
            const auto c = at(n);
            s[0] += c[0], s[1] += c[1];
          }
          if (!nbr[p].empty()) uv[p] = {s[0] / static_cast<double>(nbr[p].size()), s[1] / static_cast<double>(nbr[p].size())};
        }
      }
    }
    if (folds()) {
      out.reason = "no refined quad folds in its coarse quad (" + m.face_label(f) + ")";
      return out;
    }
    const Vec3 p0 = m.points[fv[0]], p1 = m.points[fv[1]], p2 = m.points[fv[2]], p3 = m.points[fv[3]];
    for (std::size_t p = 0; p < inner.size(); ++p) {
      const double u = uv[p][0], v = uv[p][1];
      o.mesh.points[first_inner + p] = (1 - u) * (1 - v) * p0 + u * (1 - v) * p1 + u * v * p2 + (1 - u) * v * p3;
    }
    for (const auto& q : quads) {
      o.mesh.add_face(std::span<const std::uint32_t>(q.data(), 4), m.face_group[f], line_of(m, f));
      o.face_side.push_back(a.face_side[f]);
    }
    first_child[f + 1] = first_child[f] + static_cast<std::uint32_t>(quads.size());
  }
  detail::copy_regions(a, first_child, o);
  out.ok = true;
  return out;
}

std::string check_assembly_refinement(const Assembly& coarse, const Assembly& refined, const std::vector<EdgeKey>& edges,
                                      const std::vector<std::int64_t>& x) {
  std::vector<EdgeKey> redges;
  for (std::size_t f = 0; f < refined.mesh.num_faces(); ++f) {
    const auto fv = refined.mesh.face(f);
    if (fv.size() != 4) return "the refinement is all quads";
    for (std::size_t i = 0; i < 4; ++i) redges.push_back(key(fv[i], fv[(i + 1) % 4]));
  }
  std::sort(redges.begin(), redges.end());
  redges.erase(std::unique(redges.begin(), redges.end()), redges.end());
  std::vector<std::vector<std::uint32_t>> nbr(refined.mesh.points.size());
  for (const EdgeKey& r : redges) nbr[r.first].push_back(r.second), nbr[r.second].push_back(r.first);
  const auto has = [&](std::uint32_t u, std::uint32_t v) { return std::binary_search(redges.begin(), redges.end(), key(u, v)); };
  // Each coarse edge: the path from its first end through x_e new points at its uniform
  // parameters (where the layout puts them) to its second end.
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const Vec3 p = coarse.mesh.points[edges[e].first], q = coarse.mesh.points[edges[e].second];
    std::uint32_t prev = edges[e].first;
    for (std::int64_t j = 1; j <= x[e]; ++j) {
      const double s = static_cast<double>(j) / static_cast<double>(x[e] + 1);
      const Vec3 want = (1 - s) * p + s * q;
      std::uint32_t next = UINT32_MAX;
      for (std::uint32_t w : nbr[prev]) {
        if (w >= coarse.mesh.points.size() && norm(refined.mesh.points[w] - want) <= 1e-9 * norm(q - p)) next = w;
      }
      if (next == UINT32_MAX) return "every coarse edge is split into x_e + 1 refined edges";
      prev = next;
    }
    if (!has(prev, edges[e].second)) return "every coarse edge is split into x_e + 1 refined edges";
  }
  // Interfaces: a refined face in exactly the regions of its coarse face.
  std::vector<int> uses(refined.mesh.num_faces(), 0);
  for (const AssemblyRegion& r : refined.regions) {
    for (std::uint32_t f : r.faces) ++uses[f];
  }
  for (std::size_t f = 0; f < refined.mesh.num_faces(); ++f) {
    if (uses[f] != (refined.face_side[f][1] >= 0 ? 2 : 1)) return "every interface quad is one face of both its regions";
  }
  for (std::size_t r = 0; r < refined.regions.size(); ++r) {
    const std::string in = " (region '" + refined.regions[r].name + "')";
    RegionSurface s;
    try {
      s = region_surface(refined, r);
    } catch (const std::exception&) {
      return "every region is a closed manifold" + in;
    }
    const RegionSurface c = region_surface(coarse, r);
    if (!is_connected(s.mesh) || genus(s.mesh) != genus(c.mesh)) return "every region is connected, of its coarse genus" + in;
    if (s.mesh.num_faces() % 2 != 0) return "every region has an even number of quads" + in;
    if (find_non_simple(s.mesh)) return "every region is simple (Lemma 3)" + in;
    if (genus(s.mesh) == 0 && find_3connectivity_violation(s.mesh)) return "every region is 3-connected (Lemma 3)" + in;
    if (compute_chords(s.mesh).self_intersecting() != 0) return "every chord of every region is simple (Lemma 4)" + in;
  }
  return {};
}

double assembly_fit(const Assembly& a, const DensityField& field) {
  std::map<EdgeKey, int> group;
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto fv = a.mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) group.emplace(key(fv[i], fv[(i + 1) % fv.size()]), a.mesh.face_group[f]);
  }
  double sum = 0;
  for (const auto& [e, g] : group) {
    const Vec3 p = a.mesh.points[e.first], q = a.mesh.points[e.second];
    sum += std::abs(std::log(norm(q - p) / field.size_at(0.5 * (p + q), g)));
  }
  return group.empty() ? 0.0 : sum / static_cast<double>(group.size());
}

AssemblyRefineResult refine_assembly(const Assembly& a, const DensityField& field, const AssemblyRefineOptions& options) {
  AssemblyRefineResult r;
  auto t0 = Clock::now();
  const PolyMesh& m = a.mesh;
  const std::size_t nf = m.num_faces();
  for (std::size_t f = 0; f < nf; ++f) {
    if (m.face(f).size() != 4) throw std::invalid_argument("refine_assembly: face " + std::to_string(f) + " is not a quad");
  }
  const Edges t = edges_of(m);
  const std::size_t ne = t.edges.size();
  r.edges = t.edges;
  r.stats.coarse_quads = nf;
  r.stats.edges = ne;
  for (std::size_t e = 0; e < ne; ++e) {
    std::vector<std::uint32_t> fs = t.faces[e];
    std::sort(fs.begin(), fs.end());
    if (std::adjacent_find(fs.begin(), fs.end()) != fs.end()) {
      r.reason = "no quad has two sides on one edge";
      return r;
    }
  }
  // Wanted points s_e - 1, the class parities, the half targets.
  std::vector<double> seg(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    seg[e] = segments_wanted(a, t.edges[e], t.faces[e], field);
    if (!std::isfinite(seg[e])) {
      r.reason = "the density field is finite on every edge";
      return r;
    }
  }
  const ChordClasses classes = chord_classes(a);
  r.stats.classes = classes.count;
  std::vector<int> parity(classes.count, 0);
  if (options.class_parity) {
    // Per class, the parity whose best segment count per edge (2y + 1 + p, y >= 0) deviates less
    // in Σ |log|: odd counts for p = 0, even ones for p = 1.
    std::vector<std::array<double, 2>> dev(classes.count, {0, 0});
    for (std::size_t e = 0; e < ne; ++e) {
      const std::uint32_t c = classes.of(t.edges[e].first, t.edges[e].second);
      const double s = std::max(seg[e], 1e-9);
      for (int p = 0; p < 2; ++p) {
        const double y = std::max(0.0, std::round((s - 1 - p) / 2));
        double best = INFINITY;
        for (double yy : {y - 1, y, y + 1}) {
          if (yy >= 0) best = std::min(best, std::abs(std::log((2 * yy + 1 + p) / s)));
        }
        dev[c][static_cast<std::size_t>(p)] += best;
      }
    }
    for (std::uint32_t c = 0; c < classes.count; ++c) {
      parity[c] = dev[c][1] < dev[c][0] ? 1 : 0;
      r.stats.odd_classes += static_cast<std::size_t>(parity[c]);
    }
  }
  std::vector<int> p_of(ne);
  std::vector<std::int64_t> lower(ne, 0), upper(ne);
  std::vector<std::vector<matching::CostPoint>> cost(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    p_of[e] = parity[classes.of(t.edges[e].first, t.edges[e].second)];
    const double tau = (seg[e] - 1 - p_of[e]) / 2;
    upper[e] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(options.upper_factor * (std::max(tau, 0.0) + 1))));
    // One unit of y is two segments: relative to the wanted segments as refine_model.cpp's weight.
    const std::int64_t w =
        std::max<std::int64_t>(1, std::llround(2.0 * static_cast<double>(options.cost_weight) / std::max(seg[e], 1.0)));
    cost[e] = half_cost(tau, lower[e], upper[e], w);
  }
  // Branching edges first: their best half count, then GF(2) parity flips over the patches.
  std::vector<std::int64_t> y(ne, 0);
  std::vector<char> fixed(ne, 0);
  UnionFind patch(nf);
  std::vector<std::uint32_t> branching;
  for (std::size_t e = 0; e < ne; ++e) {
    if (t.faces[e].size() == 2) {
      patch.unite(t.faces[e][0], t.faces[e][1]);
      continue;
    }
    branching.push_back(static_cast<std::uint32_t>(e));
    fixed[e] = 1;
    std::int64_t best = lower[e];
    for (std::int64_t v = lower[e]; v <= upper[e]; ++v) {
      if (cost_at(cost[e], v) < cost_at(cost[e], best)) best = v;
    }
    y[e] = best;
  }
  r.stats.branching_edges = branching.size();
  std::vector<std::uint32_t> patch_of(nf, UINT32_MAX);
  std::size_t patches = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t root = patch.find(static_cast<std::uint32_t>(f));
    if (patch_of[root] == UINT32_MAX) patch_of[root] = static_cast<std::uint32_t>(patches++);
    patch_of[f] = patch_of[root];
  }
  r.stats.patches = patches;
  if (!branching.empty() && options.branching_parity) {
    const std::size_t words = (branching.size() + 63) / 64;
    std::vector<std::vector<std::uint64_t>> rows(patches, std::vector<std::uint64_t>(words, 0));
    std::vector<char> rhs(patches, 0);
    for (std::size_t b = 0; b < branching.size(); ++b) {
      for (std::uint32_t f : t.faces[branching[b]]) {
        rows[patch_of[f]][b / 64] ^= std::uint64_t{1} << (b % 64);
        if (y[branching[b]] % 2) rhs[patch_of[f]] ^= 1;
      }
    }
    std::vector<char> flip;
    if (!detail::solve_gf2(std::move(rows), std::move(rhs), branching.size(), flip)) {
      r.reason = "the GF(2) system for the branching edges' half counts has a solution";
      return r;
    }
    for (std::size_t b = 0; b < branching.size(); ++b) {
      if (!flip[b]) continue;
      const std::uint32_t e = branching[b];
      const bool down = y[e] - 1 >= lower[e] && (y[e] + 1 > upper[e] || cost_at(cost[e], y[e] - 1) <= cost_at(cost[e], y[e] + 1));
      if (!down) upper[e] = std::max(upper[e], y[e] + 1);
      y[e] += down ? -1 : 1;
      ++r.stats.branching_flipped;
    }
  }
  // The half-density b-matching: a node per face, a dual edge per non-branching edge, a loop per
  // face; b(v) = Σ upper of its dual edges plus its branching half counts, made even, minus those.
  matching::Problem p;
  p.num_nodes = static_cast<std::uint32_t>(nf);
  p.b.assign(nf, 0);
  std::vector<std::int64_t> fixed_sum(nf, 0);
  std::vector<std::uint32_t> dual_edge;  // assembly edge of each matching edge
  for (std::size_t e = 0; e < ne; ++e) {
    if (fixed[e]) {
      for (std::uint32_t f : t.faces[e]) fixed_sum[f] += y[e];
      continue;
    }
    matching::Edge me;
    me.u = t.faces[e][0];
    me.v = t.faces[e][1];
    me.lower = lower[e];
    me.upper = upper[e];
    me.cost = cost[e];
    p.b[me.u] += me.upper;
    p.b[me.v] += me.upper;
    p.edges.push_back(std::move(me));
    dual_edge.push_back(static_cast<std::uint32_t>(e));
  }
  for (std::size_t f = 0; f < nf; ++f) {
    std::int64_t& b = p.b[f];
    if ((b + fixed_sum[f]) % 2) ++b;
    matching::Edge loop;
    loop.u = loop.v = static_cast<std::uint32_t>(f);
    loop.upper = b / 2 + 1;
    p.edges.push_back(std::move(loop));
  }
  r.stats.seconds_model = since(t0);
  t0 = Clock::now();
  const matching::Solution sol = matching::solve_bmatching(p);
  r.stats.seconds_matching = since(t0);
  if (sol.status != matching::Status::Optimal) {
    r.reason = "the half-density b-matching is feasible (" + sol.infeasibility_reason + ")";
    return r;
  }
  r.stats.matching_cost = sol.cost;
  for (std::size_t k = 0; k < dual_edge.size(); ++k) y[dual_edge[k]] = sol.x[k];
  r.points.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) r.points[e] = 2 * y[e] + p_of[e];
  r.stats.min_points = ne ? *std::min_element(r.points.begin(), r.points.end()) : 0;
  r.stats.max_points = ne ? *std::max_element(r.points.begin(), r.points.end()) : 0;
  double estimate = 0;  // before any allocation: a size of 1e-300 asks for 1e300 points
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t k = m.face_start[f];
    const auto n = [&](std::size_t i) { return static_cast<double>(r.points[t.side_edge[k + i]]); };
    estimate += (std::max(n(0), n(2)) + 1) * (std::max(n(1), n(3)) + 1);
  }
  if (!(estimate <= options.max_quads)) {
    r.reason = fmt_quads(estimate, options.max_quads);
    return r;
  }
  t0 = Clock::now();
  AssemblyLayout lay = layout_assembly(a, r.edges, r.points, options.caps_near_side);
  r.stats.seconds_layout = since(t0);
  r.stats.caps = lay.caps;
  r.stats.relaxed_faces = lay.relaxed_faces;
  if (!lay.ok) {
    r.reason = lay.reason;
    return r;
  }
  if (options.check) {
    t0 = Clock::now();
    r.reason = check_assembly_refinement(a, lay.assembly, r.edges, r.points);
    r.stats.seconds_checks = since(t0);
    if (!r.reason.empty()) return r;
  }
  r.assembly = std::move(lay.assembly);
  r.stats.quads = r.assembly.mesh.num_faces();
  r.ok = true;
  return r;
}

}  // namespace hexcycle::surface
