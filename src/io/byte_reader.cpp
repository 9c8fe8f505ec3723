#include "io/byte_reader.h"

#include <cmath>

namespace hexcycle::io {

std::size_t bin_size(BinType t) {
  switch (t) {
    case BinType::i8:
    case BinType::u8: return 1;
    case BinType::i16:
    case BinType::u16: return 2;
    case BinType::i32:
    case BinType::u32:
    case BinType::f32: return 4;
    case BinType::i64:
    case BinType::u64:
    case BinType::f64: return 8;
  }
  return 1;
}

std::optional<BinType> bin_type_named(std::string_view name, const std::array<std::string_view, 10>& names) {
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (!names[k].empty() && names[k] == name) return static_cast<BinType>(k);
  }
  return std::nullopt;
}

double ByteReader::real(BinType t, std::string_view what) {
  switch (t) {
    case BinType::f32: return static_cast<double>(get<float>(what));
    case BinType::f64: return get<double>(what);
    default: return static_cast<double>(integer(t, what));
  }
}

long long ByteReader::integer(BinType t, std::string_view what) {
  const std::size_t at = pos_;
  switch (t) {
    case BinType::i8: return get<std::int8_t>(what);
    case BinType::u8: return get<std::uint8_t>(what);
    case BinType::i16: return get<std::int16_t>(what);
    case BinType::u16: return get<std::uint16_t>(what);
    case BinType::i32: return get<std::int32_t>(what);
    case BinType::u32: return get<std::uint32_t>(what);
    case BinType::i64: return get<std::int64_t>(what);
    case BinType::u64: {
      const std::uint64_t v = get<std::uint64_t>(what);
      if (v > static_cast<std::uint64_t>(INT64_MAX))
        fail_at(at, std::string(what) + " " + std::to_string(v) + " is out of range");
      return static_cast<long long>(v);
    }
    case BinType::f32:
    case BinType::f64: {
      const double v = t == BinType::f32 ? static_cast<double>(get<float>(what)) : get<double>(what);
      if (!(std::abs(v) < 9e15) || v != std::floor(v)) fail_at(at, std::string(what) + " is not an integer");
      return static_cast<long long>(v);
    }
  }
  return 0;
}

}  // namespace hexcycle::io
