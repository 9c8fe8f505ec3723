#include "surface/remesh.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/topology.h"
#include "surface/project.h"
#include "surface/tri_surface.h"

namespace hexcycle::surface {

namespace {

using detail::angle_at;
using detail::Tri;
using detail::TriSurface;

enum class Kind : std::uint8_t { free, line, corner };

// Largest turn of a triangle's normal an operation may make (against the triangle it replaces).
constexpr double kMaxTurnDeg = 60;

double min_angle(const std::array<Vec3, 3>& q) { return detail::min_angle(q[0], q[1], q[2]); }

Vec3 normal(const std::array<Vec3, 3>& q) { return normalized(cross(q[1] - q[0], q[2] - q[0])); }

class Remesher {
 public:
  Remesher(const SparsifyResult& sr, const std::function<double(const Vec3&, int)>& target, const RemeshOptions& o)
      : o_(o), target_(target), proj_(sr.input_triangles, sr.input_patch, sr.input_features) {
    const SurfaceMesh& m = sr.mesh;
    s_.track = true;
    for (VertexId v : m.vertices()) s_.p.push_back(m.position(v));
    s_.at.resize(s_.p.size());
    for (FaceId f : m.faces()) {
      const std::vector<VertexId> vs = m.face_vertices(f);
      s_.add({vs[0].idx(), vs[1].idx(), vs[2].idx()}, m.group(f), sr.face_patch[f.idx()]);
    }
    s_.vertex_alive.assign(s_.p.size(), 1);
    s_.vertices_alive = s_.p.size();
    fn_.resize(s_.p.size());
    for (EdgeId e : m.edges()) {
      if (!sr.feature_edge[e.idx()]) continue;
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const std::uint32_t a = m.from(h).idx(), b = m.to(h).idx();
      fn_[a].push_back(b);
      fn_[b].push_back(a);
    }
    const double cos_corner = std::cos(o_.corner_angle_deg * std::numbers::pi / 180);
    for (std::uint32_t v = 0; v < s_.p.size(); ++v) {
      std::sort(fn_[v].begin(), fn_[v].end());
      Kind k = fn_[v].empty() ? Kind::free : Kind::corner;
      if (fn_[v].size() == 2) {
        const Vec3 d1 = normalized(s_.p[v] - s_.p[fn_[v][0]]), d2 = normalized(s_.p[fn_[v][1]] - s_.p[v]);
        if (dot(d1, d2) >= cos_corner) k = Kind::line;
      }
      kind_.push_back(k);
      if (k == Kind::corner) ++corners_;
    }
    cos_turn_ = std::cos(kMaxTurnDeg * std::numbers::pi / 180);
    min_angle_ = o_.min_angle_deg * std::numbers::pi / 180;
  }

  void run(RemeshStats* st) {
    for (int r = 0; r < o_.rounds; ++r) {
      st->splits += split_long();
      st->collapses += collapse_short();
      st->flips += flip_degrees();
      st->flips += flip_delaunay(4);
      st->moves += smooth();
    }
    for (int r = 0; r < 2; ++r) {
      st->moves += smooth();
      st->flips += flip_delaunay(4);
    }
    if (o_.repair_angle_deg > 0) st->repairs = repair_angles(o_.repair_angle_deg * std::numbers::pi / 180);
  }

  std::size_t corners() const { return corners_; }
  const TriSurface& surface() const { return s_; }
  bool feature(std::uint32_t a, std::uint32_t b) const { return std::binary_search(fn_[a].begin(), fn_[a].end(), b); }
  const Projector& projector() const { return proj_; }

 private:
  // The edge length aimed at on edge a-b (the smaller target of its two triangles' groups).
  double aim(std::uint32_t a, std::uint32_t b) const {
    const Vec3 mid = (s_.p[a] + s_.p[b]) * 0.5;
    double l = target_(mid, s_.group[s_.triangle_with(a, b)]);
    const std::uint32_t t2 = s_.triangle_with(b, a);
    if (t2 != UINT32_MAX) l = std::min(l, target_(mid, s_.group[t2]));
    return o_.length * l;
  }

