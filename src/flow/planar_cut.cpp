#include "flow/planar_cut.h"

#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>

namespace hexcycle::flow {
namespace {

void check_lengths(const std::vector<std::int64_t>& length, std::size_t edges) {
  if (length.size() != edges) throw std::invalid_argument("planar separator: length needs one entry per edge");
  std::int64_t total = 0;
  for (std::size_t e = 0; e < length.size(); ++e) {
    if (length[e] < 0) throw std::invalid_argument("planar separator: edge " + std::to_string(e) + " has a negative length");
    if (length[e] > (std::int64_t{1} << 62) - total)
      throw std::invalid_argument("planar separator: lengths sum past 2^62 at edge " + std::to_string(e));
    total += length[e];
  }
}

}  // namespace

PlanarSeparator::PlanarSeparator(PlanarGraph g) : g_(std::move(g)) {
  const std::size_t darts = g_.tail.size();
  if (darts % 2 || g_.next.size() != darts || g_.face.size() != darts || g_.length.size() != darts / 2)
    throw std::invalid_argument("planar separator: tail, next and face need one entry per dart, length one per edge");
  std::vector<char> hit(darts, 0);
  for (std::size_t d = 0; d < darts; ++d) {
    if (g_.tail[d] >= g_.num_vertices || g_.face[d] >= g_.num_faces || g_.next[d] >= darts || hit[g_.next[d]]++)
      throw std::invalid_argument("planar separator: dart " + std::to_string(d) +
                                  " has an index out of range or next is not a permutation");
    if (g_.face[g_.next[d]] != g_.face[d] || g_.tail[g_.next[d]] != g_.tail[d ^ 1])
      throw std::invalid_argument("planar separator: dart " + std::to_string(d) +
                                  " and its next do not follow each other on one face");
  }
  check_lengths(g_.length, darts / 2);
}

PlanarCut PlanarSeparator::cut(const std::vector<std::uint8_t>& region, bool certify) const {
  return cut(region, g_.length, certify);
}

PlanarCut PlanarSeparator::cut(const std::vector<std::uint8_t>& region, const std::vector<std::int64_t>& length,
                               bool certify) const {
  check_lengths(length, g_.tail.size() / 2);
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t nf = g_.num_faces;
  const auto ne = static_cast<std::uint32_t>(length.size());
  if (region.size() != nf) throw std::invalid_argument("planar separator: region needs one entry per face");
  bool has[3] = {false, false, false};
  for (std::uint32_t f = 0; f < nf; ++f) {
    if (region[f] > 2) throw std::invalid_argument("planar separator: region of face " + std::to_string(f) + " is not 0, 1 or 2");
    has[region[f]] = true;
  }
  if (!has[1] || !has[2])
    throw std::invalid_argument(std::string("planar separator: region ") + (has[1] ? "2" : "1") + " is empty");
  // Flow nodes: 0 the source (S), 1 the sink (T), then the free faces in ascending order.
  std::vector<std::uint32_t> node_of(nf);
  std::uint32_t nodes = 2;
  for (std::uint32_t f = 0; f < nf; ++f) node_of[f] = region[f] == 1 ? 0 : region[f] == 2 ? 1 : nodes++;
  FlowProblem p;
  p.num_nodes = nodes;
  p.source = 0;
  p.sink = 1;
  p.arcs.reserve(2 * static_cast<std::size_t>(ne));
  for (std::uint32_t e = 0; e < ne; ++e) {
    const std::uint32_t a = node_of[g_.face[2 * e]], b = node_of[g_.face[2 * e + 1]];
    if (a == b) continue;
    p.arcs.push_back({a, b, length[e]});
    p.arcs.push_back({b, a, length[e]});  // the reverse right after: one residual pair
  }
  const CutResult r = min_cut(p, certify);
  if (certify) {
    if (const std::string why = verify_cut(p, r); !why.empty())
      throw std::logic_error("planar separator: the minimum cut's certificate fails: " + why);
  }
  PlanarCut out;
  out.face_side.resize(nf);
  for (std::uint32_t f = 0; f < nf; ++f) out.face_side[f] = r.source_side[node_of[f]] ? 0 : 1;
  for (std::uint32_t e = 0; e < ne; ++e)
    if (out.face_side[g_.face[2 * e]] != out.face_side[g_.face[2 * e + 1]]) out.edges.push_back(e), out.cost += length[e];
  if (out.cost != r.value)
    throw std::logic_error("planar separator: the cut costs " + std::to_string(out.cost) + ", the flow is " +
                           std::to_string(r.value));
  out.stats.nodes = nodes;
  out.stats.arcs = p.arcs.size();
  out.stats.flow = r.stats;
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

PlanarCut planar_separating_cut(const PlanarGraph& g, const std::vector<std::uint8_t>& region) {
  return PlanarSeparator(g).cut(region, true);
}

}  // namespace hexcycle::flow
