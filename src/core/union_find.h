#pragma once
// Disjoint sets over ids 0..n-1 with path halving; the smaller id of two united sets is the
// root, so roots do not depend on the order of unions.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace hexcycle {

struct UnionFind {
  std::vector<std::uint32_t> parent;
  UnionFind() = default;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  // A new singleton set; returns its id. O(1) amortised.
  std::uint32_t add() {
    parent.push_back(static_cast<std::uint32_t>(parent.size()));
    return parent.back();
  }
  // The root of x's set. Amortised O(log n).
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace hexcycle
