#include "io/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace hexcycle::io {

Rgb palette(std::size_t i) {
  const double h = std::fmod(0.13 + 0.61803398875 * static_cast<double>(i), 1.0) * 6.0;
  const double s = 0.65, v = 0.85;
  const int k = static_cast<int>(h);
  const double f = h - k;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (k) {
    case 0:
      r = v;
      g = t;
      b = p;
      break;
    case 1:
      r = q;
      g = v;
      b = p;
      break;
    case 2:
      r = p;
      g = v;
      b = t;
      break;
    case 3:
      r = p;
      g = q;
      b = v;
      break;
    case 4:
      r = t;
      g = p;
      b = v;
      break;
    default:
      r = v;
      g = p;
      b = q;
      break;
  }
  return {static_cast<std::uint8_t>(r * 255), static_cast<std::uint8_t>(g * 255), static_cast<std::uint8_t>(b * 255)};
}

namespace {

struct Camera {
  Vec3 centre, right, up, toward;  // toward: from the scene to the viewer
  double scale = 1;
  double cx = 0, cy = 0;
  // Screen x, y in pixels and depth (larger is nearer).
  Vec3 project(const Vec3& p) const {
    const Vec3 d = p - centre;
    return {cx + scale * dot(d, right), cy - scale * dot(d, up), dot(d, toward)};
  }
};

Camera make_camera(const std::vector<Vec3>& pts, const RenderOptions& o) {
  Camera c;
  BoundingBox box;
  for (const Vec3& p : pts) box.add(p);
  c.centre = box.empty() ? Vec3{} : (box.lo + box.hi) * 0.5;
  const double az = o.azimuth_deg * std::numbers::pi / 180, el = o.elevation_deg * std::numbers::pi / 180;
  c.toward = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  c.right = normalized(cross(Vec3{0, 0, 1}, c.toward));
  if (norm(c.right) == 0) c.right = {1, 0, 0};
  c.up = cross(c.toward, c.right);
  double rx = 0, ry = 0;
  for (const Vec3& p : pts) {
    rx = std::max(rx, std::abs(dot(p - c.centre, c.right)));
    ry = std::max(ry, std::abs(dot(p - c.centre, c.up)));
  }
  const double margin = 0.92;
  c.scale = margin * std::min(o.width / (2 * std::max(rx, 1e-12)), o.height / (2 * std::max(ry, 1e-12)));
  c.cx = o.width / 2.0;
  c.cy = o.height / 2.0;
  return c;
}

class Raster {
 public:
  Raster(const RenderOptions& o)
      : image_(o.width, o.height, o.background[0], o.background[1], o.background[2]),
        depth_(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height), -std::numeric_limits<double>::infinity()) {
  }

  void triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Rgb& color) {
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(area) < 1e-12) return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(image_.width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(image_.height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
        const double w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z + w1 * b.z + w2 * c.z;
        double& d = depth_[static_cast<std::size_t>(y) * static_cast<std::size_t>(image_.width) + static_cast<std::size_t>(x)];
        if (z > d) {
          d = z;
          image_.set(x, y, color[0], color[1], color[2]);
        }
      }
    }
  }

  void line(const Vec3& a, const Vec3& b, const Rgb& color, int width, double bias) {
    const double len = std::max(std::abs(b.x - a.x), std::abs(b.y - a.y));
    const int steps = std::max(1, static_cast<int>(std::ceil(len)));
    const int r = width / 2;
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      const double x = a.x + t * (b.x - a.x), y = a.y + t * (b.y - a.y), z = a.z + t * (b.z - a.z);
      for (int dy = -r; dy <= width - 1 - r; ++dy) {
        for (int dx = -r; dx <= width - 1 - r; ++dx) {
          const int px = static_cast<int>(std::floor(x)) + dx, py = static_cast<int>(std::floor(y)) + dy;
          if (px < 0 || py < 0 || px >= image_.width || py >= image_.height) continue;
          const double d =
              depth_[static_cast<std::size_t>(py) * static_cast<std::size_t>(image_.width) + static_cast<std::size_t>(px)];
          if (z + bias >= d) image_.set(px, py, color[0], color[1], color[2]);
        }
      }
    }
  }

  Image take() { return std::move(image_); }

 private:
  Image image_;
  std::vector<double> depth_;
};

}  // namespace

Image render(const PolyMesh& faces, const std::vector<Rgb>& face_colors, const std::vector<Polyline>& lines,
             const RenderOptions& options) {
  std::vector<Vec3> all = faces.points;
  for (const Polyline& l : lines) all.insert(all.end(), l.points.begin(), l.points.end());
  const Camera cam = make_camera(all, options);
  Raster raster(options);
  std::vector<Vec3> screen(faces.points.size());
  for (std::size_t i = 0; i < faces.points.size(); ++i) screen[i] = cam.project(faces.points[i]);
  const Vec3 light = normalized(cam.toward * 0.8 + cam.up * 0.4 + cam.right * 0.2);
  // Depth bias of about three pixels' worth of depth, so that edges on faces slanted to the
  // view are not hidden by their own face.
  const double bias = 3.0 / cam.scale;
  for (std::size_t f = 0; f < faces.num_faces(); ++f) {
    auto fv = faces.face(f);
    Vec3 n{};
    for (std::size_t i = 0; i < fv.size(); ++i) {
      n += cross(faces.points[fv[i]], faces.points[fv[(i + 1) % fv.size()]]);
    }
    const double shade = options.ambient + (1 - options.ambient) * std::abs(dot(normalized(n), light));
    const Rgb base = f < face_colors.size() ? face_colors[f] : Rgb{205, 210, 220};
    const Rgb c{static_cast<std::uint8_t>(base[0] * shade), static_cast<std::uint8_t>(base[1] * shade),
                static_cast<std::uint8_t>(base[2] * shade)};
    for (std::size_t i = 1; i + 1 < fv.size(); ++i) raster.triangle(screen[fv[0]], screen[fv[i]], screen[fv[i + 1]], c);
  }
  if (options.edges) {
    for (std::size_t f = 0; f < faces.num_faces(); ++f) {
      auto fv = faces.face(f);
      for (std::size_t i = 0; i < fv.size(); ++i) {
        raster.line(screen[fv[i]], screen[fv[(i + 1) % fv.size()]], options.edge_color, 1, bias);
      }
    }
  }
  for (const Polyline& l : lines) {
    const std::size_t n = l.points.size();
    for (std::size_t i = 0; i + (l.closed ? 0 : 1) < n; ++i) {
      raster.line(cam.project(l.points[i]), cam.project(l.points[(i + 1) % n]), l.color, l.width, 4 * bias);
    }
  }
  return raster.take();
}

}  // namespace hexcycle::io
