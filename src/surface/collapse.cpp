#include "surface/collapse.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "surface/project.h"
#include "surface/quad_soup.h"
#include "surface/regions.h"

namespace hexcycle::surface {

namespace {

using detail::BuiltSoup;
using detail::Quad;
using detail::QuadSoup;

class Collapser {
 public:
  Collapser(const SurfaceMesh& input, const CollapseOptions& o)
      : o_(o),
        genus_(genus(input)),
        sharp_(sharp_edges(input, o.sharp_angle_deg)),
        region_of_face_(face_regions(input, sharp_)),
        projector_(input.to_poly(), region_of_face_, {}) {
    for (VertexId v : input.vertices()) s_.pos.push_back(input.position(v));
    for (FaceId f : input.faces()) {
      const std::vector<VertexId> vs = input.face_vertices(f);
      s_.quads.push_back({vs[0].idx(), vs[1].idx(), vs[2].idx(), vs[3].idx()});
      s_.group.push_back(input.group(f));
      s_.region.push_back(region_of_face_[f.idx()]);
    }
    original_ = s_.pos;
    for (std::uint32_t f = 0; f < s_.quads.size(); ++f) input_face_.push_back(f);
    frozen_ = o.frozen;
    frozen_.resize(s_.pos.size(), 0);
    // Feature points: the ends of sharp edges. A point on two regions is one (the faces around
    // it would be one region if no edge there were sharp), and so is a point on a crease that
    // ends inside one region. Collapses keep it so: a free point never gains a face of another
    // region (two merged free corners share the collapsed quad's region).
    feature_.assign(s_.pos.size(), 0);
    for (EdgeId e : input.edges()) {
      if (!sharp_[e.idx()]) continue;
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      feature_[input.from(h).idx()] = feature_[input.to(h).idx()] = 1;
    }
    input_quads_ = s_.quads;
    for (FaceId f : input.faces()) input_min_sine_ = std::min(input_min_sine_, corner_sine(input, f, s_.region[f.idx()]));
  }

  CollapseStats run(CollapseResult* out) {
    CollapseStats st;
    st.quads_before = s_.quads.size();
    BuiltSoup b = detail::build_soup(s_);
    std::set<std::array<std::uint32_t, 5>> refused;  // (sorted quad's stable ids, merged corner)
    for (bool first = true;; first = false) {
      const ChordSet chords = compute_chords(b.mesh);
      std::size_t crossings = 0;
      for (const Chord& c : chords.chords) crossings += c.self_crossings;
      if (first) {
        st.self_crossings_before = crossings;
        st.self_intersecting_before = chords.self_intersecting();
      }
      st.self_crossings_after = crossings;
      st.self_intersecting_after = chords.self_intersecting();
      if (crossings == 0) break;
      bool taken = false;
      for (const Chord& c : chords.chords) {
        for (FaceId q : c.self_crossing_quads) {
          if (has_frozen_corner(b, q)) continue;  // counted on the output
          // The two passes through q: entering through x1 (leaving x2), and through y1 (leaving y2).
          std::size_t i = c.quads.size(), j = c.quads.size();
          for (std::size_t k = 0; k < c.quads.size(); ++k) {
            if (c.quads[k] != q) continue;
            (i == c.quads.size() ? i : j) = k;
          }
          const HalfedgeId x1 = c.crossed[i], x2 = b.mesh.next(b.mesh.next(x1));
          const HalfedgeId y1 = c.crossed[j], y2 = b.mesh.next(b.mesh.next(y1));
          // Joining x2 to y1 and y2 to x1 (around their shared corners) splits the chord; the
          // corners to merge are then the other two.
          const VertexId keep1 = shared_corner(b.mesh, x2, y1), keep2 = shared_corner(b.mesh, x1, y2);
          const std::vector<VertexId> qv = b.mesh.face_vertices(q);
          std::vector<VertexId> rest;
          for (VertexId v : qv) {
            if (v != keep1 && v != keep2) rest.push_back(v);
          }
          if (rest.size() != 2) throw std::logic_error("collapse: a self-crossing quad's passes do not meet at two corners");
          const std::array<std::array<VertexId, 2>, 2> diagonals{{{rest[0], rest[1]}, {keep1, keep2}}};
          std::array<std::uint32_t, 5> key{};
          for (int k = 0; k < 4; ++k) key[k] = b.stable[qv[k].idx()];
          std::sort(key.begin(), key.begin() + 4);
          for (int d = 0; d < 2 && !taken; ++d) {
            key[4] = b.stable[diagonals[d][0].idx()] ^ (static_cast<std::uint32_t>(d) << 31);
            if (refused.count(key)) continue;
            std::vector<std::uint32_t> ring;
            if (try_collapse(b, q, diagonals[d][0], diagonals[d][1], &ring)) {
              ++st.collapses;
              st.splitting += d == 0 ? 1 : 0;
              taken = true;
              // A refusal near the change is tried again.
              const std::set<std::uint32_t> touched(ring.begin(), ring.end());
              for (auto it = refused.begin(); it != refused.end();) {
                const bool near =
                    std::any_of(it->begin(), it->begin() + 4, [&](std::uint32_t v) { return touched.count(v) > 0; });
                it = near ? refused.erase(it) : std::next(it);
              }
            } else {
              ++st.refused;
              refused.insert(key);
            }
          }
          if (taken) break;
        }
        if (taken) break;
      }
      if (!taken) break;
      b = detail::build_soup(s_);
    }
    // The output's guarantees.
    if (!b.mesh.is_quad_mesh() || genus(b.mesh) != genus_ || !is_connected(b.mesh)) {
      throw std::logic_error("collapse guarantee 'closed quad mesh of the input's genus' broken on component '" + o_.name + "'");
    }
    if (find_non_simple(b.mesh)) throw std::logic_error("collapse guarantee 'simple' broken on component '" + o_.name + "'");
    if (find_3connectivity_violation(b.mesh)) {
      throw std::logic_error("collapse guarantee '3-connected' broken on component '" + o_.name + "'");
    }
    if (st.self_crossings_after > st.self_crossings_before) {
      throw std::logic_error("collapse guarantee 'no new self-crossing' broken on component '" + o_.name + "'");
    }
    check_frozen(b);
    for (const Chord& c : compute_chords(b.mesh).chords) {
      for (FaceId q : c.self_crossing_quads) st.frozen_skipped += has_frozen_corner(b, q) ? 1 : 0;
    }
    st.quads_after = b.mesh.num_faces();
    for (VertexId v : b.mesh.vertices()) st.moved += b.mesh.position(v) != original_[b.stable[v.idx()]] ? 1 : 0;
    st.min_corner_sine = 1;
    for (FaceId f : b.mesh.faces()) st.min_corner_sine = std::min(st.min_corner_sine, corner_sine(b.mesh, f, s_.region[f.idx()]));
    // Quads away from the collapses are the input's; near them corners keep o_.min_corner_sine,
    // and a smoothing move never takes a quad below the smaller of what it had and 0.5.
    if (st.collapses > 0 && st.min_corner_sine < std::min(input_min_sine_, o_.min_corner_sine) - 1e-12) {
      throw std::logic_error("collapse guarantee 'corners no worse than the input's or the bound' broken on component '" +
                             o_.name + "'");
    }
    for (std::uint32_t v : b.stable) out->input_vertex.push_back(VertexId(v));
    for (std::uint32_t f : input_face_) out->input_face.push_back(FaceId(f));
    out->mesh = std::move(b.mesh);
    return st;
  }

