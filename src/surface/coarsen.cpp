#include "surface/coarsen.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "core/union_find.h"
#include "surface/quad_soup.h"

namespace hexcycle::surface {

namespace {

using detail::BuiltSoup;
using detail::QuadSoup;
using Pair = std::pair<std::uint32_t, std::uint32_t>;

Pair sorted_pair(std::uint32_t a, std::uint32_t b) { return a < b ? Pair{a, b} : Pair{b, a}; }

enum class Kind { free, line, corner };

class Coarsener {
 public:
  Coarsener(const SurfaceMesh& coarse, const CoarseOnInput& where, const SparsifyResult& sparse, const DensityField& field,
            const CoarsenOptions& o)
      : o_(o), field_(field), projector_(sparse.input_triangles, sparse.input_patch, sparse.input_features) {
    for (VertexId v : coarse.vertices()) s_.pos.push_back(coarse.position(v));
    fixed_.assign(where.fixed.begin(), where.fixed.end());
    for (FaceId f : coarse.faces()) {
      const std::vector<VertexId> vs = coarse.face_vertices(f);
      s_.quads.push_back({vs[0].idx(), vs[1].idx(), vs[2].idx(), vs[3].idx()});
      s_.group.push_back(coarse.group(f));
      s_.region.push_back(where.face_region[f.idx()]);
    }
    for (EdgeId e : coarse.edges()) {
      if (!where.feature_edge[e.idx()]) continue;
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      feature_.insert(sorted_pair(coarse.from(h).idx(), coarse.to(h).idx()));
    }
  }

  CoarsenResult run() {
    CoarsenResult r;
    CoarsenStats& st = r.stats;
    BuiltSoup b = detail::build_soup(s_);
    double fit = predicted_fit(b.mesh, field_);
    ChordSet cs = compute_chords(b.mesh);  // of b.mesh, kept from the check of each collapse taken
    st.quads_before = b.mesh.num_faces();
    st.chords_before = cs.chords.size();
    st.fit_before = fit;
    std::set<std::vector<Pair>> refused;  // chords (by their rungs' stable ids) refused since their rungs last moved
    const std::size_t max_trials = std::min(
        o_.max_trials, static_cast<std::size_t>(o_.max_work / static_cast<double>(std::max<std::size_t>(1, st.quads_before))));
    while (st.trials < max_trials) {
      std::vector<std::pair<double, std::size_t>> candidates;
      for (std::size_t i = 0; i < cs.chords.size(); ++i) {
        double log_sum = 0;
        for (HalfedgeId h : cs.chords[i].crossed) log_sum += std::log(ratio(b.mesh, h));
        const double mean = log_sum / static_cast<double>(cs.chords[i].crossed.size());
        if (mean < std::log(o_.max_ratio)) candidates.emplace_back(mean, i);
      }
      std::sort(candidates.begin(), candidates.end());
      bool taken = false;
      ChordSet next;
      for (const auto& [score, i] : candidates) {
        std::vector<Pair> key;
        for (HalfedgeId h : cs.chords[i].crossed)
          key.push_back(sorted_pair(b.stable[b.mesh.from(h).idx()], b.stable[b.mesh.to(h).idx()]));
        std::sort(key.begin(), key.end());
        if (refused.count(key)) continue;
        if (st.trials >= max_trials) break;
        ++st.trials;
        std::vector<std::uint32_t> touched;
        if (try_collapse(b, cs.chords[i], &fit, &touched, &next, &st)) {
          ++st.collapses;
          taken = true;
          const std::set<std::uint32_t> near(touched.begin(), touched.end());
          for (auto it = refused.begin(); it != refused.end();) {
            const bool moved =
                std::any_of(it->begin(), it->end(), [&](const Pair& p) { return near.count(p.first) || near.count(p.second); });
            it = moved ? refused.erase(it) : std::next(it);
          }
          break;
        }
        refused.insert(key);
      }
      if (!taken) break;
      cs = std::move(next);
    }
    // The output's guarantees.
    const SurfaceMesh& m = b.mesh;
    if (!m.is_quad_mesh() || !is_connected(m) || genus(m) != 0) {
      throw std::logic_error("coarsen guarantee 'closed genus-0 quad mesh' broken on component '" + o_.name + "'");
    }
    if (find_non_simple(m)) throw std::logic_error("coarsen guarantee 'simple' broken on component '" + o_.name + "'");
    if (find_3connectivity_violation(m))
      throw std::logic_error("coarsen guarantee '3-connected' broken on component '" + o_.name + "'");
    if (cs.self_intersecting() > 0) {
      throw std::logic_error("coarsen guarantee 'every chord simple' broken on component '" + o_.name + "'");
    }
    if (predicted_fit(m, field_) > st.fit_before + 1e-12) {
      throw std::logic_error("coarsen guarantee 'predicted fit no worse' broken on component '" + o_.name + "'");
    }
    st.quads_after = m.num_faces();
    st.chords_after = cs.chords.size();
    st.fit_after = fit;
    for (FaceId f : m.faces()) {
      r.where.face_region.push_back(s_.region[f.idx()]);
      st.min_corner_sine = std::min(st.min_corner_sine, detail::quad_corner_sine(m, f, projector_, s_.region[f.idx()]));
    }
    for (EdgeId e : m.edges()) r.where.feature_edge.push_back(is_feature(b, SurfaceMesh::halfedge(e)) ? 1 : 0);
    for (VertexId v : m.vertices()) r.where.fixed.push_back(fixed_[b.stable[v.idx()]]);
    r.mesh = std::move(b.mesh);
    return r;
  }

