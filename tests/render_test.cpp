#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>
#include <vector>

#include "core/shapes.h"
#include "hex/hex_mesh.h"
#include "io/hex_pictures.h"
#include "io/job.h"
#include "io/pictures.h"
#include "io/png.h"
#include "io/render.h"
#include "io/report_html.h"
#include "io/run_job.h"

using namespace hexcycle;
namespace fs = std::filesystem;

namespace {

// Decodes the PNG at `png` with Python's zlib and PNG's unfiltering (written here, independently
// of the encoder) into `rgb_out`; returns false when Python is absent.
bool decode_with_python(const fs::path& png, const fs::path& rgb_out) {
  if (!fs::exists("/usr/bin/python3")) return false;
  const std::string script =
      "import zlib,struct,sys\n"
      "d=open(sys.argv[1],'rb').read()\n"
      "assert d[:8]==b'\\x89PNG\\r\\n\\x1a\\n'\n"
      "i=8;raw=b''\n"
      "while i<len(d):\n"
      "  n=struct.unpack('>I',d[i:i+4])[0];t=d[i+4:i+8]\n"
      "  if zlib.crc32(d[i+4:i+8+n])&0xffffffff!=struct.unpack('>I',d[i+8+n:i+12+n])[0]: sys.exit(3)\n"
      "  if t==b'IHDR': w,h=struct.unpack('>II',d[i+8:i+16]); assert d[i+16:i+21]==bytes([8,2,0,0,0])\n"
      "  if t==b'IDAT': raw+=d[i+8:i+8+n]\n"
      "  i+=12+n\n"
      "px=zlib.decompress(raw)\n"
      "row=3*w\n"
      "assert len(px)==(row+1)*h\n"
      "out=bytearray();prev=bytearray(row)\n"
      "for y in range(h):\n"
      "  t=px[y*(row+1)];f=px[y*(row+1)+1:(y+1)*(row+1)];cur=bytearray(row)\n"
      "  for x in range(row):\n"
      "    a=cur[x-3] if x>=3 else 0;b=prev[x];c=prev[x-3] if x>=3 else 0\n"
      "    if t==0: p=0\n"
      "    elif t==1: p=a\n"
      "    elif t==2: p=b\n"
      "    elif t==3: p=(a+b)//2\n"
      "    elif t==4:\n"
      "      q=a+b-c;pa,pb,pc=abs(q-a),abs(q-b),abs(q-c)\n"
      "      p=a if pa<=pb and pa<=pc else (b if pb<=pc else c)\n"
      "    else: sys.exit(5)\n"
      "    cur[x]=(f[x]+p)&255\n"
      "  out+=cur;prev=cur\n"
      "open(sys.argv[2],'wb').write(out)\n";
  const fs::path py = fs::temp_directory_path() / "hexcycle_png_check.py";
  std::ofstream(py) << script;
  const std::string cmd = "/usr/bin/python3 " + py.string() + " " + png.string() + " " + rgb_out.string();
  const int rc = std::system(cmd.c_str());
  CHECK(WEXITSTATUS(rc) == 0);
  return true;
}

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("PNG encoding: signature, chunk layout, and an independent decoder gives the pixels back") {
  // Flat areas (long matches), a gradient (filters), noise (literals), and more than 32 KiB per
  // stretch of one colour (matches at the window's end).
  io::Image img(300, 80, 10, 20, 30);
  std::uint32_t seed = 12345;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (y < 20) continue;
      if (y < 40) img.set(x, y, static_cast<std::uint8_t>(x), static_cast<std::uint8_t>(2 * y), static_cast<std::uint8_t>(x + y));
      else if (y < 50) {
        seed = seed * 1664525u + 1013904223u;
        img.set(x, y, static_cast<std::uint8_t>(seed >> 24), static_cast<std::uint8_t>(seed >> 16),
                static_cast<std::uint8_t>(seed >> 8));
      }
    }
  }
  img.set(3, 4, 200, 100, 50);
  const std::vector<std::uint8_t> png = io::encode_png(img);
  REQUIRE(png.size() > 8 + 25 + 12);
  CHECK(png[0] == 0x89);
  CHECK(png[1] == 'P');
  CHECK(std::string(png.begin() + 12, png.begin() + 16) == "IHDR");
  CHECK(io::encode_png(img) == png);  // deterministic
  const fs::path p = fs::temp_directory_path() / "hexcycle_render_test.png";
  const fs::path rgb = fs::temp_directory_path() / "hexcycle_render_test.rgb";
  io::write_png(p.string(), img);
  CHECK(read_bytes(p) == png);
  if (!decode_with_python(p, rgb)) {
    MESSAGE("skipped: /usr/bin/python3 absent, cannot decode the PNG independently");
    return;
  }
  CHECK(read_bytes(rgb) == img.rgb);
  // Tiny and one-pixel images, and one of a single colour.
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{2, 1}, std::pair{1, 3}, std::pair{400, 300}}) {
    io::Image t(w, h, 7, 8, 9);
    io::write_png(p.string(), t);
    REQUIRE(decode_with_python(p, rgb));
    CHECK(read_bytes(rgb) == t.rgb);
    if (w == 400) CHECK(fs::file_size(p) < 3600);  // 360,000 bytes of one colour: under 1%
  }
}

