#pragma once
// Closed, oriented, manifold polygon surface as a half-edge mesh.
//
// Representation invariants (checked by validate()):
//  - edge e owns halfedges 2e and 2e+1; twin(h) = h ^ 1, and twin(h) runs the other way;
//  - every halfedge has a face (the surface is closed); next/prev are inverse permutations
//    whose orbits are exactly the face boundaries, face(next(h)) == face(h);
//  - to(h) == from(next(h)); halfedge(v) leaves v; the halfedges around every vertex form
//    one fan (the vertex is manifold); no face repeats a vertex.
// Ids are dense and ordered as in the source face list (edges by first appearance).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/attribute.h"
#include "core/ids.h"
#include "core/poly_mesh.h"
#include "core/vec3.h"

namespace hexcycle {

template <class IdT>
class IdRange {
 public:
  class Iterator {
   public:
    explicit Iterator(std::uint32_t i) : i_(i) {}
    IdT operator*() const { return IdT(i_); }
    Iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator!=(const Iterator& o) const { return i_ != o.i_; }
    bool operator==(const Iterator& o) const { return i_ == o.i_; }

   private:
    std::uint32_t i_;
  };
  explicit IdRange(std::size_t n) : n_(static_cast<std::uint32_t>(n)) {}
  Iterator begin() const { return Iterator(0); }
  Iterator end() const { return Iterator(n_); }
  std::size_t size() const { return n_; }

 private:
  std::uint32_t n_;
};

class SurfaceMesh {
 public:
  SurfaceMesh() = default;

  // Builds the half-edge mesh of a closed, consistently oriented manifold soup (run
  // check_poly_mesh and orient_outward first). Throws FormatError naming the face (and its
  // line) for: an edge in one face (open boundary), in more than two faces (non-manifold
  // edge), traversed twice in the same direction (inconsistent orientation), a non-manifold
  // vertex, a vertex used by no face. O(n) for bounded degree.
  static SurfaceMesh from_poly(const PolyMesh& poly);

  // The face list, positions and groups of this mesh (inverse of from_poly). O(n).
  PolyMesh to_poly() const;

  std::size_t num_vertices() const { return vertex_halfedge_.size(); }
  std::size_t num_halfedges() const { return to_.size(); }
  std::size_t num_edges() const { return to_.size() / 2; }
  std::size_t num_faces() const { return face_halfedge_.size(); }

  IdRange<VertexId> vertices() const { return IdRange<VertexId>(num_vertices()); }
  IdRange<HalfedgeId> halfedges() const { return IdRange<HalfedgeId>(num_halfedges()); }
  IdRange<EdgeId> edges() const { return IdRange<EdgeId>(num_edges()); }
  IdRange<FaceId> faces() const { return IdRange<FaceId>(num_faces()); }

  VertexId to(HalfedgeId h) const { return to_[h]; }
  VertexId from(HalfedgeId h) const { return to_[twin(h)]; }
  HalfedgeId next(HalfedgeId h) const { return next_[h]; }
  HalfedgeId prev(HalfedgeId h) const { return prev_[h]; }
  static HalfedgeId twin(HalfedgeId h) { return HalfedgeId(h.idx() ^ 1u); }
  FaceId face(HalfedgeId h) const { return face_[h]; }
  static EdgeId edge(HalfedgeId h) { return EdgeId(h.idx() >> 1); }
  static HalfedgeId halfedge(EdgeId e, int side = 0) { return HalfedgeId(2 * e.idx() + static_cast<std::uint32_t>(side)); }
  HalfedgeId halfedge(FaceId f) const { return face_halfedge_[f]; }
  HalfedgeId halfedge(VertexId v) const { return vertex_halfedge_[v]; }
  // The next outgoing halfedge of from(h) around that vertex: twin(prev(h)), counter-clockwise
  // seen from outside for outward-oriented faces. O(1).
  HalfedgeId rotate(HalfedgeId h) const { return twin(prev(h)); }

  const Vec3& position(VertexId v) const { return position_[v]; }
  void set_position(VertexId v, const Vec3& p) { position_[v] = p; }
  const Attribute<VertexId, Vec3>& positions() const { return position_; }
  int group(FaceId f) const { return group_[f]; }
  void set_group(FaceId f, int g) { group_[f] = g; }

  // Number of sides of f. O(valence).
  std::uint32_t valence(FaceId f) const;
  // Number of edges at v. O(degree).
  std::uint32_t degree(VertexId v) const;
  // Vertices of f in boundary order, starting at from(halfedge(f)) (the soup's first vertex). O(valence).
  std::vector<VertexId> face_vertices(FaceId f) const;
  bool is_quad_mesh() const;

  // Euler characteristic V - E + F. O(1).
  long euler_characteristic() const {
    return static_cast<long>(num_vertices()) - static_cast<long>(num_edges()) + static_cast<long>(num_faces());
  }

  // Checks every representation invariant with bounded loops; throws std::logic_error naming
  // the broken invariant and the element. O(n).
  void validate() const;

 private:
  Attribute<HalfedgeId, VertexId> to_;
  Attribute<HalfedgeId, HalfedgeId> next_;
  Attribute<HalfedgeId, HalfedgeId> prev_;
  Attribute<HalfedgeId, FaceId> face_;
  Attribute<VertexId, HalfedgeId> vertex_halfedge_;
  Attribute<VertexId, Vec3> position_;
  Attribute<FaceId, HalfedgeId> face_halfedge_;
  Attribute<FaceId, int> group_;
};

// The unit normal of face f by Newell's method over its corners from from(halfedge(f)) (as
// newell_normal of its points). O(valence).
Vec3 face_normal(const SurfaceMesh& m, FaceId f);

}  // namespace hexcycle