 private:
  static VertexId shared_corner(const SurfaceMesh& m, HalfedgeId g, HalfedgeId h) {
    if (m.next(g) == h) return m.to(g);
    if (m.next(h) == g) return m.to(h);
    throw std::logic_error("collapse: two passes of a chord through a quad do not cross");
  }

  // Mesh faces are in soup order (build_soup() adds them so), so face f's region is s_.region[f].
  bool is_feature(const BuiltSoup& b, VertexId v) const { return feature_[b.stable[v.idx()]] != 0; }
  bool is_frozen(const BuiltSoup& b, VertexId v) const { return frozen_[b.stable[v.idx()]] != 0; }
  bool has_frozen_corner(const BuiltSoup& b, FaceId q) const {
    const std::vector<VertexId> vs = b.mesh.face_vertices(q);
    return std::any_of(vs.begin(), vs.end(), [&](VertexId v) { return is_frozen(b, v); });
  }

  // Every frozen vertex at its input position, every input face of frozen vertices as it was.
  void check_frozen(const BuiltSoup& b) const {
    for (std::uint32_t v = 0; v < frozen_.size(); ++v) {
      if (!frozen_[v]) continue;
      if (b.local[v] == UINT32_MAX || b.mesh.position(VertexId(b.local[v])) != original_[v]) {
        throw std::logic_error("collapse guarantee 'frozen vertices kept' broken on component '" + o_.name + "'");
      }
    }
    // s_ holds the kept input faces, in input order, each with its input face in input_face_.
    std::size_t k = 0;
    for (std::uint32_t f = 0; f < input_quads_.size(); ++f) {
      const Quad& in = input_quads_[f];
      if (!std::all_of(in.begin(), in.end(), [&](std::uint32_t v) { return frozen_[v] != 0; })) continue;
      while (k < input_face_.size() && input_face_[k] < f) ++k;
      if (k == input_face_.size() || input_face_[k] != f || s_.quads[k] != in) {
        throw std::logic_error("collapse guarantee 'faces of frozen vertices kept' broken on component '" + o_.name + "'");
      }
    }
  }

  // Smallest corner sine of quad f about the input's normal at its centre (in its region).
  double corner_sine(const SurfaceMesh& m, FaceId f, std::uint32_t region) const {
    return detail::quad_corner_sine(m, f, projector_, region);
  }