TEST_CASE("a rendered picture is compressed: under a tenth of its pixel bytes") {
  const SurfaceMesh cube = SurfaceMesh::from_poly(box_surface(3, 2, 1));
  io::RenderOptions o;
  o.width = 600;
  o.height = 400;
  const io::Image img = io::render(cube.to_poly(), {}, {}, o);
  const std::vector<std::uint8_t> png = io::encode_png(img);
  CHECK(png.size() * 10 < img.rgb.size());
  const fs::path p = fs::temp_directory_path() / "hexcycle_render_cube.png";
  const fs::path rgb = fs::temp_directory_path() / "hexcycle_render_cube.rgb";
  io::write_png(p.string(), img);
  if (decode_with_python(p, rgb)) CHECK(read_bytes(rgb) == img.rgb);
}

TEST_CASE("rendering a cube covers the centre and leaves the corners as background") {
  const SurfaceMesh cube = SurfaceMesh::from_poly(box_surface(1, 1, 1));
  io::RenderOptions o;
  o.width = 200;
  o.height = 150;
  const io::Image img = io::render(cube.to_poly(), {}, {}, o);
  auto px = [&](int x, int y) {
    const std::size_t i = (static_cast<std::size_t>(y) * 200 + static_cast<std::size_t>(x)) * 3;
    return std::array<int, 3>{img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
  };
  CHECK(px(0, 0) == std::array<int, 3>{255, 255, 255});
  CHECK(px(100, 75) != std::array<int, 3>{255, 255, 255});
  // Chord lines: one polyline per chord, twice as many points as the chord is long.
  const auto lines = io::chord_polylines(cube, compute_chords(cube));
  REQUIRE(lines.size() == 3);
  for (const auto& l : lines) CHECK(l.points.size() == 8);
}

namespace {

// n × n × n unit cubes, VTK corner order.
hex::HexMesh cube_grid(std::uint32_t n) {
  hex::HexMesh m;
  const std::uint32_t s = n + 1;
  for (std::uint32_t k = 0; k <= n; ++k)
    for (std::uint32_t j = 0; j <= n; ++j)
      for (std::uint32_t i = 0; i <= n; ++i) m.points.push_back({double(i), double(j), double(k)});
  const auto id = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return (k * s + j) * s + i; };
  for (std::uint32_t k = 0; k < n; ++k)
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint32_t i = 0; i < n; ++i) {
        m.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                           id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
      }
  return m;
}

std::array<int, 3> pixel_at(const io::Image& img, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)) * 3;
  return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

}  // namespace

TEST_CASE("hex pictures: outer faces point out, the cut keeps the far half") {
  const hex::HexMesh m = cube_grid(2);
  std::vector<std::uint32_t> all(m.hexes.size());
  for (std::uint32_t h = 0; h < all.size(); ++h) all[h] = h;
  const io::HexFaces f = io::outer_faces(m, all);
  REQUIRE(f.faces.num_faces() == 24);  // 6 sides of 2 × 2 quads
  for (std::size_t q = 0; q < f.faces.num_faces(); ++q) {
    const auto v = f.faces.face(q);
    Vec3 n{}, c{};
    for (std::size_t i = 0; i < 4; ++i) {
      n += cross(m.points[v[i]], m.points[v[(i + 1) % 4]]);
      c += m.points[v[i]] * 0.25;
    }
    CHECK(dot(n, c - Vec3{1, 1, 1}) > 0);  // the grid's centre is (1, 1, 1)
  }
  io::RenderOptions o;  // the default view looks mostly along x, from x > 0
  CHECK(io::cut_axis(o) == 0);
  const std::vector<std::uint32_t> behind = io::hexes_behind_cut(m, 0, o);
  CHECK(behind == std::vector<std::uint32_t>{0, 2, 4, 6});  // centroid x = 0.5
  CHECK(io::outer_faces(m, behind).faces.num_faces() == 16);
  o.azimuth_deg = 180 + 35;  // from x < 0: the other half
  CHECK(io::hexes_behind_cut(m, 0, o) == std::vector<std::uint32_t>{1, 3, 5, 7});
  o.azimuth_deg = 80;
  CHECK(io::cut_axis(o) == 1);
  o.elevation_deg = 70;
  CHECK(io::cut_axis(o) == 2);
}

