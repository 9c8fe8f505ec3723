#include "surface/sparsify.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/errors.h"
#include "core/topology.h"
#include "surface/project.h"
#include "surface/tri_surface.h"

namespace hexcycle::surface {

namespace {

using detail::angle_at;
using detail::area;
using detail::to_poly;
using detail::Tri;
using detail::triangulate;
using detail::TriSurface;

enum class VertexKind : std::uint8_t { flat, crease, corner };

class Sparsifier {
 public:
  Sparsifier(TriSurface& s, const SparsifyOptions& o)
      : s_(s),
        o_(o),
        approx_(static_cast<bool>(o.target_size)),
        cos_plane_(std::cos(o.plane_angle_deg * std::numbers::pi / 180)),
        cos_sharp_(std::cos(o.sharp_angle_deg * std::numbers::pi / 180)),
        cos_bend_(std::cos(o.max_bend_deg * std::numbers::pi / 180)),
        min_angle_(o.min_angle_deg * std::numbers::pi / 180) {
    if (!approx_) return;
    s_.track = true;
    s_.under.resize(s_.tris.size());
    // Feature lines of the approximation, fixed on the input: sharp edges and group boundaries.
    feat_.resize(s_.p.size());
    for (std::uint32_t t = 0; t < s_.tris.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = s_.tris[t][k], b = s_.tris[t][(k + 1) % 3];
        const std::uint32_t t2 = s_.triangle_with(b, a);
        if (t2 == UINT32_MAX) throw std::logic_error("sparsify: edge without two triangles");
        const bool sharp = s_.group[t] != s_.group[t2] ||
                           dot(normalized(s_.area_vector(s_.tris[t])), normalized(s_.area_vector(s_.tris[t2]))) < cos_sharp_;
        if (sharp) feat_[a].push_back(b);
      }
    }
    for (auto& f : feat_) std::sort(f.begin(), f.end());
    // Regions: triangles connected across non-feature edges, numbered in order of their first triangle.
    s_.patch.assign(s_.tris.size(), UINT32_MAX);
    std::uint32_t regions = 0;
    for (std::uint32_t t0 = 0; t0 < s_.tris.size(); ++t0) {
      if (s_.patch[t0] != UINT32_MAX) continue;
      std::vector<std::uint32_t> stack{t0};
      s_.patch[t0] = regions;
      while (!stack.empty()) {
        const std::uint32_t t = stack.back();
        stack.pop_back();
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = s_.tris[t][k], b = s_.tris[t][(k + 1) % 3];
          if (tracked_feature(a, b)) continue;
          const std::uint32_t t2 = s_.triangle_with(b, a);
          if (s_.patch[t2] == UINT32_MAX) {
            s_.patch[t2] = regions;
            stack.push_back(t2);
          }
        }
      }
      ++regions;
    }
  }

  bool approximating() const { return approx_; }

  bool tracked_feature(std::uint32_t u, std::uint32_t w) const { return std::binary_search(feat_[u].begin(), feat_[u].end(), w); }
  std::size_t approximated() const { return approximated_; }
  const std::vector<std::uint32_t>& features_at(std::uint32_t u) const { return feat_[u]; }

  bool same_plane(std::uint32_t t1, std::uint32_t t2) const {
    if (s_.group[t1] != s_.group[t2]) return false;
    return dot(normalized(s_.area_vector(s_.tris[t1])), normalized(s_.area_vector(s_.tris[t2]))) >= cos_plane_;
  }

  bool is_feature(std::uint32_t u, std::uint32_t w) const {
    const std::uint32_t t1 = s_.triangle_with(u, w), t2 = s_.triangle_with(w, u);
    if (t1 == UINT32_MAX || t2 == UINT32_MAX) throw std::logic_error("sparsify: edge without two triangles");
    return !same_plane(t1, t2);
  }

  // The kind of u and, for a crease, its two feature neighbours.
  VertexKind classify(std::uint32_t u, std::uint32_t* a, std::uint32_t* b) const {
    std::vector<std::uint32_t> features;
    for (std::uint32_t w : s_.neighbours(u)) {
      if (is_feature(u, w)) features.push_back(w);
    }
    if (features.empty()) return VertexKind::flat;
    if (features.size() != 2) return VertexKind::corner;
    *a = features[0];
    *b = features[1];
    const Vec3 d1 = normalized(s_.p[u] - s_.p[*a]), d2 = normalized(s_.p[*b] - s_.p[u]);
    return dot(d1, d2) >= cos_plane_ ? VertexKind::crease : VertexKind::corner;
  }