  // Alive edges a < b, each once (from the triangle in which it runs a -> b).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges() const {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> e;
    for (std::size_t t = 0; t < s_.tris.size(); ++t) {
      if (!s_.alive[t]) continue;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = s_.tris[t][k], b = s_.tris[t][(k + 1) % 3];
        if (a < b) e.emplace_back(a, b);
      }
    }
    return e;
  }

  std::uint32_t opposite(std::uint32_t t, std::uint32_t a, std::uint32_t b) const {
    for (std::uint32_t v : s_.tris[t]) {
      if (v != a && v != b) return v;
    }
    throw std::logic_error("remesh: a triangle repeats a vertex");
  }

  void kill(std::uint32_t t) {
    s_.alive[t] = 0;
    for (std::uint32_t v : s_.tris[t]) s_.detach(v, t);
  }

  std::uint32_t region(std::uint32_t v) const { return s_.patch[s_.at[v].front()]; }

  // Whether triangle q may replace one with normal n0 and smallest angle a0.
  bool acceptable(const std::array<Vec3, 3>& q, const Vec3& n0, double a0) const {
    if (norm(cross(q[1] - q[0], q[2] - q[0])) <= 0) return false;
    return dot(normal(q), n0) >= cos_turn_ && min_angle(q) >= std::min(min_angle_, a0);
  }

  // Whether triangle q (in region reg, group g) stays within the tolerance of the input there:
  // its centre and its sides' midpoints. Corners are on the input already.
  bool near_input(const std::array<Vec3, 3>& q, std::uint32_t reg, int g) const {
    const Vec3 c = (q[0] + q[1] + q[2]) / 3.0;
    const double tol = o_.tolerance * target_(c, g);
    for (const Vec3& x : {c, (q[0] + q[1]) * 0.5, (q[1] + q[2]) * 0.5, (q[2] + q[0]) * 0.5}) {
      if (norm(proj_.nearest(x, false, reg).first - x) > tol) return false;
    }
    return true;
  }

  // Whether a feature edge x-y stays within the tolerance of the input's feature lines.
  bool near_line(const Vec3& x, const Vec3& y, int g) const {
    const Vec3 m = (x + y) * 0.5;
    return norm(proj_.nearest(m, true).first - m) <= o_.tolerance * target_(m, g);
  }

  std::array<Vec3, 3> corners_of(const Tri& t) const { return {s_.p[t[0]], s_.p[t[1]], s_.p[t[2]]}; }

  // The point of the input nearest to q (on the feature lines, or on region `reg`'s triangles),
  // when it is within `reach`.
  std::optional<Vec3> onto_input(const Vec3& q, bool on_line, std::uint32_t reg, double reach) const {
    const Vec3 x = proj_.nearest(q, on_line, on_line ? Projector::kAnyRegion : reg).first;
    if (norm(x - q) > reach) return std::nullopt;
    return x;
  }

  std::size_t split_long() {
    std::vector<std::tuple<double, std::uint32_t, std::uint32_t>> todo;
    for (const auto& [a, b] : edges()) {
      const double len = norm(s_.p[b] - s_.p[a]);
      if (len > 4.0 / 3.0 * aim(a, b)) todo.emplace_back(-len, a, b);
    }
    std::sort(todo.begin(), todo.end());
    std::size_t n = 0;
    for (const auto& [neg, a, b] : todo) n += split(a, b) ? 1 : 0;
    return n;
  }

