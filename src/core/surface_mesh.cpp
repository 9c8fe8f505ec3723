#include "core/surface_mesh.h"

#include <stdexcept>

#include "core/edge_pairs.h"
#include "core/errors.h"

namespace hexcycle {

namespace {
std::size_t line_of(const PolyMesh& m, std::size_t f) { return f < m.face_line.size() ? m.face_line[f] : 0; }
}  // namespace

SurfaceMesh SurfaceMesh::from_poly(const PolyMesh& poly) {
  const EdgePairs pairs = pair_sides(poly);
  const std::size_t ns = poly.face_verts.size();
  const std::size_t ng = pairs.group_start.size() - 1;
  SurfaceMesh m;
  // Halfedge of side s: the first side of its group gets 2g, the second 2g+1.
  std::vector<std::uint32_t> side_he(ns);
  for (std::size_t g = 0; g < ng; ++g) {
    const std::uint32_t count = pairs.group_start[g + 1] - pairs.group_start[g];
    const std::uint32_t s0 = pairs.group_sides[pairs.group_start[g]];
    const std::string where = "edge " + std::to_string(pairs.side_from[s0]) + "-" + std::to_string(pairs.side_to[s0]);
    if (count == 1) {
      throw FormatError(where + " of " + poly.face_label(pairs.side_face[s0]) +
                            " belongs to no other face: the surface is open (free boundary edge)",
                        line_of(poly, pairs.side_face[s0]));
    }
    if (count > 2) {
      throw FormatError(where + " is shared by " + std::to_string(count) + " faces (non-manifold edge), first " +
                            poly.face_label(pairs.side_face[s0]),
                        line_of(poly, pairs.side_face[s0]));
    }
    const std::uint32_t s1 = pairs.group_sides[pairs.group_start[g] + 1];
    if (pairs.side_from[s0] == pairs.side_from[s1]) {
      throw FormatError(poly.face_label(pairs.side_face[s0]) + " and " + poly.face_label(pairs.side_face[s1]) + " traverse " +
                            where + " in the same direction (inconsistent orientation)",
                        line_of(poly, pairs.side_face[s1]));
    }
    side_he[s0] = static_cast<std::uint32_t>(2 * g);
    side_he[s1] = static_cast<std::uint32_t>(2 * g + 1);
  }
  const std::size_t nh = 2 * ng;
  const std::size_t nf = poly.num_faces();
  const std::size_t nv = poly.points.size();
  m.to_.resize(nh);
  m.next_.resize(nh);
  m.prev_.resize(nh);
  m.face_.resize(nh);
  m.face_halfedge_.resize(nf);
  m.group_.resize(nf);
  m.vertex_halfedge_.resize(nv);
  m.position_.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) m.position_[VertexId(v)] = poly.points[v];
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t b = poly.face_start[f], e = poly.face_start[f + 1];
    m.face_halfedge_[FaceId(f)] = HalfedgeId(side_he[b]);
    m.group_[FaceId(f)] = f < poly.face_group.size() ? poly.face_group[f] : 0;
    for (std::uint32_t s = b; s < e; ++s) {
      const HalfedgeId h(side_he[s]);
      const HalfedgeId hn(side_he[s + 1 < e ? s + 1 : b]);
      m.to_[h] = VertexId(pairs.side_to[s]);
      m.face_[h] = FaceId(f);
      m.next_[h] = hn;
      m.prev_[hn] = h;
      if (!m.vertex_halfedge_[VertexId(pairs.side_from[s])].valid()) m.vertex_halfedge_[VertexId(pairs.side_from[s])] = h;
    }
  }
  // Every vertex used, and manifold: the fan from halfedge(v) reaches every outgoing halfedge.
  std::vector<std::uint32_t> out_count(nv, 0);
  for (std::size_t s = 0; s < ns; ++s) ++out_count[pairs.side_from[s]];
  for (std::size_t v = 0; v < nv; ++v) {
    const HalfedgeId h0 = m.vertex_halfedge_[VertexId(v)];
    if (!h0.valid()) throw FormatError("vertex " + std::to_string(v) + " is not used by any face (unused vertex)");
    std::uint32_t fan = 0;
    HalfedgeId h = h0;
    do {
      ++fan;
      h = m.rotate(h);
    } while (h != h0 && fan <= out_count[v]);
    if (fan != out_count[v]) {
      throw FormatError("vertex " + std::to_string(v) + " is non-manifold: its faces form more than one fan (" +
                        std::to_string(fan) + " of " + std::to_string(out_count[v]) + " edges reached)");
    }
  }
  return m;
}

PolyMesh SurfaceMesh::to_poly() const {
  PolyMesh p;
  p.points = position_.raw();
  std::vector<std::uint32_t> buf;
  for (FaceId f : faces()) {
    buf.clear();
    for (VertexId v : face_vertices(f)) buf.push_back(v.idx());
    p.add_face(buf, group_[f]);
  }
  return p;
}

std::uint32_t SurfaceMesh::valence(FaceId f) const {
  std::uint32_t n = 0;
  HalfedgeId h = face_halfedge_[f];
  do {
    ++n;
    h = next_[h];
  } while (h != face_halfedge_[f]);
  return n;
}

