#include "io/hex_pictures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "hex/complex.h"
#include "hex/quality.h"

namespace hexcycle::io {

namespace {

// 5 × 7 dots per glyph, one row per byte, the leftmost dot in bit 4.
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;
};
constexpr std::array<Glyph, 16> kGlyphs = {{
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}},
    {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}},
}};
constexpr std::array<std::uint8_t, 7> kUnknownGlyph = {0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F};

Rgb mix(const Rgb& a, const Rgb& b, double t) {
  Rgb out{};
  for (int k = 0; k < 3; ++k) out[k] = static_cast<std::uint8_t>(std::lround(a[k] + (b[k] - a[k]) * t));
  return out;
}

Rgb pixel(const Image& im, int x, int y) {
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(x));
  return {im.rgb[i], im.rgb[i + 1], im.rgb[i + 2]};
}

void put(Image& im, int x, int y, const Rgb& c) { im.set(x, y, c[0], c[1], c[2]); }

// The hex faces as a renderable mesh over all of mesh.points (so every picture of the mesh
// has the same framing), with one colour per face from its hex's value.
PolyMesh face_mesh(const hex::HexMesh& mesh, const HexFaces& f) {
  PolyMesh m = f.faces;
  m.points = mesh.points;
  return m;
}

}  // namespace

Rgb quality_color(double sj) {
  if (!(sj > 0)) return {90, 20, 90};
  const Rgb red{178, 24, 43}, yellow{250, 215, 110}, blue{40, 100, 175};
  const double t = std::min(1.0, sj);
  return t < 0.5 ? mix(red, yellow, t / 0.5) : mix(yellow, blue, (t - 0.5) / 0.5);
}

int cut_axis(const RenderOptions& o) {
  const double az = o.azimuth_deg * std::numbers::pi / 180, el = o.elevation_deg * std::numbers::pi / 180;
  const std::array<double, 3> toward = {std::abs(std::cos(el) * std::cos(az)), std::abs(std::cos(el) * std::sin(az)),
                                        std::abs(std::sin(el))};
  return static_cast<int>(std::max_element(toward.begin(), toward.end()) - toward.begin());
}

std::vector<std::uint32_t> hexes_behind_cut(const hex::HexMesh& mesh, int axis, const RenderOptions& o) {
  if (mesh.points.empty()) return {};
  double lo = mesh.points[0][axis], hi = lo;
  for (const Vec3& p : mesh.points) {
    lo = std::min(lo, p[axis]);
    hi = std::max(hi, p[axis]);
  }
  const double mid = 0.5 * (lo + hi);
  const double az = o.azimuth_deg * std::numbers::pi / 180, el = o.elevation_deg * std::numbers::pi / 180;
  const std::array<double, 3> toward = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const double sign = toward[static_cast<std::size_t>(axis)] >= 0 ? 1.0 : -1.0;  // the camera's side of the plane
  std::vector<std::uint32_t> out;
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    double c = 0;
    for (std::uint32_t v : mesh.hexes[h]) c += mesh.points.at(v)[axis];
    if (sign * (c / 8 - mid) <= 0) out.push_back(static_cast<std::uint32_t>(h));
  }
  return out;
}

HexFaces outer_faces(const hex::HexMesh& mesh, const std::vector<std::uint32_t>& hexes) {
  struct Entry {
    std::array<std::uint32_t, 4> key;
    std::uint32_t hex;
    std::uint8_t side;
  };
  std::vector<Entry> all;
  all.reserve(6 * hexes.size());
  for (std::uint32_t h : hexes) {
    for (std::uint8_t s = 0; s < 6; ++s) {
      Entry e{};
      for (int k = 0; k < 4; ++k) e.key[k] = mesh.hexes[h][hex::kHexFaces[s][k]];
      std::sort(e.key.begin(), e.key.end());
      e.hex = h;
      e.side = s;
      all.push_back(e);
    }
  }
  std::sort(all.begin(), all.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : (a.hex != b.hex ? a.hex < b.hex : a.side < b.side);
  });
  HexFaces out;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i + 1;
    while (j < all.size() && all[j].key == all[i].key) ++j;
    if (j == i + 1) {
      std::array<std::uint32_t, 4> q{};
      for (int k = 0; k < 4; ++k) q[k] = mesh.hexes[all[i].hex][hex::kHexFaces[all[i].side][k]];
      out.faces.add_face(std::span<const std::uint32_t>(q.data(), 4));
      out.hex.push_back(all[i].hex);
    }
    i = j;
  }
  return out;
}

std::vector<double> scaled_jacobians(const hex::HexMesh& mesh) {
  std::vector<double> sj;
  sj.reserve(mesh.hexes.size());
  for (const hex::HexQuality& q : hex::hex_qualities(mesh)) sj.push_back(q.scaled_jacobian);
  return sj;
}

