#pragma once
// A polygon soup as read from a file: points, faces as vertex lists (CSR), face groups.
// It may be open, non-manifold or inconsistently oriented; check_poly_mesh() and
// SurfaceMesh::from_poly() say what is wrong with it.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/vec3.h"

namespace hexcycle {

struct PolyMesh {
  std::vector<Vec3> points;
  std::vector<std::uint32_t> face_start{0};  // face f has vertices face_verts[face_start[f] .. face_start[f+1])
  std::vector<std::uint32_t> face_verts;
  std::vector<int> face_group;                           // one per face; 0 when the format has no groups
  std::vector<std::uint32_t> face_line;                  // source line of each face, 0 when unknown
  std::vector<std::uint32_t> point_line;                 // source line of each point (empty: unknown)
  std::vector<std::pair<int, std::string>> group_names;  // optional names of groups, by tag

  std::size_t num_faces() const { return face_start.size() - 1; }
  std::span<const std::uint32_t> face(std::size_t f) const {
    return {face_verts.data() + face_start[f], face_verts.data() + face_start[f + 1]};
  }
  // Appends a face. O(face size).
  void add_face(std::span<const std::uint32_t> verts, int group = 0, std::uint32_t line = 0);
  void add_face(std::initializer_list<std::uint32_t> verts, int group = 0, std::uint32_t line = 0) {
    add_face(std::span<const std::uint32_t>(verts.begin(), verts.size()), group, line);
  }
  // Reverses the vertex order of face f (keeps its first vertex). O(face size).
  void flip_face(std::size_t f);
  // Appends the points and faces of `other` (its vertex ids shifted past ours); its faces get
  // `group` if group >= 0, else keep theirs. O(size of other).
  void append(const PolyMesh& other, int group = -1);
  // "face 12 (line 40)" or "face 12": how errors name a face.
  std::string face_label(std::size_t f) const;
};

// The largest coordinate magnitude a surface may have: products of three stay finite (a box of
// size 1e308 overflowed in the smoothing).
inline constexpr double kMaxCoordinate = 1e100;

// Checks what can be checked face by face: finite coordinates of magnitude at most kMaxCoordinate, vertex indices in range, at
// least 3 vertices per face, no vertex repeated in a face, no unused point, no two points at
// the same position. Throws FormatError naming the first problem (with the face's or the point's
// line). O(n log n).
void check_poly_mesh(const PolyMesh& mesh);

// Edge-connected components of the faces: component index per face, numbered by smallest face.
// O(n) for bounded degree.
std::vector<std::uint32_t> face_components(const PolyMesh& mesh, std::uint32_t* num_components);

struct OrientStats {
  std::size_t faces_flipped_for_consistency = 0;
  std::size_t components_flipped_outward = 0;
};

// Orients every edge-connected component consistently (by breadth-first search from its
// smallest face) and then outward (positive enclosed volume). Precondition: every edge is in
// one or two faces. Throws FormatError if a component is not orientable or an edge is in more
// than two faces. O(n) for bounded degree.
OrientStats orient_outward(PolyMesh& mesh);

// Signed volume enclosed by the faces (triangle fans around each face's first vertex). O(n).
double signed_volume(const PolyMesh& mesh);

// Sub-mesh of the faces with comp[f] == c, points renumbered by first use. O(n).
PolyMesh extract_faces(const PolyMesh& mesh, const std::vector<std::uint32_t>& comp, std::uint32_t c);

}  // namespace hexcycle
