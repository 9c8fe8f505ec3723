#pragma once
// Pictures of meshes: a small software renderer (orthographic camera, z-buffer, flat
// shading, dark edges, coloured polylines drawn over the surface) producing an Image.
#include <array>
#include <vector>

#include "core/poly_mesh.h"
#include "io/png.h"

namespace hexcycle::io {

using Rgb = std::array<std::uint8_t, 3>;

struct Polyline {
  std::vector<Vec3> points;
  Rgb color{0, 0, 0};
  int width = 1;  // pixels
  bool closed = true;
};

struct RenderOptions {
  int width = 900, height = 700;
  double azimuth_deg = 35, elevation_deg = 25;  // view direction around the bounding box centre
  bool edges = true;
  double ambient = 0.35;  // shade of a face seen edge-on to the light; 1 draws colours as given
  Rgb background{255, 255, 255};
  Rgb edge_color{40, 40, 40};
};

// Renders the faces (triangulated as fans), each with its colour (empty: light grey), and
// the polylines on top (depth-tested with a small bias). O(pixels + covered area).
Image render(const PolyMesh& faces, const std::vector<Rgb>& face_colors, const std::vector<Polyline>& lines,
             const RenderOptions& options);

// A distinct colour for index i (golden-ratio hue steps), deterministic.
Rgb palette(std::size_t i);

}  // namespace hexcycle::io