  // With approximation: the kind of u by its tracked feature edges (a crease when exactly two,
  // turning by less than the sharp angle), and whether removing it keeps the surface exactly
  // (classify() finds the same kind and, for a crease, the same two neighbours).
  VertexKind classify_tracked(std::uint32_t u, std::uint32_t* a, std::uint32_t* b, bool* exact) const {
    std::uint32_t ea = 0, eb = 0;
    const VertexKind ek = classify(u, &ea, &eb);
    const std::vector<std::uint32_t>& f = feat_[u];
    VertexKind tk = VertexKind::corner;
    if (f.empty()) {
      tk = VertexKind::flat;
    } else if (f.size() == 2) {
      *a = f[0];
      *b = f[1];
      const Vec3 d1 = normalized(s_.p[u] - s_.p[*a]), d2 = normalized(s_.p[*b] - s_.p[u]);
      tk = dot(d1, d2) >= cos_sharp_ ? VertexKind::crease : VertexKind::corner;
    }
    *exact = ek == tk && (tk != VertexKind::crease || std::minmax(ea, eb) == std::minmax(*a, *b));
    return tk;
  }

  // The neighbours of u in counter-clockwise order seen from outside (triangle (u, x, y) gives
  // x before y), starting at the smallest. O(d log d).
  std::vector<std::uint32_t> link(std::uint32_t u) const {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> next;
    for (std::uint32_t t : s_.at[u]) next.push_back(TriSurface::after(s_.tris[t], u));
    std::sort(next.begin(), next.end());
    std::vector<std::uint32_t> ring;
    std::uint32_t w = next.front().first;
    for (std::size_t step = 0; step < next.size(); ++step) {
      ring.push_back(w);
      const auto it = std::lower_bound(next.begin(), next.end(), std::make_pair(w, std::uint32_t{0}));
      if (it == next.end() || it->first != w) throw std::logic_error("sparsify: the link of a vertex is not a cycle");
      w = it->second;
    }
    if (w != ring.front()) throw std::logic_error("sparsify: the link of a vertex is not one cycle");
    return ring;
  }