TEST_CASE("hex pictures: the cut view is coloured by scaled Jacobian and has its colour bar; the worst hex shows through") {
  const hex::HexMesh m = cube_grid(3);
  std::vector<double> sj(m.hexes.size(), 1.0);
  sj[13] = 0.05;  // the centre hex
  io::RenderOptions o;
  o.width = 400;
  o.height = 300;
  const io::Image cut = io::hex_cut_image(m, sj, o);
  REQUIRE(cut.width == 400);
  // The view (left of the bar) shows cubes in the colour of 1, shaded: mostly blue over red.
  int blue = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 300; ++x) {
      const auto p = pixel_at(cut, x, y);
      blue += p[2] > p[0] + 40 ? 1 : 0;
    }
  CHECK(blue > 300 * 300 / 5);
  // The bar: the colour of 1 at its top, of about 0 at its bottom, the inverted swatch below.
  const int x0 = 400 - 100 + 12, y0 = 300 * 15 / 100, y1 = 300 * 80 / 100;
  const io::Rgb top = io::quality_color(1.0), bottom = io::quality_color(0.01);
  const auto t = pixel_at(cut, x0 + 9, y0 + 1);
  CHECK(std::abs(t[0] - top[0]) <= 3);
  CHECK(std::abs(t[2] - top[2]) <= 3);
  const auto b = pixel_at(cut, x0 + 9, y1 - 1);
  CHECK(std::abs(b[0] - bottom[0]) <= 3);
  CHECK(std::abs(b[2] - bottom[2]) <= 3);
  const io::Rgb inv = io::quality_color(-0.5);
  CHECK(pixel_at(cut, x0 + 9, y1 + 20) == std::array<int, 3>{inv[0], inv[1], inv[2]});
  // The centre hex is behind the cut (its centroid is on the plane): its red face is in view.
  bool red = false;
  for (int y = 0; y < 300 && !red; ++y)
    for (int x = 0; x < 300 && !red; ++x) {
      const auto p = pixel_at(cut, x, y);
      red = p[0] > p[2] + 60 && p[0] > p[1] + 60;
    }
  CHECK(red);

  CHECK(io::worst_hexes(sj, 3) == std::vector<std::uint32_t>{13, 0, 1});
  const io::Image w = io::worst_hexes_image(m, sj, {13}, o);
  // The centre hex, inside the block, shows through the faint boundary at the picture's centre;
  // a corner of the block's silhouette is light grey.
  const auto c = pixel_at(w, 200, 150);
  CHECK(c[0] > c[2] + 40);
  int light = 0;
  for (int x = 0; x < 400; ++x) {
    const auto p = pixel_at(w, x, 60);
    light += (p[0] > 200 && p[0] < 255 && std::abs(p[0] - p[2]) < 30) ? 1 : 0;
  }
  CHECK(light > 20);
  CHECK_THROWS_AS(io::hex_cut_image(m, {}, o), std::invalid_argument);
}

TEST_CASE("labels: each glyph's dots, unknown characters as a box") {
  io::Image img(40, 10);
  io::draw_label(img, 0, 0, "1", {0, 0, 0}, 1);
  int dots = 0;
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 40; ++x) dots += pixel_at(img, x, y)[0] == 0 ? 1 : 0;
  CHECK(dots == 10);
  io::Image box(40, 10);
  io::draw_label(box, 0, 0, "x", {0, 0, 0}, 1);
  dots = 0;
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 40; ++x) dots += pixel_at(box, x, y)[0] == 0 ? 1 : 0;
  CHECK(dots == 5 + 5 + 5 * 2);  // top and bottom rows, two sides of the five rows between
}