  // Removes quad q of b.mesh merging corner w into corner u, smooths, checks; on success
  // updates s_ and returns the stable ids of the smoothed ring.
  bool try_collapse(const BuiltSoup& b, FaceId q, VertexId u, VertexId w, std::vector<std::uint32_t>* ring_out) {
    const SurfaceMesh& m = b.mesh;
    const bool fu = is_feature(b, u), fw = is_feature(b, w);
    if (fu && fw) return false;
    if (fw) std::swap(u, w);  // u is the feature point, if there is one
    const bool u_fixed = fu || fw;
    // Local topology: no other face has both corners; they share no neighbour but q's other two
    // corners, which keep degree >= 3.
    std::set<std::uint32_t> nu;
    for (HalfedgeId h = m.halfedge(u), h0 = h;;) {
      nu.insert(m.to(h).idx());
      if (m.face(h) != q) {
        for (VertexId x : m.face_vertices(m.face(h))) {
          if (x == w) return false;
        }
      }
      h = m.rotate(h);
      if (h == h0) break;
    }
    std::size_t common = 0;
    for (HalfedgeId h = m.halfedge(w), h0 = h;;) {
      common += nu.count(m.to(h).idx());
      h = m.rotate(h);
      if (h == h0) break;
    }
    if (common != 2 || nu.count(w.idx())) return false;
    for (VertexId x : m.face_vertices(q)) {
      if (x != u && x != w && m.degree(x) < 4) return false;
    }
    // The candidate state.
    QuadSoup t = s_;
    const std::uint32_t su = b.stable[u.idx()], sw = b.stable[w.idx()];
    const std::uint32_t q_region = s_.region[q.idx()];
    t.quads.erase(t.quads.begin() + q.idx());
    t.group.erase(t.group.begin() + q.idx());
    t.region.erase(t.region.begin() + q.idx());
    std::vector<std::uint32_t> t_input_face = input_face_;
    t_input_face.erase(t_input_face.begin() + q.idx());
    for (Quad& f : t.quads) {
      for (std::uint32_t& v : f) v = v == sw ? su : v;
    }
    if (!u_fixed) t.pos[su] = projector_.nearest((s_.pos[su] + s_.pos[sw]) * 0.5, false, q_region).first;
    BuiltSoup c;
    try {
      c = detail::build_soup(t);
    } catch (const std::exception&) {
      return false;
    }
    // A collapse keeps all quads, connectivity and the Euler characteristic (one vertex, two
    // edges and one face fewer), so the genus holds (run() checks it on the output); simplicity
    // and 3-connectivity may break.
    if (find_non_simple(c.mesh) || find_3connectivity_violation(c.mesh)) return false;
    // The two rings around the merged vertex, and their quads.
    const VertexId mv(c.local[su]);
    const std::vector<VertexId> ring = detail::quad_rings(c.mesh, {mv}, 2);
    const std::vector<FaceId> ring_faces = detail::faces_at(c.mesh, ring);
    // Smoothing on the input (as project_refinement's), in the region of each quad.
    const auto region_of = [&](FaceId f) { return t.region[f.idx()]; };
    detail::smooth_on_input(
        c.mesh, ring, [&](VertexId v) { return !is_feature(c, v) && !is_frozen(c, v); }, region_of, projector_, o_.smooth_sweeps);
    const auto sine_of = [&](FaceId f) { return corner_sine(c.mesh, f, t.region[f.idx()]); };
    for (FaceId f : ring_faces) {
      if (sine_of(f) < o_.min_corner_sine) return false;
    }
    for (VertexId v : ring) t.pos[c.stable[v.idx()]] = c.mesh.position(v);
    s_ = std::move(t);
    input_face_ = std::move(t_input_face);
    ring_out->clear();
    for (VertexId v : ring) ring_out->push_back(c.stable[v.idx()]);
    return true;
  }

  const CollapseOptions& o_;
  long genus_ = 0;
  std::vector<char> sharp_;  // per input edge: a feature edge (sharp_edges)
  std::vector<std::uint32_t> region_of_face_;
  Projector projector_;
  QuadSoup s_;
  std::vector<Vec3> original_;
  std::vector<char> feature_;  // per stable id: on a feature line of the input
  std::vector<char> frozen_;   // per stable id: options.frozen (never merged, never moved)
  std::vector<Quad> input_quads_;
  std::vector<std::uint32_t> input_face_;  // per quad of s_: its input face
  double input_min_sine_ = 1;              // smallest corner sine of the input
};

}  // namespace

CollapseResult collapse_self_crossings(const SurfaceMesh& input, const CollapseOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!input.is_quad_mesh()) throw MeshingError(options.name, Stage::collapse, "the surface is not all quads");
  if (!is_connected(input)) throw MeshingError(options.name, Stage::collapse, "the surface is not connected");
  if (const auto w = find_non_simple(input))
    throw MeshingError(options.name, Stage::collapse, "the surface is not simple: " + *w);
  if (const auto w = find_3connectivity_violation(input)) {
    throw MeshingError(options.name, Stage::collapse, "the surface is not 3-connected: " + *w);
  }
  if (!options.frozen.empty() && options.frozen.size() != input.num_vertices()) {
    throw std::invalid_argument("collapse: options.frozen has " + std::to_string(options.frozen.size()) + " entries for " +
                                std::to_string(input.num_vertices()) + " vertices");
  }
  CollapseResult r;
  Collapser c(input, options);
  r.stats = c.run(&r);
  r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexcycle::surface