  // Removes u and fills its hole (flat: the whole link; crease: the two sides of the new feature
  // edge a-b) with the triangulation of largest smallest angle, when that angle is at least
  // min(min_angle, the smallest angle around u). Returns whether u was removed.
  bool try_remove(std::uint32_t u) {
    if (s_.vertices_alive <= 4) return false;
    std::uint32_t a = 0, b = 0;
    bool exact = true;
    const VertexKind kind = approx_ ? classify_tracked(u, &a, &b, &exact) : classify(u, &a, &b);
    if (kind == VertexKind::corner || (exact_only_ && !exact)) return false;
    const std::vector<std::uint32_t> ring = link(u);
    if (ring.size() > kMaxHole) return false;
    std::vector<std::vector<std::uint32_t>> holes;
    if (kind == VertexKind::flat) {
      holes.push_back(ring);
    } else {
      const std::vector<std::uint32_t> na = s_.neighbours(a);
      if (std::binary_search(na.begin(), na.end(), b)) return false;  // a-b would be a second edge
      const auto ia = static_cast<std::size_t>(std::find(ring.begin(), ring.end(), a) - ring.begin());
      const auto ib = static_cast<std::size_t>(std::find(ring.begin(), ring.end(), b) - ring.begin());
      for (const auto& [from, to] : {std::pair{ia, ib}, std::pair{ib, ia}}) {
        std::vector<std::uint32_t> h;
        for (std::size_t i = from;; i = (i + 1) % ring.size()) {
          h.push_back(ring[i]);
          if (i == to) break;
        }
        holes.push_back(h);
      }
    }
    double old_min = std::numbers::pi;
    for (std::uint32_t t : s_.at[u]) old_min = std::min(old_min, s_.min_angle(s_.tris[t]));
    const double bound = std::min(min_angle_, old_min) - 1e-12;
    struct Fill {
      std::vector<Tri> tris;
      int group;
      std::uint32_t patch;
    };
    std::vector<Fill> fills;
    for (const std::vector<std::uint32_t>& h : holes) {
      // The triangles of u over this hole give its plane and group.
      Vec3 normal;
      int group = 0;
      std::uint32_t patch = 0;
      for (std::uint32_t t : s_.at[u]) {
        const auto [x, y] = TriSurface::after(s_.tris[t], u);
        const auto pos = std::find(h.begin(), h.end(), x);
        if (pos == h.end() || pos + 1 == h.end() || *(pos + 1) != y) continue;
        normal += s_.area_vector(s_.tris[t]);
        group = s_.group[t];
        if (approx_) patch = s_.patch[t];
      }
      std::vector<Tri> tris;
      if (fill(h, normalized(normal), &tris) < bound) return false;
      fills.push_back({std::move(tris), group, patch});
    }
    // With approximation: where each removed vertex goes (its nearest new triangle), and for a
    // removal that moves the surface, the tolerance, edge length and bend checks.
    std::vector<std::pair<std::uint32_t, std::size_t>> moved;  // (vertex, index into the new triangles)
    if (approx_) {
      std::vector<std::pair<Tri, int>> all;
      for (const Fill& fl : fills) {
        for (const Tri& t : fl.tris) all.emplace_back(t, fl.group);
      }
      std::vector<std::uint32_t> pts{u};
      for (std::uint32_t t : s_.at[u]) pts.insert(pts.end(), s_.under[t].begin(), s_.under[t].end());
      for (std::uint32_t v : pts) {
        std::size_t best = 0;
        double d = 1e300;
        for (std::size_t i = 0; i < all.size(); ++i) {
          const double di = s_.distance(v, all[i].first);
          if (di < d) d = di, best = i;
        }
        if (!exact && d > o_.tolerance * o_.target_size(s_.p[v], all[best].second)) return false;
        moved.emplace_back(v, best);
      }
      if (!exact && !approximation_ok(u, kind, a, b, all)) return false;
    }
    for (std::uint32_t t : std::vector<std::uint32_t>(s_.at[u])) {
      s_.alive[t] = 0;
      if (approx_) s_.under[t].clear();
      for (std::uint32_t w : s_.tris[t]) {
        if (w != u) s_.detach(w, t);
      }
    }
    s_.at[u].clear();
    std::vector<std::uint32_t> added;
    for (const Fill& fl : fills) {
      for (const Tri& t : fl.tris) added.push_back(s_.add(t, fl.group, fl.patch));
    }
    for (const auto& [v, i] : moved) s_.under[added[i]].push_back(v);
    if (approx_ && kind == VertexKind::crease) {  // u-a, u-b become the feature edge a-b
      for (std::uint32_t w : {a, b}) {
        auto& f = feat_[w];
        f.erase(std::find(f.begin(), f.end(), u));
        f.insert(std::lower_bound(f.begin(), f.end(), w == a ? b : a), w == a ? b : a);
      }
    }
    if (approx_) feat_[u].clear();
    if (!exact) ++approximated_;
    s_.vertex_alive[u] = 0;
    --s_.vertices_alive;
    return true;
  }