  bool split(std::uint32_t a, std::uint32_t b) {
    const std::uint32_t t1 = s_.triangle_with(a, b), t2 = s_.triangle_with(b, a);
    if (t1 == UINT32_MAX || t2 == UINT32_MAX) return false;  // gone since the list was made
    const std::uint32_t c = opposite(t1, a, b), d = opposite(t2, a, b);
    const bool feat = feature(a, b);
    const Vec3 mid = (s_.p[a] + s_.p[b]) * 0.5;
    const std::optional<Vec3> x = onto_input(mid, feat, s_.patch[t1], 0.5 * norm(s_.p[b] - s_.p[a]));
    if (!x) return false;
    const Vec3 n1 = normal(corners_of(s_.tris[t1])), n2 = normal(corners_of(s_.tris[t2]));
    const double a1 = s_.min_angle(s_.tris[t1]), a2 = s_.min_angle(s_.tris[t2]);
    const Vec3 &pa = s_.p[a], &pb = s_.p[b], &pc = s_.p[c], &pd = s_.p[d];
    if (!acceptable({pa, *x, pc}, n1, a1) || !acceptable({*x, pb, pc}, n1, a1) || !acceptable({pb, *x, pd}, n2, a2) ||
        !acceptable({*x, pa, pd}, n2, a2)) {
      return false;
    }
    const auto m = static_cast<std::uint32_t>(s_.p.size());
    s_.p.push_back(*x);
    s_.at.emplace_back();
    s_.vertex_alive.push_back(1);
    ++s_.vertices_alive;
    fn_.emplace_back();
    kind_.push_back(feat ? Kind::line : Kind::free);
    const int g1 = s_.group[t1], g2 = s_.group[t2];
    const std::uint32_t r1 = s_.patch[t1], r2 = s_.patch[t2];
    kill(t1);
    kill(t2);
    s_.add({a, m, c}, g1, r1);
    s_.add({m, b, c}, g1, r1);
    s_.add({b, m, d}, g2, r2);
    s_.add({m, a, d}, g2, r2);
    if (feat) {
      replace_feature(a, b, m);
      replace_feature(b, a, m);
      fn_[m] = {std::min(a, b), std::max(a, b)};
    }
    return true;
  }

  // In u's feature neighbours, `from` becomes `to`.
  void replace_feature(std::uint32_t u, std::uint32_t from, std::uint32_t to) {
    auto& f = fn_[u];
    f.erase(std::find(f.begin(), f.end(), from));
    f.insert(std::lower_bound(f.begin(), f.end(), to), to);
  }

  std::size_t collapse_short() {
    std::vector<std::tuple<double, std::uint32_t, std::uint32_t>> todo;
    for (const auto& [a, b] : edges()) {
      const double len = norm(s_.p[b] - s_.p[a]);
      if (len < 0.8 * aim(a, b)) todo.emplace_back(len, a, b);
    }
    std::sort(todo.begin(), todo.end());
    std::size_t n = 0;
    for (const auto& [len, a, b] : todo) {
      if (!s_.vertex_alive[a] || !s_.vertex_alive[b] || s_.triangle_with(a, b) == UINT32_MAX) continue;
      // The vertex of the lower kind goes (a free one before one on a line).
      const bool b_first = kind_[b] < kind_[a] || (kind_[b] == kind_[a] && b > a);
      if (b_first ? (collapse(b, a) || collapse(a, b)) : (collapse(a, b) || collapse(b, a))) ++n;
    }
    return n;
  }

