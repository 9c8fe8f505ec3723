#include "hex/complex.h"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexcycle::hex {

namespace {

[[noreturn]] void fail(const std::string& check, const std::string& what) {
  throw std::logic_error("hex complex check '" + check + "' failed: " + what);
}

// A quad face: its sorted point set, the cycle rotated to start at the smallest point, and
// where it comes from (hex index and face slot, or the surface face with cell = UINT32_MAX).
struct FaceRec {
  std::array<std::uint32_t, 4> key;
  std::array<std::uint32_t, 4> cycle;
  std::uint32_t cell;
  std::uint32_t slot;
};

FaceRec make_face(const std::array<std::uint32_t, 4>& v, std::uint32_t cell, std::uint32_t slot) {
  FaceRec r{v, v, cell, slot};
  std::sort(r.key.begin(), r.key.end());
  const auto m = std::min_element(v.begin(), v.end()) - v.begin();
  for (int i = 0; i < 4; ++i) r.cycle[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>((m + i) % 4)];
  return r;
}

bool same_cycle(const FaceRec& a, const FaceRec& b) { return a.cycle == b.cycle; }
bool reversed_cycle(const FaceRec& a, const FaceRec& b) {
  return a.cycle[0] == b.cycle[0] && a.cycle[1] == b.cycle[3] && a.cycle[2] == b.cycle[2] && a.cycle[3] == b.cycle[1];
}

std::string cell_name(std::uint32_t c) { return "hex " + std::to_string(c); }

}  // namespace