  // The checks of an approximating removal of u (see sparsify.h) on the new triangles `all`:
  // a crease vertex within the tolerance of a-b, new edges no longer than max_edge × the target
  // size, and no new non-feature edge bending by more than max_bend against its neighbour.
  bool approximation_ok(std::uint32_t u, VertexKind kind, std::uint32_t a, std::uint32_t b,
                        const std::vector<std::pair<Tri, int>>& all) const {
    if (kind == VertexKind::crease) {
      const double d = norm(closest_point_on_segment(s_.p[u], s_.p[a], s_.p[b]) - s_.p[u]);
      if (d > o_.tolerance * std::min(o_.target_size(s_.p[u], all.front().second), o_.target_size(s_.p[u], all.back().second))) {
        return false;
      }
    }
    const auto new_feature = [&](std::uint32_t x, std::uint32_t y) {
      return kind == VertexKind::crease && std::minmax(x, y) == std::minmax(a, b);
    };
    for (const auto& [t, group] : all) {
      const Vec3 n = normalized(s_.area_vector(t));
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t x = t[k], y = t[(k + 1) % 3];
        // An edge that exists is a side of the hole: the triangle across it lies outside (u's
        // own triangles run x -> y like the fill). A new edge has another new triangle across.
        const std::uint32_t outside = s_.triangle_with(y, x);
        const bool existing = outside != UINT32_MAX;
        if (!existing && norm(s_.p[y] - s_.p[x]) > o_.max_edge * o_.target_size((s_.p[x] + s_.p[y]) * 0.5, group)) return false;
        if (new_feature(x, y) || (existing && tracked_feature(x, y))) continue;
        Vec3 m;
        bool found = existing;
        if (existing) m = normalized(s_.area_vector(s_.tris[outside]));
        for (std::size_t i = 0; i < all.size() && !found; ++i) {
          const Tri& t2 = all[i].first;
          for (int j = 0; j < 3 && !found; ++j) {
            if (t2[j] == y && t2[(j + 1) % 3] == x) m = normalized(s_.area_vector(t2)), found = true;
          }
        }
        if (!found || dot(n, m) < cos_bend_) return false;
      }
    }
    return true;
  }

  // Removal rounds, each followed by flips, until one removes nothing (at most max_rounds).
  void rounds(SparsifyStats* stats) {
    for (int round = 0; round < o_.max_rounds; ++round) {
      const std::size_t c = remove_round();
      stats->removed += c;
      stats->flips += flip_rounds(50);
      ++stats->rounds;
      if (c == 0) break;
    }
  }

  // The greedy rounds stall where every single removal leaves a triangle below the angle bound
  // but a few removals and flips together do not: a face whose corners alone would triangulate
  // above the bound is reached only through thinner triangles (docs/method.md, "Sparsification").
  // So the rounds run again, removing only without moving the surface, with half the bound and
  // then with the bound (a detour). Then, while some triangle below the bound has one of the
  // detour's removed vertices in its plane and inside its circumcircle, the one nearest the
  // circumcentre of the thinnest such triangle is put back (Delaunay-style; a 2 × 0.6 face needs
  // its long sides' midpoints back), and flips follow. The detour is kept when it ends with fewer
  // vertices and no triangle below 0.9 × the bound unless the stalled result had one as thin at
  // one of its corners (an input's thin triangles stay thin, the detour spreads none); otherwise
  // the stalled result stays.
  void detour(SparsifyStats* stats) {
    const double bound = min_angle_;
    // Per vertex, the smallest angle of the stalled result's triangles at it.
    std::vector<double> stalled_min(s_.p.size(), std::numbers::pi);
    for (std::uint32_t t = 0; t < s_.tris.size(); ++t) {
      if (!s_.alive[t]) continue;
      for (std::uint32_t v : s_.tris[t]) stalled_min[v] = std::min(stalled_min[v], s_.min_angle(s_.tris[t]));
    }
    // A triangle below the bound is allowed down to 0.9 × the bound, and below that where the
    // stalled result had one as thin at one of its corners.
    const auto thin_allowed = [&] {
      for (std::uint32_t t = 0; t < s_.tris.size(); ++t) {
        if (!s_.alive[t]) continue;
        const double a = s_.min_angle(s_.tris[t]);
        const Tri& x = s_.tris[t];
        if (a < 0.9 * bound && std::min({stalled_min[x[0]], stalled_min[x[1]], stalled_min[x[2]]}) > a + 1e-9) return false;
      }
      return true;
    };
    const std::size_t alive = s_.vertices_alive;
    const std::vector<char> stalled_alive = s_.vertex_alive;
    const SparsifyStats before = *stats;
    double extent = 0;
    for (std::uint32_t v = 0; v < s_.p.size(); ++v) extent = std::max(extent, norm(s_.p[v] - s_.p[0]));
    const double eps = 1e-9 * std::max(extent, 1e-300);
    Saved saved = save();
    set_exact_only(true);
    set_min_angle_deg(o_.min_angle_deg / 2);
    rounds(stats);
    set_min_angle_deg(o_.min_angle_deg);
    rounds(stats);
    set_exact_only(false);
    for (std::size_t repairs = 0; s_.vertices_alive < alive && repairs < alive; ++repairs) {
      std::vector<std::pair<double, std::uint32_t>> thin;
      for (std::uint32_t t = 0; t < s_.tris.size(); ++t) {
        if (!s_.alive[t]) continue;
        const double a = s_.min_angle(s_.tris[t]);
        if (a < bound) thin.emplace_back(a, t);
      }
      std::sort(thin.begin(), thin.end());
      bool put_back = false;
      for (std::size_t k = 0; k < thin.size() && !put_back; ++k) {
        for (std::uint32_t v : put_back_candidates(thin[k].second, stalled_alive, eps)) {
          if ((put_back = insert(v, eps))) break;
        }
      }
      if (!put_back) break;
      --stats->removed;
      ++stats->put_back;
      stats->flips += flip_rounds(50);
    }
    if (s_.vertices_alive >= alive || !thin_allowed()) {
      restore(std::move(saved));
      *stats = before;
      return;
    }
    stats->detour_removed = alive - s_.vertices_alive;
  }

  // The removed vertices in the plane of triangle t (within eps) and inside its circumcircle,
  // nearest its circumcentre first. O(n log n).
  std::vector<std::uint32_t> put_back_candidates(std::uint32_t t, const std::vector<char>& was_alive, double eps) const {
    const Tri& x = s_.tris[t];
    const Vec3 a = s_.p[x[0]], ab = s_.p[x[1]] - a, ac = s_.p[x[2]] - a, n = cross(ab, ac);
    const Vec3 centre = a + (cross(n, ab) * dot(ac, ac) + cross(ac, n) * dot(ab, ab)) * (0.5 / dot(n, n));
    const double unit = 1 / norm(n), radius = norm(centre - a) - eps;
    std::vector<std::pair<double, std::uint32_t>> near;
    for (std::uint32_t v = 0; v < s_.p.size(); ++v) {
      if (!was_alive[v] || s_.vertex_alive[v] || std::abs(dot(s_.p[v] - a, n) * unit) > eps) continue;
      const double dv = norm(s_.p[v] - centre);
      if (dv < radius) near.emplace_back(dv, v);
    }
    std::sort(near.begin(), near.end());
    std::vector<std::uint32_t> out;
    for (const auto& [d, v] : near) out.push_back(v);
    return out;
  }

  // One pass over the vertices, those with the shortest edge first. Returns the removals.
  std::size_t remove_round() {
    std::vector<std::pair<double, std::uint32_t>> cand;
    for (std::uint32_t u = 0; u < s_.p.size(); ++u) {
      if (!s_.vertex_alive[u]) continue;
      double shortest = 1e300;
      for (std::uint32_t w : s_.neighbours(u)) shortest = std::min(shortest, norm(s_.p[u] - s_.p[w]));
      cand.emplace_back(shortest, u);
    }
    std::sort(cand.begin(), cand.end());
    std::size_t done = 0;
    for (const auto& [len, u] : cand) {
      if (s_.vertex_alive[u] && try_remove(u)) ++done;
    }
    return done;
  }

  // Puts the removed vertex v back where it lies on the surface: inside a triangle (split in
  // three) or on an edge (its two triangles split in two each, a feature edge into two). Only
  // for a vertex removed without moving the surface, so that it lies on it. Returns false when
  // no triangle holds v within `eps`.
  bool insert(std::uint32_t v, double eps) {
    std::uint32_t best = UINT32_MAX;
    double d = eps;
    for (std::uint32_t t = 0; t < s_.tris.size(); ++t) {
      if (!s_.alive[t]) continue;
      const double dt = s_.distance(v, s_.tris[t]);
      if (dt <= d) d = dt, best = t;
    }
    if (best == UINT32_MAX) return false;
    const Tri x = s_.tris[best];
    // The side of x that v lies on, if any: the one whose segment is within eps of v.
    int side = -1;
    for (int k = 0; k < 3; ++k) {
      if (norm(closest_point_on_segment(s_.p[v], s_.p[x[k]], s_.p[x[(k + 1) % 3]]) - s_.p[v]) <= eps) side = k;
    }
    std::vector<std::pair<std::uint32_t, Tri>> split;  // (old triangle, a new triangle in it, with v)
    if (side < 0) {
      for (int k = 0; k < 3; ++k) split.push_back({best, {x[k], x[(k + 1) % 3], v}});
    } else {
      const std::uint32_t a = x[side], b = x[(side + 1) % 3];
      const std::uint32_t other = s_.triangle_with(b, a);
      if (other == UINT32_MAX) throw std::logic_error("sparsify: edge without two triangles");
      const Tri& y = s_.tris[other];
      const std::uint32_t c = x[(side + 2) % 3];
      std::uint32_t e = y[0];
      for (std::uint32_t w : y) {
        if (w != a && w != b) e = w;
      }
      split = {{best, {c, a, v}}, {best, {b, c, v}}, {other, {e, b, v}}, {other, {a, e, v}}};
      if (approx_ && tracked_feature(a, b)) {
        for (auto [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
          auto& f = feat_[p];
          f.erase(std::find(f.begin(), f.end(), q));
          f.insert(std::lower_bound(f.begin(), f.end(), v), v);
          feat_[v].insert(std::lower_bound(feat_[v].begin(), feat_[v].end(), p), p);
        }
      }
    }
    std::vector<std::uint32_t> old, pts;
    for (const auto& [t, tri] : split) {
      if (old.empty() || old.back() != t) old.push_back(t);
    }
    std::vector<std::uint32_t> added;
    for (const auto& [t, tri] : split) {
      added.push_back(s_.add({tri[0], tri[1], tri[2]}, s_.group[t], approx_ ? s_.patch[t] : 0));
    }
    for (std::uint32_t t : old) {
      s_.alive[t] = 0;
      for (std::uint32_t w : s_.tris[t]) s_.detach(w, t);
      if (approx_) {
        pts.insert(pts.end(), s_.under[t].begin(), s_.under[t].end());
        s_.under[t].clear();
      }
    }
    if (approx_) {  // v is a mesh vertex again; the others go to the nearest new triangle
      // Every removed vertex is kept under exactly one triangle, its nearest: for v, which lies
      // on them, one of the split triangles. Only if not, look everywhere.
      const auto kept = std::remove(pts.begin(), pts.end(), v);
      const bool found = kept != pts.end();
      pts.erase(kept, pts.end());
      if (!found) {
        for (std::uint32_t t = 0; t < s_.tris.size(); ++t) {
          auto& u = s_.under[t];
          u.erase(std::remove(u.begin(), u.end(), v), u.end());
        }
      }
      hand_over(pts, added);
    }
    s_.vertex_alive[v] = 1;
    ++s_.vertices_alive;
    return true;
  }

  // Hands each removed point in pts to the nearest of the triangles `to` (the first on a tie),
  // whose `under` keeps it. O(|pts| · |to|).
  void hand_over(const std::vector<std::uint32_t>& pts, const std::vector<std::uint32_t>& to) {
    for (std::uint32_t w : pts) {
      std::uint32_t near = to.front();
      double d = s_.distance(w, s_.tris[near]);
      for (std::size_t i = 1; i < to.size(); ++i) {
        const double di = s_.distance(w, s_.tris[to[i]]);
        if (di < d) d = di, near = to[i];
      }
      s_.under[near].push_back(w);
    }
  }

  // Delaunay flips of edges inside a plane until none applies (at most `passes` passes).
  std::size_t flip_rounds(int passes) {
    std::size_t total = 0;
    for (int pass = 0; pass < passes; ++pass) {
      std::size_t flips = 0;
      for (std::uint32_t t = 0; t < s_.tris.size(); ++t) {
        for (int k = 0; k < 3 && s_.alive[t]; ++k) {
          if (try_flip(t, k)) {
            ++flips;
            break;
          }
        }
      }
      total += flips;
      if (flips == 0) break;
    }
    return total;
  }

 private:
  static constexpr std::size_t kMaxHole = 24;  // larger holes are left for later rounds

  // What a detour has to give back when it does not pay.
  struct Saved {
    TriSurface surface;
    std::vector<std::vector<std::uint32_t>> features;
    std::size_t approximated;
  };
  Saved save() const { return {s_, feat_, approximated_}; }
  void restore(Saved&& saved) {
    s_ = std::move(saved.surface);
    feat_ = std::move(saved.features);
    approximated_ = saved.approximated;
  }
  void set_min_angle_deg(double deg) { min_angle_ = deg * std::numbers::pi / 180; }
  void set_exact_only(bool on) { exact_only_ = on; }

  // The triangulation of the polygon h (counter-clockwise about `normal`, its closing side
  // h.back() -> h.front() included) that maximises the smallest angle: dynamic programming over
  // sub-polygons h[i..j], each triangle positively oriented in the plane, empty of the other
  // polygon points, its new sides crossing no polygon side and not already mesh edges. Returns
  // the smallest angle (-1 when no triangulation exists) and the triangles. O(k⁴).
  double fill(const std::vector<std::uint32_t>& h, const Vec3& normal, std::vector<Tri>* out) const {
    const std::size_t k = h.size();
    if (k < 3) return -1;
    const Vec3 axis = std::abs(normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 e1 = normalized(cross(normal, axis)), e2 = cross(normal, e1);
    std::vector<std::array<double, 2>> q(k);
    double scale = 0;
    for (std::size_t i = 0; i < k; ++i) {
      const Vec3 d = s_.p[h[i]] - s_.p[h[0]];
      q[i] = {dot(d, e1), dot(d, e2)};
      scale = std::max(scale, dot(d, d));
    }
    const auto orient = [&](std::size_t i, std::size_t j, std::size_t m) {
      return (q[j][0] - q[i][0]) * (q[m][1] - q[i][1]) - (q[j][1] - q[i][1]) * (q[m][0] - q[i][0]);
    };
    const double eps = 1e-12 * scale;
    std::vector<std::vector<std::uint32_t>> nbr(k);
    for (std::size_t i = 0; i < k; ++i) nbr[i] = s_.neighbours(h[i]);
    // A new side i-j: not a mesh edge, crossing no polygon side.
    const auto side_ok = [&](std::size_t i, std::size_t j) {
      if (j == i + 1 || (i == 0 && j == k - 1)) return true;
      if (std::binary_search(nbr[i].begin(), nbr[i].end(), h[j])) return false;
      for (std::size_t p = 0; p < k; ++p) {
        const std::size_t r = (p + 1) % k;
        if (p == i || p == j || r == i || r == j) continue;
        const double o1 = orient(i, j, p), o2 = orient(i, j, r), o3 = orient(p, r, i), o4 = orient(p, r, j);
        if (((o1 > -eps && o2 < eps) || (o1 < eps && o2 > -eps)) && ((o3 > -eps && o4 < eps) || (o3 < eps && o4 > -eps))) {
          return false;
        }
      }
      return true;
    };
    const auto triangle_ok = [&](std::size_t i, std::size_t m, std::size_t j) {
      if (orient(i, m, j) <= eps) return false;
      for (std::size_t p = 0; p < k; ++p) {
        if (p == i || p == m || p == j) continue;
        if (orient(i, m, p) > -eps && orient(m, j, p) > -eps && orient(j, i, p) > -eps) return false;
      }
      return true;
    };
    std::vector<double> best(k * k, -1);
    std::vector<std::size_t> split(k * k, 0);
    std::vector<char> ok(k * k, 0);
    for (std::size_t i = 0; i < k; ++i) {
      for (std::size_t j = i + 1; j < k; ++j) ok[i * k + j] = side_ok(i, j) ? 1 : 0;
    }
    for (std::size_t i = 0; i + 1 < k; ++i) best[i * k + i + 1] = std::numbers::pi;
    for (std::size_t len = 2; len < k; ++len) {
      for (std::size_t i = 0; i + len < k; ++i) {
        const std::size_t j = i + len;
        if (!ok[i * k + j]) continue;
        for (std::size_t m = i + 1; m < j; ++m) {
          const double v = std::min(best[i * k + m], best[m * k + j]);
          if (v <= best[i * k + j] || !triangle_ok(i, m, j)) continue;
          const double a = std::min(v, s_.min_angle({h[i], h[m], h[j]}));
          if (a > best[i * k + j]) {
            best[i * k + j] = a;
            split[i * k + j] = m;
          }
        }
      }
    }
    const double result = best[k - 1];
    if (result < 0) return -1;
    std::vector<std::pair<std::size_t, std::size_t>> stack{{0, k - 1}};
    while (!stack.empty()) {
      const auto [i, j] = stack.back();
      stack.pop_back();
      if (j < i + 2) continue;
      const std::size_t m = split[i * k + j];
      out->push_back({h[i], h[m], h[j]});
      stack.emplace_back(i, m);
      stack.emplace_back(m, j);
    }
    return result;
  }

  // Flips the edge a -> b of triangle t = (a, b, c) with its twin triangle (b, a, d) into
  // (c, a, d), (d, b, c) when both lie in one plane and the angles at c and d sum above π.
  bool try_flip(std::uint32_t t, int k) {
    const Tri x = s_.tris[t];
    const std::uint32_t a = x[k], b = x[(k + 1) % 3], c = x[(k + 2) % 3];
    const std::uint32_t t2 = s_.triangle_with(b, a);
    if (t2 == UINT32_MAX) throw std::logic_error("sparsify: edge without two triangles");
    const Tri& y = s_.tris[t2];
    std::uint32_t d = y[0];
    for (std::uint32_t w : y) {
      if (w != a && w != b) d = w;
    }
    if (!same_plane(t, t2)) return false;
    if (approx_ && tracked_feature(a, b)) return false;
    if (s_.at[a].size() <= 3 || s_.at[b].size() <= 3) return false;
    const double sum = angle_at(s_.p[c], s_.p[a], s_.p[b]) + angle_at(s_.p[d], s_.p[a], s_.p[b]);
    if (sum <= std::numbers::pi + 1e-9) return false;
    const std::vector<std::uint32_t> nc = s_.neighbours(c);
    if (std::binary_search(nc.begin(), nc.end(), d)) return false;
    const Tri n1{c, a, d}, n2{d, b, c};
    const Vec3 n_old = normalized(s_.area_vector(x));
    for (const Tri& n : {n1, n2}) {
      const Vec3 an = s_.area_vector(n);
      if (norm(an) <= 1e-12 * norm(s_.area_vector(x))) return false;
      if (dot(normalized(an), n_old) < cos_plane_) return false;
    }
    s_.tris[t] = n1;
    s_.tris[t2] = n2;
    s_.detach(b, t);
    s_.at[d].push_back(t);
    s_.detach(a, t2);
    s_.at[c].push_back(t2);
    if (approx_) {  // the removed vertices under the two go to the nearer new one
      std::vector<std::uint32_t> pts = std::move(s_.under[t]);
      pts.insert(pts.end(), s_.under[t2].begin(), s_.under[t2].end());
      s_.under[t].clear();
      s_.under[t2].clear();
      hand_over(pts, {t, t2});
    }
    return true;
  }

  TriSurface& s_;
  const SparsifyOptions& o_;
  bool approx_;
  double cos_plane_, cos_sharp_, cos_bend_;
  double min_angle_;
  std::vector<std::vector<std::uint32_t>> feat_;  // approximation: sorted feature neighbours of each vertex
  bool exact_only_ = false;                       // only removals that keep the surface
  std::size_t approximated_ = 0;
};

}  // namespace