  // Removes b, merging it into a (see remesh.h). Returns whether it was done.
  bool collapse(std::uint32_t b, std::uint32_t a) {
    if (s_.vertices_alive <= 4 || kind_[b] == Kind::corner) return false;
    const bool feat = feature(a, b);
    if (kind_[b] == Kind::line && !feat) return false;
    const std::uint32_t t1 = s_.triangle_with(a, b), t2 = s_.triangle_with(b, a);
    const std::uint32_t c = opposite(t1, a, b), d = opposite(t2, a, b);
    const std::vector<std::uint32_t> na = s_.neighbours(a), nb = s_.neighbours(b);
    std::vector<std::uint32_t> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    if (common.size() != 2 || !(std::minmax(c, d) == std::minmax(common[0], common[1]))) return false;
    if (s_.at[c].size() <= 3 || s_.at[d].size() <= 3) return false;  // degree = triangles around
    std::uint32_t e = UINT32_MAX;                                    // b's other feature neighbour
    if (kind_[b] == Kind::line) {
      e = fn_[b][0] == a ? fn_[b][1] : fn_[b][0];
      if (std::binary_search(na.begin(), na.end(), e)) return false;
    }
    // Where a goes: the midpoint of two free or two line vertices (back on the input), else a stays.
    Vec3 to = s_.p[a];
    if (kind_[a] == kind_[b]) {
      const std::optional<Vec3> x =
          onto_input((s_.p[a] + s_.p[b]) * 0.5, kind_[a] == Kind::line, region(a), 0.5 * norm(s_.p[b] - s_.p[a]));
      if (!x) return false;
      to = *x;
    }
    for (std::uint32_t x : nb) {
      if (x != a && norm(s_.p[x] - to) > 4.0 / 3.0 * aim(b, x)) return false;
    }
    for (const std::uint32_t v : {a, b}) {
      for (std::uint32_t t : s_.at[v]) {
        if (t == t1 || t == t2) continue;
        std::array<Vec3, 3> q = corners_of(s_.tris[t]);
        for (int k = 0; k < 3; ++k) {
          if (s_.tris[t][k] == a || s_.tris[t][k] == b) q[k] = to;
        }
        if (!acceptable(q, normal(corners_of(s_.tris[t])), s_.min_angle(s_.tris[t])) ||
            !near_input(q, s_.patch[t], s_.group[t])) {
          return false;
        }
      }
    }
    if (e != UINT32_MAX && !near_line(to, s_.p[e], s_.group[t1])) return false;
    if (kind_[a] == Kind::line && to != s_.p[a]) {
      for (std::uint32_t w : fn_[a]) {
        if (w != b && !near_line(to, s_.p[w], s_.group[t1])) return false;
      }
    }
    kill(t1);
    kill(t2);
    const std::vector<std::uint32_t> moving = s_.at[b];
    for (std::uint32_t t : moving) {
      for (std::uint32_t& v : s_.tris[t]) {
        if (v == b) v = a;
      }
      s_.at[a].push_back(t);
    }
    s_.at[b].clear();
    s_.p[a] = to;
    s_.vertex_alive[b] = 0;
    --s_.vertices_alive;
    if (e != UINT32_MAX) {
      replace_feature(a, b, e);
      replace_feature(e, b, a);
    }
    fn_[b].clear();
    return true;
  }

  int aimed_degree(std::uint32_t v) const {
    if (kind_[v] == Kind::free) return 6;
    if (kind_[v] == Kind::line) return 4;
    return -1;  // a corner: its degree counts as it is
  }

  std::size_t flip_degrees() {
    std::size_t n = 0;
    for (const auto& [a, b] : edges()) n += flip(a, b) ? 1 : 0;
    return n;
  }

  // Delaunay flips: an edge whose opposite angles sum to more than pi is flipped (with the same
  // checks), until none is or `max_sweeps` sweeps.
  std::size_t flip_delaunay(int max_sweeps) {
    std::size_t n = 0;
    for (int sweep = 0; sweep < max_sweeps; ++sweep) {
      std::size_t k = 0;
      for (const auto& [a, b] : edges()) k += flip(a, b, true) ? 1 : 0;
      n += k;
      if (k == 0) break;
    }
    return n;
  }