 private:
  double ratio(const SurfaceMesh& m, HalfedgeId h) const {
    const Vec3 a = m.position(m.from(h)), c = m.position(m.to(h));
    return norm(c - a) / field_.size_at((a + c) * 0.5, m.group(m.face(h)));
  }

  bool is_feature(const BuiltSoup& b, HalfedgeId h) const {
    return feature_.count(sorted_pair(b.stable[b.mesh.from(h).idx()], b.stable[b.mesh.to(h).idx()])) > 0;
  }

  // Corner, line or free (see the header), from the feature edges at v.
  Kind kind(const BuiltSoup& b, VertexId v) const {
    std::vector<Vec3> dirs;
    for (HalfedgeId h = b.mesh.halfedge(v), h0 = h;;) {
      if (is_feature(b, h)) dirs.push_back(normalized(b.mesh.position(b.mesh.to(h)) - b.mesh.position(v)));
      h = b.mesh.rotate(h);
      if (h == h0) break;
    }
    if (dirs.empty()) return Kind::free;
    if (dirs.size() == 2 && dot(dirs[0], dirs[1]) < -std::cos(o_.straight_deg * std::numbers::pi / 180)) return Kind::line;
    return Kind::corner;
  }

  // Collapses chord c of b if that is valid and lowers *fit (see the header); then updates s_,
  // b, *fit, sets *chords to the new mesh's chords and returns the stable ids of the smoothed rings.
  bool try_collapse(BuiltSoup& b, const Chord& c, double* fit, std::vector<std::uint32_t>* touched, ChordSet* chords,
                    CoarsenStats* st) {
    const SurfaceMesh& m = b.mesh;
    // No quad with feature edges on both sides.
    for (HalfedgeId h : c.crossed) {
      if (is_feature(b, m.next(h)) && is_feature(b, m.prev(h))) return ++st->refused_feature, false;
    }
    UnionFind merged(s_.pos.size()), along_lines(s_.pos.size());
    std::set<Pair> rungs;
    std::map<std::uint32_t, Kind> kinds;
    for (HalfedgeId h : c.crossed) {
      const std::uint32_t u = b.stable[m.from(h).idx()], w = b.stable[m.to(h).idx()];
      rungs.insert(sorted_pair(u, w));
      merged.unite(u, w);
      if (is_feature(b, h)) along_lines.unite(u, w);
      kinds.emplace(u, kind(b, m.from(h)));
      kinds.emplace(w, kind(b, m.to(h)));
    }
    std::map<std::uint32_t, std::vector<std::uint32_t>> classes;  // root -> rung ends merged into it
    for (const auto& [v, k] : kinds) classes[merged.find(v)].push_back(v);
    QuadSoup t;  // the quads are filled below
    t.pos = s_.pos;
    std::vector<char> fixed = fixed_;
    for (const auto& [root, members] : classes) {
      std::vector<std::uint32_t> corners, lines;
      for (std::uint32_t v : members) {
        if (kinds[v] == Kind::corner) corners.push_back(v);
        if (kinds[v] != Kind::free) lines.push_back(v);  // corners too
      }
      if (corners.size() > 1) return ++st->refused_feature, false;
      for (std::uint32_t v : lines) {
        if (along_lines.find(v) != along_lines.find(lines[0])) return ++st->refused_feature, false;
      }
      const std::vector<std::uint32_t>& at = !corners.empty() ? corners : !lines.empty() ? lines : members;
      Vec3 p;
      for (std::uint32_t v : at) p += s_.pos[v];
      t.pos[root] = p / static_cast<double>(at.size());
      fixed[root] = at.size() == 1 ? fixed_[at[0]] : 0;
    }
    // The quads left, over the merged points.
    std::vector<char> removed(s_.quads.size(), 0);
    for (FaceId q : c.quads) removed[q.idx()] = 1;
    for (std::size_t f = 0; f < s_.quads.size(); ++f) {
      if (removed[f]) continue;
      detail::Quad q = s_.quads[f];
      for (std::uint32_t& v : q) v = merged.find(v);
      for (int i = 0; i < 4; ++i) {
        for (int j = i + 1; j < 4; ++j) {
          if (q[i] == q[j]) return ++st->refused_topology, false;
        }
      }
      t.quads.push_back(q);
      t.group.push_back(s_.group[f]);
      t.region.push_back(s_.region[f]);
    }
    BuiltSoup n;
    try {
      n = detail::build_soup(t);
    } catch (const std::exception&) {
      return ++st->refused_topology, false;
    }
    if (!is_connected(n.mesh) || genus(n.mesh) != 0 || find_non_simple(n.mesh) || find_3connectivity_violation(n.mesh)) {
      return ++st->refused_topology, false;
    }
    ChordSet n_chords = compute_chords(n.mesh);
    if (n_chords.self_intersecting() > 0) return ++st->refused_topology, false;
    // Feature edges: the images of those that were not rungs, among the new mesh's edges.
    std::set<Pair> image;
    for (const Pair& e : feature_) {
      if (!rungs.count(e)) image.insert(sorted_pair(merged.find(e.first), merged.find(e.second)));
    }
    std::set<Pair> features;
    for (EdgeId e : n.mesh.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      const Pair p = sorted_pair(n.stable[n.mesh.from(h).idx()], n.stable[n.mesh.to(h).idx()]);
      if (image.count(p)) features.insert(p);
    }
    // Smoothing on the input around the merged points, then the checks.
    std::vector<VertexId> seeds;
    for (const auto& cl : classes) seeds.push_back(VertexId(n.local[cl.first]));
    const std::vector<VertexId> ring = detail::quad_rings(n.mesh, seeds, 2);
    const auto region_of = [&](FaceId f) { return t.region[f.idx()]; };
    const auto movable = [&](VertexId v) {
      for (HalfedgeId h = n.mesh.halfedge(v), h0 = h;;) {
        if (features.count(sorted_pair(n.stable[v.idx()], n.stable[n.mesh.to(h).idx()]))) return false;
        h = n.mesh.rotate(h);
        if (h == h0) break;
      }
      return true;
    };
    detail::smooth_on_input(n.mesh, ring, movable, region_of, projector_, o_.smooth_sweeps);
    // The bound, or the smallest sine of the quads around the chord's rungs before, when lower.
    std::vector<VertexId> rung_ends;
    for (HalfedgeId h : c.crossed) rung_ends.push_back(m.from(h)), rung_ends.push_back(m.to(h));
    double bound = o_.min_corner_sine;
    for (FaceId f : detail::faces_at(m, detail::quad_rings(m, rung_ends, 2))) {
      bound = std::min(bound, detail::quad_corner_sine(m, f, projector_, s_.region[f.idx()]));
    }
    double worst = 1;
    for (FaceId f : detail::faces_at(n.mesh, ring))
      worst = std::min(worst, detail::quad_corner_sine(n.mesh, f, projector_, t.region[f.idx()]));
    if (worst < bound) return ++st->refused_corner, false;
    const double new_fit = predicted_fit(n.mesh, field_);
    if (new_fit >= *fit * (1 - 1e-9)) return ++st->refused_fit, false;  // a gain, not a rounding
    touched->clear();
    for (VertexId v : ring) {
      const std::uint32_t sv = n.stable[v.idx()];
      if (n.mesh.position(v) != t.pos[sv]) fixed[sv] = 0;
      t.pos[sv] = n.mesh.position(v);
      touched->push_back(sv);
    }
    for (const auto& cl : classes) {
      for (std::uint32_t v : cl.second) touched->push_back(v);
    }
    s_ = std::move(t);
    fixed_ = std::move(fixed);
    feature_ = std::move(features);
    b = std::move(n);
    *chords = std::move(n_chords);
    *fit = new_fit;
    return true;
  }

