#pragma once
// Minimal PNG writer (8-bit RGB, no dependency, files every viewer opens): each row with the PNG
// filter of smallest absolute sum, then one deflate block with the fixed Huffman codes and
// greedy LZ77 matches (hash chains). Report pictures (flat background, shaded faces) come out a
// little larger than zlib's level 6 makes of them (docs/benchmarks.md, "Pictures").
#include <cstdint>
#include <string>
#include <vector>

namespace hexcycle::io {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel, top row first
  Image() = default;
  Image(int w, int h, std::uint8_t r = 255, std::uint8_t g = 255, std::uint8_t b = 255);
  void set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

// PNG bytes of the image; the same image gives the same bytes. O(pixels).
std::vector<std::uint8_t> encode_png(const Image& image);

// Writes the image through a temporary file. Throws InputError on failure.
void write_png(const std::string& path, const Image& image);

}  // namespace hexcycle::io