std::vector<std::uint32_t> worst_hexes(const std::vector<double>& sj, std::size_t count) {
  std::vector<std::uint32_t> ids(sj.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::uint32_t>(i);
  count = std::min(count, ids.size());
  std::partial_sort(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(count), ids.end(),
                    [&](std::uint32_t a, std::uint32_t b) { return sj[a] != sj[b] ? sj[a] < sj[b] : a < b; });
  ids.resize(count);
  return ids;
}

void draw_label(Image& image, int x, int y, const std::string& text, Rgb color, int scale) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto* rows = &kUnknownGlyph;
    for (const Glyph& g : kGlyphs) {
      if (g.c == text[i]) rows = &g.rows;
    }
    const int x0 = x + static_cast<int>(i) * 6 * scale;
    for (int r = 0; r < 7; ++r) {
      for (int c = 0; c < 5; ++c) {
        if (!((*rows)[static_cast<std::size_t>(r)] & (0x10 >> c))) continue;
        for (int dy = 0; dy < scale; ++dy) {
          for (int dx = 0; dx < scale; ++dx) {
            const int px = x0 + c * scale + dx, py = y + r * scale + dy;
            if (px >= 0 && py >= 0 && px < image.width && py < image.height) put(image, px, py, color);
          }
        }
      }
    }
  }
}

Image hex_cut_image(const hex::HexMesh& mesh, const std::vector<double>& sj, const RenderOptions& options) {
  if (sj.size() != mesh.hexes.size()) throw std::invalid_argument("hex_cut_image: one scaled Jacobian per hex expected");
  constexpr int bar_width = 100;
  RenderOptions ro = options;
  ro.width = std::max(16, options.width - bar_width);
  ro.ambient = std::max(ro.ambient, 0.7);  // the colours carry the values: shade them little
  const HexFaces f = outer_faces(mesh, hexes_behind_cut(mesh, cut_axis(options), options));
  std::vector<Rgb> colors;
  colors.reserve(f.hex.size());
  for (std::uint32_t h : f.hex) colors.push_back(quality_color(sj[h]));
  const Image view = render(face_mesh(mesh, f), colors, {}, ro);
  Image out(options.width, options.height, options.background[0], options.background[1], options.background[2]);
  for (int y = 0; y < view.height; ++y) {
    for (int x = 0; x < view.width; ++x) put(out, x, y, pixel(view, x, y));
  }
  // The colour bar: 1 at the top, 0 at the bottom, the colour of inverted hexes below it.
  const int x0 = out.width - bar_width + 12, x1 = x0 + 18;
  const int y0 = out.height * 15 / 100, y1 = out.height * 80 / 100;
  if (out.width >= bar_width + 16 && y1 - y0 > 20) {
    const Rgb ink{30, 30, 30};
    for (int y = y0; y <= y1; ++y) {
      const Rgb c = quality_color(1.0 - static_cast<double>(y - y0) / (y1 - y0) + 1e-9);
      for (int x = x0; x <= x1; ++x) put(out, x, y, (x == x0 || x == x1 || y == y0 || y == y1) ? ink : c);
    }
    for (int k = 0; k <= 4; ++k) {
      const int y = y0 + (y1 - y0) * k / 4;
      for (int x = x1; x <= x1 + 4; ++x) put(out, x, y, ink);
      static const char* const kLabels[] = {"1", "0.75", "0.5", "0.25", "0"};
      draw_label(out, x1 + 8, y - 7, kLabels[k], ink, 2);
    }
    const int ys = y1 + 14;
    for (int y = ys; y < ys + 14 && y < out.height; ++y) {
      for (int x = x0; x <= x1; ++x) put(out, x, y, quality_color(-1));
    }
    draw_label(out, x1 + 8, ys, "<=0", ink, 2);
  }
  return out;
}

Image worst_hexes_image(const hex::HexMesh& mesh, const std::vector<double>& sj, const std::vector<std::uint32_t>& worst,
                        const RenderOptions& options) {
  if (sj.size() != mesh.hexes.size()) throw std::invalid_argument("worst_hexes_image: one scaled Jacobian per hex expected");
  std::vector<std::uint32_t> every(mesh.hexes.size());
  for (std::size_t h = 0; h < every.size(); ++h) every[h] = static_cast<std::uint32_t>(h);
  RenderOptions faint = options;
  faint.edges = false;
  const Image ghost = render(face_mesh(mesh, outer_faces(mesh, every)), {}, {}, faint);
  // The worst hexes alone on a background no shaded colour can have, to tell them apart.
  RenderOptions solid = options;
  solid.edges = true;
  solid.background = {255, 0, 255};
  const HexFaces wf = outer_faces(mesh, worst);
  std::vector<Rgb> colors;
  for (std::uint32_t h : wf.hex) colors.push_back(quality_color(std::min(sj[h], 0.25)));
  const Image top = render(face_mesh(mesh, wf), colors, {}, solid);
  Image out(options.width, options.height);
  const Rgb white{255, 255, 255};
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const Rgb g = pixel(ghost, x, y), t = pixel(top, x, y);
      put(out, x, y, t == solid.background ? mix(g, white, 0.6) : mix(t, g, 0.15));
    }
  }
  return out;
}

}  // namespace hexcycle::io
