#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/shapes.h"
#include "io/pictures.h"
#include "io/png.h"
#include "io/render.h"

using namespace hexcycle;
namespace fs = std::filesystem;

TEST_CASE("PNG encoding: signature, chunk layout, and a decoder that agrees") {
  io::Image img(70000 / 3 / 10, 10, 10, 20, 30);  // more than one stored deflate block
  img.set(3, 4, 200, 100, 50);
  const std::vector<std::uint8_t> png = io::encode_png(img);
  REQUIRE(png.size() > 8 + 25 + 12);
  CHECK(png[0] == 0x89);
  CHECK(png[1] == 'P');
  CHECK(std::string(png.begin() + 12, png.begin() + 16) == "IHDR");
  const fs::path p = fs::temp_directory_path() / "hexcycle_render_test.png";
  io::write_png(p.string(), img);
  if (!fs::exists("/usr/bin/python3")) {
    MESSAGE("skipped: /usr/bin/python3 absent, cannot decode the PNG independently");
    return;
  }
  // Python's zlib inflates the IDAT stream; check size and the one coloured pixel.
  const std::string script =
      "import zlib,struct,sys\n"
      "d=open(sys.argv[1],'rb').read()\n"
      "i=8;raw=b''\n"
      "while i<len(d):\n"
      "  n=struct.unpack('>I',d[i:i+4])[0];t=d[i+4:i+8]\n"
      "  if zlib.crc32(d[i+4:i+8+n])&0xffffffff!=struct.unpack('>I',d[i+8+n:i+12+n])[0]: sys.exit(3)\n"
      "  if t==b'IHDR': w,h=struct.unpack('>II',d[i+8:i+16])\n"
      "  if t==b'IDAT': raw+=d[i+8:i+8+n]\n"
      "  i+=12+n\n"
      "px=zlib.decompress(raw)\n"
      "row=1+3*w\n"
      "assert len(px)==row*h\n"
      "o=4*row+1+3*3\n"
      "sys.exit(0 if px[o:o+3]==bytes([200,100,50]) and px[1:4]==bytes([10,20,30]) else 4)\n";
  const fs::path py = fs::temp_directory_path() / "hexcycle_png_check.py";
  std::ofstream(py) << script;
  const std::string cmd = "/usr/bin/python3 " + py.string() + " " + p.string();
  CHECK(WEXITSTATUS(std::system(cmd.c_str())) == 0);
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
