#pragma once
// What the readers take at most, in one place (the README's "Limits" lists them with the
// output limits of pipeline::Limits and the option bounds of docs/jobs.md).
#include <cstdint>

namespace hexcycle::io {

// The largest element or node count a reader accepts: ids are 32-bit, with the top value kept
// for "no id" (core/ids.h).
inline constexpr long long kMaxCount = static_cast<long long>(UINT32_MAX) - 1;

// The largest file a reader takes (4 GiB): every format we read holds far fewer elements than the
// 32-bit ids allow in that size.
inline constexpr std::uintmax_t kMaxInputBytes = std::uintmax_t{4} << 30;

// Arrays and objects nest at most this deep in a job or an instance (theirs nest 4 deep).
inline constexpr int kMaxJsonDepth = 64;

// The most nodes a DIMACS file may declare: the solver's arrays take tens of bytes a node, so
// this is a few GiB (a file's arcs are bounded by its size).
inline constexpr long long kMaxFlowNodes = 1LL << 27;

// The largest coordinate magnitude is core's kMaxCoordinate (core/poly_mesh.h).

}  // namespace hexcycle::io