std::uint32_t SurfaceMesh::degree(VertexId v) const {
  std::uint32_t n = 0;
  HalfedgeId h = vertex_halfedge_[v];
  do {
    ++n;
    h = rotate(h);
  } while (h != vertex_halfedge_[v]);
  return n;
}

std::vector<VertexId> SurfaceMesh::face_vertices(FaceId f) const {
  std::vector<VertexId> out;
  HalfedgeId h = face_halfedge_[f];
  do {
    out.push_back(from(h));
    h = next_[h];
  } while (h != face_halfedge_[f]);
  return out;
}

bool SurfaceMesh::is_quad_mesh() const {
  for (FaceId f : faces()) {
    if (valence(f) != 4) return false;
  }
  return true;
}

void SurfaceMesh::validate() const {
  auto fail = [](const std::string& invariant, const std::string& where) {
    throw std::logic_error("SurfaceMesh invariant '" + invariant + "' broken at " + where);
  };
  const std::size_t nh = num_halfedges(), nv = num_vertices(), nf = num_faces();
  if (nh % 2 != 0) fail("even halfedge count", "mesh");
  if (next_.size() != nh || prev_.size() != nh || face_.size() != nh) fail("halfedge arrays sized alike", "mesh");
  if (position_.size() != nv) fail("one position per vertex", "mesh");
  if (group_.size() != nf) fail("one group per face", "mesh");
  for (HalfedgeId h : halfedges()) {
    const std::string at = "halfedge " + std::to_string(h.idx());
    if (!to_[h].valid() || to_[h].idx() >= nv) fail("to(h) is a vertex", at);
    if (!next_[h].valid() || next_[h].idx() >= nh) fail("next(h) is a halfedge", at);
    if (!prev_[h].valid() || prev_[h].idx() >= nh) fail("prev(h) is a halfedge", at);
    if (!face_[h].valid() || face_[h].idx() >= nf) fail("face(h) is a face (closed surface)", at);
    if (prev_[next_[h]] != h) fail("prev(next(h)) == h", at);
    if (next_[prev_[h]] != h) fail("next(prev(h)) == h", at);
    if (face_[next_[h]] != face_[h]) fail("face(next(h)) == face(h)", at);
    if (to_[h] != from(next_[h])) fail("to(h) == from(next(h))", at);
    if (to_[h] == to_[twin(h)]) fail("an edge joins two distinct vertices", at);
  }
  std::vector<std::uint32_t> seen(nh, UINT32_MAX);
  for (FaceId f : faces()) {
    const std::string at = "face " + std::to_string(f.idx());
    const HalfedgeId h0 = face_halfedge_[f];
    if (!h0.valid() || h0.idx() >= nh) fail("halfedge(f) is a halfedge", at);
    if (face_[h0] != f) fail("face(halfedge(f)) == f", at);
    HalfedgeId h = h0;
    std::size_t steps = 0;
    do {
      if (seen[h.idx()] != UINT32_MAX) fail("face boundaries are disjoint cycles", at);
      seen[h.idx()] = f.idx();
      h = next_[h];
      if (++steps > nh) fail("face boundary is a finite cycle", at);
    } while (h != h0);
    if (steps < 3) fail("a face has at least 3 sides", at);
  }
  for (HalfedgeId h : halfedges()) {
    if (seen[h.idx()] == UINT32_MAX)
      fail("every halfedge lies on its face's boundary cycle", "halfedge " + std::to_string(h.idx()));
  }
  // Vertex fans: every outgoing halfedge reached from halfedge(v), no vertex twice in a face.
  std::vector<std::uint32_t> out_count(nv, 0);
  for (HalfedgeId h : halfedges()) ++out_count[from(h).idx()];
  for (VertexId v : vertices()) {
    const std::string at = "vertex " + std::to_string(v.idx());
    const HalfedgeId h0 = vertex_halfedge_[v];
    if (!h0.valid() || h0.idx() >= nh) fail("halfedge(v) is a halfedge (no isolated vertex)", at);
    if (from(h0) != v) fail("halfedge(v) leaves v", at);
    std::uint32_t fan = 0;
    HalfedgeId h = h0;
    do {
      if (from(h) != v) fail("rotation around v stays at v", at);
      h = rotate(h);
      if (++fan > out_count[v.idx()]) fail("vertex fan is one cycle (manifold vertex)", at);
    } while (h != h0);
    if (fan != out_count[v.idx()]) fail("vertex fan reaches every outgoing halfedge (manifold vertex)", at);
  }
  std::vector<std::uint32_t> mark(nv, UINT32_MAX);
  for (FaceId f : faces()) {
    HalfedgeId h = face_halfedge_[f];
    do {
      if (mark[to_[h].idx()] == f.idx()) fail("no vertex repeated in a face", "face " + std::to_string(f.idx()));
      mark[to_[h].idx()] = f.idx();
      h = next_[h];
    } while (h != face_halfedge_[f]);
  }
}

Vec3 face_normal(const SurfaceMesh& m, FaceId f) {
  Vec3 n;
  const HalfedgeId h0 = m.halfedge(f);
  HalfedgeId h = h0;
  do {
    n += cross(m.position(m.from(h)), m.position(m.to(h)));
    h = m.next(h);
  } while (h != h0);
  return normalized(n);
}

}  // namespace hexcycle
