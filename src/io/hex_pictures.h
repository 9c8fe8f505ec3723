#pragma once
// Pictures of hex meshes: a cut view (the hexes behind a plane through the centre, faces
// coloured by their hex's scaled Jacobian, with a colour bar) and the worst hexes shown in
// place through a faint boundary.
#include <cstdint>
#include <string>
#include <vector>

#include "hex/hex_mesh.h"
#include "io/render.h"

namespace hexcycle::io {

// The colour of a scaled Jacobian: red at 0 through yellow at 0.5 to blue at 1; values <= 0
// (inverted or degenerate hexes) dark purple. O(1).
Rgb quality_color(double scaled_jacobian);

// The axis (0 x, 1 y, 2 z) the view direction of `options` is closest to: the cut plane is
// normal to it so that the cut faces the camera. O(1).
int cut_axis(const RenderOptions& options);

// The hexes whose centroid lies on the far side (from the camera) of the plane through the
// bounding box centre normal to `axis`, or on it. O(hexes).
std::vector<std::uint32_t> hexes_behind_cut(const hex::HexMesh& mesh, int axis, const RenderOptions& options);

// The faces of `hexes` that are not shared by two of them, each with the hex it bounds, as a
// face list over mesh.points (outward winding). O(hexes log hexes).
struct HexFaces {
  PolyMesh faces;
  std::vector<std::uint32_t> hex;  // per face
};
HexFaces outer_faces(const hex::HexMesh& mesh, const std::vector<std::uint32_t>& hexes);

// The cut view of `mesh` with a colour bar (0 to 1, labelled) on the right; `scaled_jacobian`
// holds one value per hex. The framing is the whole mesh's, so cut and uncut views line up.
// Throws std::invalid_argument if the sizes differ. O(hexes log hexes + pixels).
Image hex_cut_image(const hex::HexMesh& mesh, const std::vector<double>& scaled_jacobian, const RenderOptions& options);

// The `worst` hexes drawn solid in their colours, seen through the mesh's boundary drawn
// faint (an X-ray view): where they are in the part. O(hexes log hexes + pixels).
Image worst_hexes_image(const hex::HexMesh& mesh, const std::vector<double>& scaled_jacobian,
                        const std::vector<std::uint32_t>& worst, const RenderOptions& options);

// The scaled Jacobian of every hex (hex::hex_qualities), by hex id: what the pictures colour by.
// Throws std::invalid_argument for a point index out of range. O(hexes).
std::vector<double> scaled_jacobians(const hex::HexMesh& mesh);

// The `count` hexes with the smallest scaled Jacobian, smallest first (ties by id). O(n log n).
std::vector<std::uint32_t> worst_hexes(const std::vector<double>& scaled_jacobian, std::size_t count);

// Draws `text` (digits, '.', '-', '<', '>', '=' and ' ') with its top left corner at (x, y),
// `scale` pixels per font dot; characters outside that set are drawn as a box. O(text).
void draw_label(Image& image, int x, int y, const std::string& text, Rgb color, int scale = 2);

}  // namespace hexcycle::io