  // Flips a-b (see flip_degrees and flip_delaunay).
  bool flip(std::uint32_t a, std::uint32_t b, bool delaunay = false) {
    if (feature(a, b)) return false;
    const std::uint32_t t1 = s_.triangle_with(a, b), t2 = s_.triangle_with(b, a);
    if (t1 == UINT32_MAX || t2 == UINT32_MAX) return false;
    const std::uint32_t c = opposite(t1, a, b), d = opposite(t2, a, b);
    if (c == d || s_.triangle_with(c, d) != UINT32_MAX || s_.triangle_with(d, c) != UINT32_MAX) return false;
    if (s_.at[a].size() <= 3 || s_.at[b].size() <= 3) return false;  // degree = triangles around
    if (delaunay) {
      if (angle_at(s_.p[c], s_.p[a], s_.p[b]) + angle_at(s_.p[d], s_.p[a], s_.p[b]) <= std::numbers::pi + 1e-9) return false;
    } else {
      // The distance of the four degrees from those aimed at must drop (a corner's does not count).
      const std::array<std::uint32_t, 4> v{a, b, c, d};
      const std::array<int, 4> change{-1, -1, 1, 1};
      int before = 0, after = 0;
      for (int k = 0; k < 4; ++k) {
        const int deg = static_cast<int>(s_.at[v[k]].size()), aimed = aimed_degree(v[k]);
        if (aimed < 0) continue;
        before += std::abs(deg - aimed);
        after += std::abs(deg + change[k] - aimed);
      }
      if (after >= before) return false;
    }
    const Vec3 n0 = normalized(normal(corners_of(s_.tris[t1])) + normal(corners_of(s_.tris[t2])));
    const double a0 = std::min(s_.min_angle(s_.tris[t1]), s_.min_angle(s_.tris[t2]));
    const std::array<Vec3, 3> q1{s_.p[a], s_.p[d], s_.p[c]}, q2{s_.p[d], s_.p[b], s_.p[c]};
    if (!acceptable(q1, n0, a0) || !acceptable(q2, n0, a0) || dot(normal(q1), normal(q2)) < cos_turn_ ||
        !near_input(q1, s_.patch[t1], s_.group[t1]) || !near_input(q2, s_.patch[t1], s_.group[t1])) {
      return false;
    }
    const int g = s_.group[t1];
    const std::uint32_t r = s_.patch[t1];
    kill(t1);
    kill(t2);
    s_.add({a, d, c}, g, r);
    s_.add({d, b, c}, g, r);
    return true;
  }

  std::size_t smooth() {
    std::size_t n = 0;
    for (std::uint32_t v = 0; v < s_.p.size(); ++v) {
      if (s_.vertex_alive[v] && kind_[v] != Kind::corner) n += move(v) ? 1 : 0;
    }
    return n;
  }

  // Vertices of triangles with an angle below `bound` moved (a full, half or quarter step towards
  // their neighbours' mean) when that raises the smallest angle around them; at most 3 sweeps.
  std::size_t repair_angles(double bound) {
    std::size_t n = 0;
    for (int sweep = 0; sweep < 3; ++sweep) {
      std::vector<std::uint32_t> todo;
      for (std::size_t t = 0; t < s_.tris.size(); ++t) {
        if (!s_.alive[t] || s_.min_angle(s_.tris[t]) >= bound) continue;
        for (std::uint32_t v : s_.tris[t]) {
          if (kind_[v] != Kind::corner) todo.push_back(v);
        }
      }
      std::sort(todo.begin(), todo.end());
      todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
      std::size_t k = 0;
      for (std::uint32_t v : todo) {
        for (double lambda : {1.0, 0.5, 0.25}) {
          if (move(v, lambda, true)) {
            ++k;
            break;
          }
        }
      }
      n += k;
      if (k == 0) break;
    }
    return n;
  }

  // Moves v by `lambda` of the way to the mean of its neighbours (a line vertex: of its two
  // feature neighbours), in its tangent plane, and back onto the input; with `raise`, only when
  // the smallest angle around v grows.
  bool move(std::uint32_t v, double lambda = 0.5, bool raise = false) {
    const Vec3 p = s_.p[v];
    Vec3 mean, n;
    double shortest = std::numeric_limits<double>::infinity();
    const std::vector<std::uint32_t> nb = kind_[v] == Kind::line ? fn_[v] : s_.neighbours(v);
    for (std::uint32_t w : nb) {
      mean += s_.p[w];
      shortest = std::min(shortest, norm(s_.p[w] - p));
    }
    mean = mean / static_cast<double>(nb.size());
    for (std::uint32_t t : s_.at[v]) n += s_.area_vector(s_.tris[t]);
    n = normalized(n);
    Vec3 step = (mean - p) * lambda;
    if (kind_[v] == Kind::free) step = step - n * dot(step, n);
    const std::optional<Vec3> x = onto_input(p + step, kind_[v] == Kind::line, region(v), 0.5 * shortest);
    if (!x || norm(*x - p) < 1e-12 * shortest) return false;
    double before = std::numbers::pi, after = std::numbers::pi;
    for (std::uint32_t t : s_.at[v]) {
      std::array<Vec3, 3> q = corners_of(s_.tris[t]);
      for (int k = 0; k < 3; ++k) {
        if (s_.tris[t][k] == v) q[k] = *x;
      }
      if (!acceptable(q, normal(corners_of(s_.tris[t])), s_.min_angle(s_.tris[t])) || !near_input(q, s_.patch[t], s_.group[t])) {
        return false;
      }
      before = std::min(before, s_.min_angle(s_.tris[t]));
      after = std::min(after, min_angle(q));
    }
    if (raise && !(after > before + 1e-12)) return false;
    if (kind_[v] == Kind::line) {
      for (std::uint32_t w : fn_[v]) {
        if (!near_line(*x, s_.p[w], s_.group[s_.at[v].front()])) return false;
      }
    }
    s_.p[v] = *x;
    return true;
  }