namespace {

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("report.html: a summary row per component, a failure once in red, SVG histograms, relative paths") {
  const fs::path dir = fs::absolute(fs::temp_directory_path() / "hexcycle_report_page");
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  fs::create_directories(dir / "models");
  std::ofstream(dir / "models" / "good.obj") << "# the source; only its path matters\n";
  using nlohmann::json;
  json sj_counts = json::array(), sj_edges = json::array(), k_counts = json::array();
  for (int b = 0; b <= 20; ++b) sj_edges.push_back(-1.0 + 0.1 * b);
  for (int b = 0; b < 20; ++b) sj_counts.push_back(b >= 14 ? b - 13 : 0);  // 6 non-empty bins
  for (int b = 0; b < 10; ++b) k_counts.push_back(b < 3 ? 5 : 0);
  const json k_edges = {3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 10.0, 20.0, 50.0, 100.0, 1e30};
  const std::string reason = "no perfect cycle elimination scheme within 7 backtracks";
  json report = {{"job", "page <test>"},
                 {"hexcycle_version", "9.9"},
                 {"failed", 1},
                 {"components",
                  {{{"name", "good"},
                    {"status", "meshed"},
                    {"source", (dir / "models" / "good.obj").string()},
                    {"quads", 96},
                    {"hex",
                     {{"hexes", 160},
                      {"quality",
                       {{"min_scaled_jacobian", 0.5},
                        {"avg_scaled_jacobian", 0.875},
                        {"avg_condition", 3.5},
                        {"max_condition", 4.25},
                        {"histogram",
                         {{"scaled_jacobian", {{"edges", sj_edges}, {"counts", sj_counts}}},
                          {"condition", {{"edges", k_edges}, {"counts", k_counts}}}}}}}}},
                    {"pictures", {{{"file", "good.surface.png"}, {"caption", "the surface"}}}},
                    {"outputs", {(dir / "out" / "good.hex.vtk").string()}}},
                   {{"name", "bad"},
                    {"status", "failed"},
                    {"source", "shape:ball"},
                    {"quads", 12},
                    {"hex", {{"status", "failed"}, {"stage", "hex"}, {"reason", reason}}},
                    {"failure", {{"stage", "hex"}, {"reason", reason}}}}}}};
  io::write_report_html((dir / "out" / "report.html").string(), report);
  const std::string page = read_text(dir / "out" / "report.html");
  CHECK(page.find("<title>hexcycle report: page &lt;test&gt;</title>") != std::string::npos);
  const std::size_t table = page.find("<table class=\"summary\">");
  REQUIRE(table != std::string::npos);
  const std::string summary = page.substr(table, page.find("</table>", table) - table);
  CHECK(occurrences(summary, "<tr") == 3);  // the header and one row per component
  CHECK(occurrences(summary, "<tr class=\"failed\">") == 1);
  CHECK(summary.find("<td>0.875</td>") != std::string::npos);
  CHECK(summary.find("<td>4.25</td>") != std::string::npos);
  // The reason: once in the summary, once in the component's section (the report has it twice).
  CHECK(occurrences(page, reason) == 2);
  CHECK(occurrences(page, "<p class=\"failure\">hex: " + reason + "</p>") == 1);
  // Two charts for the component with hexes; bars only for the non-empty bins.
  CHECK(occurrences(page, "<svg class=\"hist\"") == 2);
  const std::size_t svg = page.find("<svg class=\"hist\"");
  const std::string chart = page.substr(svg, page.find("</svg>", svg) - svg);
  CHECK(occurrences(chart, "<rect") == 6);
  const std::size_t svg2 = page.find("<svg class=\"hist\"", svg + 1);
  CHECK(occurrences(page.substr(svg2, page.find("</svg>", svg2) - svg2), "<rect") == 3);
  // Paths relative to the page, none absolute.
  CHECK(page.find("<img src=\"good.surface.png\"") != std::string::npos);
  CHECK(page.find("href=\"good.hex.vtk\"") != std::string::npos);
  CHECK(page.find("from ../models/good.obj") != std::string::npos);
  CHECK(page.find("from shape:ball") != std::string::npos);  // not a file: as it is
  CHECK(page.find(dir.string()) == std::string::npos);
}

TEST_CASE("run_job: the report lists the surface, cut and worst-hex pictures, and the page shows them") {
  const fs::path dir = fs::absolute(fs::temp_directory_path() / "hexcycle_report_run");
  fs::remove_all(dir);
  const io::Job job = io::parse_job(
      "{\"components\": [{\"name\": \"s\", \"shape\": {\"type\": \"sphere\", \"cells\": [3]}}],"
      " \"output\": {\"directory\": \"" +
          (dir / "out").string() + "\", \"surface\": [\"obj\"]}}",
      (dir / "job.json").string());
  const io::RunResult r = io::run_job(job);
  REQUIRE(r.failed == 0);
  const auto& pictures = r.report["components"][0]["pictures"];
  REQUIRE(pictures.size() == 3);
  const std::string page = read_text(dir / "out" / "report.html");
  for (const auto& p : pictures) {
    const std::string file = p["file"].get<std::string>();
    CHECK(fs::exists(dir / "out" / file));
    CHECK(page.find("<img src=\"" + file + "\"") != std::string::npos);
  }
  CHECK(pictures[1]["file"] == "s.hex-cut.png");
  CHECK(pictures[2]["file"] == "s.hex-worst.png");
  // A second run without pictures removes them.
  io::Job plain = job;
  plain.output.pictures = false;
  (void)io::run_job(plain);
  CHECK_FALSE(fs::exists(dir / "out" / "s.hex-cut.png"));
  CHECK_FALSE(fs::exists(dir / "out" / "s.surface.png"));
}
