#include "io/png.h"

#include <algorithm>
#include <array>
#include <cstdlib>

#include "io/atomic_file.h"

namespace hexcycle::io {

Image::Image(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b)
    : width(w), height(h), rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

void Image::set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
  rgb[i] = r;
  rgb[i + 1] = g;
  rgb[i + 2] = b;
}

namespace {

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put32(out, crc32(out.data() + start, out.size() - start));
}

// Writes bits least significant first, as deflate packs them (RFC 1951 §3.1.1).
class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void bits(std::uint32_t value, int n) {
    acc_ |= static_cast<std::uint64_t>(value) << fill_;
    fill_ += n;
    while (fill_ >= 8) {
      out_.push_back(static_cast<std::uint8_t>(acc_));
      acc_ >>= 8;
      fill_ -= 8;
    }
  }
  // A Huffman code goes most significant bit first.
  void code(std::uint32_t code, int n) {
    std::uint32_t r = 0;
    for (int i = 0; i < n; ++i) r |= ((code >> i) & 1u) << (n - 1 - i);
    bits(r, n);
  }
  void flush() {
    if (fill_ > 0) bits(0, 8 - fill_);
  }

 private:
  std::vector<std::uint8_t>& out_;
  std::uint64_t acc_ = 0;
  int fill_ = 0;
};

// The fixed literal/length code of RFC 1951 §3.2.6.
void put_literal(BitWriter& w, int sym) {
  if (sym < 144) w.code(0x30 + sym, 8);
  else if (sym < 256) w.code(0x190 + (sym - 144), 9);
  else if (sym < 280) w.code(sym - 256, 7);
  else w.code(0xC0 + (sym - 280), 8);
}

void put_match(BitWriter& w, int length, int distance) {
  static constexpr int len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                       31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static constexpr int len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  static constexpr int dist_base[30] = {1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
                                        193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
  static constexpr int dist_extra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                         6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
  int l = 28;
  while (len_base[l] > length) --l;
  put_literal(w, 257 + l);
  w.bits(static_cast<std::uint32_t>(length - len_base[l]), len_extra[l]);
  int d = 29;
  while (dist_base[d] > distance) --d;
  w.code(static_cast<std::uint32_t>(d), 5);  // fixed distance codes: 5 bits
  w.bits(static_cast<std::uint32_t>(distance - dist_base[d]), dist_extra[d]);
}

// One deflate block with the fixed Huffman codes; matches found greedily through hash chains of
// 3-byte prefixes (window 32 KiB, at most max_chain candidates each). Deterministic.
std::vector<std::uint8_t> deflate_fixed(const std::vector<std::uint8_t>& in) {
  constexpr int kWindow = 32768, kMaxMatch = 258, kMinMatch = 3, kHashBits = 15, kMaxChain = 64;
  std::vector<std::uint8_t> out;
  BitWriter w(out);
  w.bits(1, 1);  // last block
  w.bits(1, 2);  // fixed Huffman codes
  std::vector<std::int32_t> head(std::size_t{1} << kHashBits, -1), prev(in.size(), -1);
  const auto hash = [&](std::size_t i) {
    return ((static_cast<std::uint32_t>(in[i]) << 10) ^ (static_cast<std::uint32_t>(in[i + 1]) << 5) ^ in[i + 2]) &
           ((1u << kHashBits) - 1);
  };
  const auto insert = [&](std::size_t i) {
    if (i + kMinMatch > in.size()) return;
    const std::uint32_t h = hash(i);
    prev[i] = head[h];
    head[h] = static_cast<std::int32_t>(i);
  };
  std::size_t i = 0;
  while (i < in.size()) {
    int best_len = 0, best_dist = 0;
    if (i + kMinMatch <= in.size()) {
      const std::size_t limit = std::min<std::size_t>(kMaxMatch, in.size() - i);
      std::int32_t cand = head[hash(i)];
      for (int chain = 0; cand >= 0 && chain < kMaxChain; ++chain, cand = prev[static_cast<std::size_t>(cand)]) {
        const std::size_t c = static_cast<std::size_t>(cand);
        if (i - c > kWindow) break;
        std::size_t len = 0;
        while (len < limit && in[c + len] == in[i + len]) ++len;
        if (static_cast<int>(len) > best_len) {
          best_len = static_cast<int>(len);
          best_dist = static_cast<int>(i - c);
          if (len == limit) break;
        }
      }
    }
    if (best_len >= kMinMatch) {
      put_match(w, best_len, best_dist);
      for (int k = 0; k < best_len; ++k) insert(i + static_cast<std::size_t>(k));
      i += static_cast<std::size_t>(best_len);
    } else {
      put_literal(w, in[i]);
      insert(i);
      ++i;
    }
  }
  put_literal(w, 256);  // end of block
  w.flush();
  return out;
}

// PNG filter types 0-4 of one row (bpp 3), the one with the smallest sum of |signed bytes|
// (the PNG specification's suggested heuristic), written with its type byte.
void filter_row(const std::uint8_t* row, const std::uint8_t* above, std::size_t n, std::vector<std::uint8_t>& raw) {
  constexpr std::size_t bpp = 3;
  std::array<std::vector<std::uint8_t>, 5> f;
  std::array<std::uint64_t, 5> cost{};
  for (int t = 0; t < 5; ++t) {
    f[t].resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int a = i >= bpp ? row[i - bpp] : 0, b = above ? above[i] : 0, c = (above && i >= bpp) ? above[i - bpp] : 0;
      int pred = 0;
      switch (t) {
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default: break;
      }
      const auto v = static_cast<std::uint8_t>(row[i] - pred);
      f[t][i] = v;
      cost[t] += static_cast<std::uint64_t>(std::abs(static_cast<int>(static_cast<std::int8_t>(v))));
    }
  }
  const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  raw.push_back(static_cast<std::uint8_t>(best));
  raw.insert(raw.end(), f[best].begin(), f[best].end());
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image) {
  std::vector<std::uint8_t> raw;  // per row: filter type byte + filtered row
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  raw.reserve((row + 1) * static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* r = image.rgb.data() + row * static_cast<std::size_t>(y);
    filter_row(r, y > 0 ? r - row : nullptr, row, raw);
  }
  // zlib: header (deflate, 32 KiB window; 0x789C is divisible by 31), one fixed-code block, Adler-32.
  std::vector<std::uint8_t> z{0x78, 0x9C};
  const std::vector<std::uint8_t> d = deflate_fixed(raw);
  z.insert(z.end(), d.begin(), d.end());
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t c : raw) {
    a = (a + c) % 65521u;
    b = (b + a) % 65521u;
  }
  put32(z, (b << 16) | a);
  std::vector<std::uint8_t> out{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(image.width));
  put32(ihdr, static_cast<std::uint32_t>(image.height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filtering, no interlace
  chunk(out, "IHDR", ihdr);
  chunk(out, "IDAT", z);
  chunk(out, "IEND", {});
  return out;
}

void write_png(const std::string& path, const Image& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image);
  AtomicFile f(path);
  f.stream().write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

}  // namespace hexcycle::io
