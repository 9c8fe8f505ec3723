#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>
#include <vector>

#include "core/shapes.h"
#include "io/pictures.h"
#include "io/png.h"
#include "io/render.h"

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