  const RemeshOptions& o_;
  const std::function<double(const Vec3&, int)>& target_;
  Projector proj_;
  TriSurface s_;
  std::vector<std::vector<std::uint32_t>> fn_;  // sorted feature neighbours of each vertex
  std::vector<Kind> kind_;
  std::size_t corners_ = 0;
  double cos_turn_ = 0, min_angle_ = 0;
};

}  // namespace

RemeshStats remesh_sparse(SparsifyResult& sparse, const std::function<double(const Vec3& p, int group)>& target_size,
                          const RemeshOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (sparse.input_triangles.num_faces() == 0 || sparse.face_patch.size() != sparse.mesh.num_faces() ||
      sparse.feature_edge.size() != sparse.mesh.num_edges()) {
    throw MeshingError(options.name, Stage::remesh, "the sparse triangles carry no input data (an exact sparsification)");
  }
  if (!(options.length > 0)) throw MeshingError(options.name, Stage::remesh, "the edge length must be positive");
  if (options.rounds < 0) throw MeshingError(options.name, Stage::remesh, "the number of rounds must not be negative");
  RemeshStats st;
  st.vertices_before = sparse.mesh.num_vertices();
  st.triangles_before = sparse.mesh.num_faces();
  Remesher rm(sparse, target_size, options);
  rm.run(&st);

  detail::CheckedMesh out =
      detail::checked_mesh(rm.surface(), "remesh", [&rm](std::uint32_t u, std::uint32_t w) { return rm.feature(u, w); },
                           sparse.mesh.euler_characteristic());
  const SurfaceMesh& mesh = out.mesh;
  const std::vector<char>& feature = out.feature_edge;
  // Every vertex on the input, and both ends of a feature edge on its feature lines (to rounding
  // relative to the model's size).
  std::vector<char> on_line(mesh.num_vertices(), 0);
  for (EdgeId e : mesh.edges()) {
    if (!feature[e.idx()]) continue;
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    on_line[mesh.from(h).idx()] = on_line[mesh.to(h).idx()] = 1;
  }
  double extent = 0;
  for (VertexId v : mesh.vertices()) extent = std::max(extent, norm(mesh.position(v) - mesh.position(VertexId(0))));
  const double eps = 1e-9 * std::max(extent, 1e-300);
  const Projector& proj = rm.projector();
  for (VertexId v : mesh.vertices()) {
    const Vec3& p = mesh.position(v);
    const double off = norm(proj.nearest(p, false).first - p);
    st.max_off_input = std::max(st.max_off_input, off);
    if (off > eps) throw std::logic_error("remesh: output guarantee 'every vertex lies on the input' broken");
    if (on_line[v.idx()] && norm(proj.nearest(p, true).first - p) > eps) {
      throw std::logic_error("remesh: output guarantee 'feature edges end on the input's feature lines' broken");
    }
  }
  st.corners = rm.corners();
  st.min_angle_deg = out.min_angle * 180 / std::numbers::pi;
  sparse.mesh = std::move(out.mesh);
  sparse.face_patch = std::move(out.face_patch);
  sparse.feature_edge = std::move(out.feature_edge);
  st.vertices = sparse.mesh.num_vertices();
  st.triangles = sparse.mesh.num_faces();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace hexcycle::surface