  const CoarsenOptions& o_;
  const DensityField& field_;
  Projector projector_;
  QuadSoup s_;
  std::vector<char> fixed_;  // per stable id: at its place on the input
  std::set<Pair> feature_;   // edges on feature lines, by stable ids
};

}  // namespace

double predicted_fit(const SurfaceMesh& m, const DensityField& field) {
  double sum = 0, weight = 0;
  for (double r : length_ratios(m, field)) {
    const double lo = std::max(1.0, std::floor(r));
    const double n = std::abs(std::log(r / lo)) <= std::abs(std::log(r / (lo + 1))) ? lo : lo + 1;
    sum += n * std::abs(std::log(r / n));
    weight += n;
  }
  return weight > 0 ? sum / weight : 0;
}

CoarsenResult coarsen_chords(const SurfaceMesh& coarse, const CoarseOnInput& where, const SparsifyResult& sparse,
                             const DensityField& field, const CoarsenOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (field.keep) throw MeshingError(options.name, Stage::coarsen, "no density field to coarsen to");
  if (!coarse.is_quad_mesh()) throw MeshingError(options.name, Stage::coarsen, "the surface is not all quads");
  if (!is_connected(coarse) || genus(coarse) != 0)
    throw MeshingError(options.name, Stage::coarsen, "the surface is not a connected genus-0 surface");
  if (const auto w = find_non_simple(coarse))
    throw MeshingError(options.name, Stage::coarsen, "the surface is not simple: " + *w);
  if (const auto w = find_3connectivity_violation(coarse)) {
    throw MeshingError(options.name, Stage::coarsen, "the surface is not 3-connected: " + *w);
  }
  if (compute_chords(coarse).self_intersecting() > 0) throw MeshingError(options.name, Stage::coarsen, "a chord is not simple");
  if (where.face_region.size() != coarse.num_faces() || where.feature_edge.size() != coarse.num_edges() ||
      where.fixed.size() != coarse.num_vertices()) {
    throw MeshingError(options.name, Stage::coarsen, "the regions, feature edges and fixed vertices do not match the surface");
  }
  Coarsener c(coarse, where, sparse, field, options);
  CoarsenResult r = c.run();
  if (r.stats.collapses == 0) {  // the input as it was, vertex ids too
    r.mesh = coarse;
    r.where = where;
  }
  r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexcycle::surface
