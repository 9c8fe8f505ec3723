#include "surface/cancel.h"

#include <array>
#include <chrono>
#include <stdexcept>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"

namespace hexcycle::surface {

namespace {

struct Corners {
  std::array<Vec3, 4> p;
  // Bilinear point at (u, v) with corner 0 at (0,0), 1 at (1,0), 2 at (1,1), 3 at (0,1).
  Vec3 at(double u, double v) const {
    return p[0] * ((1 - u) * (1 - v)) + p[1] * (u * (1 - v)) + p[2] * (u * v) + p[3] * ((1 - u) * v);
  }
};

Corners corners(const SurfaceMesh& m, FaceId f) {
  Corners c;
  HalfedgeId h = m.halfedge(f);
  for (int k = 0; k < 4; ++k) {
    c.p[static_cast<std::size_t>(k)] = m.position(m.from(h));
    h = m.next(h);
  }
  return c;
}

// uv of the outer block boundary o_0..o_7 and of the inner ring i_0..i_7 (a diamond turned by one
// boundary step: i_{k+1} lies towards o_k).
constexpr double kInner = 0.3;
constexpr std::array<std::array<double, 2>, 8> kInnerUv = {{{0.5 - kInner, 0.5},
                                                            {0.5 - kInner / 2, 0.5 - kInner / 2},
                                                            {0.5, 0.5 - kInner},
                                                            {0.5 + kInner / 2, 0.5 - kInner / 2},
                                                            {0.5 + kInner, 0.5},
                                                            {0.5 + kInner / 2, 0.5 + kInner / 2},
                                                            {0.5, 0.5 + kInner},
                                                            {0.5 - kInner / 2, 0.5 + kInner / 2}}};

std::string check_output(const SurfaceMesh& m, const ChordSet& chords, bool connectivity) {
  if (chords.self_intersecting() != 0) return "every chord is simple";
  if (!connectivity) return {};
  if (find_non_simple(m)) return "the mesh is simple";
  if (find_3connectivity_violation(m)) return "the mesh is 3-connected";
  return {};
}

}  // namespace

void append_block(PolyMesh& p, const std::array<std::uint32_t, 8>& o, const std::array<Vec3, 4>& corners, bool templated,
                  int group, std::uint32_t line) {
  const Corners c{corners};
  if (!templated) {
    const auto centre = static_cast<std::uint32_t>(p.points.size());
    p.points.push_back(c.at(0.5, 0.5));
    for (std::size_t k = 0; k < 4; ++k) p.add_face({o[2 * k], o[2 * k + 1], centre, o[(2 * k + 7) % 8]}, group, line);
    return;
  }
  std::array<std::uint32_t, 8> in{};
  for (std::size_t k = 0; k < 8; ++k) {
    in[k] = static_cast<std::uint32_t>(p.points.size());
    p.points.push_back(c.at(kInnerUv[k][0], kInnerUv[k][1]));
  }
  const auto centre = static_cast<std::uint32_t>(p.points.size());
  p.points.push_back(c.at(0.5, 0.5));
  for (std::size_t k = 0; k < 8; ++k) p.add_face({o[k], o[(k + 1) % 8], in[(k + 2) % 8], in[(k + 1) % 8]}, group, line);
  for (std::size_t j = 0; j < 4; ++j) p.add_face({in[2 * j], in[2 * j + 1], centre, in[(2 * j + 7) % 8]}, group, line);
}

SurfaceMesh split_quads(const SurfaceMesh& mesh) {
  PolyMesh p;
  const std::size_t nv = mesh.num_vertices(), ne = mesh.num_edges();
  p.points = mesh.positions().raw();
  for (EdgeId e : mesh.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    p.points.push_back((mesh.position(mesh.from(h)) + mesh.position(mesh.to(h))) * 0.5);
  }
  for (FaceId f : mesh.faces()) p.points.push_back(corners(mesh, f).at(0.5, 0.5));
  for (FaceId f : mesh.faces()) {
    const auto centre = static_cast<std::uint32_t>(nv + ne + f.idx());
    HalfedgeId h = mesh.halfedge(f);
    for (int k = 0; k < 4; ++k) {
      p.add_face({mesh.from(h).idx(), static_cast<std::uint32_t>(nv + SurfaceMesh::edge(h).idx()), centre,
                  static_cast<std::uint32_t>(nv + SurfaceMesh::edge(mesh.prev(h)).idx())},
                 mesh.group(f));
      h = mesh.next(h);
    }
  }
  return SurfaceMesh::from_poly(p);
}

CancelResult cancel_self_intersections(const SurfaceMesh& mesh, const CancelOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!mesh.is_quad_mesh()) throw MeshingError(options.name, Stage::cancel, "the surface is not all quads");
  if (!is_connected(mesh)) throw MeshingError(options.name, Stage::cancel, "the surface is not connected");
  if (options.require_3connected) {
    if (auto bad = find_non_simple(mesh)) throw MeshingError(options.name, Stage::cancel, *bad);
    if (auto bad = find_3connectivity_violation(mesh)) throw MeshingError(options.name, Stage::cancel, *bad);
  }
  const ChordSet before = compute_chords(mesh);
  // A surface with handles passes through when its chords are simple (nothing to cancel); the
  // templates are proven on balls only.
  if (genus(mesh) != 0 && (options.always_split || before.self_intersecting() > 0))
    throw MeshingError(options.name, Stage::cancel,
                       "the surface has genus " + std::to_string(genus(mesh)) +
                           " and self-intersecting chords: §3.1 is implemented for balls only");
  CancelResult r;
  r.stats.quads_before = mesh.num_faces();
  r.stats.chords_before = before.chords.size();
  r.stats.self_intersecting_before = before.self_intersecting();
  if (r.stats.self_intersecting_before == 0 && !options.always_split) {
    r.mesh = mesh;
    r.origin.reserve(mesh.num_faces());
    for (FaceId f : mesh.faces()) r.origin.push_back({f, 0});
    r.stats.quads_after = r.stats.quads_before;
    r.stats.chords_after = r.stats.chords_before;
    r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  std::vector<char> block(mesh.num_faces(), 0);
  for (const Chord& c : before.chords) {
    for (FaceId f : c.self_crossing_quads) block[f.idx()] = 1;
  }
  // only_self_intersecting: the lanes of the chords that are not simple are doubled, the others
  // kept; a quad is split across each of its two chords that is doubled.
  std::vector<char> doubled(before.chords.size(), 1);
  if (options.only_self_intersecting) {
    for (std::size_t c = 0; c < before.chords.size(); ++c) doubled[c] = before.chords[c].simple() ? 0 : 1;
  }
  PolyMesh p;
  const std::size_t nv = mesh.num_vertices();
  p.points = mesh.positions().raw();
  for (EdgeId e : mesh.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    p.points.push_back((mesh.position(mesh.from(h)) + mesh.position(mesh.to(h))) * 0.5);
  }
  const auto mid = [&](HalfedgeId h) { return static_cast<std::uint32_t>(nv + SurfaceMesh::edge(h).idx()); };
  for (FaceId f : mesh.faces()) {
    const Corners c = corners(mesh, f);
    std::array<std::uint32_t, 8> o{};  // outer boundary o_0..o_7
    HalfedgeId h = mesh.halfedge(f);
    for (int k = 0; k < 4; ++k) {
      o[static_cast<std::size_t>(2 * k)] = mesh.from(h).idx();
      o[static_cast<std::size_t>(2 * k + 1)] = mid(h);
      h = mesh.next(h);
    }
    const std::array<std::uint32_t, 2>& fc = before.face_chords[f.idx()];  // through sides 0/2, through 1/3
    if (!doubled[fc[0]] || !doubled[fc[1]]) {
      if (doubled[fc[0]]) {  // split across sides 0 and 2 (o_1 and o_5)
        p.add_face({o[0], o[1], o[5], o[6]}, mesh.group(f));
        p.add_face({o[1], o[2], o[4], o[5]}, mesh.group(f));
      } else if (doubled[fc[1]]) {  // across sides 1 and 3 (o_3 and o_7)
        p.add_face({o[0], o[2], o[3], o[7]}, mesh.group(f));
        p.add_face({o[7], o[3], o[4], o[6]}, mesh.group(f));
      } else {
        p.add_face({o[0], o[2], o[4], o[6]}, mesh.group(f));  // kept whole: its corners
      }
      const bool halves = doubled[fc[0]] || doubled[fc[1]];
      r.origin.push_back({f, static_cast<std::uint8_t>(halves ? 16 : 0)});
      if (halves) r.origin.push_back({f, 17});
      continue;
    }
    const bool templated = block[f.idx()] != 0;
    append_block(p, o, c.p, templated, mesh.group(f));
    for (std::uint8_t k = templated ? 4 : 0; k < (templated ? 16 : 4); ++k) r.origin.push_back({f, k});
    r.stats.crossings_cancelled += templated ? 1 : 0;
  }
  if (options.only_self_intersecting) {  // midpoints of edges no doubled chord crosses are not used
    std::vector<std::uint32_t> id(p.points.size(), UINT32_MAX);
    for (std::uint32_t& v : p.face_verts) id[v] = 0;
    std::vector<Vec3> kept;
    for (std::size_t i = 0; i < id.size(); ++i) {
      if (id[i] == 0) {
        id[i] = static_cast<std::uint32_t>(kept.size());
        kept.push_back(p.points[i]);
      }
    }
    for (std::uint32_t& v : p.face_verts) v = id[v];
    p.points = std::move(kept);
  }
  r.mesh = SurfaceMesh::from_poly(p);
  r.mesh.validate();
  const ChordSet after = compute_chords(r.mesh);
  r.stats.split = true;
  r.stats.quads_after = r.mesh.num_faces();
  r.stats.chords_after = after.chords.size();
  r.stats.self_intersecting_after = after.self_intersecting();
  if (const std::string broken = check_output(r.mesh, after, options.require_3connected); !broken.empty()) {
    throw std::logic_error("cancel (Lemma 1) guarantee '" + broken + "' broken on component '" + options.name + "'");
  }
  r.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexcycle::surface