SparsifyResult sparsify(const SurfaceMesh& input, const SparsifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!is_connected(input)) throw MeshingError(options.name, Stage::sparsify, "the surface is not connected");
  SparsifyResult r;
  r.stats.input_vertices = input.num_vertices();
  r.stats.input_faces = input.num_faces();
  TriSurface s = triangulate(input);
  r.stats.triangles_before = s.tris.size();
  const double area0 = area(s), volume0 = signed_volume(to_poly(s));
  Sparsifier sp(s, options);
  if (sp.approximating()) {
    r.input_triangles = to_poly(s);
    r.input_patch = s.patch;
    for (std::uint32_t u = 0; u < s.p.size(); ++u) {
      for (std::uint32_t w : sp.features_at(u)) {
        if (u < w) r.input_features.push_back({s.p[u], s.p[w]});
      }
    }
  }
  r.stats.flips += sp.flip_rounds(50);
  sp.rounds(&r.stats);
  sp.detour(&r.stats);

  detail::CheckedMesh out =
      detail::checked_mesh(s, "sparsify",
                           sp.approximating() ? [&sp](std::uint32_t u, std::uint32_t w) { return sp.tracked_feature(u, w); }
                                              : std::function<bool(std::uint32_t, std::uint32_t)>(),
                           input.euler_characteristic());
  r.mesh = std::move(out.mesh);
  if (sp.approximating()) {
    // Output edges on feature lines (tracked from the input's feature edges, before any removal).
    r.face_patch = std::move(out.face_patch);
    r.feature_edge = std::move(out.feature_edge);
    r.stats.approximated = sp.approximated();
    for (std::size_t t = 0; t < s.tris.size(); ++t) {
      if (!s.alive[t]) continue;
      for (std::uint32_t v : s.under[t]) r.stats.max_deviation = std::max(r.stats.max_deviation, s.distance(v, s.tris[t]));
    }
  }
  const double min_angle = out.min_angle;
  r.stats.vertices = r.mesh.num_vertices();
  r.stats.triangles = r.mesh.num_faces();
  r.stats.min_angle_deg = min_angle * 180 / std::numbers::pi;
  r.stats.area_change = area0 > 0 ? std::abs(area(s) - area0) / area0 : 0;
  r.stats.volume_change = volume0 != 0 ? std::abs(signed_volume(out.poly) - volume0) / std::abs(volume0) : 0;
  r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexcycle::surface
