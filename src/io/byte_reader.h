#pragma once
// Reading fixed-size binary numbers from a file held in memory, with the byte offset at hand for
// messages, for the binary readers (STL, PLY, legacy VTK, VTU, MSH).
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "core/errors.h"

namespace hexcycle::io {

// The binary number types of the formats we read.
enum class BinType : std::uint8_t { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };
// Bytes of one value of type t. O(1).
std::size_t bin_size(BinType t);
// The type whose name in `names` (given in BinType order: i8 u8 i16 u16 i32 u32 i64 u64 f32 f64;
// "" for none) is `name`, or nullopt. O(1).
std::optional<BinType> bin_type_named(std::string_view name, const std::array<std::string_view, 10>& names);
// True for f32 and f64.
inline bool bin_is_real(BinType t) { return t == BinType::f32 || t == BinType::f64; }

class ByteReader {
 public:
  // `data` must outlive the reader; `path` names the file in errors; `big_endian` the byte order.
  ByteReader(std::string path, std::string_view data, bool big_endian) : path_(std::move(path)), data_(data), big_(big_endian) {}

  std::size_t offset() const { return pos_; }
  void seek(std::size_t to) { pos_ = to; }
  std::size_t remaining() const { return pos_ < data_.size() ? data_.size() - pos_ : 0; }
  const std::string& path() const { return path_; }

  // InputError "at byte <offset>: <what>" (line 0: the file has no lines here).
  [[noreturn]] void fail(const std::string& what) const { fail_at(pos_, what); }
  [[noreturn]] void fail_at(std::size_t at, const std::string& what) const {
    throw InputError(path_, 0, "at byte " + std::to_string(at) + ": " + what);
  }
  // Throws "file ends inside <what>" unless `bytes` more bytes are there.
  void need(std::size_t bytes, std::string_view what) const {
    if (remaining() < bytes) {
      fail("file ends inside " + std::string(what) + " (" + std::to_string(bytes) + " bytes needed, " +
           std::to_string(remaining()) + " left)");
    }
  }

  // One value of C++ type T in the file's byte order. Throws at the end of the data.
  template <class T>
  T get(std::string_view what) {
    static_assert(std::is_arithmetic_v<T>);
    need(sizeof(T), what);
    unsigned char b[sizeof(T)];
    std::memcpy(b, data_.data() + pos_, sizeof(T));
    if (big_ != (std::endian::native == std::endian::big)) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    pos_ += sizeof(T);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  // One value of type t as a double (reals) or as an integer (exact up to 2^63; an u64 above
  // that is refused). Throws at the end of the data.
  double real(BinType t, std::string_view what);
  long long integer(BinType t, std::string_view what);

 private:
  std::string path_;
  std::string_view data_;
  std::size_t pos_ = 0;
  bool big_ = false;
};

}  // namespace hexcycle::io