std::vector<EdgeHex> edge_hexes(const HexMesh& mesh) {
  std::vector<EdgeHex> out;
  out.reserve(mesh.hexes.size() * 12);
  for (std::size_t c = 0; c < mesh.hexes.size(); ++c) {
    for (const auto& e : kHexEdges) {
      const std::uint32_t a = mesh.hexes[c][static_cast<std::size_t>(e[0])], b = mesh.hexes[c][static_cast<std::size_t>(e[1])];
      out.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(c)});
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<std::string> find_thin_interior_edge(const HexMesh& mesh, const SurfaceMesh& boundary) {
  const std::vector<EdgeHex> eh = edge_hexes(mesh);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> surface_edges;
  for (EdgeId e : boundary.edges()) {
    const HalfedgeId h = SurfaceMesh::halfedge(e);
    const std::uint32_t a = boundary.from(h).idx(), b = boundary.to(h).idx();
    surface_edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(surface_edges.begin(), surface_edges.end());
  for (std::size_t i = 0; i < eh.size();) {
    std::size_t j = i;
    while (j < eh.size() && eh[j].u == eh[i].u && eh[j].v == eh[i].v) ++j;
    if (j - i < 3 && !std::binary_search(surface_edges.begin(), surface_edges.end(), std::pair{eh[i].u, eh[i].v})) {
      std::string s = "interior edge (" + std::to_string(eh[i].u) + ", " + std::to_string(eh[i].v) + ") lies in " +
                      std::to_string(j - i) + " hexes only:";
      for (std::size_t k = i; k < j; ++k) s += " " + cell_name(eh[k].hex);
      return s;
    }
    i = j;
  }
  return std::nullopt;
}

HexComplexStats validate_hex_complex(const HexMesh& mesh, const SurfaceMesh& boundary, long euler) {
  HexComplexStats st;
  const std::size_t np = mesh.points.size(), nc = mesh.hexes.size();
  st.cells = nc;
  std::vector<char> used(np, 0);
  for (std::size_t c = 0; c < nc; ++c) {
    auto h = mesh.hexes[c];
    for (std::uint32_t v : h) {
      if (v >= np) fail("point index in range", cell_name(static_cast<std::uint32_t>(c)) + " uses point " + std::to_string(v));
      used[v] = 1;
    }
    std::sort(h.begin(), h.end());
    if (std::adjacent_find(h.begin(), h.end()) != h.end()) {
      fail("8 distinct points per hex", cell_name(static_cast<std::uint32_t>(c)) + " repeats a point");
    }
  }
  for (std::size_t v = 0; v < np; ++v) {
    if (!used[v]) fail("every point used", "point " + std::to_string(v) + " is in no hex");
  }
  st.vertices = np;

  std::vector<FaceRec> faces;
  faces.reserve(6 * nc);
  for (std::size_t c = 0; c < nc; ++c) {
    for (std::uint32_t s = 0; s < 6; ++s) {
      std::array<std::uint32_t, 4> v{};
      for (int k = 0; k < 4; ++k)
        v[static_cast<std::size_t>(k)] = mesh.hexes[c][static_cast<std::size_t>(kHexFaces[s][static_cast<std::size_t>(k)])];
      faces.push_back(make_face(v, static_cast<std::uint32_t>(c), s));
    }
  }
  std::sort(faces.begin(), faces.end(), [](const FaceRec& a, const FaceRec& b) {
    return a.key != b.key ? a.key < b.key : (a.cell != b.cell ? a.cell < b.cell : a.slot < b.slot);
  });
  std::vector<FaceRec> bfaces;  // faces in one hex
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    const std::string where = "face {" + std::to_string(faces[i].key[0]) + "," + std::to_string(faces[i].key[1]) + "," +
                              std::to_string(faces[i].key[2]) + "," + std::to_string(faces[i].key[3]) + "}";
    if (j - i > 2) fail("every face in one or two hexes", where + " is in " + std::to_string(j - i) + " hexes");
    if (j - i == 2) {
      if (!reversed_cycle(faces[i], faces[i + 1])) {
        fail("consistent orientation", where + " is traversed " +
                                           (same_cycle(faces[i], faces[i + 1]) ? "the same way" : "as different cycles") +
                                           " by " + cell_name(faces[i].cell) + " and " + cell_name(faces[i + 1].cell));
      }
      ++st.interior_faces;
    } else {
      bfaces.push_back(faces[i]);
    }
    i = j;
  }
  st.boundary_faces = bfaces.size();
  st.faces = st.boundary_faces + st.interior_faces;
  {
    std::vector<std::array<std::uint32_t, 8>> sorted(mesh.hexes);
    for (auto& h : sorted) std::sort(h.begin(), h.end());
    std::vector<std::uint32_t> order(nc);
    for (std::uint32_t c = 0; c < nc; ++c) order[c] = c;
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return sorted[a] < sorted[b]; });
    for (std::size_t k = 1; k < nc; ++k) {
      if (sorted[order[k]] == sorted[order[k - 1]]) {
        fail("no two hexes on the same points", cell_name(order[k - 1]) + " and " + cell_name(order[k]));
      }
    }
  }

  std::vector<FaceRec> surf;
  for (FaceId f : boundary.faces()) {
    const std::vector<VertexId> fv = boundary.face_vertices(f);
    if (fv.size() != 4) fail("boundary equals the surface", "surface face " + std::to_string(f.idx()) + " is not a quad");
    surf.push_back(make_face({fv[0].idx(), fv[1].idx(), fv[2].idx(), fv[3].idx()}, UINT32_MAX, f.idx()));
  }
  std::sort(surf.begin(), surf.end(), [](const FaceRec& a, const FaceRec& b) { return a.key < b.key; });
  if (surf.size() != bfaces.size()) {
    fail("boundary equals the surface",
         std::to_string(bfaces.size()) + " boundary faces for " + std::to_string(surf.size()) + " surface quads");
  }
  for (std::size_t k = 0; k < surf.size(); ++k) {
    if (surf[k].key != bfaces[k].key) {
      fail("boundary equals the surface",
           "surface face " + std::to_string(surf[k].slot) + " is not a boundary face of the complex");
    }
    if (!same_cycle(surf[k], bfaces[k])) {
      fail("hexes positively oriented",
           "surface face " + std::to_string(surf[k].slot) + " is traversed the other way by " + cell_name(bfaces[k].cell));
    }
  }

  const std::vector<EdgeHex> eh = edge_hexes(mesh);
  for (std::size_t i = 0; i < eh.size(); ++i) st.edges += i == 0 || eh[i].u != eh[i - 1].u || eh[i].v != eh[i - 1].v;
  st.euler =
      static_cast<long>(st.vertices) - static_cast<long>(st.edges) + static_cast<long>(st.faces) - static_cast<long>(st.cells);
  if (st.euler != euler) {
    fail(euler == 1 ? "Euler characteristic of a ball" : "Euler characteristic of the solid",
         "V - E + F - C = " + std::to_string(st.euler) + ", not " + std::to_string(euler));
  }
  return st;
}

std::optional<std::array<std::uint32_t, 8>> cube_hex(const SurfaceMesh& cube) {
  if (cube.num_faces() != 6 || cube.num_vertices() != 8 || cube.num_edges() != 12) return std::nullopt;
  for (VertexId v : cube.vertices()) {
    if (cube.degree(v) != 3) return std::nullopt;
  }
  const std::vector<VertexId> f = cube.face_vertices(FaceId(0u));
  if (f.size() != 4) return std::nullopt;
  // The neighbour of each bottom corner that is not on the bottom face.
  auto up = [&](VertexId v) {
    const HalfedgeId h0 = cube.halfedge(v);
    HalfedgeId h = h0;
    do {
      const VertexId w = cube.to(h);
      if (std::find(f.begin(), f.end(), w) == f.end()) return w.idx();
      h = cube.rotate(h);
    } while (h != h0);
    return UINT32_MAX;
  };
  std::array<std::uint32_t, 8> hx{f[0].idx(), f[3].idx(), f[2].idx(), f[1].idx(), up(f[0]), up(f[3]), up(f[2]), up(f[1])};
  std::array<std::uint32_t, 8> s = hx;
  std::sort(s.begin(), s.end());
  if (s.back() == UINT32_MAX || std::adjacent_find(s.begin(), s.end()) != s.end()) return std::nullopt;
  return hx;
}

}  // namespace hexcycle::hex
